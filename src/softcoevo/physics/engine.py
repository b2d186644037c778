"""simulate / simulate_many: the Python face of the C++ engine (softcoevo._voxsim).

Inputs are checked here (shape, dtype, palette, finiteness) so that every bad argument becomes a
ValueError/TypeError naming it; the C++ side then only sees consistent data, runs with the GIL
released and reports divergence as a flag, never as an exception.
"""

from __future__ import annotations

import functools
import os
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from softcoevo import _voxsim
from softcoevo.canvas import xyz_to_flat
from softcoevo.physics.params import CONTACT_MODELS, PhysicsParams

__all__ = ["SimResult", "simulate", "simulate_many"]


@dataclass(frozen=True)
class SimResult:
    """Result of one simulation.

    `trace` rows are (t, x, y, z) of the free end (the last voxel in flat order), recorded as the
    original program does. `displacement_z` = z(last row) - z(first row) (the authors' fitness: with
    their settings the rows are 0 and 5); `displacement_yz` = the yz-plane distance between the same
    rows. A diverged run (a bond strain above 100, MODEL.md 11) stops at the abandoned step:
    `diverged=True`, both displacements NaN, `trace`/`final_positions` hold the state before that
    step and `num_steps` counts the completed steps.
    """

    dt: float
    num_steps: int
    trace: np.ndarray
    displacement_z: float
    displacement_yz: float
    diverged: bool
    final_positions: np.ndarray
    free_end_ijk: tuple[int, int, int]
    positions_history: np.ndarray | None = None
    # extensions (detail for validation and analysis)
    optimal_dt: float = float("nan")
    final_time: float = float("nan")
    num_voxels: int = 0
    num_bonds: int = 0
    final_scales: np.ndarray | None = None  # (nx, ny, nz), NaN where empty
    final_orientations: np.ndarray | None = None  # (nx, ny, nz, 4) quaternions (w, x, y, z)
    free_end_per_step: np.ndarray | None = None  # (num_steps, 3)
    collisions_per_step: np.ndarray | None = None  # (num_steps,) candidate-list sizes
    collision_pairs_step1: np.ndarray | None = None  # (k, 2) flat lattice indices
    collision_pairs_final: np.ndarray | None = None  # (k, 2) flat lattice indices
    max_speed_per_step: np.ndarray | None = None  # (num_steps,) the largest voxel speed after each step, m/s
    stopped_at_rest: bool = False  # the run ended by params.rest_speed before stop_time


@functools.lru_cache(maxsize=64)
def _native_params(params: PhysicsParams) -> _voxsim.Params:
    """The C++ parameter block for `params` (cached: PhysicsParams is frozen and hashable)."""
    p = _voxsim.Params()
    for name in ("lattice_dim", "dt_frac", "bond_damping_z", "col_damping_z", "slow_damping_z",
                 "self_collisions", "col_system", "collision_horizon", "stop_time", "init_cm_time",
                 "actuation_start_time", "temp_enabled", "temp_amplitude", "temp_period", "min_temp_fact",
                 "time_between_traces", "gravity_enabled", "gravity_acc", "floor_enabled", "floor_slope_deg",
                 "expand_only", "contract_only", "max_steps", "fluid_viscosity", "fluid_density",
                 "fluid_drag_coefficient", "actuation_ramp_time", "rest_speed", "rest_window"):
        setattr(p, name, getattr(params, name))
    p.contact_model = CONTACT_MODELS.index(params.contact_model)
    regions = []
    for r in params.fixed_regions:
        nr = _voxsim.Region()
        nr.x, nr.y, nr.z = r.corner
        nr.dx, nr.dy, nr.dz = r.size
        nr.dof_fixed = r.dof_fixed
        regions.append(nr)
    p.regions = regions
    top = max((m.id for m in params.materials), default=0)
    mats = [_voxsim.Material() for _ in range(top + 1)]
    for m in params.materials:
        nm = mats[m.id]
        nm.defined = True
        nm.elastic_modulus = float(m.elastic_modulus)
        nm.density = float(m.density)
        nm.poisson = float(m.poisson)
        nm.cte = float(m.cte)
        nm.mu_static = float(m.mu_static)
        nm.mu_dynamic = float(m.mu_dynamic)
    p.materials = mats
    return p


FLOAT32_MAX = float(np.finfo(np.float32).max)

BYTES_PER_VOXEL = 2048
"""Engine memory per voxel, with a margin: 1.4 KB measured (bonds, state, collision lists, detailed result)."""
BYTES_PER_SITE = 16
"""Per lattice site, empty or not: the body's arrays and the engine's site-to-voxel map."""


def available_memory() -> int | None:
    """Bytes of memory available to a new allocation (Linux MemAvailable), or None where unknown."""
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return None


