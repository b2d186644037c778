"""The cache key holds exactly what the engine reads: checked against the engine itself.

Inputs with equal keys must simulate to bit-identical results (run both and compare every output);
inputs the engine tells apart must get different keys.
"""

from __future__ import annotations

import numpy as np
import pytest

from softcoevo.physics import PhysicsParams, simulate
from softcoevo.physics.key import actuated_ids, result_key

PAPER = PhysicsParams.paper()
ACT = actuated_ids(PAPER)


def _body(seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """A small paper-palette body with empty, passive (1, 2) and active (3, 4) sites."""
    rng = np.random.default_rng(seed)
    m = rng.choice(np.array([0, 1, 2, 3, 4], np.uint8), size=(6, 3, 3), p=[0.1, 0.3, 0.1, 0.3, 0.2])
    m[:, 1, 1] = 3  # one connected active core
    return m, rng.uniform(-1.0, 1.0, m.shape)


def _key(m, o, act=ACT) -> bytes:
    return result_key(materials=m, offsets=o, actuated=act)


def _same_result(a, b) -> bool:
    return (np.array_equal(a.final_positions, b.final_positions, equal_nan=True) and np.array_equal(a.trace, b.trace)
            and a.displacement_z == b.displacement_z)


def test_paper_actuated_materials_are_the_two_active_tissues():
    assert ACT.tolist() == [3, 4]
    assert actuated_ids(PAPER.replace(temp_enabled=False)).size == 0


def test_offsets_on_passive_and_empty_sites_change_neither_key_nor_result():
    m, o = _body()
    o2 = o.copy()
    passive = np.isin(m, [0, 1, 2])
    o2[passive] = np.random.default_rng(9).uniform(-6.0, 6.0, passive.sum())
    assert _key(m, o) == _key(m, o2)
    assert _same_result(simulate(m, o, PAPER), simulate(m, o2, PAPER))


def test_offsets_equal_as_float32_share_a_key_and_a_result():
    m, o = _body(1)
    o2 = o.copy()
    active = np.isin(m, ACT)
    o2[active] = np.nextafter(o[active], 10.0)  # one float64 ulp: the same float32 (almost surely)
    assert np.array_equal(o.astype(np.float32), o2.astype(np.float32))
    assert _key(m, o) == _key(m, o2)
    assert _same_result(simulate(m, o, PAPER), simulate(m, o2, PAPER))


def test_an_active_offset_the_engine_sees_changes_key_and_result():
    m, o = _body(2)
    o2 = o.copy()
    i = tuple(np.argwhere(m == 3)[0])
    o2[i] = o[i] + 0.25
    assert _key(m, o) != _key(m, o2)
    assert not _same_result(simulate(m, o, PAPER), simulate(m, o2, PAPER))


def test_materials_and_shape_are_part_of_the_key():
    m, o = _body(3)
    m2 = m.copy()
    m2[0, 0, 0] = 2 if m[0, 0, 0] != 2 else 1
    assert _key(m, o) != _key(m2, o)
    assert _key(m.reshape(3, 6, 3), o.reshape(3, 6, 3)) != _key(m, o)


def test_without_actuation_no_offset_is_read():
    p = PAPER.replace(temp_enabled=False)
    m, o = _body(4)
    act = actuated_ids(p)
    assert _key(m, o, act) == _key(m, np.zeros(m.shape), act)
    assert _same_result(simulate(m, o, p), simulate(m, np.zeros(m.shape), p))


def test_non_finite_offsets_keep_their_raw_bytes():
    m, o = _body(5)
    o_nan = o.copy()
    o_nan[tuple(np.argwhere(m == 1)[0])] = np.nan
    assert _key(m, o_nan) != _key(m, o)
    assert _key(m, o_nan) == _key(m, o_nan.copy())


def test_offsets_must_have_the_shape_of_materials():
    m, o = _body(6)
    with pytest.raises(ValueError, match="offsets"):
        _key(m, o[:-1])
