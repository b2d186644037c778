"""softcoevo.physics.engine: argument checking, determinism, threads, record_every, robustness.

Bad input must raise ValueError/TypeError naming the argument (never crash inside C++), random
small bodies must never crash (hypothesis), and results must not depend on the thread count.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from softcoevo.physics import PhysicsParams, Region, simulate, simulate_many

# VOXSIM_SIMD values of the width tests: the scalar path, AVX2, AVX-512 (the widest the machine has where it
# has none) and the AVX-512 kernels' 8-lane code built for AVX2, which runs wherever AVX2 does
WIDTHS = ("1", "4", "8", "8e")

SHORT = PhysicsParams.paper().replace(stop_time=0.02)


def body(nx=4, ny=2, nz=2, seed=0):
    rng = np.random.default_rng(seed)
    m = rng.choice(np.array([1, 3, 4], dtype=np.uint8), size=(nx, ny, nz))
    o = rng.uniform(-1, 1, size=(nx, ny, nz))
    return m, o


# ---------------------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    "materials, offsets, exc, words",
    [
        ([[[1]]], np.zeros((1, 1, 1)), TypeError, "materials"),
        (np.ones((2, 2, 2), dtype=np.int64), np.zeros((2, 2, 2)), TypeError, "uint8"),
        (np.ones((2, 2, 2), dtype=np.uint8), np.zeros((2, 2, 2), dtype=np.float32), TypeError, "float64"),
        (np.ones((2, 2), dtype=np.uint8), np.zeros((2, 2)), ValueError, "3-D"),
        (np.ones((2, 2, 2), dtype=np.uint8), np.zeros((2, 2, 3)), ValueError, "does not match"),
        (np.full((2, 2, 2), 7, dtype=np.uint8), np.zeros((2, 2, 2)), ValueError, "[7]"),
        (np.zeros((2, 2, 2), dtype=np.uint8), np.zeros((2, 2, 2)), ValueError, "empty body"),
        (np.ones((2, 2, 2), dtype=np.uint8), np.full((2, 2, 2), np.nan), ValueError, "finite"),
        (np.ones((2, 2, 2), dtype=np.uint8), np.full((2, 2, 2), np.inf), ValueError, "finite"),
        (np.ones((0, 2, 2), dtype=np.uint8), np.zeros((0, 2, 2)), ValueError, "non-empty"),
    ],
)
def test_bad_body_is_rejected_with_a_clear_message(materials, offsets, exc, words):
    with pytest.raises(exc) as info:
        simulate(materials, offsets, SHORT)
    assert words in str(info.value)


@pytest.mark.parametrize(
    "changes, exc, words",
    [
        ({"dt_frac": 0.0}, ValueError, "dt_frac"),
        ({"dt_frac": -0.5}, ValueError, "dt_frac"),
        ({"stop_time": 0.0}, ValueError, "stop_time"),
        ({"stop_time": -1.0}, ValueError, "stop_time"),
        ({"stop_time": float("nan")}, ValueError, "stop_time"),
        ({"temp_period": 0.0}, ValueError, "temp_period"),
        ({"col_system": 7}, ValueError, "col_system"),
        ({"self_collisions": 1}, TypeError, "self_collisions"),
        ({"dt_frac": "0.9"}, TypeError, "dt_frac"),
    ],
)
def test_bad_params_are_rejected(changes, exc, words):
    with pytest.raises(exc) as info:
        PhysicsParams.paper().replace(**changes)
    assert words in str(info.value)


def test_too_many_steps_is_refused_not_run():
    m, o = body()
    with pytest.raises(ValueError, match="max_steps"):
        simulate(m, o, SHORT.replace(stop_time=1e6, max_steps=1000))


def test_other_bad_arguments():
    m, o = body()
    with pytest.raises(TypeError, match="params"):
        simulate(m, o, {"dt_frac": 0.9})
    with pytest.raises(ValueError, match="record_every"):
        simulate(m, o, SHORT, record_every=-1)
    with pytest.raises(ValueError, match="lengths differ"):
        simulate_many([m, m], [o], SHORT)
    with pytest.raises(ValueError, match="threads"):
        simulate_many([m], [o], SHORT, threads=0)
    with pytest.raises(ValueError, match=r"materials\[1\]"):
        simulate_many([m, np.zeros_like(m)], [o, o], SHORT)
    assert simulate_many([], [], SHORT) == []


# ---------------------------------------------------------------------------- determinism and threads
def test_repeated_runs_and_thread_counts_are_bit_identical():
    bodies = [body(5, 3, 3, seed=s) for s in range(5)]
    ms, os_ = [b[0] for b in bodies], [b[1] for b in bodies]
    serial = [simulate(m, o, SHORT) for m, o in bodies]
    for threads in (1, 2, 3):
        batch = simulate_many(ms, os_, SHORT, threads=threads)
        for a, b in zip(serial, batch):
            np.testing.assert_array_equal(a.trace, b.trace)
            np.testing.assert_array_equal(a.final_positions, b.final_positions)
            assert a.displacement_z == b.displacement_z or (np.isnan(a.displacement_z) and np.isnan(b.displacement_z))
    again = simulate(ms[0], os_[0], SHORT)
    np.testing.assert_array_equal(again.final_positions, serial[0].final_positions)


def test_results_do_not_depend_on_what_ran_before():
    # each thread reuses its simulation arrays: bodies of other sizes run before must leave no trace
    sizes = [(6, 4, 3), (2, 1, 1), (5, 3, 3), (3, 2, 2), (7, 2, 4)]
    bodies = [body(*d, seed=10 + k) for k, d in enumerate(sizes)]
    forward = [simulate(m, o, SHORT) for m, o in bodies]
    backward = [simulate(m, o, SHORT) for m, o in reversed(bodies)][::-1]
    ms, os_ = [b[0] for b in bodies], [b[1] for b in bodies]
    mixed = simulate_many(ms[::-1] + ms, os_[::-1] + os_, SHORT, threads=2)
    mixed = mixed[len(bodies):]
    for a, b, c in zip(forward, backward, mixed):
        for r in (b, c):
            np.testing.assert_array_equal(a.trace, r.trace)
            np.testing.assert_array_equal(a.final_positions, r.final_positions)
            np.testing.assert_array_equal(a.final_orientations, r.final_orientations)
            np.testing.assert_array_equal(a.collision_pairs_final, r.collision_pairs_final)
            assert (a.num_steps, a.num_bonds) == (r.num_steps, r.num_bonds)


FIELDS = ("trace", "final_positions", "final_orientations", "final_scales", "free_end_per_step",
          "collisions_per_step", "collision_pairs_step1", "collision_pairs_final")


def _assert_same_run(a, b):
    for name in FIELDS:
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert (a.num_steps, a.num_bonds, a.dt, a.optimal_dt, a.diverged) == (b.num_steps, b.num_bonds, b.dt,
                                                                         b.optimal_dt, b.diverged)


def _holey_body(seed, shape=(10, 4, 4)):
    rng = np.random.default_rng(seed)
    m = rng.choice(np.array([0, 1, 2, 3, 4], np.uint8), p=[0.3, 0.2, 0.1, 0.25, 0.15], size=shape)
    m[:, :, 0] = 3  # connected, with gaps above it: collision pairs from step 1
    return m


@pytest.mark.parametrize("params", [
    PhysicsParams.paper(),
    PhysicsParams.paper().replace(stop_time=0.1, gravity_enabled=True, gravity_acc=-9.81, floor_enabled=True),
    PhysicsParams.paper().replace(self_collisions=False, temp_amplitude=60.0),
    # settling first: the next body restores the state at init_cm_time instead of the set-up's
    PhysicsParams.paper().replace(init_cm_time=0.05, stop_time=0.12, gravity_enabled=True, gravity_acc=-0.0113,
                                  floor_enabled=True),
    PhysicsParams.paper().replace(init_cm_time=0.031, stop_time=0.1),
])
def test_a_body_with_the_last_runs_materials_runs_as_if_fresh(params):
    # A thread's next body with the materials of its last one skips set-up (the engine rewinds the
    # last run's state): its result must equal the run after a body of other materials (full set-up).
    m = _holey_body(1)
    other = _holey_body(2)
    rng = np.random.default_rng(3)
    offsets = [rng.uniform(-2, 2, m.shape) for _ in range(3)]
    fresh = []
    for o in offsets:
        simulate(other, o, params)  # a body of other materials: the next run sets up from scratch
        fresh.append(simulate(m, o, params))
    simulate(m, offsets[-1], params)
    rewound = [simulate(m, o, params) for o in offsets]  # each after a run of m itself
    for a, b in zip(fresh, rewound):
        _assert_same_run(a, b)
    assert len(fresh[0].collision_pairs_step1) > 0 or not params.self_collisions


def test_a_rewound_run_records_the_same_history():
    m, other = _holey_body(8, (6, 3, 3)), _holey_body(9, (6, 3, 3))
    o = np.random.default_rng(10).uniform(-1, 1, m.shape)
    simulate(other, o, SHORT)
    fresh = simulate(m, o, SHORT, record_every=2)
    rewound = simulate(m, o, SHORT, record_every=2)
    np.testing.assert_array_equal(fresh.positions_history, rewound.positions_history)
    _assert_same_run(fresh, rewound)


def test_a_settled_restore_keeps_history_and_per_step_records_whatever_ran_before():
    # the settled state is kept with the run's recording options: runs with other options start over,
    # and each run equals a fresh one field by field (the settle steps' records included)
    m, other = _holey_body(11, (6, 3, 3)), _holey_body(12, (6, 3, 3))
    params = PhysicsParams.paper().replace(init_cm_time=0.04, stop_time=0.1, gravity_enabled=True,
                                           gravity_acc=-0.0113, floor_enabled=True)
    rng = np.random.default_rng(13)
    offsets = [rng.uniform(-1, 1, m.shape) for _ in range(4)]
    fresh = []
    for k, o in enumerate(offsets):
        simulate(other, o, params)
        fresh.append(simulate(m, o, params, record_every=k % 2 * 2))
    simulate(other, offsets[0], params)
    for k, o in enumerate(offsets):  # alternating record_every: restores and fresh starts interleave
        again = simulate(m, o, params, record_every=k % 2 * 2)
        _assert_same_run(fresh[k], again)
        np.testing.assert_array_equal(fresh[k].positions_history, again.positions_history)
    again = [simulate(m, o, params, record_every=2) for o in offsets]  # restores every time
    for k in (1, 3):
        np.testing.assert_array_equal(fresh[k].positions_history, again[k].positions_history)
        _assert_same_run(fresh[k], again[k])
    assert fresh[0].trace[0, 0] > 0.04  # the trace starts after the settling


def test_rewinding_checks_every_parameter_and_survives_a_diverged_run():
    m = _holey_body(4, (6, 3, 3))
    o = np.random.default_rng(5).uniform(-1, 1, m.shape)
    base = PhysicsParams.paper()
    blown = base.replace(gravity_enabled=True, gravity_acc=-1e8, stop_time=0.5)  # tears the bonds
    assert simulate(m, o, blown).diverged
    after_diverged = simulate(m, o, base)
    for changed in (base.replace(collision_horizon=3.0), base.replace(dt_frac=0.5), base.replace(
            materials=tuple(mat if mat.id != 1 else type(mat)(1, "stiffer", 6e6, 1e6, 0.35, 0.0, 1.0, 0.5)
                            for mat in base.materials))):
        simulate(m, o, base)
        after_same_materials = simulate(m, o, changed)  # same materials, other parameters
        simulate(_holey_body(6, (6, 3, 3)), o, base)
        _assert_same_run(after_same_materials, simulate(m, o, changed))
    simulate(_holey_body(6, (6, 3, 3)), o, base)
    _assert_same_run(after_diverged, simulate(m, o, base))


def test_simulate_many_groups_equal_bodies_and_keeps_the_input_order():
    shapes = [_holey_body(s, (8, 3, 3)) for s in range(3)]
    rng = np.random.default_rng(7)
    ms = [shapes[k % 3] for k in range(14)]  # interleaved: the engine regroups them internally
    os_ = [rng.uniform(-1, 1, m.shape) for m in ms]
    fresh = []
    for m, o in zip(ms, os_):
        simulate(_holey_body(99, (5, 2, 2)), o[:5, :2, :2], SHORT)  # forces a full set-up next
        fresh.append(simulate(m, o, SHORT))
    for threads in (1, 2, 3):
        for a, b in zip(fresh, simulate_many(ms, os_, SHORT, threads=threads)):
            _assert_same_run(a, b)


def test_results_do_not_depend_on_input_memory_layout():
    m, o = body(5, 3, 2, seed=3)
    a = simulate(m, o, SHORT)
    b = simulate(np.asfortranarray(m), np.asfortranarray(o), SHORT)
    np.testing.assert_array_equal(a.final_positions, b.final_positions)


# ---------------------------------------------------------------------------- result fields
def test_record_every_returns_frames_of_every_voxel():
    m, o = body(4, 2, 2, seed=1)
    m[2, 1, 1] = 0
    r = simulate(m, o, SHORT, record_every=2)
    h = r.positions_history
    assert h.shape == (1 + r.num_steps // 2, 4, 2, 2, 3)
    # frame 0 is the nominal lattice: L*(i+1/2, j+1/2, k+1/2)
    i, j, k = np.meshgrid(np.arange(4), np.arange(2), np.arange(2), indexing="ij")
    nominal = 0.05 * (np.stack([i, j, k], axis=-1) + 0.5)
    np.testing.assert_array_equal(h[0][m > 0], nominal[m > 0])
    assert np.isnan(h[:, 2, 1, 1]).all()
    # the free-end column of the history is the per-step free end at steps 2, 4, ...
    fe = r.free_end_ijk
    np.testing.assert_array_equal(h[1:, fe[0], fe[1], fe[2]], r.free_end_per_step[1::2][: len(h) - 1])
    assert simulate(m, o, SHORT).positions_history is None


def test_grids_of_scales_and_orientations():
    m, o = body(4, 3, 2, seed=4)
    m[1, 2, 0] = 0
    r = simulate(m, o, SHORT)
    occ = m > 0
    assert r.final_scales.shape == (4, 3, 2) and r.final_orientations.shape == (4, 3, 2, 4)
    assert np.isnan(r.final_scales[~occ]).all() and np.isnan(r.final_orientations[~occ]).all()
    assert np.isfinite(r.final_scales[occ]).all() and (r.final_scales[occ] > 0).all()
    np.testing.assert_allclose(np.linalg.norm(r.final_orientations[occ], axis=-1), 1.0, rtol=1e-12)
    # the grids are views of one site-order (x fastest) layout: same voxel, same cell of each grid
    assert np.isnan(r.final_positions[~occ]).all() and np.isfinite(r.final_positions[occ]).all()


def test_fields_of_a_normal_run():
    m, o = body(4, 2, 2, seed=2)
    m[3, 1, 1] = 0  # the free end is then the last non-empty site in flat order
    r = simulate(m, o, SHORT)
    assert r.free_end_ijk == (2, 1, 1)
    assert r.final_positions.shape == (4, 2, 2, 3)
    assert np.isnan(r.final_positions[3, 1, 1]).all()
    assert not r.diverged
    assert r.displacement_z == r.trace[-1, 3] - r.trace[0, 3]
    assert r.displacement_yz == pytest.approx(np.hypot(r.trace[-1, 2] - r.trace[0, 2], r.trace[-1, 3] - r.trace[0, 3]))
    # trace rows: first after step 1 (t = dt), then every >= 0.01 s
    assert r.trace[0, 0] == r.dt
    assert np.all(np.diff(r.trace[:, 0]) >= 0.01 - 1e-15)


def test_divergence_is_reported_not_raised():
    m = np.ones((3, 1, 1), dtype=np.uint8)
    o = np.zeros((3, 1, 1))
    # ten million g tears the bonds in the first steps
    r = simulate(m, o, PhysicsParams.paper().replace(gravity_enabled=True, gravity_acc=-1e8, stop_time=10.0, self_collisions=False,
                                                         fixed_regions=(Region((0, 0, 0), (0.01, 1, 1), 63),),
                                                         materials=(PhysicsParams.paper().material(1),),
                                                         temp_enabled=False))
    assert r.diverged
    assert np.isnan(r.displacement_z) and np.isnan(r.displacement_yz)
    assert r.num_steps < 10.0 / r.dt


# ---------------------------------------------------------------------------- property-based
@st.composite
def random_case(draw):
    nx, ny, nz = draw(st.integers(1, 4)), draw(st.integers(1, 3)), draw(st.integers(1, 3))
    flat = draw(st.lists(st.sampled_from([0, 1, 2, 3, 4]), min_size=nx * ny * nz, max_size=nx * ny * nz))
    if not any(flat):
        flat[draw(st.integers(0, len(flat) - 1))] = draw(st.sampled_from([1, 2, 3, 4]))
    materials = np.array(flat, dtype=np.uint8).reshape(nx, ny, nz)
    offsets = np.array(draw(st.lists(st.floats(-10, 10), min_size=len(flat), max_size=len(flat)))).reshape(nx, ny, nz)
    params = PhysicsParams.paper().replace(
        dt_frac=draw(st.floats(0.05, 1.0)),
        stop_time=draw(st.floats(0.001, 0.03)),
        self_collisions=draw(st.booleans()),
        col_system=draw(st.sampled_from([0, 1, 2, 3])),
        collision_horizon=draw(st.floats(1.0, 4.0)),
        temp_amplitude=draw(st.floats(0.0, 200.0)),
        gravity_enabled=draw(st.booleans()),
        gravity_acc=draw(st.floats(-50.0, 0.0)),
        floor_enabled=draw(st.booleans()),
        fixed_regions=draw(st.sampled_from([(), PhysicsParams.paper().fixed_regions])),
        bond_damping_z=draw(st.floats(0.0, 2.0)),
    )
    return materials, offsets, params


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_case())
def test_random_small_bodies_never_crash(case):
    materials, offsets, params = case
    r = simulate(materials, offsets, params, record_every=3)
    assert r.num_steps >= 0
    assert r.final_positions.shape == materials.shape + (3,)
    occupied = materials > 0
    assert np.isnan(r.final_positions[~occupied]).all()
    if not r.diverged:
        assert r.num_steps >= 1
        assert r.final_time > params.stop_time
    else:
        assert np.isnan(r.displacement_z)
    assert r.positions_history.shape[0] == 1 + r.num_steps // 3


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_case(), st.integers(0, 2**31 - 1))
def test_random_bodies_rewound_equal_fresh(case, seed):
    # any body, parameters and a second offset set: the run after a run of the same materials
    # (rewound) equals the run after a run of other materials (full set-up)
    materials, offsets, params = case
    other_offsets = np.random.default_rng(seed).uniform(-10, 10, materials.shape)
    simulate(np.ones((2, 1, 1), np.uint8), np.zeros((2, 1, 1)), params)
    fresh = simulate(materials, offsets, params, record_every=3)
    simulate(materials, other_offsets, params)
    rewound = simulate(materials, offsets, params, record_every=3)
    _assert_same_run(fresh, rewound)
    np.testing.assert_array_equal(fresh.positions_history, rewound.positions_history)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_case(), st.integers(2, 8), st.booleans())
def test_random_bodies_equal_at_every_simd_width(case, stretch, fluid):
    # the lane model gives the same bits with one lane (VOXSIM_SIMD=1) and with the machine's vectors,
    # for any body and parameters (stretched along x so that whole vectors of bonds and voxels occur)
    materials, offsets, params = case
    materials, offsets = np.tile(materials, (stretch, 1, 1)), np.tile(offsets, (stretch, 1, 1))
    if fluid:
        params = params.replace(fluid_viscosity=0.05, fluid_density=5e5, fluid_drag_coefficient=1.05)
    runs = {}
    with pytest.MonkeyPatch.context() as mp:
        for width in WIDTHS:
            mp.setenv("VOXSIM_SIMD", width)
            runs[width] = simulate(materials, offsets, params)
    scalar = runs["1"]
    for width in WIDTHS[1:]:
        vector = runs[width]
        assert scalar.diverged == vector.diverged and scalar.num_steps == vector.num_steps
        for name in ("final_positions", "final_orientations", "final_scales", "trace", "free_end_per_step"):
            np.testing.assert_array_equal(getattr(scalar, name), getattr(vector, name))


def test_each_width_asked_for_is_the_width_run(monkeypatch):
    # the width tests mean something only if VOXSIM_SIMD selects what it names: 8e (the 8-lane code
    # built for AVX2) runs on every machine with AVX2, 4 on every machine with AVX2, 8 only with AVX-512
    from softcoevo import _voxsim

    monkeypatch.delenv("VOXSIM_SIMD", raising=False)
    widest = _voxsim.simd_width()
    expected = {"1": 1, "4": min(widest, 4), "8": widest, "8e": 8 if widest >= 4 else 1}
    for width, runs in expected.items():
        monkeypatch.setenv("VOXSIM_SIMD", width)
        assert _voxsim.simd_width() == runs, width


@pytest.mark.parametrize("width", WIDTHS[1:])
@pytest.mark.parametrize("floor", [False, True])
def test_simd_kernels_equal_the_scalar_path_bit_for_bit(monkeypatch, width, floor):
    """VOXSIM_SIMD selects the bond path (1 scalar, 4 AVX2, 8 AVX-512, 8e the 8-lane code on AVX2; unsupported
    widths fall back)."""
    rng = np.random.default_rng(7)
    m = rng.choice(np.array([0, 1, 2, 3, 4], dtype=np.uint8), p=[0.1, 0.3, 0.1, 0.3, 0.2], size=(8, 4, 4))
    m[-1, -1, -1] = 1
    o = rng.uniform(-6, 6, size=m.shape)
    params = PhysicsParams.paper().replace(stop_time=0.15, fixed_regions=(), gravity_enabled=True,
                                           gravity_acc=-9.81, floor_enabled=floor)
    monkeypatch.setenv("VOXSIM_SIMD", "1")
    scalar = simulate(m, o, params)
    monkeypatch.setenv("VOXSIM_SIMD", width)
    vector = simulate(m, o, params)
    np.testing.assert_array_equal(scalar.final_positions, vector.final_positions)
    np.testing.assert_array_equal(scalar.final_orientations, vector.final_orientations)
    np.testing.assert_array_equal(scalar.trace, vector.trace)


@pytest.mark.parametrize("width", WIDTHS[1:])
def test_simd_kernels_with_fixed_voxels_and_holes(monkeypatch, width):
    """Fixed voxels and holes split the kernels' chunks (gathered and contiguous lanes, scalar lanes)."""
    rng = np.random.default_rng(11)
    m = rng.choice(np.array([0, 1, 3, 4], dtype=np.uint8), p=[0.25, 0.25, 0.25, 0.25], size=(12, 5, 4))
    m[:, :, 0] = 3  # a full bottom layer: long runs of consecutive voxels
    m[-1, -1, -1] = 1
    o = rng.uniform(-1, 1, size=m.shape)
    params = PhysicsParams.paper().replace(stop_time=0.1)  # the paper's fixed region at x = 0
    monkeypatch.setenv("VOXSIM_SIMD", "1")
    scalar = simulate(m, o, params)
    monkeypatch.setenv("VOXSIM_SIMD", width)
    vector = simulate(m, o, params)
    for name in ("final_positions", "final_orientations", "final_scales", "trace", "free_end_per_step",
                 "collision_pairs_final"):
        np.testing.assert_array_equal(getattr(scalar, name), getattr(vector, name))


