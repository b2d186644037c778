"""The strain map of designed bars: known sides, shares and curvature (softcoevo.strainmap)."""

from __future__ import annotations

import numpy as np
import pytest

from softcoevo.beam import beam_prediction, designed_bar, section_strains
from softcoevo.physics import PhysicsParams
from softcoevo.strainmap import held_strains, summarise_strains

P = PhysicsParams.paper()
EPS = 0.01 * 14.4714242553


def test_the_bottom_half_bar_asks_for_an_upward_bend():
    s = summarise_strains(*designed_bar("bottom half active"), P)
    # below the mid-plane: rows 0..3 of 8 x 8 = 256 voxels, 3 rows x 6 x 18 active = 324 of 20 x 8 x 4 = 640
    assert s.lower_strain == pytest.approx(EPS * 324 / 640, rel=1e-12)
    assert s.upper_strain == 0.0 and not s.opposite_sides and s.active_lower_share == 1.0
    assert s.strain_curvature > 0


def test_the_bilayer_asks_for_opposite_strains_and_the_beam_curvature():
    m, o = designed_bar("bilayer")
    s = summarise_strains(m, o, P)
    assert s.opposite_sides and s.lower_strain == pytest.approx(-s.upper_strain, rel=1e-12)
    assert s.active_lower_share == 0.5
    # the end slabs are passive: their 2 of 20 slabs add to the denominator only
    cte = {mat.id: mat.cte for mat in P.materials}
    beam = beam_prediction(section_strains(m, o, cte=cte, amplitude=P.temp_amplitude), active_length=18, lattice_dim=1.0)
    assert s.strain_curvature == pytest.approx(beam.curvature * 18 / 20, rel=1e-12)


def test_a_filled_one_phase_body_asks_for_no_bend():
    s = summarise_strains(*designed_bar("filled one phase"), P)
    assert s.strain_curvature == pytest.approx(0.0, abs=1e-15) and not s.opposite_sides
    assert s.lower_strain == pytest.approx(s.upper_strain, rel=1e-12) and s.lower_strain > 0


def test_held_strains_follow_the_sine_and_the_material_sign():
    m = np.array([[[3, 4, 1, 0]]], np.uint8)
    o = np.array([[[0.25, 0.25, 0.25, 0.25]]])
    assert held_strains(m, o, P).ravel().tolist() == pytest.approx([EPS, -EPS, 0.0, 0.0])


def test_the_linear_end_rise_is_the_beam_formula_to_first_order_and_odd_in_the_strains():
    """strainmap.linear_end_rises: for a bar of one section along its length, the curvature of beam.beam_prediction
    times the levers of the 18 bending slabs (sum 1..18 = 171 voxel lengths) and nothing else; a map of the
    opposite strains (offsets negated) gives exactly the opposite rise; a body that cannot bend gives 0."""
    from softcoevo.beam import beam_prediction, designed_bar, section_strains
    from softcoevo.strainmap import linear_end_rises
    from softcoevo.taskevidence import task_params

    p = task_params()
    cte = {mat.id: mat.cte for mat in p.materials}
    for design in ("bottom half active", "bilayer"):
        m, o = designed_bar(design)
        kappa = beam_prediction(section_strains(m, o, cte=cte, amplitude=p.temp_amplitude), active_length=18,
                                lattice_dim=p.lattice_dim).curvature  # 1/m
        up, down = linear_end_rises(m, np.stack([o, -o]), p)
        assert up == pytest.approx(kappa * 171 * p.lattice_dim**2, rel=1e-12)
        assert down == -up
    m, o = designed_bar("filled one phase")
    assert linear_end_rises(m, o[None], p)[0] == pytest.approx(0.0, abs=1e-15)
    with pytest.raises(ValueError, match="do not fit"):
        linear_end_rises(m, o, p)


def test_random_strain_maps_bend_a_filled_body_as_the_first_order_says():
    """Three random held strain maps (the robustness test's offsets) on the filled interior: the engine's end
    rise follows the linear prediction within 15 % and 1 mm (reproduction/evidence/task_random_maps_bend.tsv:
    over 1000 maps, correlation 0.999, slope 0.99)."""
    from softcoevo.beam import designed_bar
    from softcoevo.physics import simulate
    from softcoevo.physics.readings import end_rise
    from softcoevo.robustness import draw_offset_sets
    from softcoevo.strainmap import linear_end_rises
    from softcoevo.taskevidence import task_params

    p = task_params()
    m, _ = designed_bar("filled one phase")
    sets = draw_offset_sets(3, seed=11)
    for o, linear in zip(sets, linear_end_rises(m, sets, p)):
        engine = end_rise(simulate(m, o, p), p.lattice_dim)
        assert engine == pytest.approx(linear, rel=0.15, abs=1e-3)
