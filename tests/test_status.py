"""`softcoevo status` on a synthetic results directory with runs finished, started and missing: the jobs done,
the started run's generation, the CPU spent and the time left, each against numbers computed by hand from
the study's shape (populations of 25, 3 generations) and the benchmark files written for it. The benchmark
files are written by Snakemake's own writer, so the reader is checked against the format as Snakemake makes it."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
import synthetic_results as syn
from snakemake.benchmark import BenchmarkRecord, write_benchmark_records

from softcoevo import layout, studystatus
from softcoevo.cli import main

# Hand counts for populations of 25 and 3 generations (2*3 + 1 = 7 half-steps after the initial 25 x 25):
NF1 = 625 + 7 * 25 + 1  # 801 simulations of an n = 1 run
N2 = 625 + 7 * 50 + 1  # 976 of an n = 2 run (NF and NW alike)
AFPO = 50 + 3 * 51 + 1  # 204 of an AFPO run of 50 over 3 generations


def _benchmark(results: Path, job: str, cpu: float, wall: float | None = None) -> None:
    rec = BenchmarkRecord(running_time=wall if wall is not None else cpu + 0.5, max_rss=10, max_vms=20, max_uss=5,
                          max_pss=6, io_in=0, io_out=0, cpu_time=cpu)
    rec.data_collected = True
    path = results / layout.BENCHMARKS / f"{job}.tsv"
    path.parent.mkdir(parents=True, exist_ok=True)
    write_benchmark_records([rec], str(path), False)


def _finish(run_dir: Path) -> None:
    for name in layout.RUN_FILES:
        if not (run_dir / name).exists():
            (run_dir / name).write_text("{}\n", encoding="utf-8")


@pytest.fixture
def study_dir(tmp_path):
    """NF and NW x n = 1, 2 x seeds 0, 1 and one AFPO run. Finished, with a benchmark whose CPU time is
    1 s + 0.01 s per simulation: NF n1 s0, NF n1 s1, NF n2 s0, AFPO s0; twice and four times that: NW n1 s0,
    NW n1 s1; finished without one (restored): NW n2 s0; started at half-step 2 (generation 1): NF n2 s1;
    missing: NW n2 s1. Each job's wall time is its CPU time + 0.5 s."""
    res = tmp_path / "results"
    cfg = syn.make_study(res, seeds=(0, 1), generations=3, strategies=("NF", "NW"), n_values=(1, 2), afpo_seeds=(0,))
    cfg["methods_robustness"] = {"enabled": False}
    coev = lambda s, n, k: layout.coevolution_run_dir(res, s, n, k)  # noqa: E731
    for (s, n, k), cpu in {("NF", 1, 0): 9.01, ("NF", 1, 1): 9.01, ("NF", 2, 0): 10.76, ("NW", 1, 0): 18.02,
                           ("NW", 1, 1): 36.04}.items():
        _finish(coev(s, n, k))
        _benchmark(res, f"coevolution/{s}/n{n}/seed{k}", cpu)
    _finish(coev("NW", 2, 0))
    _finish(layout.afpo_run_dir(res, 0))
    _benchmark(res, "afpo/seed0", 3.04)
    syn.write_generations(coev("NF", 2, 1) / layout.GENERATIONS_TSV, syn.curve(0.005, 1))  # half-steps 0, 1, 2
    (coev("NF", 2, 1) / layout.BEST_JSON).unlink()
    shutil.rmtree(coev("NW", 2, 1))
    return res, syn.study(cfg), cfg


