"""Tests of softcoevo.evidence against expectations worked out independently of it."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import synthetic_results as syn
from softcoevo.bodies import LoadedSam
from softcoevo.evidence import CONTROLLER_SETS, Arm, _collision_share, bodies_table, controllers_table, threshold_units_table
from softcoevo.physics import PhysicsParams

SHARED = Path(__file__).resolve().parents[2] / "shared"


def test_a_solid_body_gets_nothing_from_self_collision():
    # On a solid box, two surface voxels closer than the contact distance (0.75 * (s1 + s2) = 0.075 m) are
    # lattice neighbours or diagonal ones; a diagonal pair shares a neighbour (2 hops), and pairs within
    # 3 hops are never in the contact list (MODEL.md 8): no contact force, the same motion either way.
    m = np.ones((20, 8, 8), dtype=np.uint8)
    m[1:-1, 1:-1, 1:-1] = 3
    offsets = np.random.default_rng(3).uniform(-1, 1, m.shape)
    share = _collision_share(LoadedSam(m, offsets, "solid", "test"), PhysicsParams.paper())
    assert share["fitness_m"] == share["no_collision_m"] and share["collision_share"] == 0.0


def test_the_authors_design_gets_most_of_its_lift_from_self_collision():
    # MODEL.md 8.3: voxels diagonal across an empty site, more than 3 hops apart, repel from the first step
    # with about 1 kN, and "this dominates the authors' evolved results"
    path = SHARED / "voxelyze_ref" / "authors_neat_fittest.json"
    if not path.is_file():
        pytest.skip(f"{path} absent")
    from softcoevo.physics.refcase import load_refcase

    case = load_refcase(path)
    share = _collision_share(LoadedSam(case.materials, case.phase_offsets, "neat", str(path)), case.params)
    assert share["fitness_m"] == pytest.approx(7.41e-3, abs=5e-5)  # the fitness the authors report
    assert share["collision_share"] > 0.5


def test_controllers_table_against_physics_and_direct_simulations(tmp_path):
    from softcoevo.physics import simulate
    from softcoevo.robustness import draw_offset_sets

    cfg = syn.make_study(tmp_path, seeds=(0, 1), strategies=("NF",), n_values=(1,), generations=2, afpo_seeds=())
    run = tmp_path / "coevolution" / "NF" / "n1"
    passive = np.ones((20, 8, 8), dtype=np.uint8)  # nothing actuates: every controller gives the same motion
    syn.write_best(run / "seed0" / "best.json", method="coevolution", fitness=0.0, seed=0, materials=passive)
    top = np.ones((20, 8, 8), dtype=np.uint8)
    top[1:-1, 1:-1, 4:-1] = 3  # a solid beam actuated along its upper half bends up or down with the phase
    syn.write_best(run / "seed1" / "best.json", method="coevolution", fitness=0.0, seed=1, materials=top)
    study = syn.study(cfg)
    t = controllers_table([Arm("syn", tmp_path, study)], params=study.physics.params()).set_index("seed")
    values = ["own_m", "random_mean_m", "random_min_m", "random_max_m", "phase_min_m", "phase_max_m", "phase_mean_m"]
    assert len(set(t.loc[0, values])) == 1
    assert t.loc[1, "phase_min_m"] < 0.0 < t.loc[1, "phase_max_m"]
    # the random controllers are the first sets of the robustness draw, each simulated on its own here
    params = study.physics.params()
    z = [simulate(top, o, params).displacement_z for o in draw_offset_sets(CONTROLLER_SETS, seed=study.robustness.seed)]
    assert (t.loc[1, "random_min_m"], t.loc[1, "random_max_m"]) == (min(z), max(z))
    assert t.loc[1, "random_mean_m"] == pytest.approx(np.mean(z), rel=1e-12)


def test_threshold_readings_reach_what_the_curves_reach(tmp_path):
    cfg = syn.make_study(tmp_path, seeds=(0, 1, 2), generations=4)  # NF finals 4-10 mm, the others 3 mm
    t = threshold_units_table(Arm("syn", tmp_path, syn.study(cfg))).set_index("reading")
    assert t.loc["0.1 voxel lengths (ours)", "strategies_reaching"] == "NF"  # 5 mm: only NF's 6-10 mm groups
    assert t.loc["0.1 voxel lengths (ours)", "nf_only_verdict"] == "supported"
    assert t.loc["0.1 cm", "strategies_reaching"] == "NF,NFW,NR,NW"  # 1 mm: every strategy
    assert t.loc["0.1 m", "strategies_reaching"] == "none"
    assert t.loc["0.1 of the best final mean", "threshold_m"] == pytest.approx(0.1 * 0.010, rel=1e-9)


def test_published_sam_counts_match_the_files_own_record():
    path = SHARED / "published_sams" / "catheters.json"
    if not path.is_file():
        pytest.skip(f"{path} absent")
    data = json.loads(path.read_text())
    rows = bodies_table([], published_sams=path).set_index("group")
    for name, entry in data["sams"].items():
        counts = entry["counts"]
        assert rows.loc[name, "fittest_n_empty"] == counts.get("0", 0)
        assert rows.loc[name, "fittest_n_active"] == counts.get("3", 0) + counts.get("4", 0)
        assert rows.loc[name, "fittest_n_passive"] == counts.get("1", 0) + counts.get("2", 0)


def test_gap_tests_find_the_one_strategy_that_differs() -> None:
    """Crafted gap-body indicators over 20 (n, seed) blocks: C ends with a gap body in every block, A and B in the
    same 4: only the pairs with C differ (exact McNemar: 16 discordant blocks, all one way: p = 2 * 2^-16)."""
    import pandas as pd

    from softcoevo.explanations import gap_tests

    rows = [{"arm": "x", "group": g, "n": n, "seed": k, "gap_body": g == "C" or k < 2}
            for g in ("A", "B", "C") for n in (1, 2) for k in range(10)]
    all_tests = gap_tests(pd.DataFrame(rows))
    t = all_tests[all_tests["test"] == "mcnemar_exact"].set_index(["a", "b"])
    assert t.loc[("A", "B"), "p_raw"] == 1.0
    assert t.loc[("A", "C"), "only_b"] == 16 and t.loc[("A", "C"), "p_raw"] == pytest.approx(2 * 2.0**-16)
    assert t.loc[("A", "C"), "p_holm"] == pytest.approx(3 * 2 * 2.0**-16)
    # with the seed as the unit the 16 blocks are 8 seeds: p = 2 * 2^-8, Holm over the three pairs
    seeds = all_tests[all_tests["test"] == "sign_flip_exact_seeds"].set_index(["a", "b"])
    assert seeds.loc[("A", "C"), "only_b"] == 8 and seeds.loc[("A", "C"), "p_raw"] == pytest.approx(2 * 2.0**-8)
    assert seeds.loc[("A", "B"), "p_raw"] == 1.0


def test_factorial_of_a_body_without_contacts_has_no_interaction() -> None:
    """A solid body (no empty site) has no voxel pair in contact: collisions change nothing, and without actuation
    it does not move, so the factorial's interaction is zero to rounding."""
    import numpy as np

    from softcoevo.bodies import LoadedSam
    from softcoevo.explanations import factorial_rows
    from softcoevo.physics import PhysicsParams

    m = np.full((20, 8, 8), 3, dtype=np.uint8)
    m[:, 0, :] = m[:, -1, :] = m[:, :, 0] = m[:, :, -1] = 1
    f = factorial_rows(LoadedSam(m, np.full(m.shape, 0.2), "solid", "test"), PhysicsParams.paper())
    assert abs(f["z_coll_noact"]) < 1e-6 and abs(f["z_nocoll_noact"]) < 1e-6
    assert f["z_coll_act"] == pytest.approx(f["z_nocoll_act"], abs=1e-6)
    assert abs(f["interaction"]) < 1e-6


