"""Where a running (or finished) study stands: jobs done, each running run's generation, CPU spent, time left.

Why: a study of hours shows only Snakemake's "23 of 70 steps done"; each run's log has an ETA, but
nothing adds them up. This module reads what the study has written so far, without touching it:

- a run is *finished* when its five outputs exist, *started* when it has a ``generations.tsv`` (the run
  writes one row per completed step with its checkpoint), else *missing*;
- the other jobs are done when their outputs exist (layout names them);
- CPU time is the ``cpu_time`` of Snakemake's benchmark files (``benchmarks/<job>.tsv``, written when a
  job ends; workflow/rules/*.smk), the wall time ``s`` of a job too short for Snakemake to sample; a
  started run's time so far is the sum of its rows' ``wall_s``;
- the time left is the simulations left (``estimate``'s count of each run, less the steps done) times
  the CPU cost per simulation that the finished runs' benchmark files show. That cost differs between
  runs (cache hits, strategy, n, the machine's load), so the estimate is given with the range that the
  lowest and the highest of those costs give, and it says how many runs it rests on. The jobs that
  run no simulations (statistics, the viewer pages) add time that is not in it.
"""

from __future__ import annotations

import csv
import math
import statistics
import time
from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from softcoevo import estimate, layout

if TYPE_CHECKING:
    from softcoevo.studyconfig import StudyConfig

FINISHED, STARTED, MISSING = "finished", "started", "missing"


@dataclass(frozen=True)
class RunStatus:
    """One evolution run of the study and how far it got."""

    rule: str  # coevolution, afpo or environment_coevolution: the workflow rule that runs it
    label: str
    run_dir: Path
    group: str  # runs of one group have alike costs per simulation: the strategy, or afpo
    state: str
    steps_done: int  # rows of generations.tsv (the initial evaluation is the first)
    steps_total: int
    generation: int | None  # of the last row
    generations: int
    simulations: int  # the whole run's (estimate's upper bound)
    simulations_left: int
    benchmark: Benchmark | None  # of its finished job, None without one
    wall_so_far_s: float  # the rows' wall_s
    updated: float | None  # mtime of generations.tsv

    @property
    def cost_per_simulation(self) -> float | None:
        """CPU seconds per counted simulation of the finished job (None without a benchmark file)."""
        if self.benchmark is None or self.state != FINISHED or self.simulations <= 0:
            return None
        return self.benchmark.seconds / self.simulations


@dataclass(frozen=True)
class JobStatus:
    """One job that is not an evolution run (robustness, statistics, figures, ...)."""

    rule: str
    done: bool
    simulations: int
    benchmark: Benchmark | None


@dataclass(frozen=True)
class TimeLeft:
    """CPU seconds left: the median cost's estimate and the range of the lowest and highest costs."""

    simulations: int
    cpu_s: float
    cpu_low_s: float
    cpu_high_s: float
    costs: int  # finished runs the costs come from
    cost_low: float
    cost_median: float
    cost_high: float
    longest_job_s: tuple[float, float, float]  # the largest job left (estimate, low, high): no wall time is shorter

    def wall_s(self, cores: int) -> tuple[float, float, float]:
        """(estimate, low, high) wall seconds on ``cores`` cores, one job per core (the workflow's threads: 1)."""
        mid, low, high = (max(c / cores, longest) for c, longest in
                          zip((self.cpu_s, self.cpu_low_s, self.cpu_high_s), self.longest_job_s))
        return mid, low, high


@dataclass(frozen=True)
class StudyStatus:
    results: Path
    runs: list[RunStatus]
    jobs: list[JobStatus]
    cpu_spent_s: float  # every benchmark file under the results directory
    benchmark_files: int
    unsampled_files: int  # of them, the jobs too short for Snakemake to sample their CPU time (their wall time counts)
    left: TimeLeft | None = field(default=None)

    def jobs_by_rule(self) -> dict[str, tuple[int, int]]:
        """rule -> (done, total), in the workflow's order."""
        out: dict[str, list[int]] = {}
        for r in self.runs:
            out.setdefault(r.rule, [0, 0])
            out[r.rule][0] += r.state == FINISHED
            out[r.rule][1] += 1
        for j in self.jobs:
            out.setdefault(j.rule, [0, 0])
            out[j.rule][0] += j.done
            out[j.rule][1] += 1
        return {k: (v[0], v[1]) for k, v in out.items()}


