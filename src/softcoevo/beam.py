"""Designed bars of known bend and the beam theory they are checked against (the bending task's yardstick).

A bar whose section holds an eigenstrain eps(z) (each active voxel's held strain, CTE A sin(2 pi offset))
bends, by Euler-Bernoulli for a section of one stiffness, with the curvature

    kappa = sum_i eps_i (z_i - z_c) A_i / sum_i ((z_i - z_c)^2 A_i + A_i h^2 / 12)

over the voxels i of a section (height h = one voxel, z_c the section's centroid), pitch-up positive
when the strain is larger below the centroid. A bar clamped at x = 0 whose slabs x = 1 .. nx - 2 hold
that section turns through theta = kappa (nx - 2) L over its active length; its centroid line also
stretches by the section's mean strain, and the passive free-end slab carries the tip on for half a
voxel. The free-end slab's centroid then rises

    rise = (1 + eps_mean) (1 - cos theta) / kappa + (L / 2) sin theta.

The formula leaves out shear, Poisson's coupling and the ends, where the section's strain is not yet
a bending (Saint-Venant: over about a section height): so it should fit better as the section gets
thinner against the length, which tests/test_bend_task.py checks.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from softcoevo.canvas import ACTIVE_PLUS, DIMS, PASSIVE_SOFT

HELD_PLUS = 0.25
"""The phase offset (cycles) at which a held voxel expands fully: sin(2 pi 0.25) = +1."""
HELD_MINUS = 0.75
"""The phase offset at which a held voxel contracts fully: sin(2 pi 0.75) = -1."""

DESIGNS: tuple[str, ...] = ("bottom half active", "top half active", "bilayer", "filled one phase")
"""The designed bars: the interior's lower half active and expanding (upper half passive), its mirror in z,
the interior filled with the lower half expanding and the upper half contracting, and the interior
filled and expanding alike (it swells: no bend)."""


def designed_bar(design: str, dims: tuple[int, int, int] = DIMS) -> tuple[np.ndarray, np.ndarray]:
    """(materials, offsets) of a designed bar inside the passive shell (ids of the paper's palette)."""
    if design not in DESIGNS:
        raise ValueError(f"design: unknown designed bar {design!r}; one of {', '.join(DESIGNS)}")
    nx, ny, nz = dims
    if min(dims) < 3 or (nz - 2) % 2:
        raise ValueError(f"dims: a designed bar needs at least 3 sites a side and an even interior height, got {dims}")
    m = np.full(dims, PASSIVE_SOFT, np.uint8)
    o = np.zeros(dims)
    mid = 1 + (nz - 2) // 2
    lower, upper = (slice(1, -1), slice(1, -1), slice(1, mid)), (slice(1, -1), slice(1, -1), slice(mid, -1))
    if design == "bottom half active":
        m[lower], o[lower] = ACTIVE_PLUS, HELD_PLUS
    elif design == "top half active":
        m[upper], o[upper] = ACTIVE_PLUS, HELD_PLUS
    elif design == "bilayer":
        m[lower], o[lower] = ACTIVE_PLUS, HELD_PLUS
        m[upper], o[upper] = ACTIVE_PLUS, HELD_MINUS
    else:
        m[1:-1, 1:-1, 1:-1], o[1:-1, 1:-1, 1:-1] = ACTIVE_PLUS, HELD_PLUS
    return m, o


@dataclass(frozen=True)
class BeamPrediction:
    """Euler-Bernoulli's answer for a bar with a held eigenstrain: curvature (1/m), tip angle (rad), rise (m)."""

    curvature: float
    tip_angle: float
    end_rise: float


def section_strains(materials: np.ndarray, offsets: np.ndarray, *, cte: dict[int, float], amplitude: float,
                    x: int = 1) -> np.ndarray:
    """Held eigenstrain (ny, nz) of the section at slab ``x``: CTE A sin(2 pi offset) where active, else 0."""
    m, o = materials[x], offsets[x]
    c = np.vectorize(lambda k: cte.get(int(k), 0.0), otypes=[float])(m)
    return c * amplitude * np.sin(2.0 * math.pi * o)


def beam_prediction(strain: np.ndarray, *, active_length: int, lattice_dim: float) -> BeamPrediction:
    """The module docstring's formulas for a section of eigenstrains ``strain`` (ny, nz), every site filled."""
    ny, nz = strain.shape
    z = np.broadcast_to(np.arange(nz) + 0.5, (ny, nz))
    dz = z - z.mean()
    kappa_per_voxel = -float(np.sum(strain * dz)) / float(np.sum(dz * dz) + strain.size / 12.0)  # pitch-up positive
    kappa = kappa_per_voxel / lattice_dim
    theta = kappa_per_voxel * active_length
    eps_mean = float(np.mean(strain))
    if abs(kappa_per_voxel) < 1e-15:
        rise_voxels = 0.0
    else:
        rise_voxels = (1.0 + eps_mean) * (1.0 - math.cos(theta)) / kappa_per_voxel + 0.5 * math.sin(theta)
    return BeamPrediction(curvature=kappa, tip_angle=theta, end_rise=rise_voxels * lattice_dim)
