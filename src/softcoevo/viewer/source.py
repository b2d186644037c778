"""What a viewer page shows: a body, its phase offsets and the physics to simulate it in, from a SOURCE.

SOURCE is any of: a ``best.json`` (plain or ``.gz``), a run directory (ours or a published one), a results
directory or published folder (its fittest SAM of one method, as the robustness test picks it), a
``.vxa``, a ``voxelyze_ref/v1`` JSON case or a ``published_sams/v1`` file (``FILE.json#entry``); several
``best.json`` files or run directories mean the fittest of them. The files are read by the loaders of
:mod:`softcoevo.bodies`, :mod:`softcoevo.physics.vxa` and :mod:`softcoevo.physics.refcase`.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from softcoevo import layout
from softcoevo.bodies import LoadedSam, check_claim, fittest, load_sam, load_vxa, vouched_best

from softcoevo.physics.readings import Reading

if TYPE_CHECKING:
    from softcoevo.physics import PhysicsParams

@dataclass(frozen=True)
class ViewSource:
    """A body ready to simulate and show, with where it and its physics came from."""

    materials: np.ndarray  # uint8 (nx, ny, nz)
    offsets: np.ndarray  # float64 cycles (nx, ny, nz)
    params: PhysicsParams
    label: str
    source: str
    fitness: float | None
    notes: tuple[str, ...]  # what the page should say about choices made for the user (physics, offsets)
    reading: Reading = Reading()  # the study's reading (physics.reading) and its rest rule; the paper's by default


def _reading_of(physics: dict | None) -> Reading:
    """The reading of a ``physics`` section (softcoevo.physics.presets.reading_from_config)."""
    from softcoevo.physics.presets import reading_from_config

    return reading_from_config(physics or {})


def _physics_of_config(path: str | Path) -> tuple[PhysicsParams, Reading]:
    from softcoevo import studyconfig

    study = studyconfig.load(path)
    return study.physics.params(), _reading_of(study.section("physics"))


def _physics_of_run(run_dir: Path) -> tuple[PhysicsParams, Reading, str] | None:
    """The physics a run evolved in and the reading it selected on, from its ``run.json`` (``settings.physics``,
    else ``study_config.physics``), or None without one."""
    from softcoevo import records

    run_json = run_dir / layout.RUN_JSON
    if layout.locate(run_json) is None:
        return None
    info = records.read_run_json(run_json)  # its sections' types, and its physics by the config's rules
    params = records.run_physics(info, path=run_json)
    physics = (info.get("study_config") or {}).get("physics") or info["settings"].get("physics") or {}
    reading = _reading_of(info["settings"].get("physics") or physics)
    return params, reading, f"physics of {run_json} (preset {physics.get('preset', 'paper')})"


def _paper_physics() -> PhysicsParams:
    from softcoevo.physics import PhysicsParams

    return PhysicsParams.paper()


def _finish(sam: LoadedSam, params: PhysicsParams, notes: list[str], reading: Reading = Reading()) -> ViewSource:
    from softcoevo.bodies import UNVERIFIED_MARK

    if sam.source.endswith(UNVERIFIED_MARK):
        notes.append(f"taken with --unverified: no run.json vouches for {sam.source[:-len(UNVERIFIED_MARK)]}")
    offsets = sam.offsets
    if offsets is None:
        offsets = np.zeros(sam.materials.shape, dtype=np.float64)
        notes.append(f"{sam.source} has no phase offsets: every active voxel is driven in phase (offset 0)")
    if not reading.is_paper:
        notes.append(f"the study reads {reading.name}" + (f" at rest (every voxel slower than {reading.rest_speed:g} m/s over "
                     f"the last {reading.rest_window:g} s)" if reading.rest_speed is not None else ""))
    return ViewSource(materials=sam.materials, offsets=np.asarray(offsets, dtype=np.float64), params=params,
                      label=sam.label, source=sam.source, fitness=sam.fitness, notes=tuple(notes), reading=reading)


def _best_json_of(path: Path) -> Path | None:
    """``path`` itself for a best.json (``.gz`` stripped: the readers find either), a run directory's
    best.json, or None."""
    if path.is_dir():
        best = path / layout.BEST_JSON
        return best if layout.locate(best) is not None else None
    if path.name == f"{layout.BEST_JSON}.gz" or (path.suffix == ".gz" and path.stem.endswith(".json")):
        return path.with_suffix("")
    return path if path.suffix == ".json" else None


def _runs_physics(best: Path, config: str | None, notes: list[str]) -> tuple[PhysicsParams, Reading]:
    if config is not None:
        notes.append(f"physics of {config}")
        return _physics_of_config(config)
    found = _physics_of_run(best.parent)
    if found is None:
        notes.append(f"no {layout.RUN_JSON} beside {best}: the paper's physics")
        return _paper_physics(), Reading()
    notes.append(found[2])
    return found[0], found[1]


def _decisive(best: Path | str, *, unverified: bool, label: str | None = None) -> LoadedSam:
    """A SAM file the page shows as a run's result: a best.json must be vouched for by its run.json (or be
    taken ``unverified``, the page then says so) and is re-simulated against its claim; any other file as it is."""
    sam = load_sam(best, label=label)
    if sam.fitness is None or "#" in str(best):
        return sam
    sam = vouched_best(best, label=label, unverified=unverified)
    check_claim(sam)
    return sam


def _results_dir(path: Path, *, config: str | None, method: str, unverified: bool = False) -> ViewSource:
    """The fittest SAM of ``method`` in a results directory or published folder (as `softcoevo robustness`)."""
    from softcoevo import studyconfig
    from softcoevo.figures.build import best_json_paths
    from softcoevo.published import MANIFEST, read_manifest

    if method not in layout.VIEWER_METHODS:
        raise ValueError(f"--method: expected one of {list(layout.VIEWER_METHODS)}, got {method!r}")
    if config is None:
        if not (path / MANIFEST).is_file():
            raise ValueError(f"{path}: a results directory; name its study config with --config")
        config = read_manifest(path)["config"]
        if not Path(config).is_file():
            raise FileNotFoundError(f"{path / MANIFEST} names the config {config!r}, which does not exist here; "
                                    "run from the checkout or name it with --config")
    study = studyconfig.load(config)
    paths = best_json_paths(path, study, method=method)
    if not paths:
        raise ValueError(f"{path}: no {method} best.json of the runs {config} plans")
    sam = fittest(paths, verify=True, unverified=unverified)
    notes = [f"the fittest {method} SAM of {len(paths)} runs in {path}", f"physics of {config}"]
    return _finish(sam, study.physics.params(), notes, _reading_of(study.section("physics")))


def resolve(sources: Sequence[str | Path], *, config: str | None = None, method: str = "coevolution",
            unverified: bool = False) -> ViewSource:
    """The body, offsets and physics that SOURCE(s) describe; ValueError / FileNotFoundError naming the file.

    The physics is ``config``'s when given, else the file's own (a ``.vxa``, a JSON case, a run's
    ``run.json``, a published folder's config), else the paper's; the page says which. A best.json must be
    vouched for by its run's run.json unless ``unverified`` (softcoevo.bodies.vouched_best), and its claim
    is re-simulated.
    """
    if not sources:
        raise ValueError("SOURCE: name a best.json, a run or results directory, a .vxa or a JSON case")
    paths = [Path(s) for s in sources]
    if len(paths) > 1:
        bests = [_best_json_of(p) for p in paths]
        for p, b in zip(paths, bests):
            if b is None:
                raise ValueError(f"{p}: several SOURCEs must all be best.json files or run directories")
        sam = fittest(bests, verify=True, unverified=unverified)
        notes = [f"the fittest of {len(bests)} best.json files"]
        params, reading = _runs_physics(Path(sam.source), config, notes)
        return _finish(sam, params, notes, reading)
    spec = str(sources[0])
    path = Path(spec.split("#", 1)[0]) if "#" in spec else paths[0]
    if path.is_dir():
        best = _best_json_of(path)
        if best is not None:
            notes: list[str] = []
            sam = _decisive(best, unverified=unverified)
            params, reading = _runs_physics(best, config, notes)
            return _finish(sam, params, notes, reading)
        if any((path / d).is_dir() for d in ("coevolution", "afpo")):
            return _results_dir(path, config=config, method=method, unverified=unverified)
        raise ValueError(f"{path}: neither a run directory (no {layout.BEST_JSON}) nor a results directory "
                         "(no coevolution/ or afpo/)")
    if not path.exists() and layout.locate(path) is None:
        raise FileNotFoundError(f"SOURCE {spec!r} does not exist")
    if path.suffix.lower() == ".vxa":
        from softcoevo.physics import read_vxa

        sam = load_vxa(path)
        notes = []
        if config is not None:
            notes.append(f"physics of {config}")
            params, reading = _physics_of_config(config)
            return _finish(sam, params, notes, reading)
        notes.append(f"physics of {path}")
        return _finish(sam, read_vxa(path).params, notes)
    if path.name.lower().endswith(".vxa.gz"):
        raise ValueError(f"SOURCE {spec!r}: a compressed .vxa; name its run directory (its best.json.gz) instead, "
                         "or decompress it")
    best = _best_json_of(path)
    if best is None:
        raise ValueError(f"SOURCE {spec!r}: unsupported file type; expected best.json(.gz), a .vxa or a JSON case")
    if "#" not in spec and _schema(best) == "voxelyze_ref/v1":
        return _refcase(best, config)
    notes = []
    sam = _decisive(f"{best}#{spec.split('#', 1)[1]}" if "#" in spec else best, unverified=unverified)
    if sam.offsets is None and config is None:  # a published_sams/v1 layout: no run beside it
        notes.append("the paper's physics")
        return _finish(sam, _paper_physics(), notes)
    params, reading = _runs_physics(best, config, notes)
    return _finish(sam, params, notes, reading)


def _schema(path: Path) -> object:
    from softcoevo.stored import read_text

    try:
        data = json.loads(read_text(path))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: not valid JSON ({exc})") from None
    return data.get("schema") if isinstance(data, dict) else None


def _refcase(path: Path, config: str | None) -> ViewSource:
    from softcoevo.bodies import validate_materials
    from softcoevo.physics.refcase import load_refcase

    case = load_refcase(path)
    materials = validate_materials(case.materials, source=str(path), dims=None)
    notes = [f"physics of {config}" if config else f"physics of the case {path}"]
    params, reading = _physics_of_config(config) if config else (case.params, Reading())
    sam = LoadedSam(materials=materials, offsets=case.phase_offsets, label=case.name, source=str(path))
    return _finish(sam, params, notes, reading)