def test_runs_finished_started_and_missing(study_dir):
    res, study, _ = study_dir
    st = studystatus.study_status(study)
    runs = {r.label: r for r in st.runs}
    assert len(runs) == 9
    assert [r.label for r in st.runs if r.state == "started"] == ["NF n=2 seed=1"]
    assert [r.label for r in st.runs if r.state == "missing"] == ["NW n=2 seed=1"]
    started = runs["NF n=2 seed=1"]
    assert (started.steps_done, started.steps_total, started.generation, started.generations) == (3, 8, 1, 3)
    assert started.simulations == N2
    assert started.simulations_left == (7 - 2) * 50 + 1  # half-steps 3..7 of 50 pairs, and the best SAM's resimulation
    assert runs["NW n=2 seed=1"].simulations_left == N2
    assert runs["NF n=1 seed=0"].simulations == NF1
    assert runs["seed=0"].simulations == AFPO and runs["seed=0"].rule == "afpo"
    assert runs["NW n=2 seed=0"].state == "finished" and runs["NW n=2 seed=0"].seconds("cpu") is None
    assert runs["NW n=1 seed=1"].seconds("cpu") == pytest.approx(36.04)
    assert runs["NW n=1 seed=1"].seconds("wall") == pytest.approx(36.54)


def test_jobs_done_of_total(study_dir):
    _, study, _ = study_dir
    st = studystatus.study_status(study)
    assert st.jobs_by_rule() == {"coevolution": (6, 8), "afpo": (1, 1), "robustness": (0, 1), "stats": (0, 1),
                                 "figures": (0, 1), "viewer": (0, 2)}


def test_time_spent_is_the_sum_of_the_benchmark_files(study_dir):
    _, study, _ = study_dir
    st = studystatus.study_status(study)
    assert st.benchmark_files == 6
    assert st.cpu_spent_s == pytest.approx(9.01 * 2 + 10.76 + 18.02 + 36.04 + 3.04)
    assert st.job_time_s == pytest.approx(st.cpu_spent_s + 6 * 0.5)


def test_the_cost_model_is_the_line_through_the_finished_runs():
    """Theil-Sen: the median of the pairwise slopes and of y - slope x, so the two slower NW runs move neither."""
    runs = [studystatus.RunStatus("coevolution", f"r{i}", Path("."), group, "finished", 1, 1, 0, 1, sims, 0,
                                  studystatus.Benchmark(cpu, cpu), 0.0, None)
            for i, (group, sims, cpu) in enumerate([("NF", 801, 9.01), ("NF", 801, 9.01), ("NF", 976, 10.76),
                                                    ("afpo", 204, 3.04), ("NW", 801, 18.02), ("NW", 801, 36.04)])]
    cm = studystatus.cost_model(runs, "cpu")
    assert (cm.fixed_s, cm.per_simulation_s) == pytest.approx((1.0, 0.01))
    assert {g: pytest.approx(r) for g, r in cm.ratios.items()} == {"NF": [1, 1, 1], "afpo": [1], "NW": [2, 4]}
    assert cm.pool("NW") == pytest.approx([2, 4]) and sorted(cm.pool("NR")) == pytest.approx([1, 1, 1, 1, 2, 4])
    two = studystatus.cost_model(runs[:2], "cpu")  # too few for a line: the median seconds per simulation
    assert (two.fixed_s, two.per_simulation_s) == pytest.approx((0.0, 9.01 / 801))


def test_time_left_from_the_finished_runs(study_dir):
    """The line: 1 s + 0.01 s per simulation; ratios NF 1, 1, 1, AFPO 1, NW 2 and 4 (median 3); all six: median 1,
    range 1-4. Left: the started NF run's 251 simulations (no start) at NF's ratios; the missing NW run,
    1 + 9.76 s, at NW's; the robustness test (1 + 100 x 0.01 s), the statistics (1 s), the figures (1.01 s) and
    the two viewer pages (1 s each) at every run's."""
    _, study, _ = study_dir
    left = studystatus.study_status(study).left["cpu"]
    assert (left.jobs, left.simulations, left.runs) == (7, 251 + 976 + 100 + 1, 6)
    assert (left.fixed_s, left.per_simulation_s) == pytest.approx((1.0, 0.01))
    others = 2 + 1 + 1.01 + 2
    assert left.seconds == pytest.approx((2.51 + 10.76 * 3 + others, 2.51 + 10.76 * 2 + others, 2.51 + 10.76 * 4 + others * 4))
    assert left.longest_job_s == pytest.approx((10.76 * 3, 10.76 * 2, 10.76 * 4))
    # on 2 cores the missing NW run (one job on one core) is longer than half of everything left
    assert left.wall_s(2) == pytest.approx((10.76 * 3, 10.76 * 2, 10.76 * 4))
    assert left.wall_s(1) == pytest.approx(left.seconds)
    wall = studystatus.study_status(study).left["wall"]  # every job 0.5 s longer: the line's fixed part
    assert (wall.fixed_s, wall.per_simulation_s) == pytest.approx((1.5, 0.01))


