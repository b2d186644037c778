"""Map of a controller's phase offsets, one panel per z-layer.

Offsets are in cycles and the engine drives sin(2*pi*(t/T + phi)), so only the fractional part of phi
matters; it is shown on a cyclic colour map, at active voxels only (offsets elsewhere have no effect).
"""

from __future__ import annotations

import numpy as np

from softcoevo.canvas import EMPTY, is_active
from softcoevo.figures.common import plt


def effective_phase(offsets: np.ndarray) -> np.ndarray:
    """Fractional part of the offsets in [0, 1): the phase the actuation actually sees."""
    return np.mod(np.asarray(offsets, dtype=np.float64), 1.0)


def plot_phase_map(materials: np.ndarray, offsets: np.ndarray, *, title: str = ""):
    """Draw the phase map and return ``(fig, axes)``: z-layers bottom to top, x along, y across.

    Active voxels are coloured by frac(phi); passive voxels are light grey, empty sites white.
    """
    m = np.asarray(materials)
    o = np.asarray(offsets, dtype=np.float64)
    if m.shape != o.shape:
        raise ValueError(f"materials shape {m.shape} and offsets shape {o.shape} differ")
    nx, ny, nz = m.shape
    ncols = 2
    nrows = int(np.ceil(nz / ncols))
    fig, grid = plt.subplots(nrows, ncols, figsize=(9, 1.3 * nrows + 0.8), squeeze=False)
    phase = effective_phase(o)
    active = is_active(m)
    cmap = plt.get_cmap("twilight")
    im = None
    axes = []
    for z in range(nz):
        ax = grid[z // ncols][z % ncols]
        axes.append(ax)
        bg = np.where(m[:, :, z] == EMPTY, 1.0, 0.85).T  # y rows, x columns
        ax.imshow(bg, cmap="gray", vmin=0, vmax=1, origin="lower", aspect="equal")
        layer = np.where(active[:, :, z], phase[:, :, z], np.nan).T
        im = ax.imshow(layer, cmap=cmap, vmin=0, vmax=1, origin="lower", aspect="equal", interpolation="nearest")
        ax.set_title(f"z = {z}  ({int(active[:, :, z].sum())} active)", fontsize=7)
        ax.set_xticks([0, nx - 1])
        ax.set_yticks([0, ny - 1])
        ax.tick_params(labelsize=6)
    for k in range(nz, nrows * ncols):
        grid[k // ncols][k % ncols].set_visible(False)
    cbar = fig.colorbar(im, ax=grid.ravel().tolist(), shrink=0.8, pad=0.02)
    cbar.set_label("phase offset, fraction of a cycle (frac(phi))", fontsize=8)
    fig.suptitle(f"{title}: phase offsets of active voxels (grey passive, white empty; x right, y up)", fontsize=9)
    return fig, axes
