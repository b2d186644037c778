"""The environment study (softcoevo.environments): runs evolved in each preset, the cross tables, the
home-advantage tests, the claim line, and the workflow's plan for config/environments.yaml."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from softcoevo.coevolution.loop import run_coevolution
from softcoevo.environments import (EnvironmentStudy, environment_config, home_advantage_tests, run_dir,
                                    write_environment_study)
from softcoevo.studyconfig import StudyConfig, from_mapping

REPO = Path(__file__).resolve().parents[1]


def _config(results: Path) -> StudyConfig:
    return from_mapping({
        "results_dir": str(results),
        "physics": {"stop_time_s": 0.02},
        "encoding": {"sam_neat_config": str(REPO / "config/neat/morphology.cfg"),
                     "controller_neat_config": str(REPO / "config/neat/controller.cfg")},
        "coevolution": {"strategies": ["NF"], "n_values": [1], "seeds": [0, 1, 2], "generations": 1, "population_size": 4},
        "robustness": {"n_controllers": 6, "strategy": "NF"},
        "environments": {"presets": ["paper", "bench", "vessel"], "n": 1},
    })


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    results = tmp_path_factory.mktemp("env")
    cfg = _config(results)
    s = EnvironmentStudy.from_config(cfg)
    for preset in s.presets:
        for seed in s.seeds:
            run_coevolution(environment_config(cfg, preset), run_dir(results, s, preset, seed), strategy="NF", n=1,
                            seed=seed, log=lambda m: None)
    written = write_environment_study(cfg, results, results / "environments")
    return cfg, results, written


def test_each_run_scores_in_its_own_environment_what_it_recorded(study):
    cfg, results, _ = study
    runs = pd.read_csv(results / "environments" / "cross_runs.tsv", sep="\t")
    assert len(runs) == 3 * 3 * 3
    home = runs[runs["evolved_in"] == runs["tested_in"]]
    # best.json's fitness came from the run's own physics: re-simulated there, the same number
    assert np.array_equal(home["fitness_m"].to_numpy(), home["recorded_fitness_m"].to_numpy())
    # the bench runs were evolved with gravity, a floor and settling (their run.json says so)
    import json

    rec = json.loads((run_dir(results, EnvironmentStudy.from_config(cfg), "bench", 0) / "run.json").read_text())
    assert rec["study_config"]["physics"]["preset"] == "bench" and rec["study_config"]["physics"]["floor"] is True
    assert rec["study_config"]["physics"]["settle_time_s"] == 0.5


def test_the_robustness_cell_equals_the_robustness_test_of_that_sam(study):
    from softcoevo.bodies import load_best_json
    from softcoevo.robustness import Arm, draw_offset_sets, simulate_arms

    cfg, results, _ = study
    rob = pd.read_csv(results / "environments" / "cross_robustness.tsv", sep="\t")
    assert len(rob) == 9 and (rob["controllers"] == 6).all()
    row = rob[(rob["evolved_in"] == "paper") & (rob["tested_in"] == "paper")].iloc[0]
    sam = load_best_json(results / "coevolution" / "NF" / "n1" / f"seed{int(row.seed)}" / "best.json", label="x")
    table = simulate_arms([Arm(sam, "coevolution")], draw_offset_sets(6, seed=2024),
                          params=cfg.physics.params())
    assert row.mean_m == pytest.approx(table["displacement_z"].mean(), rel=1e-12)


def test_tables_figure_and_the_claim_line(study):
    from softcoevo.stats.analysis import analyse
    from softcoevo.stats.claims import all_claims

    cfg, results, written = study
    names = {p.name for p in written}
    assert {"cross_runs.tsv", "cross_robustness.tsv", "tests.tsv", "summary.md", "fig_environments.png"} <= names
    tests = pd.read_csv(results / "environments" / "tests.tsv", sep="\t")
    assert len(tests) == 6 and tests["p_greater_adjusted"].between(0, 1).all()
    (results / "robustness").mkdir(exist_ok=True)  # the claim line needs no robustness test
    claim = [c for c in all_claims(analyse(results, config=cfg)) if c.key == "environments"]
    assert len(claim) == 1 and claim[0].verdict in ("supported", "not supported")


def test_home_advantage_by_hand():
    # three runs at home all above three away: U = 9, exact one-sided p = 1 / C(6, 3) = 0.05
    runs = pd.DataFrame({"evolved_in": ["a"] * 3 + ["b"] * 3 + ["a"] * 3 + ["b"] * 3,
                         "tested_in": ["a"] * 6 + ["b"] * 6,
                         "fitness_m": [3.0, 4.0, 5.0, 0.0, 1.0, 2.0] + [0.5, 1.5, 2.5, 3.5, 4.5, 5.5]})
    t = home_advantage_tests(runs, p_adjust="none").set_index("tested_in")
    assert t.loc["a", "U"] == 9 and t.loc["a", "p_greater"] == pytest.approx(1 / math.comb(6, 3))
    assert t.loc["b", "p_greater"] == pytest.approx(0.05) and t.loc["b", "median_home"] == 4.5
    assert t.loc["a", "method"] == "exact"


def test_an_environments_section_must_name_runs_of_the_study():
    from softcoevo.studyconfig import StudyConfigError

    with pytest.raises(StudyConfigError, match="environments.n"):
        from_mapping({"coevolution": {"n_values": [1, 2]}, "environments": {"presets": ["paper", "bench"], "n": 3}})
    with pytest.raises(StudyConfigError, match="environments"):
        from_mapping({"environments": {"presets": ["paper"]}})  # one environment compares nothing


def test_the_workflow_plans_the_environment_study(tmp_path):
    for name in ("Snakefile", "workflow", "config", "profiles"):
        (tmp_path / name).symlink_to(REPO / name)
    res = subprocess.run([sys.executable, "-m", "snakemake", "-n", "--configfile", "config/environments.yaml", "--quiet",
                          "rules"], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr[-3000:]
    counts = dict(line.split() for line in res.stdout.splitlines() if line.split()[:1] and line.split()[-1].isdigit()
                  and len(line.split()) == 2)
    assert counts["environment_coevolution"] == "20" and counts["coevolution"] == "10" and counts["environments"] == "1"


def test_a_published_environment_study_keeps_its_runs_and_tables(study, tmp_path):
    from softcoevo.stored import read_bytes
    from softcoevo.published import publish_runs

    cfg, results, _ = study
    report = publish_runs(cfg, results=results, out=tmp_path / "pub")
    bench = tmp_path / "pub" / "environments" / "bench" / "coevolution" / "NF" / "n1" / "seed2"
    assert read_bytes(bench / "best.json") == (results / "environments" / "bench" / "coevolution" / "NF" / "n1" / "seed2" / "best.json").read_bytes()
    for name in ("cross_runs.tsv", "cross_robustness.tsv", "tests.tsv", "summary.md", "fig_environments.png"):
        assert (tmp_path / "pub" / "environments" / name).read_bytes() == (results / "environments" / name).read_bytes()
    assert report.runs == 9  # 3 presets x 3 seeds; the config's AFPO runs were never made
