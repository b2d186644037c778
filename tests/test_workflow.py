"""Tests of the Snakemake workflow: dry-run plans, config validation before any job, the config the
commands receive, and (slow) the smoke study run through a cluster executor with one job per rule.

Every run happens in a scratch directory that mirrors the repository layout with symlinks, so that
the tests never touch the checkout's .snakemake/ or results/.
"""

from __future__ import annotations

import contextlib
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from softcoevo import estimate, layout
from softcoevo import studyconfig
from terminal import default_sigint

REPO = Path(__file__).resolve().parents[1]
SNAKEMAKE = [sys.executable, "-m", "snakemake"]


@pytest.fixture()
def workdir(tmp_path: Path) -> Path:
    """A working directory laid out like the repository (symlinks to its workflow files)."""
    for name in ("Snakefile", "workflow", "config", "profiles"):
        (tmp_path / name).symlink_to(REPO / name)
    return tmp_path


def snakemake(workdir: Path, *args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run(
        [*SNAKEMAKE, *args], cwd=workdir, capture_output=True, text=True, timeout=timeout,
        env={**os.environ, "PYTHONUNBUFFERED": "1"},
    )


def job_counts(output: str) -> dict[str, int]:
    """The 'Job stats' table of a Snakemake plan as {rule: count}."""
    match = re.search(r"Job stats:\njob\s+count\n[- ]+\n(.*?)\ntotal\s+(\d+)", output, re.S)
    assert match, f"no job stats table in:\n{output[-3000:]}"
    counts = {}
    for line in match.group(1).splitlines():
        rule, count = line.split()
        counts[rule] = int(count)
    assert sum(counts.values()) == int(match.group(2))
    return counts


def written_config(workdir: Path, used: str, *args: str) -> dict:
    """The config file that a plan's commands name. A dry run writes none, so the workflow is parsed once
    more as a run parses it (--list-rules, which runs no job) with the same arguments."""
    res = snakemake(workdir, "--list-rules", *args)
    assert res.returncode == 0, res.stderr[-3000:]
    return yaml.safe_load((workdir / used).read_text(encoding="utf-8"))


def write_config(workdir: Path, data: dict, name: str = "test.yaml") -> str:
    path = workdir / name
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return name


def test_paper_config_plans_the_full_study(workdir: Path) -> None:
    res = snakemake(workdir, "-n", "--configfile", "config/paper.yaml", "--quiet", "rules")
    assert res.returncode == 0, res.stderr
    # 4 strategies x 5 n values x 10 seeds, 10 AFPO seeds, one robustness, methods_robustness, stats, figures
    # job, two viewer pages
    assert job_counts(res.stdout + res.stderr) == {
        "coevolution": 200, "afpo": 10, "robustness": 1, "methods_robustness": 1, "stats": 1, "figures": 1,
        "viewer": 2, "all": 1,
    }


def test_slurm_profile_plans_the_paper_study_with_runtime_requests(workdir: Path) -> None:
    res = snakemake(workdir, "-n", "--profile", "profiles/slurm", "--configfile", "config/paper.yaml")
    out = res.stdout + res.stderr
    assert res.returncode == 0, out[-3000:]
    assert job_counts(out)["coevolution"] == 200
    # NFW n=10: 25*25 + 401*25*20 + 1 = 201,126 simulations x 0.02 s x 3 / 60 = 201.13 -> 202 minutes
    block = re.search(r"rule coevolution:\n(?:    .*\n)*?    wildcards: strategy=NFW, n=10, seed=3\n(?:    .*\n)*?"
                      r"    resources: (.*)", out)
    assert block, "no plan for NFW n=10 seed 3"
    assert "runtime=202" in block.group(1) and "mem_mb=1500" in block.group(1)


def test_runtime_requests_scale_with_the_simulated_time(workdir: Path) -> None:
    # 0.7 s instead of the preset's 0.07 s: ten times the steps, ten times the minutes (202 -> 2012)
    res = snakemake(workdir, "-n", "--profile", "profiles/slurm", "--configfile", "config/paper.yaml",
                    "--config", "physics={preset: paper, stop_time_s: 0.7}")
    out = res.stdout + res.stderr
    assert res.returncode == 0, out[-3000:]
    block = re.search(r"rule coevolution:\n(?:    .*\n)*?    wildcards: strategy=NFW, n=10, seed=3\n(?:    .*\n)*?"
                      r"    resources: (.*)", out)
    assert block and "runtime=2012," in block.group(1) + ",", block.group(1) if block else out[-3000:]


def test_plan_calls_the_cli_with_the_contract_forms(workdir: Path) -> None:
    res = snakemake(workdir, "-n", "-p", "--configfile", "config/smoke.yaml")
    assert res.returncode == 0, res.stderr
    out = res.stdout + res.stderr
    used = re.search(r"softcoevo coevolve --config (\S+) ", out).group(1)
    # The file every command receives is the validated smoke config with all defaults filled in.
    received = written_config(workdir, used, "--configfile", "config/smoke.yaml")
    with open(REPO / "config/smoke.yaml", encoding="utf-8") as fh:
        assert received == studyconfig.from_mapping(yaml.safe_load(fh)).as_dict()
    res_dir = "results/smoke"
    assert (
        f"softcoevo coevolve --config {used} --strategy NFW --n 2 --seed 1 "
        f"--out {res_dir}/coevolution/NFW/n2/seed1 --threads 1" in out
    )
    assert f"softcoevo afpo --config {used} --seed 2 --out {res_dir}/afpo/seed2 --threads 1" in out
    coev_best = " ".join(
        f"{res_dir}/coevolution/NF/n{n}/seed{k}/best.json" for n in (1, 2) for k in (0, 1, 2)
    )
    afpo_best = " ".join(f"{res_dir}/afpo/seed{k}/best.json" for k in (0, 1, 2))
    assert (
        f"softcoevo robustness --config {used} --coevolution {coev_best} --afpo {afpo_best} "
        f"--out {res_dir}/robustness --threads 1" in out
    )
    assert f"softcoevo stats --config {used} --results {res_dir} --out {res_dir}/stats" in out
    assert f"softcoevo figures --config {used} --results {res_dir} --out {res_dir}/figures" in out


def test_config_overrides_reach_the_commands(workdir: Path) -> None:
    res = snakemake(
        workdir, "-n", "-p", "--configfile", "config/smoke.yaml",
        "--config", "coevolution={generations: 4, seeds: [5]}", "results_dir=out",
    )
    assert res.returncode == 0, res.stderr
    out = res.stdout + res.stderr
    used = re.search(r"softcoevo coevolve --config (\S+) ", out).group(1)
    assert used.startswith("out/configs/config-")
    received = written_config(workdir, used, "--configfile", "config/smoke.yaml",
                              "--config", "coevolution={generations: 4, seeds: [5]}", "results_dir=out")
    assert received["coevolution"]["generations"] == 4
    assert received["coevolution"]["seeds"] == [5]
    # keys of the same section not named by the override keep the config file's values
    assert received["coevolution"]["strategies"] == ["NF", "NFW"]
    assert received["coevolution"]["population_size"] == 6
    assert job_counts(out)["coevolution"] == 2 * 2 * 1


def test_configfile_replaces_the_default_config(workdir: Path) -> None:
    name = write_config(workdir, {"results_dir": "only", "coevolution": {"strategies": ["NR"], "n_values": [2]},
                                     "robustness": {"strategy": "NR"}})
    res = snakemake(workdir, "-n", "-p", "--configfile", name)
    assert res.returncode == 0, res.stderr
    used = re.search(r"softcoevo coevolve --config (\S+) ", res.stdout + res.stderr).group(1)
    received = written_config(workdir, used, "--configfile", name)
    # schema defaults (the paper's numbers), not config/config.yaml's small values
    assert received["coevolution"]["generations"] == 200
    assert received["coevolution"]["seeds"] == list(range(10))
    assert received["afpo"]["population_size"] == 50
    assert job_counts(res.stdout + res.stderr)["coevolution"] == 10


def test_default_config_keeps_the_study_shape(workdir: Path) -> None:
    res = snakemake(workdir, "-n", "--quiet", "rules")
    assert res.returncode == 0, res.stderr
    with open(REPO / "config/config.yaml", encoding="utf-8") as fh:
        cfg = studyconfig.from_mapping(yaml.safe_load(fh))
    assert sorted(cfg.coevolution.strategies) == ["NF", "NFW", "NR", "NW"]
    assert sorted(cfg.coevolution.n_values) == [1, 2, 3, 5, 10]
    counts = job_counts(res.stdout + res.stderr)
    assert counts["coevolution"] == 4 * 5 * len(cfg.coevolution.seeds)
    assert counts["afpo"] == len(cfg.afpo.seeds)
    assert counts["robustness"] == counts["methods_robustness"] == counts["stats"] == counts["figures"] == 1


BAD_CONFIGS = [
    pytest.param({"coevolution": {"strategies": ["NF", "NX"]}}, "coevolution.strategies.1", id="unknown-strategy"),
    pytest.param({"coevolution": {"population_size": 8, "n_values": [1, 5]}}, "coevolution.n_values",
                 id="n-too-large-for-NFW"),
    pytest.param({"encoding": {"sam_neat_config": "config/neat/missing.cfg"}}, "encoding.sam_neat_config",
                 id="missing-neat-file"),
    pytest.param({"afpo": {"generations": "ten"}}, "afpo.generations", id="wrong-type"),
    pytest.param({"stats": {"alpha": 0.05, "colour": "red"}}, "stats", id="unknown-key"),
    pytest.param({"robustness": {"strategy": "NR"}, "coevolution": {"strategies": ["NF"]}},
                 "robustness.strategy", id="robustness-strategy-not-run"),
]


@pytest.mark.parametrize(("override", "key"), BAD_CONFIGS)
def test_bad_config_stops_before_any_job(workdir: Path, override: dict, key: str) -> None:
    with open(REPO / "config/smoke.yaml", encoding="utf-8") as fh:
        data = yaml.safe_load(fh)
    for section, values in override.items():
        data.setdefault(section, {}).update(values)
    data["results_dir"] = "bad-results"
    name = write_config(workdir, data)
    res = snakemake(workdir, "--cores", "1", "--configfile", name)
    out = res.stdout + res.stderr
    assert res.returncode != 0
    assert f"key '{key}'" in out, out[-2000:]
    assert "Job stats" not in out and "rule coevolution" not in out
    assert not (workdir / "bad-results").exists()


def test_unchanged_config_writes_one_config_file(workdir: Path) -> None:
    # --list-rules parses the workflow as a run does (a dry run writes nothing: see the next test)
    for _ in range(2):
        assert snakemake(workdir, "--list-rules", "--configfile", "config/smoke.yaml").returncode == 0
    files = list((workdir / "results/smoke/configs").glob("config-*.yaml"))
    assert len(files) == 1
    other = snakemake(workdir, "--list-rules", "--configfile", "config/smoke.yaml", "--config", "stats={alpha: 0.01}")
    assert other.returncode == 0
    assert len(list((workdir / "results/smoke/configs").glob("config-*.yaml"))) == 2


@pytest.mark.parametrize("configfile", ["config/smoke.yaml", "config/environments-small.yaml"])
def test_dry_run_writes_nothing_into_results_dir(workdir: Path, configfile: str) -> None:
    """`snakemake -n` plans (and prints the commands with the config file they would read) but creates
    nothing under results_dir, not even the config files of the environment study's presets."""
    res = snakemake(workdir, "-n", "-p", "--configfile", configfile, "--config", "results_dir=planned")
    assert res.returncode == 0, res.stderr[-3000:]
    assert "coevolution" in job_counts(res.stdout)
    assert re.search(r"softcoevo coevolve --config planned/configs/config-[0-9a-f]{16}\.yaml ", res.stdout)
    assert not (workdir / "planned").exists()


def _comparable_outputs(run_dir: Path) -> dict[str, object]:
    """A run's reproducible outputs (runio: everything but generations.tsv's wall_s column and
    run.json's execution section)."""
    rows = [line.split("\t") for line in (run_dir / "generations.tsv").read_text().splitlines()]
    wall = rows[0].index("wall_s")
    return {
        "generations": [r[:wall] + r[wall + 1:] for r in rows],
        "best.json": (run_dir / "best.json").read_bytes(),
        "best.vxa": (run_dir / "best.vxa").read_bytes(),
        "genomes.json": (run_dir / "genomes.json").read_bytes(),
    }


@pytest.mark.slow
def test_interrupted_workflow_resumes_without_redoing_finished_runs(tmp_path: Path) -> None:
    import signal
    import time

    dirs = {}
    for name in ("reference", "interrupted"):
        d = tmp_path / name
        d.mkdir()
        for link in ("Snakefile", "workflow", "config", "profiles"):
            (d / link).symlink_to(REPO / link)
        dirs[name] = d
    data = yaml.safe_load((REPO / "config/smoke.yaml").read_text())
    # Enough half-steps (41) that the second run is still going when the interrupt arrives, however fast
    # the engine is: it is interrupted between half-step 3 and 9.
    data["coevolution"].update(strategies=["NF"], n_values=[1, 5], seeds=[0], generations=20, population_size=20)
    data["results_dir"] = "res"
    targets = ["res/coevolution/NF/n1/seed0/best.json", "res/coevolution/NF/n5/seed0/best.json"]
    args = ["--cores", "1", *targets, "--configfile", "test.yaml"]
    for d in dirs.values():
        write_config(d, data)

    ref = snakemake(dirs["reference"], *args, timeout=600)
    assert ref.returncode == 0, ref.stderr[-3000:]

    # Interrupt (Ctrl-C) once the first run is finished and the second is half-way.
    work = dirs["interrupted"]
    proc = subprocess.Popen([*SNAKEMAKE, *args], cwd=work, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, start_new_session=True, preexec_fn=default_sigint)
    first_done = second = None
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and proc.poll() is None:
        done = [t for t in targets if (work / t).exists()]
        if len(done) == 1:
            first_done = done[0]
            second = Path(targets[1 - targets.index(first_done)]).parent
            log = work / "res/logs/coevolution/NF" / second.parent.name / "seed0.log"
            if log.exists() and re.search(r"\] [3-9]/41 ", log.read_text()):
                break
        time.sleep(0.05)
    assert proc.poll() is None and first_done, "the workflow finished before it could be interrupted"
    os.killpg(proc.pid, signal.SIGINT)
    proc.communicate(timeout=120)
    assert not (work / second / "best.json").exists() and (work / second / "checkpoint.json").exists()
    first_mtime = (work / first_done).stat().st_mtime_ns

    again = snakemake(work, *args, timeout=600)
    out = again.stdout + again.stderr
    assert again.returncode == 0, out[-3000:]
    assert job_counts(out) == {"coevolution": 1}  # the finished run is not redone
    assert (work / first_done).stat().st_mtime_ns == first_mtime
    log = (work / "res/logs/coevolution/NF" / second.parent.name / "seed0.log").read_text()
    assert "resuming the interrupted attempt" in log and "resuming after half-step" in log
    for t in targets:
        run = Path(t).parent
        assert _comparable_outputs(work / run) == _comparable_outputs(dirs["reference"] / run), run


@pytest.mark.slow
def test_two_checkouts_on_one_results_dir_share_the_runs(tmp_path: Path) -> None:
    """Two checkouts whose configs name one absolute results_dir: the second invocation's job finds the
    run being written by the first, waits for it and takes the finished run; neither fails, the run is
    computed once (one session in run.json) and its outputs are complete and as the run wrote them."""
    import json
    import time

    results = tmp_path / "shared-results"
    dirs = {}
    for name in ("first", "second"):
        d = tmp_path / name
        d.mkdir()
        for link in ("Snakefile", "workflow", "config", "profiles"):
            (d / link).symlink_to(REPO / link)
        dirs[name] = d
    data = yaml.safe_load((REPO / "config/smoke.yaml").read_text())
    data["coevolution"].update(strategies=["NF"], n_values=[1], seeds=[0], generations=20, population_size=20)
    data["results_dir"] = str(results)
    run = results / "coevolution/NF/n1/seed0"
    args = ["--cores", "1", str(run / "best.json"), "--configfile", "test.yaml"]
    for d in dirs.values():
        write_config(d, data)

    import signal

    log_path = results / "logs/coevolution/NF/n1/seed0.log"

    def log_text() -> str:
        return log_path.read_bytes().decode("utf-8", "replace") if log_path.is_file() else ""

    # the first invocation in a session of its own, so that its job can be paused as a whole: however fast
    # the machine, the run is still being written while the second invocation's job arrives
    first = subprocess.Popen([*SNAKEMAKE, *args], cwd=dirs["first"], stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, text=True, start_new_session=True)
    second = None
    try:
        deadline = time.monotonic() + 300
        while not (run / layout.CHECKPOINT_JSON).is_file():  # the first job holds the run's lock and is writing
            assert first.poll() is None and time.monotonic() < deadline, first.communicate()[0][-3000:]
            time.sleep(0.05)
        os.killpg(first.pid, signal.SIGSTOP)
        second = subprocess.Popen([*SNAKEMAKE, *args], cwd=dirs["second"], stdout=subprocess.PIPE,
                                  stderr=subprocess.STDOUT, text=True, env={**os.environ, "PYTHONUNBUFFERED": "1"})
        deadline = time.monotonic() + 300
        while "waiting for it to finish" not in log_text():
            assert second.poll() is None and time.monotonic() < deadline, second.communicate()[0][-3000:]
            time.sleep(0.05)
        os.killpg(first.pid, signal.SIGCONT)
        first_out = first.communicate(timeout=900)[0]
        second_out = second.communicate(timeout=900)[0]
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(first.pid, signal.SIGCONT)
            os.killpg(first.pid, signal.SIGKILL)
        if second is not None:
            second.kill()
    assert first.returncode == 0, first_out[-3000:]
    assert second.returncode == 0, second_out[-3000:]
    log = log_text()
    assert "is in use by process" in log and "waiting for it to finish" in log, log[-3000:]
    assert "with the same settings while this job waited: taking its run" in log
    assert all((run / name).is_file() for name in layout.RUN_FILES)
    info = json.loads((run / "run.json").read_text())
    assert len(info["execution"]["sessions"]) == 1, info["execution"]  # computed once, never resumed or redone
    assert not (run / layout.ATTEMPT_MARKER).exists()
    # both invocations count the run as done
    for d in dirs.values():
        plan = snakemake(d, *args, "-n")
        assert plan.returncode == 0 and "Nothing to be done" in plan.stdout + plan.stderr, plan.stdout[-2000:]


def _submissions(workdir: Path) -> list[dict[str, str]]:
    rows = []
    for line in (workdir / ".cluster-generic-test/submissions.tsv").read_text().splitlines():
        jobid, rule, threads, mem_mb, runtime, jobscript = line.split("\t")
        rows.append({"id": jobid, "rule": rule, "threads": threads, "mem_mb": mem_mb, "runtime": runtime})
    return rows


@pytest.mark.slow
def test_smoke_study_runs_through_a_cluster_executor(workdir: Path) -> None:
    res = snakemake(
        workdir, "--profile", "profiles/cluster-generic-test", "--configfile", "config/smoke.yaml",
        timeout=900,
    )
    out = res.stdout + res.stderr
    assert res.returncode == 0, out[-6000:]
    results = workdir / "results/smoke"
    for rel in [
        "stats/summary.md", "robustness/robustness.tsv", "robustness/offset_sets.npy", "robustness/sams.json",
        *[f"figures/{name}" for name in (
            "fig1_convergence.png", "fig1_convergence.pdf", "fig2_robustness.png", "fig2_robustness.pdf",
            "fig3_morphologies.png", "fig3_morphologies.pdf", "best_sam_animation.gif",
            "best_sam_phase_map.png", "best_sam_phase_map.pdf", "viewer_coevolution.html", "viewer_afpo.html",
        )],
        *[f"coevolution/{s}/n{n}/seed{k}/{f}" for s in ("NF", "NFW") for n in (1, 2) for k in (0, 1, 2)
          for f in ("best.json", "generations.tsv", "best.vxa", "genomes.json", "run.json")],
        *[f"afpo/seed{k}/best.json" for k in (0, 1, 2)],
    ]:
        assert (results / rel).stat().st_size > 0, rel

    # Every file the jobs left under the results directory is a declared output, log or benchmark of the
    # plan, or one of the bookkeeping files no rule may declare (docs/architecture.md): no rule writes
    # anything Snakemake does not know about.
    plan = snakemake(workdir, "-n", "--forceall", "--configfile", "config/smoke.yaml")
    assert plan.returncode == 0, plan.stderr[-3000:]
    declared = {workdir / p.strip() for line in re.findall(r"^\s+(?:output|log|benchmark): (.+)$", plan.stdout + plan.stderr, re.M)
                for p in line.split(",")}
    left = {p for p in results.rglob("*") if p.is_file()}
    bookkeeping = {p for p in left if p.name in ("checkpoint.json", ".lock") or p.parent == results / "configs"}
    assert left - bookkeeping == declared, sorted(str(p) for p in (left - bookkeeping) ^ declared)

    # The estimate counts every (SAM, controller) pair a run evaluates (simulated or cache hit) plus
    # the resimulation of the best SAM: compare with the runs' own bookkeeping.
    def evaluated(run_dir: Path) -> int:
        rows = [line.split("\t") for line in (run_dir / "generations.tsv").read_text().splitlines()]
        sims, hits = rows[0].index("n_simulations"), rows[0].index("n_cache_hits")
        return sum(int(r[sims]) + int(r[hits]) for r in rows[1:])

    for s in ("NF", "NFW"):
        for n in (1, 2):
            for k in (0, 1, 2):
                assert evaluated(results / f"coevolution/{s}/n{n}/seed{k}") + 1 == estimate.coevolution_simulations(
                    strategy=s, n=n, population_size=6, generations=1)
    for k in (0, 1, 2):
        assert evaluated(results / f"afpo/seed{k}") + 1 == estimate.afpo_simulations(population_size=6, generations=2)

    # Every rule ran as its own submitted job, with the threads and resources it declares.
    rows = _submissions(workdir)
    assert len({r["id"] for r in rows}) == len(rows)
    by_rule: dict[str, list[dict[str, str]]] = {}
    for r in rows:
        by_rule.setdefault(r["rule"], []).append(r)
    assert {k: len(v) for k, v in by_rule.items()} == {
        "coevolution": 12, "afpo": 3, "robustness": 1, "methods_robustness": 1, "stats": 1, "figures": 1, "viewer": 2,
    }
    smoke = studyconfig.load(REPO / "config/smoke.yaml")
    res_cfg = smoke.resources

    def runtime(sims: int) -> str:
        return str(estimate.runtime_minutes(
            sims, seconds_per_simulation=res_cfg.seconds_per_simulation, threads=1,
            safety_factor=res_cfg.runtime_safety_factor, minimum_minutes=res_cfg.min_runtime_minutes,
        ))

    expected = {
        "coevolution": ("1500", runtime(estimate.coevolution_simulations(
            strategy="NFW", n=2, population_size=6, generations=1))),
        "afpo": ("1500", runtime(estimate.afpo_simulations(population_size=6, generations=2))),
        "robustness": ("2000", runtime(estimate.robustness_simulations(
            n_controllers=20, n_sams=estimate.robustness_sam_count(smoke)))),
        "methods_robustness": ("2000", runtime(estimate.methods_robustness_simulations(smoke))),
        "stats": ("1000", "10"),
        "figures": ("2000", "20"),
        "viewer": ("1000", "10"),
    }
    for rule, (mem_mb, minutes) in expected.items():
        for r in by_rule[rule]:
            assert (r["threads"], r["mem_mb"], r["runtime"]) == ("1", mem_mb, minutes), r
    assert all((workdir / f".cluster-generic-test/status/{r['id']}").read_text().strip() == "0" for r in rows)

    # Rerunning parts: nothing is left to do; a statistics setting reruns only stats and figures;
    # -R figures rebuilds only the figures.
    again = snakemake(workdir, "-n", "--configfile", "config/smoke.yaml")
    assert again.returncode == 0 and "Nothing to be done" in again.stdout + again.stderr
    alpha = snakemake(workdir, "-n", "--configfile", "config/smoke.yaml", "--config", "stats={alpha: 0.01}")
    assert job_counts(alpha.stdout + alpha.stderr) == {"stats": 1, "figures": 1, "all": 1}
    figs = snakemake(workdir, "-n", "--configfile", "config/smoke.yaml", "-R", "figures")
    assert job_counts(figs.stdout + figs.stderr) == {"figures": 1, "all": 1}
    threads = snakemake(workdir, "-n", "--configfile", "config/smoke.yaml", "--config", "threads=2")
    assert "Nothing to be done" in threads.stdout + threads.stderr

    # The HTML report holds every figure and the summary with the claims table.
    rep = snakemake(workdir, "--configfile", "config/smoke.yaml", "--report", "report.html")
    assert rep.returncode == 0, (rep.stdout + rep.stderr)[-3000:]
    html = (workdir / "report.html").read_text(encoding="utf-8", errors="replace")
    for name in ("fig1_convergence.png", "fig2_robustness.png", "fig3_morphologies.png",
                 "best_sam_animation.gif", "best_sam_phase_map.png", "summary.md", "viewer_coevolution.html",
                 "viewer_afpo.html"):
        assert name in html, name


def test_lint_reports_only_the_declined_conda_advice(workdir: Path) -> None:
    res = snakemake(workdir, "--lint")
    findings = set(re.findall(r"^\s+\* (.+?):?$", res.stdout + res.stderr, re.M))
    assert findings == {"Specify a conda environment or container for each rule."}, findings


def _schema_keys(props: dict, prefix: str = "") -> list[str]:
    keys = []
    for name, sub in props.items():
        keys.append(prefix + name)
        if sub.get("type") == "object" and "properties" in sub:
            keys += _schema_keys(sub["properties"], prefix + name + ".")
    return keys


def test_config_readme_documents_every_schema_key() -> None:
    schema = yaml.safe_load((REPO / "src/softcoevo/config.schema.yaml").read_text(encoding="utf-8"))
    readme = (REPO / "config/README.md").read_text(encoding="utf-8")
    keys = _schema_keys(schema["properties"])
    assert "coevolution.population_size" in keys and "resources.seconds_per_simulation" in keys
    missing = [k for k in keys if f"`{k}`" not in readme]
    assert not missing, f"config/README.md does not document {missing}"
    for sub in [s for s in schema["properties"].values() if s.get("type") == "object"]:
        for name, leaf in sub.get("properties", {}).items():
            assert leaf.get("description"), f"schema key {name} has no description"


@pytest.mark.slow
def test_paths_with_spaces_and_shell_metacharacters_reach_the_commands_verbatim(tmp_path: Path) -> None:
    """Every path in a rule's shell command is quoted: a checkout path with a space and a results_dir
    holding shell syntax give a complete study, under exactly that name, and nothing else runs."""
    checkout = tmp_path / "check out"
    checkout.mkdir()
    for name in ("Snakefile", "workflow", "config", "profiles"):
        (checkout / name).symlink_to(REPO / name)
    results = "results/i$(touch STRAY)x `touch STRAY2` ;y"
    cfg = write_config(checkout, {
        "results_dir": results,
        "coevolution": {"strategies": ["NF"], "n_values": [1, 2], "seeds": [0, 1, 2], "generations": 1, "population_size": 4},
        "afpo": {"seeds": [0], "generations": 1, "population_size": 4},
        "robustness": {"n_controllers": 4, "strategy": "NF", "published_sams": "absent.json"},
    })
    res = snakemake(checkout, "--cores", "2", "--configfile", cfg, timeout=900)
    assert res.returncode == 0, (res.stdout + res.stderr)[-6000:]
    assert (checkout / results / "stats/summary.md").is_file()
    assert (checkout / results / "figures/fig1_convergence.png").is_file()
    stray = [p for p in tmp_path.rglob("STRAY*")] + [p for p in Path.cwd().glob("STRAY*")]
    assert stray == []
