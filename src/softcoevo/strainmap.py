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


def linear_end_rises(materials: np.ndarray, offset_sets: np.ndarray, params: Any) -> np.ndarray:
    """The free-end slab's centroid rise (m) that small-deflection beam theory predicts for each of K held
    strain maps ``offset_sets`` (K, nx, ny, nz) on one body: slab x (clamped at x = 0) bends with the curvature
    of its own section, kappa_x = -sum eps (z - z_c) / sum ((z - z_c)^2 + 1/12) over its filled sites, and
    turns the end slab's centroid, nx - 1 - x voxel lengths beyond its centre, up by kappa_x (nx - 1 - x) L.

    Why: the prediction is linear, hence odd, in the strains, and a held offset's strain CTE A sin(2 pi phi)
    has mean 0 for the robustness test's offsets (uniform on an interval symmetric about 0): so every body's
    expected rise under random controllers is 0 to first order, whatever its shape. Beside the engine's rises
    under the same maps it says how much of the engine's bend the first order explains."""
    sets = np.asarray(offset_sets, dtype=np.float64)
    if sets.ndim != 4 or sets.shape[1:] != materials.shape:
        raise ValueError(f"offset sets of shape {sets.shape} do not fit a body of shape {materials.shape}")
    eps = held_strains(materials, sets, params)  # (K, nx, ny, nz): the body's CTEs broadcast over the maps
    nx, _, nz = materials.shape
    filled = materials != 0
    dz = np.broadcast_to(np.arange(nz) + 0.5 - nz / 2.0, materials.shape)
    moment = np.einsum("kxyz,xyz->kx", eps, np.where(filled, dz, 0.0))
    inertia = np.sum(np.where(filled, dz**2 + 1.0 / 12.0, 0.0), axis=(1, 2))
    curvature = np.divide(-moment, inertia, out=np.zeros_like(moment), where=inertia > 0)
    lever = np.maximum(nx - 1 - np.arange(nx), 0).astype(np.float64)
    lever[0] = 0.0  # the clamped slab does not bend
    return params.lattice_dim * (curvature @ lever)