# -- reading what the study wrote --------------------------------------------------------------------
def benchmark_path(results: str | Path, job: str) -> Path:
    """Snakemake's benchmark file of a job: ``benchmarks/<job>.tsv``, where a run's job is its run directory
    relative to the results directory and another job is its rule's name (workflow/rules/*.smk)."""
    return Path(results) / layout.BENCHMARKS / f"{job}.tsv"


@dataclass(frozen=True)
class Benchmark:
    """What a Snakemake benchmark file says of its job (summed over repeats)."""

    cpu_s: float | None  # None where Snakemake wrote NA
    wall_s: float

    @property
    def seconds(self) -> float:
        """The job's CPU time; its wall time where Snakemake measured none. Snakemake samples the job's
        processes a few times a second, so a job that ends before its first sample shows a CPU time of 0."""
        return self.cpu_s if self.cpu_s else self.wall_s

    @property
    def sampled(self) -> bool:
        return bool(self.cpu_s)


def _seconds(path: Path, line: int, column: str, text: str) -> float | None:
    text = text.strip()
    if text in ("NA", "-", ""):
        return None
    try:
        value = float(text)
    except ValueError:
        raise ValueError(f"{path}: line {line}: {column} {text!r} is not a number") from None
    if not math.isfinite(value) or value < 0:
        raise ValueError(f"{path}: line {line}: {column} {text!r} is not a time")
    return value


def read_benchmark(path: Path) -> Benchmark | None:
    """A Snakemake benchmark file's times; None when it is absent. A file that is not one is an error naming it."""
    if not path.is_file():
        return None
    rows = list(csv.DictReader(path.read_text(encoding="utf-8").splitlines(), delimiter="\t"))
    if not rows or "cpu_time" not in rows[0] or "s" not in rows[0]:
        raise ValueError(f"{path}: not a Snakemake benchmark file (no s and cpu_time columns)")
    cpu: float | None = 0.0
    wall = 0.0
    for i, row in enumerate(rows, 2):
        w = _seconds(path, i, "s", row.get("s") or "")
        if w is None:
            raise ValueError(f"{path}: line {i}: no wall time (s)")
        wall += w
        c = _seconds(path, i, "cpu_time", row.get("cpu_time") or "")
        cpu = None if c is None or cpu is None else cpu + c
    return Benchmark(cpu, wall)


def read_progress(path: Path) -> tuple[int, int | None, int | None, float]:
    """(rows, the last row's step, its generation, the rows' summed wall_s) of a run's generations.tsv."""
    rows = list(csv.DictReader(path.read_text(encoding="utf-8").splitlines(), delimiter="\t"))
    if not rows:
        return 0, None, None, 0.0
    step_column = "half_step" if "half_step" in rows[0] else "generation"
    try:
        last = rows[-1]
        wall = sum(float(r["wall_s"]) for r in rows)
        return len(rows), int(last[step_column]), int(last["generation"]), wall
    except (KeyError, TypeError, ValueError) as exc:
        raise ValueError(f"{path}: not a generations.tsv of softcoevo ({exc})") from None


