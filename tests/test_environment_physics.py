"""The environment features (gravity, an inclined floor with friction, a viscous fluid) against physics
worked out by hand: rest on the floor, stick and slide on an incline, drag decay, terminal velocity and
energy dissipation. docs/environment.md gives the model; each tolerance says where it comes from."""

from __future__ import annotations

import math

import numpy as np
import pytest

from softcoevo.physics import Material, PhysicsParams, simulate

L = 0.05
G = 9.81
MASS = L ** 3 * 1e6  # 125 kg: the authors' density


def params(mu_s: float = 1.0, mu_k: float = 0.5, **changes) -> PhysicsParams:
    """No fixed region, no actuation, no collisions, no global damping: only what a test switches on."""
    soft = Material(1, "soft", 5e6, 1e6, 0.35, 0.0, mu_s, mu_k)
    base = PhysicsParams.paper().replace(fixed_regions=(), self_collisions=False, temp_enabled=False,
                                          slow_damping_z=0.0, materials=(soft,))
    return base.replace(**changes)


def one_voxel() -> tuple[np.ndarray, np.ndarray]:
    return np.ones((1, 1, 1), np.uint8), np.zeros((1, 1, 1))


def test_a_block_at_rest_on_the_floor_carries_its_weight():
    # 2 x 2 x 1 bonded voxels: at rest the floor springs (k_f = 2 E L each) hold the total weight,
    # so each voxel sinks by m g / k_f below its half-size
    m = np.ones((2, 2, 1), np.uint8)
    r = simulate(m, np.zeros(m.shape), params(gravity_enabled=True, gravity_acc=-G, floor_enabled=True, stop_time=3.0,
                                              slow_damping_z=0.05))
    k_floor = 2 * 5e6 * L
    z = r.final_positions[..., 2]
    s = r.final_scales
    reaction = (k_floor * (0.5 * s - z)).sum()
    assert reaction == pytest.approx(4 * MASS * G, rel=1e-6)  # damped out to ~1e-7 by 3 s (slow damping 0.05)


