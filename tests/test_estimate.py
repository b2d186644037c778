"""Tests of softcoevo.estimate and `softcoevo estimate`: simulation counts against the hand-computed
totals of the study notes, runtime requests, the benchmark, and the command's output."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from softcoevo import estimate
from softcoevo import studyconfig

REPO = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize(
    ("strategy", "n", "expected"),
    [
        # study-setup.md section 5: 625 + 401*25*n (NF, NW, NR), 625 + 401*50*n (NFW), plus the one
        # resimulation of the best SAM for best.json
        ("NF", 1, 10_650 + 1),
        ("NW", 2, 20_675 + 1),
        ("NR", 3, 30_700 + 1),
        ("NF", 5, 50_750 + 1),
        ("NR", 10, 100_875 + 1),
        ("NFW", 10, 201_125 + 1),
    ],
)
def test_coevolution_counts_match_the_study_notes(strategy: str, n: int, expected: int) -> None:
    got = estimate.coevolution_simulations(strategy=strategy, n=n, population_size=25, generations=200)
    assert got == expected


def test_small_run_counted_by_hand() -> None:
    # P=4, g=1: 16 initial pairs, 3 half-steps x 4 individuals x 2n=2 collaborators, 1 resimulation
    assert estimate.coevolution_simulations(strategy="NFW", n=1, population_size=4, generations=1) == 16 + 24 + 1
    # AFPO P=6, g=2: 6 initial, 2 x (6 clones + 1 newcomer), 1 resimulation
    assert estimate.afpo_simulations(population_size=6, generations=2) == 6 + 14 + 1
    assert estimate.robustness_simulations(n_controllers=1000, n_sams=3) == 3000


def test_paper_study_totals() -> None:
    config = studyconfig.load(REPO / "config/paper.yaml")
    rules = {r.rule: r for r in estimate.study_simulations(config)}
    per_seed_nf = 5 * 625 + 401 * 25 * (1 + 2 + 3 + 5 + 10) + 5  # one strategy, all n, one seed
    per_seed_nfw = 5 * 625 + 401 * 50 * (1 + 2 + 3 + 5 + 10) + 5
    assert rules["coevolution"].jobs == 200
    assert rules["coevolution"].simulations == 10 * (3 * per_seed_nf + per_seed_nfw) == 10_651_450
    assert rules["coevolution"].largest_job == 201_126
    assert rules["afpo"].jobs == 10 and rules["afpo"].simulations == 10 * (50 + 200 * 51 + 1)
    assert rules["robustness"].simulations == 1000 * estimate.robustness_sam_count(config)
    # the robustness of the methods: 4 strategies x 5 n x 10 seeds + 10 AFPO runs, each with the 1000 sets
    assert rules["methods_robustness"].simulations == (200 + 10) * 1000 == 210_000
    assert rules["stats"].simulations == 0


def test_methods_robustness_counts_its_own_controllers_or_none() -> None:
    def rules(section: dict) -> dict:
        cfg = studyconfig.from_mapping({"coevolution": {"strategies": ["NF"], "n_values": [1, 2], "seeds": [0, 1, 2]},
                                        "afpo": {"seeds": [0, 1]}, "robustness": {"n_controllers": 100},
                                        "methods_robustness": section}, check_files=False)
        return {r.rule: r for r in estimate.study_simulations(cfg)}

    assert rules({"n_controllers": 30})["methods_robustness"].simulations == (6 + 2) * 30
    assert rules({})["methods_robustness"].simulations == (6 + 2) * 100
    assert "methods_robustness" not in rules({"enabled": False})


def test_published_sams_add_an_arm_only_when_the_file_exists(tmp_path: Path) -> None:
    existing = tmp_path / "catheters.json"
    existing.write_text("{}")
    def study(published: Path) -> studyconfig.StudyConfig:
        return studyconfig.from_mapping({"robustness": {"published_sams": str(published)}}, check_files=False)

    assert estimate.robustness_sam_count(study(existing)) == 3
    assert estimate.robustness_sam_count(study(tmp_path / "no.json")) == 2


def test_runtime_request_by_hand() -> None:
    # 6000 simulations x 0.05 s x factor 3 = 900 s = 15 min on one thread, 7.5 -> 8 min on two
    assert estimate.runtime_minutes(6000, seconds_per_simulation=0.05, threads=1, safety_factor=3,
                                    minimum_minutes=1) == 15
    assert estimate.runtime_minutes(6000, seconds_per_simulation=0.05, threads=2, safety_factor=3,
                                    minimum_minutes=1) == 8
    assert estimate.runtime_minutes(10, seconds_per_simulation=0.05, minimum_minutes=10) == 10


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda: estimate.coevolution_simulations(strategy="NF", n=0, population_size=25, generations=1), "n"),
        (lambda: estimate.coevolution_simulations(strategy="NF", n=1, population_size=25, generations=-1),
         "generations"),
        (lambda: estimate.afpo_simulations(population_size=1.5, generations=1), "population_size"),
        (lambda: estimate.runtime_minutes(5, seconds_per_simulation=0.0), "seconds_per_simulation"),
        (lambda: estimate.runtime_minutes(5, seconds_per_simulation=0.1, threads=0), "threads"),
        (lambda: estimate.benchmark_seconds_per_simulation(duration_s=-1), "duration_s"),
    ],
)
def test_bad_arguments_name_themselves(call, name: str) -> None:
    with pytest.raises(ValueError, match=name):
        call()


def test_random_bodies_have_the_study_enclosure() -> None:
    materials, offsets = estimate.random_study_bodies(3, seed=7)
    again, _ = estimate.random_study_bodies(3, seed=7)
    for m, o, m2 in zip(materials, offsets, again):
        assert m.shape == (20, 8, 8) and m.dtype == np.uint8
        shell = np.ones((20, 8, 8), bool)
        shell[1:-1, 1:-1, 1:-1] = False
        assert shell.sum() == 632 and np.all(m[shell] == 1)  # the forced passive enclosure
        assert set(np.unique(m[~shell])) <= {0, 1, 3}
        assert np.all(np.abs(o) <= 2 * np.pi)
        np.testing.assert_array_equal(m, m2)


def test_benchmark_agrees_with_a_direct_timing() -> None:
    from softcoevo.physics import simulate

    seconds = estimate.benchmark_seconds_per_simulation(duration_s=0.3, batch=10)
    materials, offsets = estimate.random_study_bodies(10, seed=0)
    t0 = time.process_time()
    for m, o in zip(materials, offsets):
        simulate(m, o)
    direct = (time.process_time() - t0) / 10
    assert 0 < seconds < 1.0
    assert direct / 3 < seconds < direct * 3


def test_command_prints_counts_and_cpu_hours() -> None:
    res = subprocess.run(
        [sys.executable, "-m", "softcoevo.cli", "estimate", "--config", "config/paper.yaml",
         "--seconds-per-simulation", "0.01", "--json"],
        cwd=REPO, capture_output=True, text=True, timeout=120,
    )
    assert res.returncode == 0, res.stderr
    data = json.loads(res.stdout)
    assert data["rules"]["coevolution"]["simulations"] == 10_651_450
    assert data["total_simulations"] == sum(r["simulations"] for r in data["rules"].values())
    assert data["cpu_hours"] == pytest.approx(data["total_simulations"] * 0.01 / 3600)
    assert data["seconds_per_simulation_measured"] is False

    text = subprocess.run(
        [sys.executable, "-m", "softcoevo.cli", "estimate", "--config", "config/smoke.yaml",
         "--benchmark-seconds", "0.2", "--cores", "2"],
        cwd=REPO, capture_output=True, text=True, timeout=120,
    )
    assert text.returncode == 0, text.stderr
    for rule in ("coevolution", "afpo", "robustness", "stats", "figures", "total"):
        assert any(line.startswith(rule) for line in text.stdout.splitlines()), rule
    assert "projected CPU-hours" in text.stdout and "on 2 cores" in text.stdout


def test_command_rejects_a_bad_config(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("coevolution:\n  strategies: [NF, XX]\n")
    res = subprocess.run(
        [sys.executable, "-m", "softcoevo.cli", "estimate", "--config", str(bad), "--seconds-per-simulation", "1"],
        cwd=REPO, capture_output=True, text=True, timeout=120,
    )
    assert res.returncode == 2
    assert "coevolution.strategies" in res.stderr


def test_duration_factor_is_the_simulated_time_over_the_presets():
    paper = studyconfig.from_mapping({})
    assert estimate.duration_factor(paper) == 1.0
    longer = studyconfig.from_mapping({"physics": {"stop_time_s": 0.7}})
    assert estimate.duration_factor(longer) == pytest.approx(10.0, rel=1e-12)
    # and the engine agrees: ten times the simulated time is ten times the steps
    from softcoevo.physics import simulate

    m = np.ones((4, 2, 2), dtype=np.uint8)
    steps = [simulate(m, np.zeros(m.shape), c.physics.params()).num_steps for c in (paper, longer)]
    assert steps[1] == pytest.approx(10 * steps[0], rel=0.02)


def test_the_environment_study_counts_its_runs_in_main_study_lengths():
    from softcoevo.estimate import study_simulations

    rules = {e.rule: e for e in study_simulations(studyconfig.load(REPO / "config/environments.yaml"))}
    run = rules["coevolution"].largest_job  # one NF n=2 run of the vacuum
    bench = round(run * 0.57 / 0.07)  # 0.5 s of settling, then the 0.07 s of actuation
    assert rules["environment_coevolution"].jobs == 20
    assert rules["environment_coevolution"].simulations == 10 * (bench + run)  # bench and vessel, 10 seeds each
    # every run's SAM (30) and 1000 controllers on 3 SAMs, in each of the three presets
    assert rules["environments"].simulations == round((1 + 0.57 / 0.07 + 1) * (3 * 10 + 3 * 1000))
