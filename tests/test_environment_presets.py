"""The environment presets (softcoevo.physics.presets): their numbers, and the dynamic similarity they rest on.

The presets put a real silicone body's environment into the authors' slowed time: density x k, gravity
/ k, viscosity x sqrt(k), fluid density x k. If that scaling is right, the authors' body moves exactly as
the real body does with time stretched by sqrt(k): the engine's step (proportional to sqrt(mass /
stiffness)) stretches by the same factor, so both runs take the same steps and the free end's path must
agree to rounding. That is a physical law (Newton's second law is invariant under this change of units)
checked against the engine, not against this code's own formulas.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from softcoevo.physics import PhysicsParams, simulate
from softcoevo.physics.presets import PRESETS, SLOWDOWN, physics_params_from_config


def test_preset_numbers_by_hand():
    bench = physics_params_from_config({"preset": "bench"})
    vessel = physics_params_from_config({"preset": "vessel"})
    k = 1e6 / 1150  # the authors' density over a medical silicone's
    assert SLOWDOWN == pytest.approx(k)
    assert bench.gravity_enabled and bench.gravity_acc == pytest.approx(-9.81 / k) and bench.floor_enabled
    assert {(m.mu_static, m.mu_dynamic) for m in bench.materials} == {(1.0, 0.5)}
    assert bench.init_cm_time == 0.5 and bench.stop_time == pytest.approx(0.57)  # settle, then the paper's 0.07 s
    assert vessel.gravity_acc == pytest.approx(-9.81 * (1 - 1060 / 1150) / k)  # net of buoyancy
    assert vessel.fluid_viscosity == pytest.approx(3.5e-3 * math.sqrt(k))
    assert vessel.fluid_density == pytest.approx(1060 * k) and vessel.fluid_drag_coefficient == 1.05
    assert vessel.init_cm_time == 0.0 and vessel.stop_time == 0.07
    assert physics_params_from_config({"preset": "paper"}) == PhysicsParams.paper()
    # a key given in the config overrides the preset's
    assert physics_params_from_config({"preset": "bench", "floor_static_friction": 0.2}).materials[0].mu_static == 0.2
    with pytest.raises(ValueError, match="physics.preset: unknown preset 'moon'"):
        physics_params_from_config({"preset": "moon"})


def _real_body_params(authors: PhysicsParams, density: float) -> PhysicsParams:
    """The same physics for a body of real density, in real time (every time divided by sqrt(k))."""
    k = authors.materials[0].density / density
    s = math.sqrt(k)
    return authors.replace(
        materials=tuple(dataclasses.replace(m, density=density) for m in authors.materials),
        gravity_acc=authors.gravity_acc * k,
        fluid_viscosity=authors.fluid_viscosity / s,
        fluid_density=authors.fluid_density / k,
        stop_time=authors.stop_time / s, init_cm_time=authors.init_cm_time / s, temp_period=authors.temp_period / s,
        time_between_traces=authors.time_between_traces / s,
    )


@pytest.mark.parametrize("preset", ["bench", "vessel"])
def test_the_authors_body_in_a_preset_moves_as_the_real_body_in_real_time(preset):
    rng = np.random.default_rng(4)
    m = np.ones((8, 3, 3), np.uint8)
    m[1:-1, 1, 1] = rng.choice(np.array([0, 3], np.uint8), size=6)
    m[3, :, 2] = 3
    offsets = rng.uniform(-1, 1, m.shape)
    authors = physics_params_from_config({"preset": preset, "stop_time_s": 0.2, "settle_time_s": 0.1})
    real = _real_body_params(authors, 1150.0)
    a, r = simulate(m, offsets, authors), simulate(m, offsets, real)
    assert a.num_steps == r.num_steps and a.dt == pytest.approx(r.dt * math.sqrt(SLOWDOWN), rel=1e-12)
    # positions are in metres in both: the same path, step by step, to rounding (the two unit systems
    # round differently, e.g. masses of 125 kg against 1.4e-4 kg: about 1e-9 of the motion measured)
    moved = np.ptp(a.free_end_per_step[:, 2])
    assert moved > 1e-5  # the comparison is not of two bodies at rest
    np.testing.assert_allclose(a.free_end_per_step, r.free_end_per_step, rtol=0, atol=1e-6 * moved)


def test_presets_are_the_documented_ones():
    assert set(PRESETS) == {"paper", "bench", "vessel"} and PRESETS["paper"] == {}