def test_the_report_and_the_command(study_dir, capsys, tmp_path):
    res, study, cfg = study_dir
    import yaml

    config = tmp_path / "study.yaml"
    config.write_text(yaml.safe_dump(cfg), encoding="utf-8")
    assert main(["status", "--config", str(config), "--cores", "2"]) == 0
    out = capsys.readouterr().out
    assert "jobs done: 7 of 14" in out
    assert "coevolution NF n=2 seed=1: generation 1 of 3 (step 3 of 8)" in out
    assert "time spent: 1 min 26 s of CPU in 6 finished jobs" in out  # 85.89 s
    assert "time left: 7 jobs, 1,328 simulations" in out
    assert "about 41 s of CPU (30 s to 1 min 10 s): on 2 cores about 32 s (22 s to 43 s); a run ~ 1 s + 10 ms per simulation" in out
    assert main(["status", "--config", str(config), "--cores", "2", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["jobs"]["coevolution"] == {"done": 6, "total": 8}
    assert data["time_left"]["cpu"]["seconds"] == pytest.approx([40.80, 30.04, 69.59])
    assert data["time_left"]["cpu"]["wall_s_on_cores"] == pytest.approx([32.28, 21.52, 43.04])
    assert [r["state"] for r in data["runs"] if r["run"] == "NF n=2 seed=1"] == ["started"]


def test_nothing_finished_yet_says_so(tmp_path):
    res = tmp_path / "results"
    cfg = syn.make_study(res, seeds=(0,), generations=2, strategies=("NF",), n_values=(1,), afpo_seeds=(0,))
    for d in (layout.coevolution_run_dir(res, "NF", 1, 0), layout.afpo_run_dir(res, 0)):
        (d / layout.BEST_JSON).unlink()  # both started, neither finished
    st = studystatus.study_status(syn.study(cfg))
    assert st.left == {"cpu": None, "wall": None}
    assert "no finished run has a benchmark file yet" in studystatus.format_status(st, cores=2)


def test_a_finished_study_has_no_time_left(study_dir):
    res, study, _ = study_dir
    for s, n, k in (("NF", 2, 1), ("NW", 2, 1)):
        run = layout.coevolution_run_dir(res, s, n, k)
        run.mkdir(parents=True, exist_ok=True)
        _finish(run)
    for directory, names in ((layout.robustness_dir(res), layout.ROBUSTNESS_FILES), (layout.stats_dir(res), [layout.SUMMARY_MD]),
                             (layout.figures_dir(res), layout.figure_names(study))):
        directory.mkdir(parents=True, exist_ok=True)
        for name in names:
            (directory / name).write_bytes(b"")
    for method in layout.VIEWER_METHODS:
        layout.viewer_page(res, method).write_bytes(b"")
    st = studystatus.study_status(study, res)
    assert all(d == t for d, t in st.jobs_by_rule().values())
    assert st.left["cpu"].jobs == 0 and st.left["cpu"].seconds == (0, 0, 0)
    assert "time left: none, every job is done" in studystatus.format_status(st, cores=2)


def test_an_unsampled_job_has_no_cpu_time_but_its_wall_time(tmp_path):
    """Snakemake writes cpu_time 0 for a job that ends before its first sample: no CPU measurement, not a free job."""
    _benchmark(tmp_path, "stats", 0.0, wall=1.78)
    bench = studystatus.read_benchmark(tmp_path / layout.BENCHMARKS / "stats.tsv")
    assert (bench.cpu_s, bench.wall_s) == (0.0, 1.78)
    assert studystatus.job_seconds(bench, "cpu") is None and studystatus.job_seconds(bench, "wall") == 1.78
    assert studystatus.time_spent(tmp_path) == (0.0, pytest.approx(1.78), 1)


def test_bad_files_are_errors_naming_them(tmp_path):
    bad = tmp_path / "bench.tsv"
    bad.write_text("s\tcpu_time\n1.0\tlots\n", encoding="utf-8")
    with pytest.raises(ValueError, match=r"bench.tsv: line 2: cpu_time 'lots' is not a number"):
        studystatus.read_benchmark(bad)
    bad.write_text("hello\n", encoding="utf-8")
    with pytest.raises(ValueError, match=r"bench.tsv: not a Snakemake benchmark file"):
        studystatus.read_benchmark(bad)
    gens = tmp_path / "generations.tsv"
    gens.write_text("half_step\tgeneration\twall_s\nx\t0\t0.1\n", encoding="utf-8")
    with pytest.raises(ValueError, match=r"generations.tsv: not a generations.tsv of softcoevo"):
        studystatus.read_progress(gens)


def test_no_results_directory_is_a_clear_error(tmp_path, capsys):
    cfg = syn.make_study(tmp_path / "absent-results", seeds=(0,), generations=1, strategies=("NF",), n_values=(1,))
    shutil.rmtree(tmp_path / "absent-results")
    import yaml

    config = tmp_path / "c.yaml"
    config.write_text(yaml.safe_dump(cfg), encoding="utf-8")
    assert main(["status", "--config", str(config)]) == 2
    assert "absent-results: no results directory" in capsys.readouterr().err


def test_the_benchmark_paths_are_the_workflows():
    """A run's benchmark file is benchmarks/<run dir>.tsv and another job's benchmarks/<rule>.tsv, as the
    workflow's rules declare them (read from workflow/rules/*.smk)."""
    import re

    rules = Path(__file__).resolve().parents[1] / "workflow" / "rules"
    declared = set()
    for smk in rules.glob("*.smk"):
        declared |= set(re.findall(r'f"\{BENCHMARKS\}/([^"]+)\.tsv"', smk.read_text(encoding="utf-8")))
    expected = {"coevolution/{{strategy}}/n{{n}}/seed{{seed}}", "afpo/seed{{seed}}", "robustness",
                "methods_robustness", "stats", "figures", "viewer_{{method}}", "environments",
                "environments/{{preset}}/coevolution/{{strategy}}/n{{n}}/seed{{seed}}"}
    assert declared == expected
    assert layout.COEVOLUTION_RUN.replace("{", "{{").replace("}", "}}") in declared
    assert layout.AFPO_RUN.replace("{", "{{").replace("}", "}}") in declared
    assert layout.ENVIRONMENT_RESULTS.replace("{", "{{").replace("}", "}}") + "/" + layout.COEVOLUTION_RUN.replace(
        "{", "{{").replace("}", "}}") in declared


def test_the_environment_studys_runs_are_counted_in_their_presets_lengths(tmp_path):
    """The runs evolved in the other presets: listed under their rule, each run's simulations the main study's
    count scaled by its preset's simulated time over the main one's (estimate counts them so)."""
    from softcoevo import estimate
    from softcoevo.environments import environment_config

    res = tmp_path / "results"
    cfg = syn.make_study(res, seeds=(0,), generations=2, strategies=("NF",), n_values=(2,), afpo_seeds=(0,))
    cfg["environments"] = {"presets": ["paper", "bench"], "strategy": "NF", "n": 2}
    study = syn.study(cfg)
    st = studystatus.study_status(study)
    env = [r for r in st.runs if r.rule == "environment_coevolution"]
    assert [(r.label, r.state) for r in env] == [("bench: NF n=2 seed=0", "missing")]
    factor = estimate.duration_factor(environment_config(study, "bench")) / estimate.duration_factor(study)
    assert factor > 1  # the bench preset settles first
    assert env[0].simulations == round((625 + 5 * 50 + 1) * factor)
    rules = {e.rule: e for e in estimate.study_simulations(study)}
    assert env[0].simulations == rules["environment_coevolution"].simulations
    assert st.jobs_by_rule()["environments"] == (0, 1)