def _run(results: Path, rule: str, run_dir: Path, label: str, group: str, *, steps_total: int,
         generations: int, simulations: int, left_after: Any) -> RunStatus:
    """A run's status; ``left_after(step)`` gives its simulations left once ``step`` is done."""
    tsv = run_dir / layout.GENERATIONS_TSV
    rel = run_dir.relative_to(results).as_posix()
    bench = read_benchmark(benchmark_path(results, rel))
    if all((run_dir / f).is_file() for f in layout.RUN_FILES):
        rows, _, generation, wall = read_progress(tsv)
        return RunStatus(rule, label, run_dir, group, FINISHED, rows, steps_total, generation, generations,
                         simulations, 0, bench, wall, tsv.stat().st_mtime)
    if tsv.is_file():
        rows, step, generation, wall = read_progress(tsv)
        left = simulations if step is None else left_after(step)
        return RunStatus(rule, label, run_dir, group, STARTED, rows, steps_total, generation, generations,
                         simulations, left, None, wall, tsv.stat().st_mtime)
    return RunStatus(rule, label, run_dir, group, MISSING, 0, steps_total, None, generations, simulations,
                     simulations, None, 0.0, None)


def _coevolution_run(results: Path, rule: str, run_dir: Path, strategy: str, n: int, seed: int, *,
                     population: int, generations: int, scale: float = 1.0) -> RunStatus:
    from softcoevo.coevolution.collaborators import collaborator_count
    from softcoevo.coevolution.loop import n_half_steps

    total = estimate.coevolution_simulations(strategy=strategy, n=n, population_size=population, generations=generations)
    half_steps = n_half_steps(generations)
    per_half_step = population * collaborator_count(strategy, n)
    # after half-step h (0 is the initial evaluation): the half-steps h+1..half_steps and the best SAM's resimulation
    return _run(results, rule, run_dir, f"{strategy} n={n} seed={seed}", strategy, steps_total=half_steps + 1,
                generations=generations, simulations=round(total * scale),
                left_after=lambda h: round(((half_steps - h) * per_half_step + 1) * scale))


def _afpo_run(results: Path, run_dir: Path, seed: int, *, population: int, generations: int) -> RunStatus:
    total = estimate.afpo_simulations(population_size=population, generations=generations)
    # after generation g (0 is the initial population): a clone per individual and a newcomer per generation left, and the resimulation
    return _run(results, "afpo", run_dir, f"seed={seed}", "afpo", steps_total=generations + 1, generations=generations,
                simulations=total, left_after=lambda g: (generations - g) * (population + 1) + 1)


def study_runs(study: StudyConfig, results: str | Path) -> list[RunStatus]:
    """Every evolution run the study plans (coevolution, AFPO, the environment study's), with its state."""
    results = Path(results)
    coev, afpo = study.coevolution, study.afpo
    runs = [_coevolution_run(results, "coevolution", layout.coevolution_run_dir(results, s, n, k), s, n, k,
                             population=coev.population_size, generations=coev.generations)
            for s, n, k in layout.planned_coevolution_runs(study)]
    runs += [_afpo_run(results, layout.afpo_run_dir(results, k), k, population=afpo.population_size,
                       generations=afpo.generations) for k in afpo.seeds]
    return runs + _environment_runs(study, results)


def _environment_runs(study: StudyConfig, results: Path) -> list[RunStatus]:
    """The environment study's runs in presets other than the config's own (counted in the main study's
    simulation lengths, as ``estimate`` counts them)."""
    from softcoevo.environments import EnvironmentStudy, environment_config, run_dir

    env = EnvironmentStudy.from_config(study)
    if env is None:
        return []
    base = estimate.duration_factor(study)
    out = []
    for preset in env.presets:
        if preset == env.home:
            continue
        scale = estimate.duration_factor(environment_config(study, preset)) / base
        for seed in env.seeds:
            run = _coevolution_run(results, "environment_coevolution", run_dir(results, env, preset, seed), env.strategy,
                                   env.n, seed, population=study.coevolution.population_size,
                                   generations=study.coevolution.generations, scale=scale)
            out.append(replace(run, label=f"{preset}: {run.label}"))
    return out


def _all_exist(directory: Path, names: Iterable[str]) -> bool:
    return all((directory / name).is_file() for name in names)