def test_contact_table_finds_the_gap_body_lift_only_under_the_original_law(tmp_path):
    """A checkerboard of empty sites rises at rest under the original law (its diagonal pairs repel) and
    stays at rest under the later law; a solid body rests under both and scores the same in both."""
    from softcoevo.evidence import contact_table

    cfg = syn.make_study(tmp_path, seeds=(0, 1), strategies=("NF",), n_values=(1,), generations=2, afpo_seeds=())
    run = tmp_path / "coevolution" / "NF" / "n1"
    gap = np.ones((20, 8, 8), dtype=np.uint8)
    idx = np.indices(gap.shape).sum(axis=0)
    gap[1:-1, 1:-1, 1:-1] = np.where(idx[1:-1, 1:-1, 1:-1] % 2 == 0, 3, 0)  # inside the shell: active or empty
    solid = np.ones((20, 8, 8), dtype=np.uint8)
    solid[:, :, :3] = 3  # a bottom active layer three voxels thick
    syn.write_best(run / "seed0" / "best.json", method="coevolution", fitness=0.0, seed=0, materials=gap)
    syn.write_best(run / "seed1" / "best.json", method="coevolution", fitness=0.0, seed=1, materials=solid)
    t = contact_table([Arm("syn", tmp_path, syn.study(cfg))]).set_index("seed")
    assert t.loc[0, "contact_model"] == "original"
    assert t.loc[0, "unactuated_free_end_m"] > 1e-5  # lifted by the contact springs at rest
    assert t.loc[1, "unactuated_free_end_m"] < 1e-8
    assert t.loc[1, "fitness_own_m"] == t.loc[1, "fitness_other_law_m"]  # no contact in a solid body
    assert (t.loc[1, "band_lo"], t.loc[1, "band_hi"]) == (0, 2)


