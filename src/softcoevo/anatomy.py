"""Where a body's active tissue sits: the layer profile that says whether a SAM is a bilayer bender.

A cantilever clamped at x = 0 bends up when its lower layers expand more than its upper ones (or its
upper ones contract more). The question of a body is therefore how its active voxels are spread over
the height z: the share of active tissue in each z layer, the height of its centre relative to the
body's, and the band of layers that are mostly active. numpy only.
"""

from __future__ import annotations

import numpy as np

from softcoevo.canvas import EMPTY, is_active

__all__ = ["ACTIVE_MAJORITY", "active_profile"]

ACTIVE_MAJORITY = 0.5
"""A z layer belongs to the active band when at least this share of its voxels is active."""


def active_profile(materials: np.ndarray) -> dict[str, float | int | str]:
    """Layer profile of the active tissue of a body indexed ``[x, y, z]``.

    Returns ``active_share_z`` (per z layer, active voxels / voxels present, as "a,b,..." with 3
    decimals), ``active_height`` (mean z of the active voxels minus mean z of all voxels, in voxel
    lengths: negative = active tissue below the body's centre, bending it up), ``band_lo``/``band_hi``
    (the lowest and highest z layer whose active share is at least ACTIVE_MAJORITY, -1 if none),
    ``band_layers`` (their count) and ``band_contiguous`` (1 if no layer between them falls below the
    share). A body without active voxels has height 0.
    """
    m = np.asarray(materials)
    present = m != EMPTY
    active = is_active(m) & present
    nz = m.shape[2]
    per_z_present = present.sum(axis=(0, 1))
    per_z_active = active.sum(axis=(0, 1))
    share = np.divide(per_z_active, per_z_present, out=np.zeros(nz), where=per_z_present > 0)
    z = np.arange(nz)
    height = 0.0
    if active.any():
        height = float((z * per_z_active).sum() / per_z_active.sum() - (z * per_z_present).sum() / per_z_present.sum())
    band = np.flatnonzero(share >= ACTIVE_MAJORITY)
    lo, hi = (int(band[0]), int(band[-1])) if band.size else (-1, -1)
    return {
        "active_share_z": ",".join(f"{v:.3f}" for v in share),
        "active_height": round(height, 6),
        "band_lo": lo,
        "band_hi": hi,
        "band_layers": int(band.size),
        "band_contiguous": int(band.size > 0 and band.size == hi - lo + 1),
    }