@pytest.mark.parametrize("width", WIDTHS[1:])
@pytest.mark.parametrize("environment", ["fluid", "fluid_gravity", "mixed_stiffness"])
def test_vector_lanes_cover_every_branch_of_the_lane_model(monkeypatch, width, environment):
    """The vector kernels take every bond and the fluid's drag through the lane model, like the scalar path.

    Mixed bonds (moduli 5e6 and 5e8: the stresses are balanced, F2 != -F1), large turns (strong
    actuation: both bond modes, mode changes, align() away from the axis) and a fluid around the body
    all run in the vector lanes; every width must give the scalar path's bits.
    """
    rng = np.random.default_rng(23)
    m = rng.choice(np.array([0, 1, 2, 3, 4], dtype=np.uint8), p=[0.15, 0.2, 0.25, 0.2, 0.2], size=(10, 5, 5))
    m[-1, -1, -1] = 3
    o = rng.uniform(-1, 1, size=m.shape)
    changes = {"stop_time": 0.12, "temp_amplitude": 40.0}
    if environment.startswith("fluid"):
        changes |= {"fluid_viscosity": 0.1, "fluid_density": 9e5, "fluid_drag_coefficient": 1.05}
    if environment == "fluid_gravity":
        changes |= {"gravity_enabled": True, "gravity_acc": -0.5}
    params = PhysicsParams.paper().replace(**changes)
    monkeypatch.setenv("VOXSIM_SIMD", "1")
    scalar = simulate(m, o, params)
    monkeypatch.setenv("VOXSIM_SIMD", width)
    vector = simulate(m, o, params)
    assert scalar.diverged == vector.diverged
    for name in ("final_positions", "final_orientations", "final_scales", "trace", "free_end_per_step"):
        np.testing.assert_array_equal(getattr(scalar, name), getattr(vector, name))
