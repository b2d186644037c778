"""What a simulation is read for: the free end's bend, and whether the body was at rest when read.

The paper reads one voxel, the top corner of the free end (``corner_rise``: its z at the last trace row
minus the first, ``SimResult.displacement_z``). That corner rises as much when the end swells as when
the bar bends (docs/deviations.md P4), so the bending task reads the whole free-end slab (x = nx - 1):

- ``end_rise``: the rise of the slab's centroid (the mean of all its voxels' z) from its place in the
  undeformed lattice, metres. A filled body that swells symmetrically reads ~0; a bilayer reads its bend.
- ``tip_angle``: the slab's rotation about y, pitch-up positive, radians: the direction of the mean of
  its voxels' rotated x axes (from the voxels' quaternions). It is the material rotation at the tip
  itself; the tangent of the slab centroids' line would need the next slab and lag the tip by half a
  voxel (the two agree within 0.1 degree for the designed bilayers, docs/bend.md).

A reading taken "at rest" (held actuation) also needs the definition of rest: every voxel slower than
``rest_speed`` m/s over the last ``rest_window`` seconds of the run (the engine's largest voxel speed
after each step, ``SimResult.max_speed_per_step``). :class:`Reading` bundles the choice and the rule.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

READINGS: tuple[str, ...] = ("corner_rise", "end_rise", "tip_angle")
"""Every reading a config can select (``physics.reading``); the first is the paper's."""

UNITS: Mapping[str, str] = {"corner_rise": "m", "end_rise": "m", "tip_angle": "rad"}


def corner_rise(result: Any, lattice_dim: float) -> float:
    """The paper's fitness: the free-end corner's z rise between the first and the last trace rows."""
    return float("nan") if result.diverged else float(result.displacement_z)


def _end_slab(result: Any) -> np.ndarray | None:
    """Boolean mask (ny, nz) of the voxels of the free-end slab x = nx - 1; None for a diverged run or an empty slab."""
    if result.diverged:
        return None
    mask = ~np.isnan(result.final_positions[-1, :, :, 0])
    return mask if mask.any() else None


def end_rise(result: Any, lattice_dim: float) -> float:
    """Rise of the free-end slab's centroid from its lattice place (voxel k of a column starts at (k + 0.5) L)."""
    mask = _end_slab(result)
    if mask is None:
        return float("nan")
    z_now = result.final_positions[-1, :, :, 2][mask]
    z_start = (np.nonzero(mask)[1] + 0.5) * float(lattice_dim)
    return float(np.mean(z_now) - np.mean(z_start))


def tip_angle(result: Any, lattice_dim: float) -> float:
    """Rotation of the free-end slab about y (pitch-up positive), radians, from its voxels' quaternions."""
    mask = _end_slab(result)
    if mask is None:
        return float("nan")
    w, x, y, z = (result.final_orientations[-1, :, :, k][mask] for k in range(4))
    ex = np.mean(1.0 - 2.0 * (y * y + z * z))  # the rotated x axis, averaged over the slab
    ez = np.mean(2.0 * (x * z - w * y))
    return float(math.atan2(ez, ex))


_FUNCTIONS = {"corner_rise": corner_rise, "end_rise": end_rise, "tip_angle": tip_angle}


def read_all(result: Any, lattice_dim: float) -> dict[str, float]:
    """Every reading of one result (NaN for a diverged run), in READINGS order."""
    return {name: _FUNCTIONS[name](result, lattice_dim) for name in READINGS}


def max_speed_over(result: Any, window_s: float) -> float:
    """The largest voxel speed over the last ``window_s`` seconds of the run (its last step at least), m/s."""
    speeds = result.max_speed_per_step
    if speeds is None or len(speeds) == 0:
        return float("nan")
    steps = max(1, int(math.ceil(window_s / result.dt))) if result.dt > 0 else len(speeds)
    return float(np.max(speeds[-steps:]))


@dataclass(frozen=True)
class Reading:
    """The reading a study selects on and, for a reading at rest, what "at rest" means."""

    name: str = "corner_rise"
    lattice_dim: float = 0.05
    rest_speed: float | None = None  # m/s; None: the reading needs no rest (the paper's)
    rest_window: float = 0.0  # s

    def __post_init__(self) -> None:
        if self.name not in READINGS:
            raise ValueError(f"reading: unknown reading {self.name!r}; allowed values: {', '.join(READINGS)}")
        if self.rest_speed is not None and not (math.isfinite(self.rest_speed) and self.rest_speed > 0):
            raise ValueError(f"reading: rest_speed must be a positive finite speed, got {self.rest_speed!r}")
        if not (math.isfinite(self.rest_window) and self.rest_window >= 0):
            raise ValueError(f"reading: rest_window must be finite and >= 0, got {self.rest_window!r}")

    @property
    def is_paper(self) -> bool:
        """True for the paper's reading without a rest rule (its results must stay bit-identical)."""
        return self.name == "corner_rise" and self.rest_speed is None

    def value(self, result: Any) -> float:
        """The selected reading of one result (NaN for a diverged run)."""
        return _FUNCTIONS[self.name](result, self.lattice_dim)

    def at_rest(self, result: Any) -> bool:
        """Whether the body was at rest when read (always True for a reading without a rest rule)."""
        if self.rest_speed is None:
            return True
        return bool(max_speed_over(result, self.rest_window) < self.rest_speed)

    def describe_unrest(self, result: Any) -> str:
        """Why a result is not at rest, for an error or a warning."""
        return (f"the body is not at rest when read at t = {result.final_time:.4g} s: a voxel moved at "
                f"{max_speed_over(result, self.rest_window):.3g} m/s within the last {self.rest_window:g} s "
                f"(rest: below {self.rest_speed:g} m/s)")
