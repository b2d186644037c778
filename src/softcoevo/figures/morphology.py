"""Fig. 3: 3-D voxel renderings of SAMs, red active and blue passive tissue.

Every SAM of the study is wrapped in a passive enclosure (the whole outer shell), so opaque passive
voxels would hide the active pattern; passive voxels are therefore drawn translucent and active ones
opaque, which shows the interior pattern the paper describes (pyramidal, diagonal).
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from softcoevo.canvas import EMPTY, is_active, is_passive
from softcoevo.figures.common import ACTIVE_COLOUR, PASSIVE_COLOUR, plt
from matplotlib.colors import to_rgba


def exposed_faces(mask: np.ndarray) -> np.ndarray:
    """Unit-cube faces of the voxels in ``mask`` that do not touch another voxel of the mask.

    Returns ``(F, 4, 3)`` quad corners in lattice units (voxel (i, j, k) spans [i, i+1] x ...).
    One collection of these quads renders far faster than one artist per voxel.
    """
    m = np.asarray(mask, dtype=bool)
    padded = np.pad(m, 1)
    quads = []
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=np.float64)
    for axis in range(3):
        others = [a for a in range(3) if a != axis]
        for sign in (-1, 1):
            shift = [0, 0, 0]
            shift[axis] = sign
            neighbour = padded[tuple(slice(1 + d, padded.shape[i] - 1 + d) for i, d in enumerate(shift))]
            idx = np.argwhere(m & ~neighbour).astype(np.float64)  # (V, 3)
            if idx.size == 0:
                continue
            q = np.repeat(idx[:, None, :], 4, axis=1)
            q[:, :, axis] += 1.0 if sign > 0 else 0.0
            q[:, :, others[0]] += square[:, 0]
            q[:, :, others[1]] += square[:, 1]
            quads.append(q)
    return np.concatenate(quads) if quads else np.zeros((0, 4, 3))


def draw_sam(ax, materials: np.ndarray, *, title: str = "", passive_alpha: float = 0.08) -> None:
    """Render one SAM into a 3-D Axes (x along the actuator, z up; the clamped end at x = 0).

    Active and passive tissue are separate surfaces, so active faces that touch passive voxels show
    through the translucent passive tissue.
    """
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    m = np.asarray(materials)
    active = is_active(m)
    passive = is_passive(m)
    for mask, colour, edge in ((passive, to_rgba(PASSIVE_COLOUR, passive_alpha), (0, 0, 0, 0.05)),
                               (active, to_rgba(ACTIVE_COLOUR, 1.0), (0, 0, 0, 0.3))):
        faces = exposed_faces(mask)
        if len(faces):
            ax.add_collection3d(Poly3DCollection(faces, facecolors=colour, edgecolors=edge, linewidths=0.2, shade=True))
    nx, ny, nz = m.shape
    ax.set_xlim(0, nx)
    ax.set_ylim(0, ny)
    ax.set_zlim(0, nz)
    ax.set_box_aspect((nx, ny, nz))
    ax.set_xlabel("x", labelpad=-8)
    ax.set_ylabel("y", labelpad=-8)
    ax.set_zlabel("z", labelpad=-8)
    ax.tick_params(labelsize=6, pad=-3)
    ax.view_init(elev=22, azim=-60)
    n_act = int(active.sum())
    n_pas = int(passive.sum())
    ax.set_title(f"{title}\n{n_act} active, {n_pas} passive, {int((m == EMPTY).sum())} empty", fontsize=9)


PANELS_PER_ROW = 4
"""Fig. 3 draws up to this many SAMs side by side, more in further rows (the study's figure has three)."""


def panel_label(i: int) -> str:
    """The letter of panel ``i`` (0-based): a ... z, then aa, ab, ... (spreadsheet columns)."""
    label = ""
    i += 1
    while i:
        i, r = divmod(i - 1, 26)
        label = chr(ord("a") + r) + label
    return label


def plot_morphologies(sams: Sequence[tuple[str, np.ndarray]], *, passive_alpha: float = 0.08):
    """Draw Fig. 3 for the given (title, materials) pairs, :data:`PANELS_PER_ROW` to a row; return ``(fig, axes)``."""
    if not sams:
        raise ValueError("plot_morphologies needs at least one SAM")
    columns = min(len(sams), PANELS_PER_ROW)
    rows = -(-len(sams) // columns)
    fig = plt.figure(figsize=(4.6 * columns, 3.6 * rows))
    axes = []
    for i, (title, m) in enumerate(sams):
        ax = fig.add_subplot(rows, columns, i + 1, projection="3d")
        draw_sam(ax, np.asarray(m), title=f"({panel_label(i)}) {title}", passive_alpha=passive_alpha)
        axes.append(ax)
    fig.text(0.5, 0.02, "red: active tissue (opaque); blue: passive tissue (translucent)", ha="center", fontsize=8)
    return fig, axes
