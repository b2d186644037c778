"""Loading SAM (soft actuator morphology) files into arrays, with validation.

Three sources describe a body: our own run output ``best.json`` (schema ``softcoevo/best/v1``), a
Voxelyze ``.vxa`` file (read through :func:`softcoevo.physics.read_vxa`), and an entry of the authors'
published layouts (schema ``published_sams/v1``, e.g. ``catheters.json#catheter_1``). Every loader
returns the same :class:`LoadedSam`, so the robustness test and the figures do not care where a body
came from, and every malformed file is rejected with a message that names it.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from softcoevo.brief import brief
from softcoevo.canvas import ACTIVE_MATERIALS, DIMS, MATERIAL_IDS, MATERIAL_NAMES, PASSIVE_MATERIALS, flat_to_xyz
from softcoevo.layout import BEST_SCHEMA, PUBLISHED_SAMS_SCHEMA, locate
from softcoevo.stored import read_text


@dataclass(frozen=True)
class LoadedSam:
    """A body ready to simulate: materials ``[x, y, z]`` and, when the file has them, phase offsets."""

    materials: np.ndarray  # uint8, (nx, ny, nz)
    offsets: np.ndarray | None  # float64 cycles, (nx, ny, nz), or None
    label: str
    source: str  # the file (and entry) it came from
    fitness: float | None = None  # the fitness stored in the file, where it has one
    resimulated: dict | None = None  # best.json's claim of what a re-simulation gives, where it has one


def validate_materials(materials: np.ndarray, *, source: str, dims: tuple[int, int, int] | None = DIMS) -> np.ndarray:
    """Check shape and material ids of a body and return it as uint8; raise ValueError naming ``source``."""
    arr = np.asarray(materials)
    if dims is not None and arr.shape != tuple(dims):
        raise ValueError(f"{source}: SAM has shape {arr.shape}, expected {tuple(dims)} (nx, ny, nz)")
    if arr.ndim != 3:
        raise ValueError(f"{source}: SAM must be a 3-D array [x, y, z], got {arr.ndim} dimensions")
    if arr.dtype.kind == "f":
        if not np.all(np.isfinite(arr)) or not np.all(arr == np.round(arr)):
            raise ValueError(f"{source}: material ids must be integers in {sorted(MATERIAL_IDS)}")
    elif arr.dtype.kind not in "iub":
        raise ValueError(f"{source}: material ids must be integers, got dtype {arr.dtype}")
    values = set(np.unique(arr).astype(np.int64).tolist())
    unknown = sorted(values - MATERIAL_IDS)
    if unknown:
        raise ValueError(
            f"{source}: unknown material ids {unknown}; expected only {sorted(MATERIAL_IDS)} "
            f"({', '.join(f'{k} {v}' for k, v in sorted(MATERIAL_NAMES.items()))})"
        )
    if not (values & (ACTIVE_MATERIALS | PASSIVE_MATERIALS)):
        raise ValueError(f"{source}: SAM has no voxels (every site is empty)")
    return arr.astype(np.uint8)


def _validate_offsets(offsets: np.ndarray, *, source: str, shape: tuple[int, ...]) -> np.ndarray:
    arr = np.asarray(offsets, dtype=np.float64)
    if arr.shape != shape:
        raise ValueError(f"{source}: phase offsets have shape {arr.shape}, expected {shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{source}: phase offsets contain NaN or infinite values")
    if arr.size and float(np.max(np.abs(arr))) > FLOAT32_MAX:
        raise ValueError(f"{source}: phase offsets beyond the engine's float32 range (|offset| <= {FLOAT32_MAX:.4g} cycles)")
    return arr


FLOAT32_MAX = float(np.finfo(np.float32).max)
"""The engine stores offsets as float32 (softcoevo.physics.engine refuses larger ones, naming no file)."""


def _dims_of(data: dict, *, source: str) -> tuple[int, int, int]:
    dims = data.get("dims")
    if not (isinstance(dims, list) and len(dims) == 3 and all(isinstance(d, int) and d > 0 for d in dims)):
        raise ValueError(f"{source}: key 'dims' must be a list of 3 positive integers, got {brief(dims)}")
    return (dims[0], dims[1], dims[2])


def _flat_field(values, *, source: str, key: str, dims: tuple[int, int, int]) -> np.ndarray:
    if not isinstance(values, list):
        raise ValueError(f"{source}: key {key!r} must be a flat list, got {type(values).__name__}")
    size = dims[0] * dims[1] * dims[2]
    if len(values) != size:
        raise ValueError(f"{source}: key {key!r} has {len(values)} values, expected {size} for dims {list(dims)}")
    try:
        arr = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{source}: key {key!r} must hold numbers only") from None
    return flat_to_xyz(arr, dims)


def _read_json(path: Path) -> dict:
    """A JSON object from ``path`` or its ``.gz`` (a published folder)."""
    if locate(path) is None:
        raise FileNotFoundError(f"SAM file {str(path)!r} does not exist")
    try:
        data = json.loads(read_text(path))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: not valid JSON ({exc})") from None
    if not isinstance(data, dict):
        raise ValueError(f"{path}: expected a JSON object, got {type(data).__name__}")
    return data


def load_best_json(path: str | Path, *, label: str | None = None, dims: tuple[int, int, int] | None = DIMS) -> LoadedSam:
    """Load a run's ``best.json`` (schema ``softcoevo/best/v1``): materials, offsets and stored fitness."""
    path = Path(path)
    data = _read_json(path)
    return _best_from_dict(data, source=str(path), label=label, dims=dims)


