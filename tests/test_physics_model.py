"""The engine against physical laws and hand-computed values (independent of the reference files).

Free fall under semi-implicit Euler, the stable time step of MODEL.md 5, resting contact on the
floor (N = m g), friction-free lateral rest, the actuation law of MODEL.md 6.7 and collisions.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from softcoevo.physics import Material, PhysicsParams, simulate

SOFT = Material(1, "soft", 5e6, 1e6, 0.35, 0.0, 1.0, 0.5)
ACTIVE = Material(3, "active", 5e6, 1e6, 0.35, 0.01, 1.0, 0.5)
L = 0.05


def free_params(**changes) -> PhysicsParams:
    base = PhysicsParams.paper().replace(fixed_regions=(), self_collisions=False, temp_enabled=False,
                                          slow_damping_z=0.0, materials=(SOFT, ACTIVE))
    return base.replace(**changes)


def test_single_voxel_time_step_uses_E_over_m():
    p = free_params()
    r = simulate(np.ones((1, 1, 1), np.uint8), np.zeros((1, 1, 1)), p)
    m = L ** 3 * 1e6
    assert r.optimal_dt == 1.0 / ((math.sqrt(5e6 / m) * 2.0) * 3.1415926)
    assert r.dt == 0.9 * r.optimal_dt


def test_bond_stiffness_sets_the_time_step():
    r = simulate(np.ones((2, 1, 1), np.uint8), np.zeros((2, 1, 1)), free_params())
    k = 5e6 * L  # a1 = E*A/L = E*L for a soft-soft bond
    m = L ** 3 * 1e6
    assert r.optimal_dt == pytest.approx(1 / (2 * 3.1415926 * math.sqrt(k / m)), rel=1e-15)
    assert r.optimal_dt == pytest.approx(0.0035588127777926868, rel=1e-15)


def test_free_fall_follows_semi_implicit_euler():
    g = -9.81
    p = free_params(gravity_enabled=True, gravity_acc=g, stop_time=0.1)
    r = simulate(np.ones((1, 1, 1), np.uint8), np.zeros((1, 1, 1)), p)
    n = np.arange(1, r.num_steps + 1)
    # P_n = n m g dt and z_n = z_0 + sum_k P_k dt/m = z_0 + g dt^2 n (n + 1) / 2
    expected = 0.5 * L + g * r.dt ** 2 * n * (n + 1) / 2
    np.testing.assert_allclose(r.free_end_per_step[:, 2], expected, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(r.free_end_per_step[:, :2], np.full((r.num_steps, 2), 0.5 * L))


def test_voxel_settles_on_the_floor_where_normal_force_balances_weight():
    g = -9.81
    p = free_params(gravity_enabled=True, gravity_acc=g, floor_enabled=True, stop_time=2.0, slow_damping_z=0.05)
    r = simulate(np.ones((1, 1, 1), np.uint8), np.zeros((1, 1, 1)), p)
    m = L ** 3 * 1e6
    k_floor = 2 * 5e6 * L
    penetration = m * -g / k_floor
    scale = r.final_scales[0, 0, 0]
    assert r.final_positions[0, 0, 0, 2] == pytest.approx(0.5 * scale - penetration, abs=1e-9)
    # no lateral force: the voxel never moves sideways
    assert r.final_positions[0, 0, 0, 0] == 0.5 * L and r.final_positions[0, 0, 0, 1] == 0.5 * L


def test_actuation_law_and_float32_amplitude():
    """A free active voxel's scale is L(1 + CTE*A32*sin(2*pi32*(t/T + phi))) with MODEL.md's float32 roundings."""
    p = free_params(temp_enabled=True, temp_amplitude=14.4714242553, stop_time=0.05)
    phi = 0.1
    r = simulate(np.full((1, 1, 1), 3, np.uint8), np.full((1, 1, 1), phi), p)
    f32 = lambda v: float(np.float32(v))  # noqa: E731
    t_last_start = (r.num_steps - 1) * r.dt  # the scale after the last step uses its start time
    t = 0.0
    for _ in range(r.num_steps - 1):
        t += r.dt
    assert t == pytest.approx(t_last_start)
    act = (0.01 * f32(14.4714242553)) * math.sin(f32(2 * f32(3.1415926)) * ((t / f32(0.25) + f32(phi)) + 0))
    pre = f32(L) / L - 1
    assert r.final_scales[0, 0, 0] == (act * L + ((1 + pre) * 1) * L) + 0 * L


def test_passive_block_only_moves_by_the_prenatal_term():
    m = np.ones((3, 2, 2), np.uint8)
    r = simulate(m, np.zeros(m.shape), PhysicsParams.paper(), record_every=1)
    moved = np.abs(r.final_positions - r.positions_history[0])
    assert np.all(moved[0] == 0)  # the fixed x = 0 layer
    assert 0 < moved[1:].max() < 1e-8  # f32(L)/L - 1 = 1.5e-8 relative rest-length change


def test_contact_force_between_two_unbonded_voxels():
    """Two free voxels diagonal across an empty site overlap by 0.75*(s1+s2) - sqrt(2) L (MODEL.md 8.3)."""
    m = np.zeros((2, 1, 2), np.uint8)
    m[0, 0, 0] = 1
    m[1, 0, 1] = 1
    r = simulate(m, np.zeros(m.shape), free_params(self_collisions=True, stop_time=0.01))
    assert {tuple(x) for x in r.collision_pairs_step1.tolist()} == {(0, 3)}
    k_c = 5e6 * L  # harmonic-mean E (soft-soft) times L
    overlap = 0.75 * (L + L) - math.sqrt(2) * L
    force = k_c * overlap  # about 1.07 kN, along the diagonal (+x, +z) on the upper voxel
    mass = L ** 3 * 1e6
    step1 = force / math.sqrt(2) * r.dt ** 2 / mass
    np.testing.assert_allclose(r.free_end_per_step[0], [1.5 * L + step1, 0.5 * L, 1.5 * L + step1], rtol=0, atol=1e-15)
    off = simulate(m, np.zeros(m.shape), free_params(self_collisions=False, stop_time=0.01))
    np.testing.assert_array_equal(off.free_end_per_step[0], [1.5 * L, 0.5 * L, 1.5 * L])


@pytest.mark.parametrize("ids, expected_dt", [((2, 2), 3.2029315e-4), ((1, 2), 2.2761105e-3), ((1, 1), 3.2029315e-3)])
def test_time_step_of_hard_and_mixed_bonds(ids, expected_dt):
    """MODEL.md 5: the stiffest bond sets dt; hard-hard 3.2029315e-4 s, hard-soft 2.2761105e-3 s."""
    m = np.array(ids, dtype=np.uint8).reshape(2, 1, 1)
    p = PhysicsParams.paper().replace(fixed_regions=(), stop_time=0.001)
    r = simulate(m, np.zeros(m.shape), p)
    assert r.dt == pytest.approx(expected_dt, rel=1e-7)


def test_hard_soft_chain_stays_put_without_actuation():
    """No load, no actuation: a free hard-soft chain only moves by the float32 prenatal term."""
    m = np.array([2, 1, 2, 4], dtype=np.uint8).reshape(4, 1, 1)
    p = free_params(materials=PhysicsParams.paper().materials, stop_time=0.01)
    r = simulate(m, np.zeros(m.shape), p, record_every=1)
    assert np.abs(r.final_positions - r.positions_history[0]).max() < 1e-8


@pytest.mark.parametrize("shape", [(3, 1, 1), (4, 2, 2), (6, 3, 3)])
def test_collision_search_with_negative_scales(shape):
    """min_temp_fact <= 0 lets scales go negative; the candidate search (MODEL.md 8.2) must still
    run safely (d2 < r*r holds for |r|) and give ordered, in-range pairs."""
    m = np.full(shape, 3, np.uint8)
    p = PhysicsParams.paper().replace(self_collisions=True, temp_amplitude=300.0, min_temp_fact=-3.0,
                                      stop_time=0.1, temp_period=0.025)
    r = simulate(m, np.zeros(shape), p)
    for pairs in (r.collision_pairs_step1, r.collision_pairs_final):
        pairs = np.asarray(pairs).reshape(-1, 2)
        assert ((0 <= pairs) & (pairs < m.size)).all()
        assert (pairs[:, 0] < pairs[:, 1]).all()
