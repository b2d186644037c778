"""Fig. 3: 3-D voxel renderings of SAMs, red active and blue passive tissue.

Every SAM of the study is wrapped in a passive enclosure (the whole outer shell), so opaque passive
voxels would hide the active pattern; passive voxels are therefore drawn translucent and active ones
opaque, which shows the interior pattern the paper describes (pyramidal, diagonal).
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from softcoevo.bodies import ACTIVE_MATERIALS, PASSIVE_MATERIALS
from softcoevo.figures.common import ACTIVE_COLOUR, PASSIVE_COLOUR, plt
from matplotlib.colors import to_rgba


def voxel_colours(materials: np.ndarray, *, passive_alpha: float = 0.08) -> tuple[np.ndarray, np.ndarray]:
    """Filled mask and RGBA colours per voxel: red opaque for active, blue translucent for passive."""
    m = np.asarray(materials)
    active = np.isin(m, list(ACTIVE_MATERIALS))
    passive = np.isin(m, list(PASSIVE_MATERIALS))
    colours = np.zeros(m.shape + (4,), dtype=np.float64)
    colours[active] = to_rgba(ACTIVE_COLOUR, 1.0)
    colours[passive] = to_rgba(PASSIVE_COLOUR, passive_alpha)
    return active | passive, colours


def draw_sam(ax, materials: np.ndarray, *, title: str = "", passive_alpha: float = 0.08) -> None:
    """Render one SAM into a 3-D Axes (x along the actuator, z up; the clamped end at x = 0)."""
    filled, colours = voxel_colours(materials, passive_alpha=passive_alpha)
    active = np.isin(np.asarray(materials), list(ACTIVE_MATERIALS))
    # two calls: matplotlib hides faces shared by two filled voxels, so one call would hide every
    # active face that touches passive tissue (i.e. nearly all of them, inside the enclosure)
    ax.voxels(filled & ~active, facecolors=colours, edgecolor=(0, 0, 0, 0.05), linewidth=0.2)
    ax.voxels(active, facecolors=colours, edgecolor=(0, 0, 0, 0.25), linewidth=0.2)
    nx, ny, nz = materials.shape
    ax.set_box_aspect((nx, ny, nz))
    ax.set_xlabel("x", labelpad=-8)
    ax.set_ylabel("y", labelpad=-8)
    ax.set_zlabel("z", labelpad=-8)
    ax.tick_params(labelsize=6, pad=-3)
    ax.view_init(elev=22, azim=-60)
    m = np.asarray(materials)
    n_act = int(np.isin(m, list(ACTIVE_MATERIALS)).sum())
    n_pas = int(np.isin(m, list(PASSIVE_MATERIALS)).sum())
    ax.set_title(f"{title}\n{n_act} active, {n_pas} passive, {int((m == 0).sum())} empty", fontsize=9)


def plot_morphologies(sams: Sequence[tuple[str, np.ndarray]], *, passive_alpha: float = 0.08):
    """Draw Fig. 3 for the given (title, materials) pairs side by side; return ``(fig, axes)``."""
    if not sams:
        raise ValueError("plot_morphologies needs at least one SAM")
    fig = plt.figure(figsize=(4.6 * len(sams), 3.6))
    axes = []
    for i, (title, m) in enumerate(sams):
        ax = fig.add_subplot(1, len(sams), i + 1, projection="3d")
        draw_sam(ax, np.asarray(m), title=f"({'abcdefgh'[i]}) {title}", passive_alpha=passive_alpha)
        axes.append(ax)
    fig.text(0.5, 0.02, "red: active tissue (opaque); blue: passive tissue (translucent)", ha="center", fontsize=8)
    return fig, axes
