"""The bending task against physics: designed bars under held actuation, read at rest (docs/bend.md).

Expectations come from outside the engine: Euler-Bernoulli with an eigenstrain (softcoevo.beam, and a
hand-computed curvature for the study's bar), the mirror symmetry of a bar, the swelling of a
one-phase body, and the reading's independence of the read time once the body is at rest.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from softcoevo.beam import beam_prediction, designed_bar, section_strains
from softcoevo.canvas import ACTIVE_MINUS, ACTIVE_PLUS
from softcoevo.evaluation import Evaluator
from softcoevo.physics import PhysicsParams, simulate
from softcoevo.physics.presets import HELD_PERIOD_S, SLOW_DAMPING_LIMIT, physics_params_from_config, reading_from_config
from softcoevo.physics.readings import Reading, end_rise, read_all, tip_angle

BEND_PHYSICS = {"preset": "paper", "contact_model": "voxelyze2", "actuation": "held", "reading": "end_rise",
                "stop_time_s": 12.0, "slow_damping_z": 0.015, "rest_speed_m_s": 1e-4, "rest_window_s": 1.0}
L = 0.05


def held(stop_time: float = 12.0, **changes) -> PhysicsParams:
    return physics_params_from_config({**BEND_PHYSICS, "stop_time_s": stop_time}).replace(**changes)


def strains(m: np.ndarray, o: np.ndarray, params: PhysicsParams) -> np.ndarray:
    cte = {mat.id: mat.cte for mat in params.materials}
    return section_strains(m, o, cte=cte, amplitude=params.temp_amplitude)


@pytest.fixture(scope="module")
def designed_results():
    p = held()
    return {d: simulate(*designed_bar(d), p) for d in ("bottom half active", "top half active", "bilayer",
                                                       "filled one phase")}


def test_the_study_bar_curvature_is_the_hand_computed_one():
    # bottom half active: rows z = 1..3 of the 8 x 8 section, 6 active voxels each, strain 0.01 * 14.47
    eps = 0.01 * 14.4714242553
    numerator = eps * 6 * ((1 - 3.5) + (2 - 3.5) + (3 - 3.5))
    denominator = 8 * sum((z - 3.5) ** 2 for z in range(8)) + 64 / 12
    m, o = designed_bar("bottom half active")
    pred = beam_prediction(strains(m, o, held()), active_length=18, lattice_dim=L)
    assert pred.curvature == pytest.approx(-numerator / denominator / L, rel=1e-12)
    assert math.degrees(pred.tip_angle) == pytest.approx(11.81, abs=0.01)


@pytest.mark.parametrize("design, rise_tol, angle_tol", [("bottom half active", 0.07, 0.09), ("bilayer", 0.02, 0.05)])
def test_designed_bars_bend_as_beam_theory_predicts(designed_results, design, rise_tol, angle_tol):
    # the tolerance: the formula leaves out shear, Poisson and the ends (measured 5.3 % / 7.6 % and 0.7 % /
    # 3.4 % for these bars; docs/bend.md), and the thinner-section test below shows that they shrink
    m, o = designed_bar(design)
    r = designed_results[design]
    pred = beam_prediction(strains(m, o, held()), active_length=18, lattice_dim=L)
    assert end_rise(r, L) == pytest.approx(pred.end_rise, rel=rise_tol)
    assert tip_angle(r, L) == pytest.approx(pred.tip_angle, rel=angle_tol)
    assert end_rise(r, L) > 0.05 and Reading("end_rise", rest_speed=1e-4, rest_window=1.0).at_rest(r)


def test_beam_theory_fits_better_as_the_section_thins():
    """Shear and end effects scale with section height over length: the error falls from 8 x 8 to 4 x 4."""
    errors = []
    for side in (8, 6, 4):
        m, o = designed_bar("bottom half active", (20, side, side))
        r = simulate(m, o, held(30.0))  # a thinner bar is softer: it settles later
        assert Reading("end_rise", rest_speed=1e-4, rest_window=1.0).at_rest(r)
        pred = beam_prediction(strains(m, o, held()), active_length=18, lattice_dim=L)
        errors.append(abs(end_rise(r, L) / pred.end_rise - 1.0))
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 0.03


def test_a_bar_mirrored_in_z_bends_the_other_way(designed_results):
    up, down = designed_results["bottom half active"], designed_results["top half active"]
    assert end_rise(down, L) == pytest.approx(-end_rise(up, L), rel=2e-3)
    assert tip_angle(down, L) == pytest.approx(-tip_angle(up, L), rel=2e-3)


def test_a_filled_one_phase_body_swells_without_bending(designed_results):
    r = designed_results["filled one phase"]
    assert abs(end_rise(r, L)) < 1e-3  # under 1 mm where the bilayer bends 191 mm
    assert abs(math.degrees(tip_angle(r, L))) < 0.1
    # while the paper's corner, on the swollen end's top, rises several millimetres
    assert r.displacement_z > 5e-3


def test_the_reading_does_not_change_with_the_read_time_once_at_rest():
    m, o = designed_bar("bilayer")
    a, b = simulate(m, o, held(12.0)), simulate(m, o, held(18.0))
    rule = Reading("end_rise", rest_speed=1e-4, rest_window=1.0)
    assert rule.at_rest(a) and rule.at_rest(b)
    assert end_rise(a, L) == pytest.approx(end_rise(b, L), rel=1e-3)
    assert tip_angle(a, L) == pytest.approx(tip_angle(b, L), rel=1e-3)


def test_a_body_read_while_moving_is_not_at_rest_and_fails_its_evaluation():
    m, o = designed_bar("bilayer")
    r = simulate(m, o, held(2.0))
    rule = Reading("end_rise", rest_speed=1e-4, rest_window=1.0)
    assert not rule.at_rest(r) and "not at rest" in rule.describe_unrest(r)
    ev = Evaluator(None, None, params=held(2.0), reading=rule, decode_morphology=lambda g, c, mode: m,
                   decode_controller=lambda g, c, mats, mode: o)

    class G:
        key = 1

    res = ev.evaluate([(G(), G())])
    assert res.outcomes[0].diverged and res.fitness[0] == 0.0 and res.stats.n_unsettled == 1


def test_stop_at_rest_keeps_the_settled_reading_and_saves_steps():
    m, o = designed_bar("bottom half active")
    full = simulate(m, o, held(12.0))
    short = simulate(m, o, held(12.0, rest_speed=1e-4, rest_window=1.0))
    assert short.stopped_at_rest and short.num_steps < full.num_steps
    assert end_rise(short, L) == pytest.approx(end_rise(full, L), rel=1e-3)


def test_the_ramp_reaches_the_same_rest():
    m, o = designed_bar("bottom half active")
    step, ramp = simulate(m, o, held(16.0)), simulate(m, o, held(16.0, actuation_ramp_time=2.0))
    assert end_rise(ramp, L) == pytest.approx(end_rise(step, L), rel=2e-3)


def test_held_offsets_give_the_sign_of_their_sine_and_minus_material_reverses_it():
    m, o = designed_bar("bottom half active")
    contract = simulate(m, np.where(o > 0, 0.75, 0.0), held())  # the lower half contracts: the bar bends down
    m_minus = np.where(m == ACTIVE_PLUS, ACTIVE_MINUS, m).astype(np.uint8)
    minus = simulate(m_minus, o, held())  # a negative CTE at offset 0.25 contracts too
    assert end_rise(contract, L) < -0.05 and end_rise(minus, L) == pytest.approx(end_rise(contract, L), rel=1e-9)


def test_the_paper_task_is_unchanged_by_the_new_parameters():
    """The extensions at their defaults (off) leave the paper's result bit for bit (the reference tests pin
    the values); read_all's corner reading is the paper's displacement."""
    m, o = designed_bar("bottom half active")
    a = simulate(m, o, PhysicsParams.paper())
    b = simulate(m, o, PhysicsParams.paper().replace(actuation_ramp_time=0.0, rest_speed=0.0, rest_window=0.0))
    assert a.displacement_z == b.displacement_z and np.array_equal(a.trace, b.trace)
    assert read_all(a, L)["corner_rise"] == a.displacement_z
    assert not a.stopped_at_rest and len(a.max_speed_per_step) == a.num_steps


def test_the_damping_limit_is_where_the_models_spin_factor_changes_sign():
    """MODEL.md 6.5: each step multiplies a voxel's angular momentum by 1 - 10 zeta I^-1 c_rot dt."""
    p = held()
    r = simulate(*designed_bar("filled one phase"), p)
    m = 1e6 * L ** 3
    inertia = m * L ** 2 / 6
    c_rot = 2 * math.sqrt(inertia * 5e6 * L ** 3)
    zeta_zero = 1.0 / (10 * c_rot * r.dt / inertia)
    assert SLOW_DAMPING_LIMIT == pytest.approx(zeta_zero, abs=0.005)
    assert SLOW_DAMPING_LIMIT < zeta_zero