def _best_from_dict(data: dict, *, source: str, label: str | None, dims) -> LoadedSam:
    if data.get("schema") != BEST_SCHEMA:
        raise ValueError(f"{source}: key 'schema' is {brief(data.get('schema'))}, expected {BEST_SCHEMA!r}")
    file_dims = _dims_of(data, source=source)
    if dims is not None and file_dims != tuple(dims):
        raise ValueError(f"{source}: SAM has dims {list(file_dims)}, expected {list(dims)}")
    for key in ("materials", "phase_offsets", "fitness"):
        if key not in data:
            raise ValueError(f"{source}: key {key!r} is missing")
    materials = validate_materials(
        _flat_field(data["materials"], source=source, key="materials", dims=file_dims), source=source, dims=dims
    )
    offsets = _validate_offsets(
        _flat_field(data["phase_offsets"], source=source, key="phase_offsets", dims=file_dims),
        source=source,
        shape=materials.shape,
    )
    fitness = data["fitness"]
    if not isinstance(fitness, (int, float)) or isinstance(fitness, bool):
        raise ValueError(f"{source}: key 'fitness' must be a number, got {brief(fitness)}")
    from softcoevo.records import check_best_json

    check_best_json(data, path=source)
    if label is None:
        method = data.get("method", "sam")
        parts = [str(method)]
        if method == "coevolution":
            parts += [str(data.get("strategy")), f"n{data.get('n')}"]
        parts.append(f"seed{data.get('seed')}")
        label = "_".join(parts)
    return LoadedSam(materials=materials, offsets=offsets, label=label, source=source, fitness=float(fitness),
                     resimulated=data.get("resimulated"))


def load_published(path: str | Path, entry: str, *, label: str | None = None, dims: tuple[int, int, int] | None = DIMS) -> LoadedSam:
    """Load one entry (e.g. ``catheter_1``) of a ``published_sams/v1`` file; it has no offsets."""
    path = Path(path)
    data = _read_json(path)
    source = f"{path}#{entry}"
    if data.get("schema") != PUBLISHED_SAMS_SCHEMA:
        raise ValueError(f"{path}: key 'schema' is {brief(data.get('schema'))}, expected {PUBLISHED_SAMS_SCHEMA!r}")
    file_dims = _dims_of(data, source=str(path))
    if dims is not None and file_dims != tuple(dims):
        raise ValueError(f"{path}: SAMs have dims {list(file_dims)}, expected {list(dims)}")
    sams = data.get("sams")
    if not isinstance(sams, dict):
        raise ValueError(f"{path}: key 'sams' must be an object of named layouts")
    if entry not in sams:
        raise ValueError(f"{path}: no SAM named {entry!r}; available: {brief(sorted(sams))}")
    item = sams[entry]
    if not isinstance(item, dict) or "materials" not in item:
        raise ValueError(f"{source}: entry must be an object with key 'materials'")
    materials = validate_materials(
        _flat_field(item["materials"], source=source, key="materials", dims=file_dims), source=source, dims=dims
    )
    return LoadedSam(materials=materials, offsets=None, label=label or entry, source=source, fitness=None)