def study_jobs(study: StudyConfig, results: str | Path) -> list[JobStatus]:
    """The study's jobs that are not evolution runs, in the workflow's order, done when their outputs exist."""
    results = Path(results)
    sims = {e.rule: e.simulations for e in estimate.study_simulations(study)}
    done: list[tuple[str, bool]] = [("robustness", _all_exist(layout.robustness_dir(results), layout.ROBUSTNESS_FILES))]
    if study.methods_robustness.enabled:
        done.append(("methods_robustness", _all_exist(layout.methods_robustness_dir(results), [layout.METHODS_BODIES_TSV])))
    if "environments" in sims:
        done.append(("environments", _all_exist(layout.environments_dir(results), layout.ENVIRONMENT_FILES)))
    done.append(("stats", _all_exist(layout.stats_dir(results), [layout.SUMMARY_MD])))
    done.append(("figures", _all_exist(layout.figures_dir(results), layout.figure_names(study))))
    jobs = [JobStatus(rule, ok, sims.get(rule, 0), read_benchmark(benchmark_path(results, rule))) for rule, ok in done]
    for method in layout.VIEWER_METHODS:
        page = layout.viewer_page(results, method)
        jobs.append(JobStatus("viewer", page.is_file(), 0, read_benchmark(benchmark_path(results, page.stem))))
    return jobs


def cpu_spent(results: str | Path) -> tuple[float, int, int]:
    """(seconds, files, files without a sampled CPU time) of every Snakemake benchmark file under the results
    directory: each job's CPU time, or its wall time where Snakemake sampled none (:attr:`Benchmark.seconds`)."""
    root = Path(results) / layout.BENCHMARKS
    total, count, unsampled = 0.0, 0, 0
    for path in sorted(root.rglob("*.tsv")) if root.is_dir() else []:
        bench = read_benchmark(path)
        if bench is not None:
            total += bench.seconds
            count += 1
            unsampled += not bench.sampled
    return total, count, unsampled


# -- the estimate ----------------------------------------------------------------------------------
def time_left(runs: list[RunStatus], jobs: list[JobStatus]) -> TimeLeft | None:
    """CPU time of what is left, at the costs per simulation of the finished runs; None without any.

    A run left is costed at the runs of its own group (its strategy, or AFPO) where some have finished,
    else at all finished runs; the other jobs' simulations at all finished runs."""
    costs = [(r.group, c) for r in runs if (c := r.cost_per_simulation) is not None]
    if not costs:
        return None
    every = [c for _, c in costs]

    def pool(group: str | None) -> list[float]:
        return [c for g, c in costs if g == group] or every

    parts = [(r.simulations_left, pool(r.group)) for r in runs if r.simulations_left > 0]
    parts += [(j.simulations, every) for j in jobs if not j.done and j.simulations > 0]
    levels = [[s * statistics.median(p) for s, p in parts], [s * min(p) for s, p in parts], [s * max(p) for s, p in parts]]
    mid, low, high = (sum(level) for level in levels)
    longest = tuple(max(level, default=0.0) for level in levels)
    return TimeLeft(
        simulations=sum(s for s, _ in parts), cpu_s=mid, cpu_low_s=low, cpu_high_s=high,
        costs=len(every), cost_low=min(every), cost_median=statistics.median(every), cost_high=max(every),
        longest_job_s=longest,  # type: ignore[arg-type]
    )


def study_status(study: StudyConfig, results: str | Path | None = None) -> StudyStatus:
    """The status of the study's results directory (``results_dir`` of the config unless given)."""
    results = Path(results if results is not None else study.results_dir)
    if not results.is_dir():
        raise FileNotFoundError(f"{results}: no results directory (the study has not started, or set --results)")
    runs = study_runs(study, results)
    jobs = study_jobs(study, results)
    spent, files, unsampled = cpu_spent(results)
    return StudyStatus(results, runs, jobs, spent, files, unsampled, time_left(runs, jobs))


# -- the report ---------------------------------------------------------------------------------------
def duration(seconds: float) -> str:
    """``1 h 02 min``, ``3 min 05 s`` or ``42 s``."""
    s = int(round(seconds))
    if s >= 3600:
        return f"{s // 3600} h {s % 3600 // 60:02d} min"
    if s >= 60:
        return f"{s // 60} min {s % 60:02d} s"
    return f"{s} s"