def test_held_actuation_is_a_period_far_longer_than_the_run():
    p = held()
    assert p.temp_period == HELD_PERIOD_S and 2 * math.pi * p.stop_time / p.temp_period < 1e-7
    rule = reading_from_config(BEND_PHYSICS)
    assert rule.name == "end_rise" and rule.rest_speed == 1e-4 and rule.rest_window == 1.0


def test_reading_rules_refuse_bad_values():
    with pytest.raises(ValueError, match="unknown reading"):
        Reading("midline")
    with pytest.raises(ValueError, match="rest_speed"):
        Reading("end_rise", rest_speed=-1.0)


def test_the_robustness_test_reads_the_task_under_random_strain_maps():
    from softcoevo.bodies import LoadedSam
    from softcoevo.robustness import Arm, simulate_arms

    m, _ = designed_bar("bottom half active")
    sets = np.stack([np.full(m.shape, 0.25), np.full(m.shape, 0.75)])  # expand, contract: up, then down
    arm = Arm(LoadedSam(m, None, "bar", "designed"), "user")
    table = simulate_arms([arm], sets, params=held(), reading=reading_from_config(BEND_PHYSICS))
    assert list(table.columns) == ["sam", "set_index", "displacement_z", "displacement_yz", "diverged",
                                   "end_rise", "tip_angle", "at_rest"]
    up, down = table["end_rise"].to_numpy()
    assert up > 0.09 and down < -0.05 and table["at_rest"].all()
    paper = simulate_arms([arm], sets, params=held(), reading=Reading())
    assert list(paper.columns) == ["sam", "set_index", "displacement_z", "displacement_yz", "diverged"]