def load_vxa(path: str | Path, *, label: str | None = None, dims: tuple[int, int, int] | None = DIMS) -> LoadedSam:
    """Load a Voxelyze ``.vxa`` file through :func:`softcoevo.physics.read_vxa`."""
    from softcoevo.physics import read_vxa  # the engine layer; imported only when needed

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"SAM file {str(path)!r} does not exist")
    body = read_vxa(path)
    materials = validate_materials(np.asarray(body.materials), source=str(path), dims=dims)
    offsets = None
    if getattr(body, "phase_offsets", None) is not None:
        offsets = _validate_offsets(body.phase_offsets, source=str(path), shape=materials.shape)
    return LoadedSam(materials=materials, offsets=offsets, label=label or path.stem, source=str(path), fitness=None)


def load_sam(spec: str | Path, *, label: str | None = None, dims: tuple[int, int, int] | None = DIMS) -> LoadedSam:
    """Load a SAM from any supported file, chosen by content: ``best.json``, ``FILE.json#entry``, ``.vxa``.

    ``spec`` is a path, optionally followed by ``#entry`` for a published-SAMs file (which holds several
    layouts); a published file without ``#entry`` is accepted only when it holds exactly one layout.
    """
    text = str(spec)
    entry = None
    if "#" in text:
        text, entry = text.rsplit("#", 1)
    path = Path(text)
    if path.suffix.lower() == ".vxa":
        if entry is not None:
            raise ValueError(f"{spec}: '#entry' applies only to a published-SAMs JSON file, not a .vxa")
        return load_vxa(path, label=label, dims=dims)
    if path.suffix.lower() != ".json":
        raise ValueError(f"{spec}: unsupported SAM file type {path.suffix!r}; expected .json (best.json or published SAMs) or .vxa")
    data = _read_json(path)
    schema = data.get("schema")
    if schema == BEST_SCHEMA:
        if entry is not None:
            raise ValueError(f"{spec}: '#entry' applies only to a published-SAMs file, this is a best.json")
        return _best_from_dict(data, source=str(path), label=label, dims=dims)
    if schema == PUBLISHED_SAMS_SCHEMA:
        if entry is None:
            names = sorted(data.get("sams", {}) or {})
            if len(names) != 1:
                raise ValueError(f"{path}: holds SAMs {names}; name one as {path}#NAME")
            entry = names[0]
        return load_published(path, entry, label=label, dims=dims)
    raise ValueError(f"{path}: key 'schema' is {brief(schema)}, expected {BEST_SCHEMA!r} or {PUBLISHED_SAMS_SCHEMA!r}")


def fittest(paths: "list[str | Path]", *, label: str | None = None, dims: tuple[int, int, int] | None = DIMS,
            verify: bool = False, unverified: bool = False) -> LoadedSam:
    """The SAM with the highest stored ``fitness`` among ``best.json`` files (ties: the first given).

    Every file is validated, so a malformed one is reported even when another is fitter. With ``verify``
    (where the choice decides something: the robustness test, the viewer), every file must be vouched for
    by its run's run.json (:func:`vouched_best`; ``unverified`` takes one that is not, marked so in its
    ``source``) and the winner's claim is re-simulated (:func:`check_claim`).
    """
    if not paths:
        raise ValueError("no best.json files given to choose the fittest SAM from")
    best: LoadedSam | None = None
    for p in paths:
        sam = vouched_best(p, label=label, dims=dims, unverified=unverified) if verify else load_best_json(p, label=label, dims=dims)
        if not np.isfinite(sam.fitness):
            continue
        if best is None or sam.fitness > best.fitness:
            best = sam
    if best is None:
        raise ValueError(f"none of {[str(p) for p in paths]} has a finite fitness")
    if verify:
        check_claim(best)
    return best


UNVERIFIED_MARK = " (unverified: no run.json vouches for it)"
"""What the ``source`` of a SAM taken with ``--unverified`` says, in every output that names it."""