def test_strategy_sources_separates_the_recorded_score_from_the_body():
    # Four (n, seed) blocks; in every block NF's recorded score beats NR's, which beats NW's, while the bodies
    # are the same under the best common phase. Friedman for b = 4 perfectly ordered blocks of k = 3 groups
    # (rank sums 12, 8, 4): chi2 = 12 / (b k (k + 1)) * (144 + 64 + 16) - 3 b (k + 1) = 56 - 48 = 8, and with
    # 2 degrees of freedom p = exp(-8 / 2). AFPO's two runs both above NF's four: U = 8, exact two-sided
    # p = 2 / C(6, 2) = 2 / 15.
    import pandas as pd

    from softcoevo.explanations import strategy_sources

    rows, ctrl = [], []
    for block, (n, seed) in enumerate([(1, 0), (1, 1), (2, 0), (2, 1)]):
        for rank, group in enumerate(["NF", "NR", "NW"]):
            rows.append({"arm": "a", "group": group, "n": n, "seed": seed, "fitness_m": 0.005 - 0.001 * rank + 1e-5 * block})
            ctrl.append({"arm": "a", "group": group, "n": n, "seed": seed, "own_m": 0.005 - 0.0005 * rank,
                         "phase_max_m": 0.006 + 1e-5 * block})
    for seed in (0, 1):
        rows.append({"arm": "a", "group": "AFPO", "n": 0, "seed": seed, "fitness_m": 0.01 + seed * 1e-4})
        ctrl.append({"arm": "a", "group": "AFPO", "n": 0, "seed": seed, "own_m": 0.01 + seed * 1e-4, "phase_max_m": 0.007 + seed * 1e-4})
    t = strategy_sources(pd.DataFrame(rows), pd.DataFrame(ctrl))
    t = t[~t["test"].str.contains("seed means")].set_index(["measure", "group"])  # the (n, seed) blocks and the runs
    rec = t.loc["recorded"]
    assert rec.loc["NF", "statistic"] == pytest.approx(8.0) and rec.loc["NF", "p"] == pytest.approx(np.exp(-4.0))
    assert list(rec.loc[["NF", "NR", "NW"], "mean_rank"]) == [3.0, 2.0, 1.0]
    assert rec.loc["NF", "median_m"] == pytest.approx(0.005 + 1.5e-5)
    body = t.loc["body_common_phase"]
    assert body.loc["NF", "statistic"] == 0.0 and body.loc["NF", "p"] == 1.0  # every block ties
    assert body.loc["AFPO", "statistic"] == 8.0 and body.loc["AFPO", "p"] == pytest.approx(2 / 15)


