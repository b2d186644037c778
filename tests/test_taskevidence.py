"""The bending task's measurements (softcoevo.taskevidence): hand-made cases and the published tables."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from softcoevo import randommaps, taskevidence
from softcoevo.physics import PhysicsParams

ROOT = Path(__file__).resolve().parents[1]


def test_settled_since_finds_the_last_excursion():
    t = np.arange(10.0)
    v = np.array([0.0, 5.0, 9.0, 10.5, 9.8, 10.05, 9.99, 10.0, 10.0, 10.0])
    assert taskevidence.settled_since(v, t, rel=0.01) == 5.0  # |9.8 - 10| = 0.2 > 0.1 at t = 4
    assert taskevidence.settled_since(v, t, abs_m=0.5) == 3.0  # 10.5 is 0.5 away: within; 9.0 is not
    assert math.isnan(taskevidence.settled_since(np.array([0.0, 1.0, 0.0, 1.0, 0.0]), np.arange(5.0), abs_m=0.1))


def test_voxel_factors_follow_model_md():
    # MODEL.md 2: m = 125 kg, I = 0.0520833 kg m^2, c_slow = 11180.34, c_rot = 11.41089 for the paper's voxels
    p = PhysicsParams.paper()
    dt = 0.001
    k_lin, k_spin = taskevidence.voxel_factors(p, dt)
    assert k_lin == pytest.approx(1 - 0.01 * 11180.34 * dt / 125, rel=1e-6)
    assert k_spin == pytest.approx(1 - 10 * 0.01 * 11.41089 * dt / 0.0520833, rel=1e-5)


def test_the_task_physics_is_config_bend():
    cfg = yaml.safe_load((ROOT / "config" / "bend.yaml").read_text())
    assert cfg["physics"] == dict(taskevidence.TASK_PHYSICS)


@pytest.mark.slow
def test_the_published_rest_table_is_recomputed_byte_for_byte(tmp_path, monkeypatch):
    published = ROOT / "reproduction" / "evidence" / "task_rest.tsv"
    monkeypatch.setattr(taskevidence, "TABLES", {"task_rest.tsv": taskevidence.rest_rows})
    (path,) = taskevidence.write_task_evidence(tmp_path)
    assert path.read_bytes() == published.read_bytes()


def test_the_bodies_table_reads_a_folder_and_the_designed_bars(tmp_path):
    """A results folder with one AFPO run whose best SAM is the bilayer: its row is the designed bilayer's."""
    import json

    from softcoevo.beam import designed_bar
    from softcoevo.canvas import xyz_to_flat

    m, o = designed_bar("bilayer")
    run = tmp_path / "afpo" / "seed3"
    run.mkdir(parents=True)
    (run / "best.json").write_text(json.dumps({
        "schema": "softcoevo/best/v1", "method": "afpo", "strategy": None, "n": None, "seed": 3, "dims": [20, 8, 8],
        "flat_order": "x + nx*(y + ny*z)", "materials": [int(v) for v in xyz_to_flat(m)],
        "phase_offsets": [float(v) for v in xyz_to_flat(o)], "fitness": 0.19, "sam_genome_key": 1,
        "controller_genome_key": 2, "generation": 5}))
    rows = taskevidence.body_rows(tmp_path)
    assert [r["method"] for r in rows] == ["designed", "designed", "designed", "afpo"]
    designed, evolved = rows[1], rows[3]
    assert evolved["seed"] == 3 and evolved["fitness"] == 0.19
    for key in ("end_rise_mm", "tip_angle_deg", "strain_curvature", "opposite_sides"):
        assert evolved[key] == designed[key]
    assert evolved["opposite_sides"] and abs(evolved["unactuated_end_rise_mm"]) < 1e-6
    assert evolved["body_digest"] == designed["body_digest"] != rows[0]["body_digest"]  # the bilayer, not the half bar
    import hashlib
    assert designed["body_digest"] == hashlib.sha256(m.astype(np.uint8).tobytes()).hexdigest()[:12]
    assert tuple(rows[0]) == taskevidence.BODY_COLUMNS