def vouched_best(path: str | Path, *, label: str | None = None, dims: tuple[int, int, int] | None = DIMS,
                 unverified: bool = False) -> LoadedSam:
    """A best.json whose run's run.json is there to vouch for it (its digest checked on reading, the record
    itself checked by softcoevo.records); without one, refused unless ``unverified`` (then its ``source``
    says so, :data:`UNVERIFIED_MARK`)."""
    from softcoevo.layout import RUN_JSON
    from softcoevo.stored import UnvouchedFileError

    path = Path(path)
    sam = load_best_json(path, label=label, dims=dims)  # what is wrong inside it is named first
    if locate(path.parent / RUN_JSON) is None:
        if not unverified:
            raise UnvouchedFileError(
                f"{path}: no {RUN_JSON} beside it records its digest, so nothing vouches for what it claims (a run "
                f"writes {RUN_JSON} last, when it finishes); restore the run's {RUN_JSON}, or give --unverified to "
                "use it anyway (every output then says so)")
        return dataclasses.replace(sam, source=sam.source + UNVERIFIED_MARK)
    return sam


CLAIM_ABS_TOL = 1e-9
"""Metres (or radians): how far a re-simulation may differ from what best.json claims (the engine is
deterministic; the margin is for another machine's floating-point rounding)."""
CLAIM_REL_TOL = 1e-6


def _close(a: float | None, b: float | None) -> bool:
    if a is None or b is None:
        return a is None and b is None
    return abs(a - b) <= CLAIM_ABS_TOL + CLAIM_REL_TOL * max(abs(a), abs(b))


def check_claim(sam: LoadedSam) -> None:
    """Re-simulate a vouched best.json's body (one simulation, in its run's physics from run.json) and refuse
    it unless the result is what the file claims (``resimulated``: the corner's displacements, whether the
    reading failed, every reading recorded beside them) and the claimed fitness is no more than the
    re-simulated pair gives (a SAM's fitness aggregates its pairs; the file keeps its best one). Nothing to
    check for a body taken ``--unverified`` or one without a claim."""
    if sam.source.endswith(UNVERIFIED_MARK) or sam.resimulated is None or sam.fitness is None:
        return
    from softcoevo import records
    from softcoevo.layout import RUN_JSON
    from softcoevo.physics import simulate
    from softcoevo.physics.presets import reading_from_config
    from softcoevo.physics.readings import read_all

    path = Path(sam.source)
    run_json = locate(path.parent / RUN_JSON)
    if run_json is None:
        return
    info = records.read_run_json(run_json)
    params = records.run_physics(info, path=run_json)
    settings = info["settings"]
    reading = reading_from_config(settings.get("physics") or (info.get("study_config") or {}).get("physics") or {})
    try:
        res = simulate(sam.materials, sam.offsets, params)
    except (ValueError, TypeError) as exc:
        raise ValueError(f"{sam.source}: {exc}") from None
    failed = bool(res.diverged) or not reading.at_rest(res)
    value = reading.value(res)
    actual = {"displacement_z": None if res.diverged else _finite(res.displacement_z),
              "displacement_yz": None if res.diverged else _finite(res.displacement_yz), "diverged": failed}
    claimed = sam.resimulated

    def refuse(key: str, claim: Any, got: Any) -> None:
        raise ValueError(f"{sam.source}: key '{key}': the file claims {claim!r}, a re-simulation of its body in "
                         f"its run's physics gives {got!r}; the file was edited")

    if claimed["diverged"] != failed:
        refuse("resimulated.diverged", claimed["diverged"], failed)
    for key in ("displacement_z", "displacement_yz"):
        if not _close(actual[key], claimed[key]):
            refuse(f"resimulated.{key}", claimed[key], actual[key])
    if isinstance(claimed.get("readings"), dict):
        for name, got in read_all(res, params.lattice_dim).items():
            if name in claimed["readings"] and not _close(_finite(got), claimed["readings"][name]):
                refuse(f"resimulated.readings.{name}", claimed["readings"][name], _finite(got))
    diverged_fitness = float(settings.get("diverged_fitness", 0.0))
    most = diverged_fitness if failed or not np.isfinite(value) else max(float(value), diverged_fitness)
    if sam.fitness > most and not _close(sam.fitness, most):
        raise ValueError(f"{sam.source}: key 'fitness': the file claims {sam.fitness!r}, more than its body gives "
                         f"when re-simulated in its run's physics ({most!r}); the file was edited")


def _finite(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None