def _beam(layers: slice) -> tuple[np.ndarray, np.ndarray]:
    """A solid shell with the interior active in ``layers`` of z, every active voxel at the phase 1/6 cycle."""
    m = np.ones((20, 8, 8), dtype=np.uint8)
    m[1:-1, 1:-1, layers] = 3
    return m, np.where(m == 3, 1 / 6, 0.0)


def test_free_end_tells_swelling_from_bending_by_the_mirror_symmetry_of_the_body():
    from softcoevo.explanations import free_end_rows

    params = PhysicsParams.paper()  # no gravity: a body and its mirror image in z move as mirror images
    rows = {name: free_end_rows(LoadedSam(*_beam(layers), name, "test"), params)
            for name, layers in {"filled": slice(1, 7), "bottom": slice(1, 4), "top": slice(4, 7)}.items()}
    for r in rows.values():  # the top corner is the fitness voxel: its rise is the fitness
        assert r["top_rise_m"] == pytest.approx(r["fitness_m"], abs=1e-12)
    filled = rows["filled"]  # symmetric in z: the end swells, neither its corners' mean nor its end slab moves
    assert filled["thickening_m"] > 4e-3 and abs(filled["corner_mean_rise_m"]) < 0.01 * filled["thickening_m"]
    assert abs(filled["end_rise_m"]) < 0.01 * filled["thickening_m"] and abs(filled["tip_angle_rad"]) < 1e-3
    bottom, top = rows["bottom"], rows["top"]  # mirror images: opposite readings, top and bottom corners swapped
    assert bottom["corner_mean_rise_m"] == pytest.approx(-top["corner_mean_rise_m"], rel=0.01)
    assert bottom["top_rise_m"] == pytest.approx(-top["bottom_rise_m"], rel=0.01)
    assert bottom["end_rise_m"] == pytest.approx(-top["end_rise_m"], rel=0.01)
    # the active bottom half expands below the neutral axis: the bar bends up (its end slab rises and turns up);
    # the active top half bends it down, and yet the two corners' mean rises: the top corner swells up more than
    # the bar carries it down, so that mean is no bending measure (issue 33)
    assert bottom["end_rise_m"] > 0 and bottom["tip_angle_rad"] > 0
    assert top["end_rise_m"] < 0 and top["tip_angle_rad"] < 0 and top["corner_mean_rise_m"] > 0


def test_reference_bodies_are_read_at_their_best_common_phase():
    from softcoevo.explanations import reference_free_end
    from softcoevo.physics import simulate

    params = PhysicsParams.paper()
    t = reference_free_end(params, phases=4).set_index("group")
    m, _ = _beam(slice(1, 7))
    z = [simulate(m, np.where(m == 3, k / 4, 0.0), params).displacement_z for k in range(4)]
    assert t.loc["filled", "seed"] == int(np.argmax(z)) and t.loc["filled", "fitness_m"] == max(z)
    assert t.loc["filled", "arm"] == "reference (original)"