def test_the_methods_table_compares_each_method_with_afpo_exactly():
    rows = [{"method": "designed", "strategy": "bilayer", "end_rise_mm": 191.0}]
    rows += [{"method": "coevolution", "strategy": "NF n1", "end_rise_mm": v} for v in (1.0, 2.0, 3.0)]
    rows += [{"method": "afpo", "strategy": "", "end_rise_mm": v} for v in (4.0, 5.0, 6.0)]
    nf, afpo = taskevidence.method_rows(rows)
    assert (nf["method"], nf["runs"], nf["median_end_rise_mm"], afpo["method"]) == ("NF n1", 3, 2.0, "afpo")
    # complete separation of 3 against 3: U = 0, two-sided exact p = 2 / C(6, 3) = 0.1
    assert nf["mann_whitney_u"] == 0.0 and nf["p_exact_two_sided"] == pytest.approx(0.1)
    assert nf["median_minus_afpo_mm"] == -3.0 and math.isnan(afpo["p_exact_two_sided"])
    assert math.isnan(nf["wall_h"])  # no run.json behind these rows: no cost claimed


def test_the_methods_table_counts_one_sided_bars_against_afpo():
    """Three of NF's four bodies hold their active tissue on one side only, none of AFPO's four: Fisher's exact
    two-sided p for [[3, 1], [0, 4]]: of the 3 one-sided bodies among 8, NF's 4 hold 3 or 0 with probability
    (C(3,3) C(5,1) + C(3,0) C(5,4)) / C(8,4) = 10 / 70 (the tables no likelier than the one seen)."""
    rows = [{"method": "coevolution", "strategy": "NF n1", "end_rise_mm": 1.0, "active_lower_share": s} for s in (1.0, 0.0, 1.0, 0.5)]
    rows += [{"method": "afpo", "strategy": "", "end_rise_mm": 2.0, "active_lower_share": 0.5} for _ in range(4)]
    nf, afpo = taskevidence.method_rows(rows)
    assert (nf["runs_one_sided"], afpo["runs_one_sided"]) == (3, 0)
    assert nf["one_sided_fisher_p"] == pytest.approx(10 / 70) and math.isnan(afpo["one_sided_fisher_p"])


def test_the_methods_table_sums_each_methods_run_cost():
    rows = [{"method": "afpo", "strategy": "", "end_rise_mm": 1.0, "run_wall_s": w, "n_simulations": n}
            for w, n in ((1800.0, 2000.0), (5400.0, 2300.0))]
    (afpo,) = taskevidence.method_rows(rows)
    assert afpo["wall_h"] == 2.0 and afpo["simulations"] == 4300.0


def test_the_random_maps_table_reads_the_robustness_test_against_the_first_order(tmp_path):
    """A robustness folder whose engine rises are, by hand, twice the linear prediction of each redrawn map
    plus 1 mm: the table finds the slope 2 and correlation 1, its means from the sets read (one not at rest is
    left out), and the linear mean of the same sets."""
    import json

    import yaml

    from softcoevo import studyconfig
    from softcoevo.beam import designed_bar
    from softcoevo.canvas import xyz_to_flat
    from softcoevo.robustness import draw_offset_sets
    from softcoevo.strainmap import linear_end_rises

    cfg = yaml.safe_load((ROOT / "config" / "bend.yaml").read_text(encoding="utf-8"))
    cfg["robustness"]["n_controllers"] = 5
    (tmp_path / "bend.yaml").write_text(yaml.safe_dump(cfg), encoding="utf-8")
    study = studyconfig.load(tmp_path / "bend.yaml")
    m, _ = designed_bar("filled one phase")
    linear = linear_end_rises(m, draw_offset_sets(5, seed=study.robustness.seed), study.physics.params())
    rob = tmp_path / "robustness"
    rob.mkdir()
    lines = ["sam\tset_index\tdisplacement_z\tdisplacement_yz\tdiverged\tend_rise\ttip_angle\tat_rest"]
    lines += [f"body\t{i}\t0.0\t0.0\tfalse\t{float(2 * v + 1e-3)!r}\t0.0\t{'false' if i == 4 else 'true'}" for i, v in enumerate(linear)]
    (rob / "robustness.tsv").write_text("\n".join(lines) + "\n", encoding="utf-8")
    (rob / "sams.json").write_text(json.dumps({"body": {"role": "user", "source": "x", "fitness": 0.1, "dims": [20, 8, 8],
                                                        "materials": [int(v) for v in xyz_to_flat(m)], "n_active": 648}}))
    (row,) = randommaps.random_map_rows(tmp_path, study)
    assert tuple(row) == randommaps.RANDOM_MAP_COLUMNS
    assert (row["n_sets"], row["n_read"], row["evolved_end_rise_mm"]) == (5, 4, pytest.approx(100.0))
    assert row["slope_engine_on_linear"] == pytest.approx(2.0) and row["corr_engine_linear"] == pytest.approx(1.0)
    assert row["mean_end_rise_mm"] == pytest.approx(1e3 * (2 * linear[:4].mean() + 1e-3))
    assert row["mean_linear_rise_mm"] == pytest.approx(1e3 * linear[:4].mean())


