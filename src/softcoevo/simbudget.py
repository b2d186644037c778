"""How much work one simulation is, known before it starts: engine steps, an estimate of its wall time,
a refusal above a bound, a progress line while a long one runs, and how many frames a page can hold.

Why: the engine runs a whole simulation in one call that nothing interrupts. A case of 60 s simulated on a
fine lattice needs tens of millions of steps (hours, with nothing printed), and a viewer that keeps every
step's positions of a long window runs out of memory before it writes a byte. The bending task needs
long windows (8-20 s simulated), so they must work as a user expects: estimated first, refused with the
estimate and the option that allows them when beyond :data:`DEFAULT_MAX_STEPS`, reported while they run
when longer than :data:`PROGRESS_AFTER_S`, and recorded for a page at most :data:`MAX_PAGE_FRAMES` frames.

The estimate is exact in steps: the engine's time step depends only on the body's materials and bonds
(softcoevo.physics, MODEL.md 5), which a probe of one step reads; the wall time is that of a probe of
:data:`PROBE_STEPS` steps, scaled (contacts can make later steps dearer: it is an estimate).
"""

from __future__ import annotations

import math
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, TypeVar

if TYPE_CHECKING:
    import numpy as np

    from softcoevo.physics import PhysicsParams

DEFAULT_MAX_STEPS = 5_000_000
"""Engine steps a command runs without being asked (``--max-steps``): about 8 minutes for a study body
(1000 voxels, about 0.1 ms a step on one core); the paper's runs take 22 steps, a 20 s bending window
about 6250."""
PROGRESS_AFTER_S = 3.0
"""A simulation estimated longer than this prints a progress line with its estimate (and one every
:data:`PROGRESS_EVERY_S` while it runs)."""
PROGRESS_EVERY_S = 10.0
PROBE_STEPS = 100
MAX_PAGE_FRAMES = 500
"""Frames a viewer page holds at most per run (a frame of 1000 voxels is 8 KB of page): a 12-s bending run
at a frame every 26 ms plays smoothly, and its page stays a few megabytes, not tens."""
PAGE_BYTES = 48 * 2**20
"""The position data a page holds at most, all runs together (48 MiB: a browser opens it)."""


@dataclass(frozen=True)
class Estimate:
    """What one simulation will cost: its steps (exact), time step, voxels and estimated wall seconds."""

    steps: int
    dt: float
    voxels: int
    seconds: float

    def describe(self) -> str:
        return (f"about {self.steps:,} engine steps of {self.dt:.3g} s, about {format_seconds(self.seconds)} "
                "on this machine")


def format_seconds(seconds: float) -> str:
    if not math.isfinite(seconds):
        return "?"
    s = int(round(seconds))
    h, rem = divmod(s, 3600)
    m, s = divmod(rem, 60)
    return f"{h}h{m:02d}m{s:02d}s" if h else (f"{m}m{s:02d}s" if m else f"{max(seconds, 0):.1f} s")


def _probe_params(params: PhysicsParams, stop_time: float) -> PhysicsParams:
    return params.replace(stop_time=stop_time, init_cm_time=0.0, time_between_traces=stop_time,
                          actuation_start_time=0.0)


def estimate(materials: np.ndarray, offsets: np.ndarray, params: PhysicsParams) -> Estimate:
    """The steps of ``simulate(materials, offsets, params)`` and its estimated wall time, from two probes
    (one step for the time step, :data:`PROBE_STEPS` steps for the cost of a step); the body and the
    physics are checked by the engine as for the simulation itself."""
    from softcoevo.physics import simulate

    first = simulate(materials, offsets, _probe_params(params, 1e-12))
    dt = float(first.dt)
    steps = int(math.ceil(params.stop_time / dt)) if dt > 0 else 0
    n = max(1, min(PROBE_STEPS, steps))
    t0 = time.perf_counter()
    simulate(materials, offsets, _probe_params(params, n * dt * (1 - 1e-9)))
    per_step = (time.perf_counter() - t0) / n
    return Estimate(steps=steps, dt=dt, voxels=int(first.num_voxels), seconds=steps * per_step)


def check_steps(est: Estimate, *, max_steps: int, source: str, option: str = "--max-steps",
                engine_max_steps: int | None = None) -> None:
    """Refuse a simulation of more than ``max_steps`` steps before it starts, with its estimate and the
    option that allows it; and one beyond the engine's own bound (``PhysicsParams.max_steps``), which no
    option lifts."""
    if engine_max_steps is not None and est.steps > engine_max_steps:
        raise ValueError(f"{source}: the simulation needs {est.describe()}, more than the engine runs "
                         f"(max_steps {engine_max_steps:,}); shorten its stop time or coarsen its lattice")
    if est.steps > max_steps:
        raise ValueError(f"{source}: the simulation needs {est.describe()}, more than {option} "
                         f"{max_steps:,}; give {option} {est.steps} (or more) to run it")


def frames_every(steps: int, *, record_every: int = 1, voxels: int, runs: int = 1) -> int:
    """The ``record_every`` a page uses: the one asked for, or the smallest that keeps every run within
    :data:`MAX_PAGE_FRAMES` frames and all runs within :data:`PAGE_BYTES` of position data (8 bytes a voxel
    and frame)."""
    per_frame = 8 * max(voxels, 1) * max(runs, 1)
    most = max(2, min(MAX_PAGE_FRAMES, PAGE_BYTES // per_frame))
    return max(int(record_every), math.ceil(steps / (most - 1)))


T = TypeVar("T")


def with_progress(work: Callable[[], T], est: Estimate, *, label: str,
                  log: Callable[[str], Any] | None = None, every: float = PROGRESS_EVERY_S) -> T:
    """``work()``, with a progress line (the estimate, then the elapsed time every ``every`` seconds) when
    the estimate exceeds :data:`PROGRESS_AFTER_S`. The engine's call holds no lock Python needs, so it runs
    in a daemon thread while this one reports (and a Ctrl-C here still ends the process)."""
    log = log or (lambda line: print(line, file=sys.stderr, flush=True))
    if est.seconds < PROGRESS_AFTER_S:
        return work()
    log(f"{label}: {est.describe()}")
    box: dict[str, Any] = {}

    def target() -> None:
        try:
            box["value"] = work()
        except BaseException as exc:  # handed to the caller's thread
            box["error"] = exc

    thread = threading.Thread(target=target, daemon=True)
    t0 = time.perf_counter()
    thread.start()
    while thread.is_alive():
        thread.join(timeout=every)
        if thread.is_alive():
            elapsed = time.perf_counter() - t0
            left = max(est.seconds - elapsed, 0.0)
            log(f"{label}: {format_seconds(elapsed)} elapsed, about {format_seconds(left)} left "
                f"({min(elapsed / max(est.seconds, 1e-9), 0.99):.0%} of the estimate)")
    if "error" in box:
        raise box["error"]
    log(f"{label}: done in {format_seconds(time.perf_counter() - t0)}")
    return box["value"]