def test_passive_prefix_keeps_what_the_passive_slabs_never_did():
    """A shell whose inside is active only in slabs x = 10..18: turning slabs 1..k passive changes nothing for
    k < 10 (the same body: kept share exactly 1), and for k = 18 leaves no active voxel (a passive body without
    gravity does not move: kept share 0 to float rounding)."""
    from softcoevo.explanations import PREFIX_SLABS, passive_prefix_rows

    m = np.ones((20, 8, 8), dtype=np.uint8)
    m[10:19, 1:-1, 1:-1] = 3
    sam = LoadedSam(m, np.where(m == 3, 0.2, 0.0), "prefix", "test")
    r = passive_prefix_rows(sam, PhysicsParams.paper())
    assert r["fitness_m"] > 1e-3
    assert [r[f"kept_k{k}"] for k in range(1, 10)] == [1.0] * 9
    assert abs(r[f"kept_k{PREFIX_SLABS}"]) < 1e-5  # nanometres of float rounding (docs/contact.md: a body at rest)
    assert 0.0 < r["kept_k14"] < 1.0
    with pytest.raises(ValueError, match="slabs must lie in"):
        passive_prefix_rows(sam, PhysicsParams.paper(), slabs=20)


def test_identical_bodies_are_counted_by_their_materials_not_their_offsets():
    from softcoevo.explanations import filled_shell, identical_bodies_table

    filled = filled_shell((20, 8, 8))
    other = filled.copy()
    other[5, 4, 4] = 1
    runs = [("a", "NW", 1, 0, LoadedSam(filled, np.zeros(filled.shape), "x", "t")),
            ("a", "NW", 2, 0, LoadedSam(filled.copy(), np.full(filled.shape, 0.3), "y", "t")),  # other offsets, same body
            ("a", "NW", 1, 1, LoadedSam(other, np.zeros(other.shape), "z", "t")),
            ("a", "NF", 1, 0, LoadedSam(other.copy(), np.zeros(other.shape), "w", "t"))]
    t = identical_bodies_table(runs).set_index("group")
    assert t.loc["NW", ["runs", "distinct_bodies", "filled_shell", "commonest_body_runs"]].tolist() == [3, 2, 2, 2]
    assert t.loc["NW", "commonest_body_first_run"] == "n1 seed0"
    assert t.loc["NF", ["runs", "distinct_bodies", "filled_shell"]].tolist() == [1, 1, 0]
    assert filled.sum() == 1 * (20 * 8 * 8 - 18 * 6 * 6) + 3 * 18 * 6 * 6  # the shell passive, every inner site active
    from softcoevo.explanations import REFERENCE_BODIES

    designed = np.ones((20, 8, 8), dtype=np.uint8)
    designed[1:-1, 1:-1, REFERENCE_BODIES["filled"]] = 3
    assert np.array_equal(filled, designed)  # the body counted is free_end.tsv's designed "filled" row


def test_gap_counts_with_the_seed_as_the_unit():
    """A ends with a gap body in every run, B in none of seeds 0..2 and in every run of seeds 3..9, two n values:
    McNemar over the 20 (n, seed) blocks sees 6 : 0 (two-sided p = 2 / 2^6), the seeds are three: p = 2 / 2^3."""
    import pandas as pd

    from softcoevo.explanations import gap_tests

    rows = [{"arm": "x", "group": g, "n": n, "seed": s, "gap_body": g == "A" or s >= 3} for g in "AB" for n in (1, 2)
            for s in range(10)]
    t = gap_tests(pd.DataFrame(rows)).set_index("test")
    assert t.loc["mcnemar_exact", "p_raw"] == pytest.approx(2 / 2**6)
    assert t.loc["sign_flip_exact_seeds", "p_raw"] == pytest.approx(2 / 2**3)
    assert (t.loc["sign_flip_exact_seeds", "blocks"], t.loc["sign_flip_exact_seeds", "only_a"]) == (10, 3)


