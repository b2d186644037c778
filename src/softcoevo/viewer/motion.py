"""The motion a viewer page plays: every voxel's position from the engine, recorded over the simulated time.

Frames are ``simulate(..., record_every=k)``'s ``positions_history`` (frame 0 = the initial state, then
after steps k, 2k, ...). The default k = 1 records every step: the paper's physics takes 22 steps of
3.2 ms and traces every fourth, so the page is four times finer than the trace the fitness is read from.

Beside the free-end corner the paper reads, a motion carries the end slab's readings at the end of the run
(``softcoevo.physics.readings``: ``end_rise``, ``tip_angle``; the bending task selects on them), whether the
body was at rest when read (under a rest rule), and the slab's centroid rise in every frame, so that a page
shows a bend as a bend.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from softcoevo.physics import PhysicsParams, simulate
from softcoevo.physics.readings import Reading, end_rise, read_all


@dataclass(frozen=True)
class Motion:
    """One simulation of a body as the page shows it."""

    label: str
    dt: float
    record_every: int
    times: np.ndarray  # (frames,) s
    positions: np.ndarray  # (frames, nx, ny, nz, 3) m, NaN where empty
    free_end: tuple[int, int, int]
    rise: np.ndarray  # (frames,) free-end z minus its first traced z, m
    trace_times: np.ndarray  # (k,) s, the trace the fitness is read from
    trace_rise: np.ndarray  # (k,) m
    displacement_z: float  # nan when diverged
    diverged: bool
    readings: dict[str, float] = dataclasses.field(default_factory=dict)  # READINGS at the end of the run, nan when diverged
    at_rest: bool | None = None  # at rest when read, under the reading's rest rule; None without one
    slab_rise: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0))  # (frames,) end slab centroid rise, m


def slab_rise(positions: np.ndarray, lattice_m: float) -> np.ndarray:
    """The end slab's centroid rise in every frame of ``positions`` ((frames, nx, ny, nz, 3), NaN where empty):
    ``physics.readings.end_rise`` of each frame, the one definition of the reading."""
    from types import SimpleNamespace

    return np.array([end_rise(SimpleNamespace(diverged=False, final_positions=frame), lattice_m) for frame in positions])


def simulate_motion(materials: np.ndarray, offsets: np.ndarray, params: PhysicsParams, *, label: str,
                    record_every: int = 1, reading: Reading = Reading()) -> Motion:
    """Simulate the body recording every voxel's position every ``record_every`` steps, and read it by every
    reading (``reading``'s rest rule says whether it was at rest when read)."""
    if isinstance(record_every, bool) or not isinstance(record_every, int) or record_every < 1:
        raise ValueError(f"--record-every: expected an integer >= 1, got {record_every!r}")
    k = record_every
    res = simulate(materials, offsets, params, record_every=k)
    hist = res.positions_history
    present = np.asarray(materials) != 0
    finite = np.array([np.isfinite(frame[present]).all() for frame in hist])
    if not finite[0]:
        raise ValueError(f"{label}: the engine's initial positions are not finite; nothing to show")
    if not finite.all():  # a diverged run's last frames: show the motion up to the first non-finite one
        hist = hist[: int(np.argmin(finite))]
    fe = res.free_end_ijk
    z0 = float(res.trace[0, 3]) if len(res.trace) else float(hist[0][fe][2])
    return Motion(
        label=label,
        dt=res.dt,
        record_every=k,
        times=np.arange(hist.shape[0]) * k * res.dt,
        positions=hist,
        free_end=fe,
        rise=hist[:, fe[0], fe[1], fe[2], 2] - z0,
        trace_times=np.asarray(res.trace[:, 0], dtype=np.float64),
        trace_rise=np.asarray(res.trace[:, 3] - z0, dtype=np.float64),
        displacement_z=float(res.displacement_z),
        diverged=bool(res.diverged),
        readings=read_all(res, params.lattice_dim),
        at_rest=None if reading.rest_speed is None else (not res.diverged and reading.at_rest(res)),
        slab_rise=slab_rise(hist, params.lattice_dim),
    )


INT32_LIMIT = 2**31
"""The engine's integer parameters are C ints: a --compare value beyond them is refused here, not by its binding."""
FIXED = frozenset({"lattice_dim"})
"""Fields a side-by-side run may not change: every run of a page is drawn on one lattice."""


def compare_params(params: PhysicsParams, spec: str) -> PhysicsParams:
    """``params`` with the changes of ``KEY=VALUE[,KEY=VALUE...]`` (``--compare``), e.g. ``self_collisions=off``,
    or the physics of an environment preset, ``preset=bench`` (``physics.preset`` of a study config).

    Only scalar fields (booleans, numbers and ``contact_model``) can be changed; a bad key or value is a
    ValueError naming it.
    """
    items = [s.strip() for s in spec.split(",") if s.strip()]
    if len(items) == 1 and items[0].partition("=")[0].strip() == "preset":  # a whole environment instead
        from softcoevo.physics.presets import physics_params_from_config

        name = items[0].partition("=")[2].strip()
        try:
            return physics_params_from_config({"preset": name})
        except ValueError as exc:
            raise ValueError(f"--compare: {exc}") from None
    fields = {f.name: getattr(params, f.name) for f in dataclasses.fields(params)}
    changes: dict[str, object] = {}
    for item in items:
        key, sep, text = item.partition("=")
        key, text = key.strip(), text.strip().lower()
        if not sep or key not in fields or key in FIXED or not isinstance(fields[key], (bool, int, float, str)):
            scalar = sorted(k for k, v in fields.items() if isinstance(v, (bool, int, float, str)) and k not in FIXED)
            raise ValueError(f"--compare: {item!r} is not KEY=VALUE with KEY one of {scalar}")
        current = fields[key]
        if isinstance(current, str):
            changes[key] = text  # validated by PhysicsParams below (e.g. contact_model)
        elif isinstance(current, bool):
            if text not in ("true", "false", "on", "off", "1", "0", "yes", "no"):
                raise ValueError(f"--compare: {key} takes on/off (true/false), got {text!r}")
            changes[key] = text in ("true", "on", "1", "yes")
        else:
            try:
                value = float(text)
            except ValueError:
                raise ValueError(f"--compare: {key} takes a number, got {text!r}") from None
            if not math.isfinite(value):
                raise ValueError(f"--compare: {key} takes a finite number, got {text!r}")
            if isinstance(current, int) and value != int(value):
                raise ValueError(f"--compare: {key} takes an integer, got {text!r}")
            if isinstance(current, int) and not -INT32_LIMIT < value < INT32_LIMIT:
                raise ValueError(f"--compare: {key} takes an integer of the engine's range (|value| < 2**31), got {text!r}")
            changes[key] = int(value) if isinstance(current, int) else value
    if not changes:
        raise ValueError("--compare: expected KEY=VALUE, e.g. self_collisions=off")
    try:
        return params.replace(**changes)
    except ValueError as exc:
        raise ValueError(f"--compare: {exc}") from None
