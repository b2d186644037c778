"""The later Voxelyze engines' contact law (docs/contact.md), validated against physics, not against itself.

Each expectation is independent of the implementation: a body at rest stays at rest; a voxel dropped on
another comes to rest where its weight balances the contact spring (m g = k o with k = 2 E L); the
energy bound of an undamped drop bounds how deep it can sink; a dashpot only removes energy; a body
without gaps, whose voxels never come within contact distance, does not notice which law is in force.
The original law is run beside it where the difference is the point (its diagonal pairs repel at rest).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from softcoevo.bodies import load_best_json
from softcoevo.canvas import ACTIVE_PLUS, PASSIVE_SOFT
from softcoevo.physics import PhysicsParams, read_vxa, simulate, write_vxa
from softcoevo.physics.params import Region
from softcoevo.physics.refcase import load_refcase

REPO = Path(__file__).parents[1]
REF_DIR = REPO.parent / "shared" / "voxelyze_ref"
PAPER = REPO / "reproduction" / "paper"
LATER = "voxelyze2"
L = 0.05  # the authors' lattice, m
E = 5e6  # soft material, Pa
MASS = 1e6 * L**3  # the authors' density times a voxel's volume, kg
REST_BOUND_M = 1e-8  # a solid body at rest moves ~4e-9 m (float rounding) under either law


def _unactuated(params: PhysicsParams) -> PhysicsParams:
    return params.replace(temp_enabled=False)


def _rest_motion(materials: np.ndarray, offsets: np.ndarray, params: PhysicsParams) -> float:
    """Largest displacement of any voxel over a simulation without actuation (m)."""
    r = simulate(materials, offsets, _unactuated(params), record_every=1)
    h = r.positions_history
    return float(np.nanmax(np.linalg.norm(h - h[:1], axis=-1)))


def _published_best_paths() -> list[Path]:
    return sorted(p.with_suffix("") for p in PAPER.glob("**/best.json.gz"))


# ---------------------------------------------------------------- a body at rest stays at rest


def test_every_published_best_sam_stays_at_rest_unactuated_under_the_later_law():
    paths = _published_best_paths()
    if not paths:
        pytest.skip(f"no published best SAMs under {PAPER}")
    params = PhysicsParams.paper().replace(contact_model=LATER)
    moved_original = 0
    worst = 0.0
    for path in paths:
        sam = load_best_json(path)
        worst = max(worst, _rest_motion(sam.materials, sam.offsets, params))
        moved_original += _rest_motion(sam.materials, sam.offsets, PhysicsParams.paper()) > 1e-6
    assert worst <= REST_BOUND_M, f"a published best SAM moved {worst:.3g} m at rest under the later law"
    # the same check can fail: under the original law the gap bodies lift themselves
    assert moved_original >= len(paths) // 2, moved_original


@pytest.mark.skipif(not REF_DIR.is_dir(), reason=f"reference cases not found in {REF_DIR}")
@pytest.mark.parametrize("design", ["authors_neat_fittest", "authors_hyperneat_fittest", "authors_ga_fittest"])
def test_the_authors_fittest_designs_stay_at_rest_under_the_later_law(design):
    case = load_refcase(REF_DIR / f"{design}.json")
    later = case.params.replace(contact_model=LATER)
    assert _rest_motion(case.materials, case.phase_offsets, later) <= REST_BOUND_M
    assert _rest_motion(case.materials, case.phase_offsets, case.params) > 1e-4  # original: it rises


def test_a_checkerboard_of_empty_sites_stays_at_rest():
    """Every voxel diagonal to another across an empty site: the worst case of the original law."""
    rng = np.random.default_rng(3)
    idx = np.indices((6, 4, 4)).sum(axis=0)
    m = np.where(idx % 2 == 0, PASSIVE_SOFT, 0).astype(np.uint8)
    m[0] = PASSIVE_SOFT  # the clamped layer holds the lattice together
    m[:, 0, 0] = PASSIVE_SOFT  # a spine along x: the checkerboard hangs on it
    o = rng.uniform(-1, 1, m.shape)
    params = PhysicsParams.paper().replace(contact_model=LATER)
    assert _rest_motion(m, o, params) <= REST_BOUND_M


# ---------------------------------------------------------------- genuine contact


def _drop_case(gap_sites: int = 1) -> tuple[np.ndarray, PhysicsParams]:
    """A fixed voxel at the bottom and a free voxel `gap_sites` empty sites above it, under gravity."""
    m = np.zeros((1, 1, gap_sites + 2), np.uint8)
    m[0, 0, 0] = m[0, 0, -1] = PASSIVE_SOFT
    bottom = Region((0.0, 0.0, 0.0), (1.0, 1.0, 0.5 / (gap_sites + 2)), 63)
    params = PhysicsParams.paper().replace(
        temp_enabled=False, gravity_enabled=True, gravity_acc=-9.81, stop_time=1.0, contact_model=LATER,
        fixed_regions=(bottom,))
    return m, params


def _gap(params: PhysicsParams, m: np.ndarray) -> np.ndarray:
    """Centre distance (m) of the dropped voxel above the fixed one, at every step."""
    h = simulate(m, np.zeros(m.shape), params, record_every=1).positions_history
    return h[:, 0, 0, -1, 2] - h[:, 0, 0, 0, 2]


def test_a_dropped_voxel_rests_where_its_weight_balances_the_contact_spring():
    m, params = _drop_case()
    k = 2.0 / (1.0 / (2 * E * L) + 1.0 / (2 * E * L))  # harmonic mean of the two voxels' 2 E L
    predicted = 2 * (0.625 * L) - MASS * 9.81 / k
    gap = _gap(params, m)
    assert gap[-1] == pytest.approx(predicted, abs=1e-9)
    assert np.abs(gap[-20:] - predicted).max() < 1e-9  # at rest there, not passing through it


def test_a_dropped_voxel_never_sinks_deeper_than_an_undamped_drop_allows():
    m, params = _drop_case()
    k = 2 * E * L
    w = MASS * 9.81
    fall = 2 * L - 1.25 * L  # from the lattice spacing down to first touch
    deepest = (w + math.sqrt(w * w + 2 * k * w * fall)) / k  # m g (fall + x) = k x^2 / 2
    for zeta in (0.0, 0.8):
        gap = _gap(params.replace(col_damping_z=zeta), m)
        assert gap.min() >= 1.25 * L - deepest - 1e-6, (zeta, gap.min())
        assert gap.min() > 0.5 * L  # its centre never reaches the face of the voxel below
    # and without contact it falls through
    assert _gap(params.replace(self_collisions=False), m).min() < 0


def _peaks(x: np.ndarray) -> np.ndarray:
    inner = (x[1:-1] > x[:-2]) & (x[1:-1] >= x[2:])
    return x[1:-1][inner]


def test_contact_damping_removes_energy_and_never_adds_it():
    m, params = _drop_case()
    start = 2 * L
    undamped = _peaks(_gap(params.replace(col_damping_z=0.0, slow_damping_z=0.0), m))
    damped = _peaks(_gap(params.replace(col_damping_z=0.8, slow_damping_z=0.0), m))
    assert len(undamped) >= 3 and len(damped) >= 1
    # without any damping a bounce returns to (nearly) its height: the integrator neither gains nor loses much
    assert undamped[0] == pytest.approx(start, rel=2e-2)
    assert np.all(undamped <= start * (1 + 1e-3))
    # with the dashpot every bounce is lower than the one before, and far lower than undamped
    assert damped[0] < start - 0.5 * (start - 1.25 * L)
    assert np.all(np.diff(damped) <= 1e-12)
    assert damped[0] < undamped[0]


def test_a_body_folding_onto_itself_does_not_interpenetrate():
    """A U of two arms joined at one end: gravity folds the free upper arm onto the clamped lower arm."""
    nx = 10
    m = np.zeros((nx, 1, 3), np.uint8)
    m[:, 0, 0] = m[0, 0, 1] = m[:, 0, 2] = PASSIVE_SOFT
    params = PhysicsParams.paper().replace(
        temp_enabled=False, gravity_enabled=True, gravity_acc=-9.81, stop_time=1.0, contact_model=LATER,
        fixed_regions=(Region((0.0, 0.0, 0.0), (1.0, 1.0, 1 / 6), 63),))

    def closest(p: PhysicsParams) -> float:
        h = simulate(m, np.zeros(m.shape), p, record_every=1).positions_history
        top, bottom = h[:, :, 0, 2, :], h[:, :, 0, 0, :]
        return float(np.linalg.norm(top[:, :, None] - bottom[:, None], axis=-1).min())

    assert closest(params) > L  # the arms' voxels never overlap
    assert closest(params.replace(self_collisions=False)) < 0.5 * L  # the check can fail: without contact


# ---------------------------------------------------------------- no contact, no difference


def _solid_sam(seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    m = np.where(rng.random((20, 8, 8)) < 0.5, ACTIVE_PLUS, PASSIVE_SOFT).astype(np.uint8)
    return m, rng.uniform(-1, 1, m.shape)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_body_without_empty_sites_gives_bit_identical_results_under_both_laws(seed):
    """No pair of a solid body comes within either contact distance (the fixed layer's pairs push only
    on fixed voxels), so the two laws must give the same bits."""
    m, o = _solid_sam(seed)
    params = PhysicsParams.paper()
    a = simulate(m, o, params)
    b = simulate(m, o, params.replace(contact_model=LATER))
    assert a.displacement_z != 0.0
    assert a.displacement_z == b.displacement_z and a.displacement_yz == b.displacement_yz
    np.testing.assert_array_equal(a.trace, b.trace)
    np.testing.assert_array_equal(a.final_positions, b.final_positions)


# ---------------------------------------------------------------- parameters and files


def test_the_contact_model_travels_through_vxa_files(tmp_path):
    m, o = _solid_sam(0)
    for model in ("original", LATER):
        p = PhysicsParams.paper().replace(contact_model=model)
        write_vxa(tmp_path / f"{model}.vxa", m, o, p)
        assert read_vxa(tmp_path / f"{model}.vxa").params == p
    # a file of the original law is written exactly as before the key existed
    assert "ContactModel" not in (tmp_path / "original.vxa").read_text()


def test_an_unknown_contact_model_is_refused_by_name():
    with pytest.raises(ValueError, match="contact_model"):
        PhysicsParams.paper().replace(contact_model="hertz")


def test_the_config_key_selects_the_law():
    from softcoevo.physics.presets import physics_params_from_config

    assert physics_params_from_config({}).contact_model == "original"
    assert physics_params_from_config({"contact_model": LATER}).contact_model == LATER