def test_strategy_sources_with_the_seed_as_the_unit():
    """The blocks of test_strategy_sources_separates_the_recorded_score_from_the_body, read per seed: two seeds
    ordering NF > NR > NW, Friedman chi2 = 12 / (2 * 3 * 4) * (36 + 16 + 4) - 3 * 2 * 4 = 4, p = exp(-2); AFPO's
    two runs above NF's two seed means: U = 4, exact two-sided p = 2 / C(4, 2) = 1 / 3."""
    import pandas as pd

    from softcoevo.explanations import strategy_sources

    rows, ctrl = [], []
    for block, (n, seed) in enumerate([(1, 0), (1, 1), (2, 0), (2, 1)]):
        for rank, group in enumerate(["NF", "NR", "NW"]):
            rows.append({"arm": "a", "group": group, "n": n, "seed": seed, "fitness_m": 0.005 - 0.001 * rank + 1e-5 * block})
            ctrl.append({"arm": "a", "group": group, "n": n, "seed": seed, "own_m": 0.0, "phase_max_m": 0.0})
    for seed in (0, 1):
        rows.append({"arm": "a", "group": "AFPO", "n": 0, "seed": seed, "fitness_m": 0.01 + seed * 1e-4})
        ctrl.append({"arm": "a", "group": "AFPO", "n": 0, "seed": seed, "own_m": 0.0, "phase_max_m": 0.0})
    t = strategy_sources(pd.DataFrame(rows), pd.DataFrame(ctrl))
    rec = t[t["measure"] == "recorded"]
    seeds = rec[rec["test"].str.contains("seed means")].set_index("group")
    assert seeds.loc["NF", "statistic"] == pytest.approx(4.0) and seeds.loc["NF", "p"] == pytest.approx(np.exp(-2.0))
    assert seeds.loc["NF", "runs"] == 2
    afpo = rec[rec["group"] == "AFPO"].set_index("test")
    by_seed = afpo[afpo.index.str.contains("2 seed means")].iloc[0]
    assert by_seed["statistic"] == 4.0 and by_seed["p"] == pytest.approx(1 / 3)
    by_run = afpo[afpo.index.str.contains("4 runs")].iloc[0]
    assert by_run["statistic"] == 8.0 and by_run["p"] == pytest.approx(2 / 15)


def test_penalty_contact_is_passed_through_above_its_energy_bound():
    """A voxel driven onto a fixed one stops when the contact spring can take up its kinetic energy: below
    v* = c sqrt(k / m) (c the contact distance) it bounces, above it passes through. By hand for the authors'
    soft material (E = 5 MPa, 1000 t/m^3 scaled density, L = 5 cm, m = 125 kg): original c = 1.5 L,
    k = E L: v* = 0.075 * sqrt(2.5e5 / 125) = 3.354 m/s; later law c = 1.25 L, k = 2 E L: 3.953 m/s."""
    from softcoevo.evidence import contact_impact_rows

    paper = PhysicsParams.paper()
    for law, bound in (("original", 3.354102), ("voxelyze2", 3.952847)):
        params = paper.replace(contact_model=law, col_damping_z=0.0)
        below, above = contact_impact_rows(params, 0.8 * bound), contact_impact_rows(params, 1.2 * bound)
        assert below["energy_bound_speed_m_s"] == pytest.approx(bound, rel=1e-6)
        assert below["measured_speed_m_s"] == pytest.approx(0.8 * bound, rel=0.01)
        assert not below["passes_through"] and above["passes_through"], law
        assert below["weight_sag_L"] < 0.05  # the weight alone would not push it through
    # the later law's dashpot (zeta 0.8) holds at 1.2 v*
    assert not contact_impact_rows(paper.replace(contact_model="voxelyze2"), 1.2 * 3.952847)["passes_through"]


def test_run_wall_times_read_both_fields(tmp_path):
    import json

    from softcoevo.evidence import run_wall_times

    import hashlib

    gens = b"generation\twall_s\n0\t1.5\n1\t2.25\n"
    (tmp_path / "generations.tsv").write_bytes(gens)
    digests = {"generations.tsv": hashlib.sha256(gens).hexdigest()}  # the run's outputs are read against run.json's digests
    (tmp_path / "run.json").write_text(json.dumps({"execution": {"wall_s": 12.5, "outputs_sha256": digests}}))
    assert run_wall_times(tmp_path / "best.json") == {"run_wall_s": 12.5, "generations_wall_s": 3.75}
    (tmp_path / "run.json").write_text(json.dumps({"execution": {"outputs_sha256": digests}}))
    with pytest.raises(ValueError, match=r"run.json: no number at execution.wall_s"):
        run_wall_times(tmp_path / "best.json")