def check_memory(materials: np.ndarray, *, where: str = "") -> None:
    """Refuse a body the engine could not hold in this machine's memory, saying what it would need."""
    sites = int(materials.size)
    if sites * (BYTES_PER_VOXEL + BYTES_PER_SITE) < (256 << 20):  # study bodies need about 3 MB: no look-up
        return
    free = available_memory()
    if free is None:
        return
    if sites * BYTES_PER_SITE > free:  # too large even when empty: no need to count its voxels
        raise ValueError(f"materials{where}: a body on {sites:,} sites needs at least {sites * BYTES_PER_SITE / 2**30:.1f} GiB; "
                         f"this machine has {free / 2**30:.1f} GiB available")
    voxels = int(np.count_nonzero(materials))
    need = voxels * BYTES_PER_VOXEL + sites * BYTES_PER_SITE
    if need > free:
        raise ValueError(f"materials{where}: a body of {voxels:,} voxels on {sites:,} sites needs about "
                         f"{need / 2**30:.1f} GiB; this machine has {free / 2**30:.1f} GiB available")


def _check_body(materials: object, phase_offsets: object, params: PhysicsParams, where: str = ""
                ) -> tuple[np.ndarray, np.ndarray, tuple[int, int, int]]:
    """Validated flat (x fastest) copies of one body; raises naming the bad argument."""
    if not isinstance(materials, np.ndarray):
        raise TypeError(f"materials{where} must be a numpy uint8 array of shape (nx, ny, nz), got {type(materials).__name__}")
    if not isinstance(phase_offsets, np.ndarray):
        raise TypeError(f"phase_offsets{where} must be a numpy float64 array of shape (nx, ny, nz), got {type(phase_offsets).__name__}")
    if materials.dtype != np.uint8:
        raise TypeError(f"materials{where} must have dtype uint8, got {materials.dtype}")
    if phase_offsets.dtype != np.float64:
        raise TypeError(f"phase_offsets{where} must have dtype float64, got {phase_offsets.dtype}")
    if materials.ndim != 3 or 0 in materials.shape:
        raise ValueError(f"materials{where} must be a non-empty 3-D array (nx, ny, nz), got shape {materials.shape}")
    if phase_offsets.shape != materials.shape:
        raise ValueError(f"phase_offsets{where} shape {phase_offsets.shape} does not match materials shape {materials.shape}")
    check_memory(materials, where=where)  # before any check that allocates per site
    valid = _palette_lut(params)[materials]  # one vectorised palette check (0 = empty is valid)
    if not valid.all():
        ids = np.unique(materials[~valid])
        unknown = sorted(int(i) for i in ids)
        raise ValueError(f"materials{where} holds material ids {unknown} that are not in the palette "
                         f"(expected 0 or one of {sorted(params.material_ids)})")
    if not materials.any():
        raise ValueError(f"materials{where} is an empty body (no non-zero voxel)")
    if not np.isfinite(phase_offsets).all():
        bad = np.argwhere(~np.isfinite(phase_offsets))[0]
        raise ValueError(f"phase_offsets{where} must be finite, got {phase_offsets[tuple(bad)]} at {tuple(int(b) for b in bad)}")
    if not (np.abs(phase_offsets) <= FLOAT32_MAX).all():
        bad = np.argwhere(~(np.abs(phase_offsets) <= FLOAT32_MAX))[0]
        raise ValueError(f"phase_offsets{where} must lie within float32 range (|offset| <= {FLOAT32_MAX:.4g}; the engine "
                         f"stores them as float32), got {phase_offsets[tuple(bad)]} at {tuple(int(b) for b in bad)}")
    flat_m = xyz_to_flat(materials)
    flat_o = xyz_to_flat(phase_offsets)
    nx, ny, nz = (int(s) for s in materials.shape)
    return flat_m, flat_o, (nx, ny, nz)


@functools.lru_cache(maxsize=64)
def _palette_lut(params: PhysicsParams) -> np.ndarray:
    """Boolean table over uint8 ids: True for 0 (empty) and for the ids of the palette."""
    lut = np.zeros(256, dtype=bool)
    lut[0] = True
    for i in params.material_ids:
        if 0 <= int(i) < 256:
            lut[int(i)] = True
    return lut


def _grid(flat: np.ndarray, dims: tuple[int, int, int], width: int) -> np.ndarray:
    """(nx, ny, nz, width) view of a flat site-order grid (x fastest) built by the C++ binding."""
    nx, ny, nz = dims
    return flat.reshape(nz, ny, nx, width).transpose(2, 1, 0, 3)