def _best(run, design, *, method, strategy=None, seed=0):
    """A best.json of a designed bar in ``run`` (a run folder of a results tree)."""
    import json

    from softcoevo.beam import designed_bar
    from softcoevo.canvas import xyz_to_flat

    m, o = designed_bar(design)
    run.mkdir(parents=True)
    (run / "best.json").write_text(json.dumps({
        "schema": "softcoevo/best/v1", "method": method, "strategy": strategy, "n": None if strategy is None else 1,
        "seed": seed, "dims": [20, 8, 8], "flat_order": "x + nx*(y + ny*z)", "materials": [int(v) for v in xyz_to_flat(m)],
        "phase_offsets": [float(v) for v in xyz_to_flat(o)], "fitness": 0.1, "sam_genome_key": 1,
        "controller_genome_key": 2, "generation": 5}))


def test_the_map_draws_find_nothing_between_one_body_and_itself_and_read_the_first_order(tmp_path):
    """map_draw_rows on NF and AFPO runs that all hold one body (the filled interior): every draw ties, so the
    one-sided p is 1 and the shift 0. With NF's bodies the bottom-half bar instead, each draw's shift is the
    difference of the two bodies' mean first-order rises over that draw's maps (one body a side: the
    Hodges-Lehmann shift is that difference), the study's own draw first."""
    import yaml

    from softcoevo import studyconfig
    from softcoevo.beam import designed_bar
    from softcoevo.robustness import draw_offset_sets
    from softcoevo.strainmap import linear_end_rises

    cfg = yaml.safe_load((ROOT / "config" / "bend.yaml").read_text(encoding="utf-8"))
    cfg["robustness"]["n_controllers"] = 50
    (tmp_path / "bend.yaml").write_text(yaml.safe_dump(cfg), encoding="utf-8")
    study = studyconfig.load(tmp_path / "bend.yaml")
    same = tmp_path / "same"
    for seed in (0, 1):
        _best(same / "coevolution" / "NF" / "n1" / f"seed{seed}", "filled one phase", method="coevolution", strategy="NF", seed=seed)
        _best(same / "afpo" / f"seed{seed}", "filled one phase", method="afpo", seed=seed)
    rows = randommaps.map_draw_rows(same, study, draws=2)
    assert [(r["draw"], r["group"]) for r in rows] == [("study", "NF"), ("0", "NF"), ("1", "NF")]
    assert all(r["p_greater"] == 1.0 and r["shift_mm"] == 0.0 and r["n_distinct_bodies"] == 1 for r in rows)
    assert tuple(rows[0]) == randommaps.MAP_DRAW_COLUMNS

    two = tmp_path / "two"
    _best(two / "coevolution" / "NF" / "n1" / "seed0", "bottom half active", method="coevolution", strategy="NF")
    _best(two / "afpo" / "seed0", "filled one phase", method="afpo")
    (study_row, *_) = randommaps.map_draw_rows(two, study, draws=1)
    sets = draw_offset_sets(50, seed=study.robustness.seed)
    params = study.physics.params()
    expected = 1e3 * (linear_end_rises(designed_bar("bottom half active")[0], sets, params).mean()
                      - linear_end_rises(designed_bar("filled one phase")[0], sets, params).mean())
    assert study_row["shift_mm"] == pytest.approx(expected, rel=1e-12) and study_row["n_distinct_bodies"] == 2


def test_the_published_methods_table_follows_from_the_published_bodies_table(tmp_path):
    """reproduction/evidence/task_methods_bend.tsv is method_rows of task_bodies_bend.tsv (read back): the
    methods' medians, tests and sums come from the bodies table and nothing else."""
    import csv

    evidence = ROOT / "reproduction" / "evidence"
    if not (evidence / "task_bodies_bend.tsv").is_file():
        pytest.skip("no published bend arm")
    with (evidence / "task_bodies_bend.tsv").open(encoding="utf-8") as f:
        bodies = list(csv.DictReader(f, delimiter="\t"))
    with (evidence / "task_methods_bend.tsv").open(encoding="utf-8") as f:
        published = list(csv.DictReader(f, delimiter="\t"))
    got = taskevidence.method_rows(bodies)  # from values the table rounds to 6 digits: equal to about 1e-5
    assert [r["method"] for r in got] == [r["method"] for r in published]
    for mine, theirs in zip(got, published):
        assert list(mine) == list(theirs)
        for key, value in mine.items():
            if key != "method":
                assert float(value) == pytest.approx(float(theirs[key]), rel=1e-4, nan_ok=True), (mine["method"], key)