def format_status(st: StudyStatus, *, cores: int, now: float | None = None) -> str:
    """The plain-text report of ``softcoevo status``."""
    now = time.time() if now is None else now
    by_rule = st.jobs_by_rule()
    done = sum(d for d, _ in by_rule.values())
    total = sum(t for _, t in by_rule.values())
    lines = [f"results: {st.results}", f"jobs done: {done} of {total} (Snakemake counts one more, its target `all`)"]
    w = max(len(r) for r in by_rule)
    for rule, (d, t) in by_rule.items():
        started = sum(1 for r in st.runs if r.rule == rule and r.state == STARTED)
        lines.append((f"  {rule:<{w}} {d:>4} of {t:<4}" + (f" ({started} started)" if started else "")).rstrip())
    started = [r for r in st.runs if r.state == STARTED]
    if started:
        lines += ["", "started runs (running, or interrupted: an idle file says which):"]
        for r in started:
            age = "" if r.updated is None else f", last step {duration(max(0.0, now - r.updated))} ago"
            gen = "-" if r.generation is None else r.generation
            lines.append(f"  {r.rule} {r.label}: generation {gen} of {r.generations} "
                         f"(step {r.steps_done} of {r.steps_total}){age}")
    unsampled = (f"; {st.unsampled_files} at their wall time, too short for Snakemake to sample their CPU"
                 if st.unsampled_files else "")
    lines += ["", f"CPU time spent: {duration(st.cpu_spent_s)} in {st.benchmark_files} finished jobs (their benchmark "
              f"files{unsampled})"
              + (f"; the started runs {duration(sum(r.wall_so_far_s for r in started))} of wall time so far" if started else "")]
    left = st.left
    if done == total:
        lines.append("time left: none, every job is done")
    elif left is None:
        lines.append("time left: no finished run has a benchmark file yet to measure the cost from "
                     "(`softcoevo estimate --config CONFIG` projects one from a short benchmark)")
    else:
        wall, low, high = left.wall_s(cores)
        lines += [
            f"time left: about {duration(left.cpu_s)} of CPU ({duration(left.cpu_low_s)} to {duration(left.cpu_high_s)}); "
            f"on {cores} cores about {duration(wall)} ({duration(low)} to {duration(high)})",
            f"  {left.simulations:,} simulations left (upper bounds: the cache skips repeated pairs) at "
            f"{left.cost_low * 1e3:.2f} to {left.cost_high * 1e3:.2f} ms CPU each (median {left.cost_median * 1e3:.2f} ms), "
            f"the costs of {left.costs} finished runs (the jobs without simulations, statistics and viewer pages, add their own time)",
        ]
    return "\n".join(lines)


def status_json(st: StudyStatus, *, cores: int) -> dict[str, Any]:
    """The same numbers as data (``softcoevo status --json``)."""
    left = None
    if st.left is not None:
        wall, low, high = st.left.wall_s(cores)
        left = {"simulations": st.left.simulations, "cpu_s": st.left.cpu_s, "cpu_low_s": st.left.cpu_low_s,
                "cpu_high_s": st.left.cpu_high_s, "wall_s": wall, "wall_low_s": low, "wall_high_s": high, "cores": cores,
                "finished_runs_costed": st.left.costs, "cost_per_simulation_s": [st.left.cost_low, st.left.cost_median,
                                                                                  st.left.cost_high]}
    return {
        "results": str(st.results),
        "jobs": {rule: {"done": d, "total": t} for rule, (d, t) in st.jobs_by_rule().items()},
        "runs": [{"rule": r.rule, "run": r.label, "state": r.state, "generation": r.generation,
                  "generations": r.generations, "steps_done": r.steps_done, "steps_total": r.steps_total,
                  "simulations_left": r.simulations_left,
                  "seconds": None if r.benchmark is None else r.benchmark.seconds} for r in st.runs],
        "cpu_spent_s": st.cpu_spent_s,
        "time_left": left,
    }
