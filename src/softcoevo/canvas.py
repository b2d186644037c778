"""The body canvas: the study's lattice size, the material ids and their roles, and the flat order.

Every layer that handles a body (decoding, simulation, run files, robustness, figures) agrees on
these, so they are defined once here. The module depends on numpy only, so the physics layer and
the workflow can import it too.
"""

from __future__ import annotations

import numpy as np

DIMS: tuple[int, int, int] = (20, 8, 8)
"""Canvas of the study, ``(nx, ny, nz)`` voxels; arrays of a body are indexed ``[x, y, z]``."""

EMPTY = 0
PASSIVE_SOFT = 1
PASSIVE_HARD = 2
ACTIVE_PLUS = 3
ACTIVE_MINUS = 4

MATERIAL_NAMES: dict[int, str] = {
    EMPTY: "empty",
    PASSIVE_SOFT: "passive soft",
    PASSIVE_HARD: "passive hard",
    ACTIVE_PLUS: "active +",
    ACTIVE_MINUS: "active -",
}
"""Every material id a body may hold, with its name (the palette of ``PhysicsParams.paper()``)."""

MATERIAL_IDS: frozenset[int] = frozenset(MATERIAL_NAMES)
PASSIVE_MATERIALS: frozenset[int] = frozenset({PASSIVE_SOFT, PASSIVE_HARD})
ACTIVE_MATERIALS: frozenset[int] = frozenset({ACTIVE_PLUS, ACTIVE_MINUS})
"""Materials that actuate (expand and contract with their phase offset) in the study's palette."""

FLAT_ORDER = "x + nx*(y + ny*z)"
"""The order of flat lists (files, VXA layers, JSON): x fastest, then y, then z."""


def flat_to_xyz(flat: np.ndarray, dims: tuple[int, int, int]) -> np.ndarray:
    """Turn a flat list in :data:`FLAT_ORDER` into an ``[x, y, z]`` array of shape ``dims``."""
    nx, ny, nz = dims
    return np.asarray(flat).reshape(nz, ny, nx).transpose(2, 1, 0)


def xyz_to_flat(arr: np.ndarray) -> np.ndarray:
    """Inverse of :func:`flat_to_xyz`: an ``[x, y, z]`` array as a flat (contiguous) array in :data:`FLAT_ORDER`."""
    return np.asarray(arr).transpose(2, 1, 0).ravel()


def is_active(materials: np.ndarray) -> np.ndarray:
    """Boolean mask of the actuated sites of a body."""
    return np.isin(materials, list(ACTIVE_MATERIALS))


def is_passive(materials: np.ndarray) -> np.ndarray:
    """Boolean mask of the passive (present, not actuated) sites of a body."""
    return np.isin(materials, list(PASSIVE_MATERIALS))


def material_counts(materials: np.ndarray) -> dict[str, int]:
    """``n_active``, ``n_passive`` and ``n_empty`` of a body (sams.json, the evidence tables, Fig. 3)."""
    m = np.asarray(materials)
    return {
        "n_active": int(is_active(m).sum()),
        "n_passive": int(is_passive(m).sum()),
        "n_empty": int((m == EMPTY).sum()),
    }