def test_time_scales_of_the_paper_bar_by_hand():
    """E = 5 MPa, rho = 1e6 kg/m^3: c = sqrt(5) = 2.236 m/s. The 20 x 8 x 8 bar of 5 cm voxels: l = 0.95 m,
    h = 0.4 m, I / A = h^2 / 12 = 0.01333 m^2; omega = 1.8751^2 sqrt(5 * 0.01333 / 0.95^4) = 1.006 rad/s,
    T1 = 6.25 s; the trace rows of the paper lie 0.064 s apart: 1 % of T1, a wave travel of 2.9 voxels."""
    import math
    from pathlib import Path

    from softcoevo import studyconfig
    from softcoevo.evidence import Arm, time_scales_table

    folder = Path(__file__).resolve().parents[1] / "reproduction" / "paper-contact"
    if not folder.is_dir():
        pytest.skip("reproduction/paper-contact not present")
    arm = Arm("paper-contact", folder, studyconfig.load(str(folder.parents[1] / "config" / "paper-contact.yaml")))
    row = time_scales_table([arm]).iloc[0]
    omega = 1.8751040687**2 * math.sqrt(5e6 * 0.4**2 / 12 / (1e6 * 0.95**4))
    assert row["wave_speed_m_s"] == pytest.approx(math.sqrt(5.0))
    assert row["first_bending_period_s"] == pytest.approx(2 * math.pi / omega) and 6.2 < 2 * math.pi / omega < 6.3
    assert row["window_s"] == pytest.approx(0.064, abs=1e-3)
    assert row["wave_travel_voxels"] == pytest.approx(math.sqrt(5.0) * row["window_s"] / 0.05)


def test_the_published_evidence_of_issue_33_regenerates_byte_for_byte():
    """reproduction/evidence's identical_bodies, time_scales, contact_impact and passive_prefix (the first runs of
    paper-contact) computed again, written as write_evidence writes them, are the published bytes."""
    from pathlib import Path

    import pandas as pd

    from softcoevo import studyconfig
    from softcoevo.evidence import Arm, contact_impact_table, every_run, time_scales_table
    from softcoevo.explanations import identical_bodies_table, passive_prefix_table

    root = Path(__file__).resolve().parents[1]
    folder, evidence = root / "reproduction" / "paper-contact", root / "reproduction" / "evidence"
    if not (folder.is_dir() and (evidence / "passive_prefix.tsv").is_file()):
        pytest.skip("the published folders are not present")
    arm = Arm("paper-contact", folder, studyconfig.load(str(root / "config" / "paper-contact.yaml")))
    params = arm.config.physics.params()

    def text(df: pd.DataFrame) -> str:
        return df.to_csv(sep="\t", index=False, float_format="%.6g")

    def published_rows(name: str, keep) -> str:
        df = pd.read_csv(evidence / f"{name}.tsv", sep="\t", dtype=str, keep_default_na=False)
        lines = (evidence / f"{name}.tsv").read_text().splitlines(keepends=True)
        return lines[0] + "".join(line for line, k in zip(lines[1:], keep(df)) if k)

    runs = [(arm.name, g, n, info["seed"], sam) for g, n, info, sam in every_run(arm)]
    assert text(identical_bodies_table(runs)) == published_rows("identical_bodies", lambda d: d["arm"] == "paper-contact")
    first = runs[:3]
    ours = lambda d: d["arm"] == "paper-contact"  # noqa: E731
    pp = published_rows("passive_prefix", lambda d: ours(d) & ours(d).cumsum().le(3))  # its first three runs
    assert text(passive_prefix_table(first, params=params)) == pp
    assert text(time_scales_table([arm])) == published_rows("time_scales", lambda d: d["arm"] == "paper-contact")
    # written from the first arm's (paper's) params; the table sets the contact law of each row itself
    assert text(contact_impact_table(params)) == (evidence / "contact_impact.tsv").read_text()
