"""Tests of softcoevo.canvas: the flat order, the material roles and their agreement with the physics palette."""

from __future__ import annotations

import numpy as np

from softcoevo import canvas
from softcoevo.physics.key import actuated_ids
from softcoevo.physics.params import PhysicsParams


def test_flat_order_is_x_fastest_then_y_then_z():
    nx, ny, nz = 4, 3, 2
    arr = np.empty((nx, ny, nz), dtype=np.int64)
    for x in range(nx):
        for y in range(ny):
            for z in range(nz):
                arr[x, y, z] = x + nx * (y + ny * z)
    flat = canvas.xyz_to_flat(arr)
    assert flat.tolist() == list(range(nx * ny * nz))
    assert np.array_equal(canvas.flat_to_xyz(flat, (nx, ny, nz)), arr)
    assert canvas.FLAT_ORDER == "x + nx*(y + ny*z)"


def test_material_roles_match_the_paper_palette():
    params = PhysicsParams.paper()
    assert canvas.MATERIAL_IDS == {0} | {m.id for m in params.materials}
    assert canvas.ACTIVE_MATERIALS == set(actuated_ids(params).tolist())  # the materials with a CTE
    assert canvas.PASSIVE_MATERIALS == canvas.MATERIAL_IDS - canvas.ACTIVE_MATERIALS - {canvas.EMPTY}
    assert canvas.DIMS == (20, 8, 8)


def test_material_counts():
    m = np.zeros((3, 2, 2), dtype=np.uint8)
    m[0] = canvas.ACTIVE_PLUS
    m[1, 0, 0] = canvas.ACTIVE_MINUS
    m[2, :, 0] = canvas.PASSIVE_HARD
    m[2, 0, 1] = canvas.PASSIVE_SOFT
    assert canvas.material_counts(m) == {"n_active": 5, "n_passive": 3, "n_empty": 4}
