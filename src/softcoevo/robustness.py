"""The robustness test: chosen SAMs driven by the same K random phase-offset sets.

The paper asks how well a morphology works with controllers it was not evolved with. Each of K
offset sets gives every lattice site an offset drawn uniformly from [-2pi, 2pi] (cycles, the
authors' controller clamp range); every SAM sees the *same* sets, so the samples are paired by set
index and the paired tests of ``softcoevo.stats.robust`` apply.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np
import pandas as pd

from softcoevo import layout
from softcoevo.bodies import LoadedSam
from softcoevo.canvas import DIMS, FLAT_ORDER, material_counts, xyz_to_flat

OFFSET_LOW = -2.0 * np.pi
OFFSET_HIGH = 2.0 * np.pi
CHUNK = 256
"""Simulations per simulate_many call: bounds memory (each result holds full per-voxel state)."""


@dataclass(frozen=True)
class Arm:
    """One SAM of the test and its role: coevolution, afpo, published (the authors' AFPO SAM) or user."""

    sam: LoadedSam
    role: str


def draw_offset_sets(k: int, *, seed: int, dims: tuple[int, int, int] = DIMS) -> np.ndarray:
    """K offset sets, shape ``(k, nx, ny, nz)``, every site U[-2pi, 2pi] from ``numpy.random.default_rng(seed)``.

    Drawn in one call, so set i does not depend on k (the first sets of a larger K are the same).
    """
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1:
        raise ValueError(f"k (robustness.n_controllers) must be a positive integer, got {k!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed (robustness.seed) must be an integer >= 0, got {seed!r}")
    rng = np.random.default_rng(int(seed))
    return rng.uniform(OFFSET_LOW, OFFSET_HIGH, size=(int(k), *dims))


def simulate_arms(arms: Sequence[Arm], offset_sets: np.ndarray, *, params=None, threads: int | None = None,
                  reading=None) -> pd.DataFrame:
    """Simulate every arm with every offset set; tidy table (sam, set_index, displacement_z, displacement_yz, diverged).

    Under a study reading other than the paper's corner (``reading``, a ``physics.readings.Reading``) the table
    also holds every reading of the end slab (``end_rise``, ``tip_angle``) and ``at_rest`` (the reading's rest
    rule): with held actuation a random offset set is a random strain map, read at rest like evolution's."""
    from softcoevo.physics import simulate_many
    from softcoevo.physics.readings import READINGS, read_all

    extra = reading is not None and not reading.is_paper
    extra_names = [name for name in READINGS if name != "corner_rise"] if extra else []

    labels = [a.sam.label for a in arms]
    if len(set(labels)) != len(labels):
        raise ValueError(f"SAM labels must be unique, got {labels}")
    sets = np.asarray(offset_sets, dtype=np.float64)
    rows: list[pd.DataFrame] = []
    for arm in arms:
        if sets.shape[1:] != arm.sam.materials.shape:
            raise ValueError(f"offset sets have shape {sets.shape[1:]} but SAM {arm.sam.label!r} has shape {arm.sam.materials.shape}")
        dz = np.empty(len(sets))
        dyz = np.empty(len(sets))
        div = np.zeros(len(sets), dtype=bool)
        more = {name: np.empty(len(sets)) for name in extra_names}
        rest = np.zeros(len(sets), dtype=bool)
        for start in range(0, len(sets), CHUNK):
            chunk = sets[start : start + CHUNK]
            try:
                results = simulate_many([arm.sam.materials] * len(chunk), list(chunk), params, threads=threads)
            except (ValueError, TypeError) as exc:  # the engine's refusal, named by the SAM's file
                raise ValueError(f"{arm.sam.source}: {exc}") from None
            for j, r in enumerate(results):
                dz[start + j] = r.displacement_z
                dyz[start + j] = r.displacement_yz
                div[start + j] = r.diverged
                if extra:
                    values = read_all(r, reading.lattice_dim)
                    for name in extra_names:
                        more[name][start + j] = values[name]
                    rest[start + j] = not r.diverged and reading.at_rest(r)
        columns = {"sam": arm.sam.label, "set_index": np.arange(len(sets)), "displacement_z": dz, "displacement_yz": dyz,
                   "diverged": div, **more, **({"at_rest": rest} if extra else {})}
        rows.append(pd.DataFrame(columns))
    return pd.concat(rows, ignore_index=True)


def parse_user_sam(spec: str) -> tuple[str, str]:
    """Split a ``LABEL=PATH`` command-line value."""
    if "=" not in spec:
        raise ValueError(f"--sam {spec!r}: expected LABEL=PATH (PATH a best.json, a .vxa or FILE.json#entry)")
    label, path = spec.split("=", 1)
    label, path = label.strip(), path.strip()
    if not label or not path:
        raise ValueError(f"--sam {spec!r}: expected LABEL=PATH with a non-empty label and path")
    return label, path


def choose_arms(
    coevolution: Sequence[str | Path],
    afpo: Sequence[str | Path],
    *,
    user_sams: Sequence[str] = (),
    published: str | Path | None = None,
    published_entry: str = "catheter_1",
    unverified: bool = False,
) -> tuple[list[Arm], list[str]]:
    """The arms of the test: fittest coevolution and AFPO SAMs, user SAMs, and the published AFPO SAM if present.

    Every best.json among them decides what is tested, so it must be vouched for by its run's run.json
    (``unverified`` takes one that is not; its source then says so) and its claim is re-simulated (one
    simulation each, softcoevo.bodies.check_claim). Returns (arms in that order, notes about what was
    skipped).
    """
    from softcoevo.bodies import check_claim, fittest, load_published, load_sam, vouched_best

    notes: list[str] = []
    arms: list[Arm] = []
    if coevolution:
        arms.append(Arm(fittest(list(coevolution), label="coevolution", verify=True, unverified=unverified), "coevolution"))
    if afpo:
        arms.append(Arm(fittest(list(afpo), label="afpo", verify=True, unverified=unverified), "afpo"))
    for spec in user_sams:
        label, path = parse_user_sam(spec)
        sam = load_sam(path, label=label)
        if sam.fitness is not None:  # a best.json: it claims a result
            sam = vouched_best(path, label=label, unverified=unverified)
            check_claim(sam)
        arms.append(Arm(sam, "user"))
    if published is not None:
        p = Path(published)
        if p.is_file():
            arms.append(Arm(load_published(p, published_entry), "published"))
        else:
            notes.append(f"published SAMs file {str(p)!r} not found: the {published_entry} arm is skipped")
    if not arms:
        raise ValueError("no SAM to test: give --coevolution, --afpo or --sam files")
    labels = [a.sam.label for a in arms]
    dup = sorted({x for x in labels if labels.count(x) > 1})
    if dup:
        raise ValueError(f"SAM labels must be unique; repeated: {dup} (labels 'coevolution', 'afpo' and '{published_entry}' are taken)")
    return arms, notes


def sams_record(arms: Sequence[Arm]) -> dict[str, dict]:
    """The content of ``sams.json``: label -> role, source file, materials (flat), fitness where known."""
    out: dict[str, dict] = {}
    for a in arms:
        m = a.sam.materials
        out[a.sam.label] = {
            "role": a.role,
            "source": a.sam.source,
            "fitness": a.sam.fitness,
            "dims": list(m.shape),
            "flat_order": FLAT_ORDER,
            "materials": xyz_to_flat(m).astype(int).tolist(),
            **material_counts(m),  # n_active, n_passive, n_empty
        }
    return out


def write_sams_json(path: str | Path, record: dict[str, dict]) -> None:
    """Write ``sams.json`` atomically (:func:`sams_record` builds the record; ``layout.read_sams_json`` reads it)."""
    from softcoevo.runio import atomic_write_text

    atomic_write_text(path, json.dumps(record, indent=1))


def write_outputs(out_dir: str | Path, *, offset_sets: np.ndarray, table: pd.DataFrame, arms: Sequence[Arm]) -> list[Path]:
    """Write offset_sets.npy, robustness.tsv and sams.json into ``out_dir``; return the paths."""
    import io

    from softcoevo.runio import atomic_write_bytes, atomic_write_text, output_dir

    out = output_dir(out_dir)
    paths = [out / name for name in layout.ROBUSTNESS_FILES]  # offset_sets.npy, robustness.tsv, sams.json
    buf = io.BytesIO()
    np.save(buf, np.asarray(offset_sets, dtype=np.float64))
    atomic_write_bytes(paths[0], buf.getvalue())
    t = table.copy()
    for flag in ("diverged", "at_rest"):  # at_rest: a study read at rest only
        if flag in t.columns:
            t[flag] = t[flag].map({True: "true", False: "false"})
    atomic_write_text(paths[1], t.to_csv(sep="\t", index=False, float_format="%.12g", na_rep="nan"))
    write_sams_json(paths[2], sams_record(arms))
    return paths
