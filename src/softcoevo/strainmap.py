"""What a body and its controller ask of the bar under held actuation: the strain map and its bending moment.

Under ``actuation: held`` voxel i holds the strain eps_i = CTE_i A sin(2 pi phi_i). A bar bends when the
strain differs between its lower and upper sides, and Euler-Bernoulli (softcoevo.beam) turns the map's
first moment about the section's centroid into a curvature. This module reads that off a SAM without
simulating it, so that the evolved bodies can be described by what they ask for:

- ``lower_strain``/``upper_strain``: mean strain of the voxels below / above the mid-plane (z_c = nz / 2
  in lattice units), passive and active voxels alike (passive ones hold 0);
- ``opposite_sides``: the two sides strain in opposite directions (one expands, the other contracts);
- ``strain_curvature``: -sum_i eps_i (z_i - z_c) / sum_i ((z_i - z_c)^2 + 1/12) over the body's voxels:
  beam.beam_prediction's curvature (per voxel length, pitch-up positive) of the body's sections taken
  together, exact for a bar of identical filled sections, an approximation where a body has holes;
- ``active_lower_share``: the share of the active voxels that sit below the mid-plane (0.5 for a body
  that is active alike on both sides, 1 for the bottom-half bar).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np


def held_strains(materials: np.ndarray, offsets: np.ndarray, params: Any) -> np.ndarray:
    """eps (nx, ny, nz): CTE A sin(2 pi offset) of every active voxel, 0 where passive or empty."""
    cte = np.zeros(256)
    for mat in params.materials:
        cte[mat.id] = mat.cte
    return cte[materials] * params.temp_amplitude * np.sin(2.0 * math.pi * np.asarray(offsets, dtype=np.float64))


@dataclass(frozen=True)
class StrainSummary:
    """The strain map's sides and moment (see the module docstring)."""

    lower_strain: float
    upper_strain: float
    opposite_sides: bool
    strain_curvature: float
    active_lower_share: float

    def as_row(self) -> dict[str, Any]:
        return asdict(self)


def summarise_strains(materials: np.ndarray, offsets: np.ndarray, params: Any) -> StrainSummary:
    """The summary of one SAM under held actuation (offsets of every site, cycles)."""
    eps = held_strains(materials, offsets, params)
    filled = materials != 0
    nz = materials.shape[2]
    z = np.broadcast_to(np.arange(nz) + 0.5, materials.shape)
    dz = z - nz / 2.0
    lower, upper = filled & (dz < 0), filled & (dz > 0)
    lo = float(eps[lower].mean()) if lower.any() else 0.0
    up = float(eps[upper].mean()) if upper.any() else 0.0
    denominator = float(np.sum(dz[filled] ** 2) + filled.sum() / 12.0)
    curvature = -float(np.sum(eps[filled] * dz[filled])) / denominator if denominator > 0 else 0.0
    active = eps != 0.0
    share = float((active & (dz < 0)).sum() / active.sum()) if active.any() else float("nan")
    return StrainSummary(lower_strain=lo, upper_strain=up, opposite_sides=bool(lo * up < 0),
                         strain_curvature=curvature, active_lower_share=share)