def test_the_commands_summaries_give_the_study_reading(tmp_path, capsys):
    """`softcoevo view` and `robustness` print the bending task's reading (end_rise) and rest in their one-line
    summaries, not the paper's corner: the designed bar's rest rise is task_beam.tsv's 95.95 mm (view), and
    under two random strain maps every run is at rest (robustness)."""
    from pathlib import Path

    import yaml

    from softcoevo import cli, studyconfig
    from softcoevo.physics.vxa import write_vxa

    repo = Path(__file__).resolve().parents[1]
    cfg = yaml.safe_load((repo / "config" / "bend.yaml").read_text(encoding="utf-8"))
    cfg["robustness"]["n_controllers"] = 2
    config = tmp_path / "bend.yaml"
    config.write_text(yaml.safe_dump(cfg), encoding="utf-8")
    m, o = designed_bar("bottom half active")
    vxa = tmp_path / "bar.vxa"
    write_vxa(vxa, m, o, studyconfig.load(config).physics.params())

    assert cli.main(["view", str(vxa), "--config", str(config), "--out", str(tmp_path / "bar.html")]) == 0
    line = next(x for x in capsys.readouterr().out.splitlines() if "frames every" in x)
    assert "end_rise 95.9" in line and line.endswith("; at rest") and "free-end rise" not in line

    assert cli.main(["robustness", "--config", str(config), "--sam", f"bar={vxa}", "--out", str(tmp_path / "rob"),
                     "--threads", "1"]) == 0
    line = next(x for x in capsys.readouterr().out.splitlines() if x.startswith("softcoevo robustness: bar "))
    assert "mean end_rise " in line and "0 not at rest, 0 diverged" in line and "displacement_yz" not in line
