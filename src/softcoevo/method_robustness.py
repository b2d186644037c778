"""The robustness of the methods: every run's best SAM under the robustness test's random controllers.

The robustness test (``softcoevo.robustness``) drives one fittest SAM per method with K offset sets, so
its p-values describe two particular bodies (the K sets are technical replicates of one body each). The
paper's claim is about what the methods *discover*; here every run's best SAM (each planned strategy x
n and every AFPO seed) meets the same first M offset sets of the same draw, and is summarised by its
per-body mean displacements, one value per run, which ``softcoevo.stats.methods`` compares.

Under a reading other than the paper's (the bending task, read at rest) each body's row also holds the mean,
median and sd of the end slab's readings (``mean_end_rise``, ..., ``sd_tip_angle``) and ``n_not_at_rest``, the
sets whose body was not at rest when read; those sets are left out of every summary like diverged ones. The
paper's bodies.tsv keeps its columns, byte for byte.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from softcoevo import layout
from softcoevo.robustness import Arm, draw_offset_sets, simulate_arms

BODY_COLUMNS = layout.METHODS_BODY_COLUMNS


@dataclass(frozen=True)
class PlannedBody:
    """One run whose best SAM is tested: its method, strategy, n, seed and best.json path."""

    method: str
    strategy: str
    n: int
    seed: int
    path: Path


def planned_bodies(config, results: str | Path) -> list[PlannedBody]:
    """Every planned run of the study (coevolution strategy x n x seed, then AFPO seeds), present or not."""
    runs = [PlannedBody("coevolution", s, int(n), int(k), layout.coevolution_run_dir(results, s, n, k) / layout.BEST_JSON)
            for s, n, k in layout.planned_coevolution_runs(config)]
    return runs + [PlannedBody("afpo", "AFPO", 0, int(k), layout.afpo_run_dir(results, k) / layout.BEST_JSON)
                   for k in config.afpo.seeds]


def controller_count(config) -> int:
    """M: the offset sets each body meets (``methods_robustness.n_controllers``, else all K of robustness)."""
    m = config.methods_robustness.n_controllers
    return int(config.robustness.n_controllers if m is None else m)


def reading_columns(reading=None) -> tuple[str, ...]:
    """The columns bodies.tsv adds to ``BODY_COLUMNS`` under ``reading`` (a ``physics.readings.Reading``): none
    for the paper's; else ``n_not_at_rest`` and the mean, median and sd of each end-slab reading."""
    if reading is None or reading.is_paper:
        return ()
    return ("n_not_at_rest", *(f"{s}_{r}" for r in _end_readings() for s in ("mean", "median", "sd")))


def _end_readings() -> tuple[str, ...]:
    """The end slab's readings (every reading but the paper's corner)."""
    from softcoevo.physics.readings import READINGS

    return tuple(r for r in READINGS if r != "corner_rise")


def summarise(per_set: pd.DataFrame, reading=None) -> dict[str, float | int]:
    """Per-body summary of one body's rows of ``simulate_arms``: sets, diverged, mean/median/sd of yz and z, and
    under a reading other than the paper's (``reading``) the sets not at rest and the end slab's readings.

    Diverged sets, and sets not at rest when read, are counted and left out of the summaries (NaN when none is left)."""
    diverged = per_set["diverged"].astype(bool)
    extra = bool(reading_columns(reading))
    rest = per_set["at_rest"].astype(bool) if extra else ~diverged
    ok = per_set[~diverged & rest]
    out: dict[str, float | int] = {"n_sets": int(len(per_set)), "n_diverged": int(diverged.sum())}
    named = [("yz", "displacement_yz"), ("z", "displacement_z")]
    if extra:
        out["n_not_at_rest"] = int((~diverged & ~rest).sum())
        named += [(r, r) for r in _end_readings()]
    for metric, col in named:
        x = ok[col].to_numpy(np.float64)
        x = x[np.isfinite(x)] if extra else x
        out[f"mean_{metric}"] = float(x.mean()) if x.size else float("nan")
        out[f"median_{metric}"] = float(np.median(x)) if x.size else float("nan")
        out[f"sd_{metric}"] = float(x.std(ddof=1)) if x.size > 1 else float("nan")
    return out


def body_table(config, results: str | Path, *, threads: int | None = None) -> tuple[pd.DataFrame, list[str]]:
    """Simulate every present run's best SAM with the first M offset sets; (bodies table, notes on missing runs)."""
    from softcoevo.bodies import load_best_json
    from softcoevo.physics.presets import reading_from_config

    sets = draw_offset_sets(config.robustness.n_controllers, seed=config.robustness.seed)[: controller_count(config)]
    params = config.physics.params()
    reading = reading_from_config(config.section("physics") or {})
    rows, notes = [], []
    for body in planned_bodies(config, results):
        if layout.locate(body.path) is None:
            notes.append(f"{body.path}: missing; that run is left out")
            continue
        sam = load_best_json(body.path, label=f"{body.strategy}/n{body.n}/seed{body.seed}")
        per_set = simulate_arms([Arm(sam, body.method)], sets, params=params, threads=threads, reading=reading)
        rows.append({"method": body.method, "strategy": body.strategy, "n": body.n, "seed": body.seed,
                     "fitness": sam.fitness, **_counts(sam.materials), **summarise(per_set, reading)})
    return pd.DataFrame(rows, columns=[*BODY_COLUMNS, *reading_columns(reading)]), notes


def _counts(materials: np.ndarray) -> dict[str, int]:
    from softcoevo.canvas import material_counts

    counts = material_counts(materials)
    return {k: int(counts[k]) for k in ("n_empty", "n_passive", "n_active")}


def write_bodies(out_dir: str | Path, table: pd.DataFrame) -> Path:
    """Write ``bodies.tsv`` atomically into ``out_dir``; return its path."""
    from softcoevo.runio import atomic_write_text, output_dir

    path = output_dir(out_dir) / layout.METHODS_BODIES_TSV
    columns = [*BODY_COLUMNS, *(c for c in table.columns if c not in BODY_COLUMNS)]  # a reading's columns after the paper's
    atomic_write_text(path, table[columns].to_csv(sep="\t", index=False, float_format="%.12g", na_rep="nan"))
    return path
