"""The data block a viewer page embeds (schema ``softcoevo/viewer/v1``), its writer and its one reader.

Positions travel as displacements from the lattice rest positions ``(i + 0.5) * lattice``
(``figures.animation.rest_positions``), in whole
multiples of ``unit_m`` (1 micrometre, or the smallest multiple of it that keeps the largest
displacement within int16), as little-endian int16 base64, frame after frame, voxel after voxel in flat
order (``canvas.FLAT_ORDER``), x, y, z: 8 bytes of page per voxel and frame instead of about 30 as JSON
text. A reader gets the engine's positions back to within ``unit_m / 2``.

``reading`` names the study's reading (``physics.reading``, its unit and rest rule); each run carries every
reading at the end of the run (``readings``, in their units: m, rad; null where diverged), ``at_rest`` (null
without a rest rule) and the end slab's centroid rise per frame (``slab_rise_m``).
"""

from __future__ import annotations

import base64
import json
import math
import re
from collections.abc import Sequence

import numpy as np

from softcoevo.canvas import ACTIVE_MATERIALS, EMPTY, MATERIAL_NAMES, flat_to_xyz, xyz_to_flat
from softcoevo.figures.animation import rest_positions
from softcoevo.physics.readings import UNITS
from softcoevo.viewer.motion import Motion
from softcoevo.viewer.source import ViewSource

SCHEMA = "softcoevo/viewer/v1"
DATA_ID = "softcoevo-data"
"""The id of the page's ``<script type="application/json">`` element that holds the payload."""
MICROMETRE = 1e-6
INT16_MAX = 32767
OFFSET_DECIMALS = 4
"""Phase offsets are shown to 1e-4 cycles (a colour; the motion comes from the exact offsets)."""


def flat_vectors(grid: np.ndarray) -> np.ndarray:
    """An ``(nx, ny, nz, 3)`` grid of vectors as ``(nx*ny*nz, 3)`` rows in flat order (``canvas.FLAT_ORDER``)."""
    return np.stack([xyz_to_flat(grid[..., c]) for c in range(grid.shape[-1])], axis=-1)


def grid_vectors(rows: np.ndarray, dims: Sequence[int]) -> np.ndarray:
    """Inverse of :func:`flat_vectors`."""
    return np.stack([flat_to_xyz(rows[:, c], tuple(dims)) for c in range(rows.shape[-1])], axis=-1)


def position_unit(displacements: np.ndarray) -> float:
    """1 micrometre, or the smallest whole number of micrometres that keeps every displacement in int16."""
    peak = float(np.max(np.abs(displacements))) if displacements.size else 0.0
    return MICROMETRE * max(1, math.ceil(peak / MICROMETRE / INT16_MAX))


def _b64_int16(values: np.ndarray) -> str:
    return base64.b64encode(np.ascontiguousarray(values, dtype="<i2").tobytes()).decode("ascii")


def _finite_or_none(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def _run_record(motion: Motion, sites: np.ndarray, rest: np.ndarray) -> dict:
    frames = motion.positions.shape[0]
    flat = np.stack([flat_vectors(motion.positions[j]) for j in range(frames)])  # (frames, sites, 3)
    disp = flat[:, sites, :] - rest[None, sites, :]
    unit = position_unit(disp)
    q = np.round(disp / unit)
    fe = motion.free_end
    return {
        "label": motion.label,
        "dt_s": motion.dt,
        "record_every": motion.record_every,
        "frames": int(frames),
        "times_s": [round(float(t), 9) for t in motion.times],
        "unit_m": unit,
        "displacements": _b64_int16(q),
        "free_end_ijk": [int(v) for v in fe],
        "rise_m": [round(float(v), 9) for v in motion.rise],
        "trace_times_s": [round(float(v), 9) for v in motion.trace_times],
        "trace_rise_m": [round(float(v), 9) for v in motion.trace_rise],
        "displacement_z_m": None if motion.diverged else float(motion.displacement_z),
        "diverged": motion.diverged,
        "readings": {name: _finite_or_none(v) for name, v in motion.readings.items()},
        "at_rest": motion.at_rest,
        "slab_rise_m": [None if not math.isfinite(v) else round(float(v), 9) for v in motion.slab_rise],
    }


def build_payload(view: ViewSource, motions: Sequence[Motion], *, colours: dict[int, str], magnification: float) -> dict:
    """The page's data: the body (flat order), its offsets, the material palette and each run's motion."""
    materials = np.asarray(view.materials)
    shape = materials.shape
    lattice = view.params.lattice_dim
    flat_m = xyz_to_flat(materials)
    sites = np.flatnonzero(flat_m != EMPTY)
    rest = flat_vectors(rest_positions(shape, lattice))
    present_ids = sorted(int(v) for v in np.unique(flat_m) if v != EMPTY)
    return {
        "schema": SCHEMA,
        "label": view.label,
        "source": view.source,
        "fitness_m": view.fitness,
        "reading": {"name": view.reading.name, "unit": UNITS[view.reading.name], "paper": view.reading.is_paper,
                    "rest_speed_m_s": view.reading.rest_speed, "rest_window_s": view.reading.rest_window},
        "notes": list(view.notes),
        "dims": [int(v) for v in shape],
        "lattice_m": lattice,
        "materials": [int(v) for v in flat_m],
        "phase_offsets": [round(float(v), OFFSET_DECIMALS) for v in xyz_to_flat(view.offsets)],
        "palette": [{"id": m, "name": MATERIAL_NAMES[m], "colour": colours[m], "active": m in ACTIVE_MATERIALS}
                    for m in present_ids],
        "sites": [int(v) for v in sites],
        "magnification": magnification,
        "runs": [_run_record(m, sites, rest) for m in motions],
    }


def to_script_json(payload: dict) -> str:
    """The payload as JSON safe inside ``<script>`` (no ``</`` or ``<!--`` can close or open anything)."""
    text = json.dumps(payload, separators=(",", ":"), allow_nan=False)
    return text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


def read_payload(html: str, *, source: str = "page") -> dict:
    """The payload of a viewer page's HTML; ValueError naming ``source`` when it has none or another schema."""
    match = re.search(rf'<script type="application/json" id="{DATA_ID}">(.*?)</script>', html, re.S)
    if match is None:
        raise ValueError(f"{source}: no softcoevo viewer data (element #{DATA_ID}) in the page")
    data = json.loads(match.group(1))
    if data.get("schema") != SCHEMA:
        raise ValueError(f"{source}: viewer data has schema {data.get('schema')!r}, expected {SCHEMA!r}")
    return data


def positions(payload: dict, run: int) -> np.ndarray:
    """The positions of run ``run`` as the page shows them: ``(frames, nx, ny, nz, 3)`` m, NaN where empty."""
    nx, ny, nz = payload["dims"]
    record = payload["runs"][run]
    sites = np.asarray(payload["sites"], dtype=np.int64)
    q = np.frombuffer(base64.b64decode(record["displacements"]), dtype="<i2").reshape(record["frames"], len(sites), 3)
    rest = flat_vectors(rest_positions((nx, ny, nz), payload["lattice_m"]))
    flat = np.full((record["frames"], nx * ny * nz, 3), np.nan)
    flat[:, sites, :] = rest[None, sites, :] + q * record["unit_m"]
    return np.stack([grid_vectors(frame, (nx, ny, nz)) for frame in flat])