@pytest.mark.parametrize("slope_deg", [10.0, 20.0])
def test_a_voxel_sticks_below_the_static_friction_angle(slope_deg):
    # tan(10 deg) = 0.18, tan(20 deg) = 0.36 < mu_s = 0.5: after the first contact settles it never moves
    p = params(mu_s=0.5, mu_k=0.3, gravity_enabled=True, gravity_acc=-G, floor_enabled=True, floor_slope_deg=slope_deg,
               stop_time=2.0, col_damping_z=1.0)
    r = simulate(*one_voxel(), p)
    tail = r.free_end_per_step[len(r.free_end_per_step) // 2:]
    np.testing.assert_allclose(tail, np.broadcast_to(tail[-1], tail.shape), rtol=0, atol=1e-9)


@pytest.mark.parametrize(("slope_deg", "mu_k"), [(30.0, 0.1), (40.0, 0.3)])
def test_a_voxel_slides_with_g_sin_minus_mu_k_cos_above_it(slope_deg, mu_k):
    theta = math.radians(np.float32(slope_deg))  # the engine stores the slope as float32 (MODEL.md 10)
    p = params(mu_s=0.2, mu_k=mu_k, gravity_enabled=True, gravity_acc=-G, floor_enabled=True, floor_slope_deg=slope_deg,
               stop_time=1.5, col_damping_z=1.0)
    r = simulate(*one_voxel(), p)
    pos = r.free_end_per_step
    t = r.dt * np.arange(1, len(pos) + 1)
    u = pos[:, 0] * math.cos(theta) + pos[:, 2] * math.sin(theta)  # distance up the slope
    late = t > 0.5  # the normal bounce of the first contact is damped out by then (col_damping_z 1)
    a = 2 * np.polyfit(t[late], u[late], 2)[0]
    expected = -G * (math.sin(theta) - mu_k * math.cos(theta))
    # semi-implicit Euler moves a constant acceleration exactly along a parabola; what is left of the
    # normal oscillation changes N, and so the friction, by far less than 1 %
    assert a == pytest.approx(expected, rel=1e-2)


def _two_voxel_flight(**fluid):
    """Two free voxels diagonal across an empty site: their contact pushes them apart (about 1 kN falling
    to 0 over some 30 steps, MODEL.md 8.3), then they coast through the fluid; returns the second half of
    the flight, well after the contact."""
    m = np.zeros((2, 1, 2), np.uint8)
    m[0, 0, 0] = 1
    m[1, 0, 1] = 1
    r = simulate(m, np.zeros(m.shape), params(self_collisions=True, stop_time=0.4, **fluid))
    v = np.diff(r.free_end_per_step, axis=0) / r.dt  # P/m of the step (semi-implicit Euler)
    return r, v[len(v) // 2:]


def test_linear_drag_decays_the_velocity_with_the_predicted_time_constant():
    mu = 2000.0  # Pa s: tau = m / (3 pi mu L) = 0.13 s, about 185 steps of 0.7 ms
    r, v = _two_voxel_flight(fluid_viscosity=mu)
    speed = np.linalg.norm(v, axis=1)
    tau = MASS / (3 * math.pi * mu * L * (6 / 6))  # a lone voxel: 6 faces without a neighbour
    ratio = speed[1:] / speed[:-1]
    # explicit drag: each step multiplies the speed by 1 - dt/tau (the continuous e^{-dt/tau} differs by
    # (dt/tau)^2 / 2 per step, 1.5e-5 here); the fitted time constant must be the model's to 1 %
    measured = -r.dt / np.log(ratio.mean())
    assert measured == pytest.approx(tau, rel=1e-2)
    np.testing.assert_allclose(ratio, 1 - r.dt / tau, rtol=1e-9)


@pytest.mark.parametrize(("mu", "rho", "cd"), [(3000.0, 0.0, 0.0), (500.0, 1e6, 1.05)])
def test_a_sinking_voxel_reaches_the_terminal_velocity(mu, rho, cd):
    p = params(gravity_enabled=True, gravity_acc=-G, stop_time=3.0, fluid_viscosity=mu, fluid_density=rho,
               fluid_drag_coefficient=cd)
    r = simulate(*one_voxel(), p)
    vz = np.diff(r.free_end_per_step[:, 2]) / r.dt
    c1 = 3 * math.pi * mu * L  # linear coefficient (N s / m), all six faces exposed
    c2 = 0.5 * rho * cd * L ** 2  # quadratic coefficient (N s^2 / m^2)
    # weight = drag: c2 v^2 + c1 v - m g = 0
    v_t = MASS * G / c1 if c2 == 0 else (-c1 + math.sqrt(c1 * c1 + 4 * c2 * MASS * G)) / (2 * c2)
    # the fixed point of the explicit update is the exact terminal speed; after 3 s (> 10 time constants)
    # the remaining approach is far below 1 %
    assert -vz[-1] == pytest.approx(v_t, rel=1e-3)


@pytest.mark.parametrize("fluid", [{"fluid_viscosity": 2000.0}, {"fluid_density": 1e6, "fluid_drag_coefficient": 1.05},
                                   {"fluid_viscosity": 500.0, "fluid_density": 1e5, "fluid_drag_coefficient": 1.05}])
def test_drag_never_adds_energy(fluid):
    _, v = _two_voxel_flight(**fluid)
    free = 0.5 * MASS * (v ** 2).sum(axis=1)  # the contact has ended: no potential energy is left
    assert np.all(np.diff(free) <= 0)
    assert free[-1] < free[0]


def test_no_fluid_is_the_engine_without_drag():
    # every fluid parameter 0 switches drag off: the same bits as before the fluid existed
    m = np.ones((4, 2, 2), np.uint8)
    a = simulate(m, np.zeros(m.shape), params(gravity_enabled=True, gravity_acc=-G))
    b = simulate(m, np.zeros(m.shape), params(gravity_enabled=True, gravity_acc=-G, fluid_density=1e3))  # no Cd: off
    np.testing.assert_array_equal(a.free_end_per_step, b.free_end_per_step)


def test_config_keys_reach_the_engine():
    from softcoevo.physics.presets import physics_params_from_config

    p = physics_params_from_config({"preset": "paper", "gravity_m_s2": 9.81, "floor": True, "floor_static_friction": 0.8,
                                    "floor_kinetic_friction": 0.6, "floor_slope_deg": 5.0, "fluid_viscosity_pa_s": 3.5e-3,
                                    "fluid_density_kg_m3": 1060.0, "fluid_drag_coefficient": 1.05, "settle_time_s": 0.5})
    assert (p.gravity_enabled, p.gravity_acc, p.floor_enabled, p.floor_slope_deg) == (True, -9.81, True, 5.0)
    assert {(m.mu_static, m.mu_dynamic) for m in p.materials} == {(0.8, 0.6)}
    assert (p.fluid_viscosity, p.fluid_density, p.fluid_drag_coefficient) == (3.5e-3, 1060.0, 1.05)
    assert (p.init_cm_time, p.stop_time) == (0.5, 0.5 + 0.07)
    assert physics_params_from_config({"preset": "paper"}) == PhysicsParams.paper()


def test_with_a_settle_time_the_fitness_is_the_rise_from_rest():
    # a cantilever under (weak) gravity: sagging before the trace starts does not count as fitness
    m = np.ones((6, 2, 2), np.uint8)
    m[1:, :, 1] = 3
    o = np.zeros(m.shape)
    settle = 0.3
    p = PhysicsParams.paper().replace(gravity_enabled=True, gravity_acc=-0.05, init_cm_time=settle, stop_time=settle + 0.07)
    r = simulate(m, o, p)
    t = r.dt * np.arange(1, r.num_steps + 1)
    first = np.argmax(t > settle)  # the first trace row is the first step after the rest
    assert r.trace[0, 0] == pytest.approx(t[first], rel=1e-12)
    last = int(np.argmin(np.abs(t - r.trace[-1, 0])))  # the step of the last trace row
    assert r.displacement_z == pytest.approx(r.free_end_per_step[last, 2] - r.free_end_per_step[first, 2], abs=1e-15)
    # the free end had sagged during the rest: measured from the lattice, the "fitness" would differ
    assert r.free_end_per_step[first, 2] < 1.5 * L - 1e-6