def _result(raw: dict, dims: tuple[int, int, int], where: str = "") -> SimResult:
    status = raw["status"]
    if status == 2:
        raise ValueError(f"simulate{where}: {raw['message']}")
    nx, ny, nz = dims
    trace = raw["trace"]
    diverged = status == 1
    if diverged or len(trace) == 0:
        dz = dyz = float("nan")
    else:
        dz = float(trace[-1, 3] - trace[0, 3])
        dyz = float(np.hypot(trace[-1, 2] - trace[0, 2], trace[-1, 3] - trace[0, 3]))
    fe = int(raw["free_end"])
    history = raw["history_grid"]
    if history is not None:
        frames = int(raw["history_frames"])
        history = history.reshape(frames, nz, ny, nx, 3).transpose(0, 3, 2, 1, 4)
    return SimResult(
        dt=float(raw["dt"]),
        num_steps=int(raw["num_steps"]),
        trace=trace,
        displacement_z=dz,
        displacement_yz=dyz,
        diverged=diverged,
        final_positions=_grid(raw["pos_grid"], dims, 3),
        free_end_ijk=(fe % nx, (fe // nx) % ny, fe // (nx * ny)),
        positions_history=history,
        optimal_dt=float(raw["optimal_dt"]),
        final_time=float(raw["final_time"]),
        num_voxels=int(raw["num_voxels"]),
        num_bonds=int(raw["num_bonds"]),
        final_scales=_grid(raw["scale_grid"], dims, 1)[..., 0],
        final_orientations=_grid(raw["quat_grid"], dims, 4),
        free_end_per_step=raw["step_free_end"],
        collisions_per_step=raw["step_num_collisions"],
        collision_pairs_step1=raw["pairs_step1"],
        collision_pairs_final=raw["pairs_final"],
        max_speed_per_step=raw["step_max_speed"],
        stopped_at_rest=bool(raw["stopped_at_rest"]),
    )


def _check_params(params: PhysicsParams | None) -> PhysicsParams:
    if params is None:
        return PhysicsParams.paper()
    if not isinstance(params, PhysicsParams):
        raise TypeError(f"params must be a PhysicsParams or None, got {type(params).__name__}")
    # the displacements come from the trace: settings under which none is recorded are refused
    if not params.time_between_traces > 0:
        raise ValueError(f"params.time_between_traces is {params.time_between_traces!r}: no trace would be recorded, "
                         "so there is no displacement to report (set a trace interval > 0, e.g. 0.01 s)")
    if not params.init_cm_time < params.stop_time:
        raise ValueError(f"params.init_cm_time ({params.init_cm_time!r} s) must be below stop_time ({params.stop_time!r} s): "
                         "the trace starts after it")
    return params


def simulate(materials: np.ndarray, phase_offsets: np.ndarray, params: PhysicsParams | None = None, *,
             record_every: int = 0) -> SimResult:
    """Simulate one body (uint8 ids and float64 offsets in cycles, both shaped (nx, ny, nz)).

    `params=None` means the authors' settings. `record_every=k > 0` also returns every voxel's
    position every k steps in `positions_history` (frame 0 = initial state, then after steps k, 2k, ...).
    """
    params = _check_params(params)
    if isinstance(record_every, bool) or not isinstance(record_every, (int, np.integer)) or record_every < 0:
        raise ValueError(f"record_every must be an int >= 0, got {record_every!r}")
    flat_m, flat_o, dims = _check_body(materials, phase_offsets, params)
    raw = _voxsim.simulate(flat_m, flat_o, *dims, _native_params(params), int(record_every))
    return _result(raw, dims)


def simulate_many(materials_list: Sequence[np.ndarray], offsets_list: Sequence[np.ndarray],
                  params: PhysicsParams | None = None, *, threads: int | None = None) -> list[SimResult]:
    """Simulate many independent bodies on C++ threads (GIL released); results in input order.

    Results are bit-identical to `simulate` on each body, whatever `threads` is. `threads=None`
    uses os.cpu_count().
    """
    params = _check_params(params)
    if threads is None:
        threads = os.cpu_count() or 1
    if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 1:
        raise ValueError(f"threads must be a positive int or None, got {threads!r}")
    materials_list = list(materials_list)
    offsets_list = list(offsets_list)
    if len(materials_list) != len(offsets_list):
        raise ValueError(f"materials_list and offsets_list lengths differ: {len(materials_list)} != {len(offsets_list)}")
    flats_m, flats_o, dims_all, dims_flat = [], [], [], []
    for k, (m, o) in enumerate(zip(materials_list, offsets_list)):
        fm, fo, dims = _check_body(m, o, params, where=f"[{k}]")
        flats_m.append(fm)
        flats_o.append(fo)
        dims_all.append(dims)
        dims_flat.extend(dims)
    if not flats_m:
        return []
    raws = _voxsim.simulate_many(flats_m, flats_o, dims_flat, _native_params(params), int(threads))
    return [_result(raw, dims, where=f"[{k}]") for k, (raw, dims) in enumerate(zip(raws, dims_all))]
