"""Where a running (or finished) study stands: jobs done, each running run's generation, CPU spent, time left.

Why: a study of hours shows only Snakemake's "23 of 70 steps done"; each run's log has an ETA, but
nothing adds them up. This module reads what the study has written so far, without touching it:

- a run is *finished* when its five outputs exist, *started* when it has a ``generations.tsv`` (the run
  writes one row per completed step with its checkpoint), else *missing*;
- the other jobs are done when their outputs exist (layout names them);
- a finished job's times are those of Snakemake's benchmark file (``benchmarks/<job>.tsv``, written when
  the job ends; workflow/rules/*.smk): its CPU time ``cpu_time``, which Snakemake samples (a job that ends
  before its first sample shows 0), and its wall time ``s``; a started run's time so far is the sum of
  its rows' ``wall_s``;
- the time left is costed by the finished runs: a line through their seconds against their simulation
  counts (``estimate``'s count of each run) gives a job's fixed seconds and its seconds per simulation;
  each job left (a missing run, the simulations left of a started one, the other jobs) counts at that
  line times the finished runs' ratios to it. The runs differ (cache hits, strategy, n, the machine's
  load), so the estimate takes the median ratio and gives the range of the lowest and the highest, by
  CPU time and by wall time (the pace at the machine's load so far), and says how many runs it rests
  on. Snakemake's own scheduling is not in it.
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

    def seconds(self, measure: str) -> float | None:
        """The finished job's seconds by ``measure`` (:func:`job_seconds`); None for a run not finished by a job
        of this results directory (restored runs have no benchmark file)."""
        if self.state != FINISHED or self.benchmark is None:
            return None
        return job_seconds(self.benchmark, measure)


@dataclass(frozen=True)
class JobStatus:
    """One job that is not an evolution run (robustness, statistics, figures, ...)."""

    rule: str
    done: bool
    simulations: int
    benchmark: Benchmark | None


@dataclass(frozen=True)
class TimeLeft:
    """The seconds of the jobs left by one measure (CPU, or the jobs' wall time): the estimate at the typical
    finished run's pace and the range of the slowest and fastest, with the model they rest on."""

    measure: str
    simulations: int
    jobs: int
    seconds: tuple[float, float, float]  # estimate, low, high: summed over the jobs left
    longest_job_s: tuple[float, float, float]  # the largest job left (estimate, low, high): no wall time is shorter
    runs: int  # finished runs the model is fitted to
    fixed_s: float  # a job's seconds without simulations (starting Python, imports, writing)
    per_simulation_s: float

    def wall_s(self, cores: int) -> tuple[float, float, float]:
        """(estimate, low, high) wall seconds on ``cores`` cores, one job per core (the workflow's threads: 1)."""
        mid, low, high = (max(c / cores, longest) for c, longest in zip(self.seconds, self.longest_job_s))
        return mid, low, high


@dataclass(frozen=True)
class StudyStatus:
    results: Path
    runs: list[RunStatus]
    jobs: list[JobStatus]
    cpu_spent_s: float  # every benchmark file under the results directory, as Snakemake sampled it
    job_time_s: float  # their wall times summed
    benchmark_files: int
    left: dict[str, TimeLeft | None] = field(default_factory=dict)  # by measure (MEASURES)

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


MEASURES: tuple[str, ...] = ("cpu", "wall")
"""What a job's time is read as: its CPU time (what the machine must do) or its wall time (at the pace the
machine's load allowed)."""


def job_seconds(bench: Benchmark, measure: str) -> float | None:
    """A job's CPU seconds (None where Snakemake sampled none: NA, or 0 for a job that ended before its first
    sample) or its wall seconds."""
    if measure == "cpu":
        return bench.cpu_s or None
    if measure == "wall":
        return bench.wall_s
    raise ValueError(f"measure: expected one of {', '.join(MEASURES)}, got {measure!r}")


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


def time_spent(results: str | Path) -> tuple[float, float, int]:
    """(CPU seconds, wall seconds, files) of every Snakemake benchmark file under the results directory."""
    root = Path(results) / layout.BENCHMARKS
    cpu, wall, count = 0.0, 0.0, 0
    for path in sorted(root.rglob("*.tsv")) if root.is_dir() else []:
        bench = read_benchmark(path)
        if bench is not None:
            cpu += bench.cpu_s or 0.0
            wall += bench.wall_s
            count += 1
    return cpu, wall, count


# -- the estimate ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class CostModel:
    """A run's seconds ~ ``fixed_s`` + ``per_simulation_s`` x its simulations, and how far each finished run
    was from it (its seconds over the model's), by group.

    Why both parts: a small run's time is mostly the job's start (Python, imports, writing its files), a large
    one's its simulations; a cost per simulation alone would undercount a study of many small runs. The line
    is Theil-Sen's (scipy): the median of the pairwise slopes, robust to a few runs slowed by the machine's load."""

    fixed_s: float
    per_simulation_s: float
    ratios: dict[str, list[float]]
    runs: int

    def model(self, simulations: int, *, started: bool = False) -> float:
        """The model's seconds of a job of ``simulations`` (a started run has paid its start already)."""
        return (0.0 if started else self.fixed_s) + self.per_simulation_s * simulations

    def pool(self, group: str | None) -> list[float]:
        """The ratios of the group's finished runs, else of every finished run."""
        return self.ratios.get(group or "", []) or [r for rs in self.ratios.values() for r in rs]


def cost_model(runs: list[RunStatus], measure: str) -> CostModel | None:
    """The cost model of the finished runs' benchmark files; None without any. With fewer than three runs
    or a single size (or a line that would give a job negative seconds) the fixed part is 0 and the cost per
    simulation is the median of the runs' ratios."""
    points = [(r.group, r.simulations, sec) for r in runs if (sec := r.seconds(measure)) is not None and r.simulations > 0]
    if not points:
        return None
    sims = [float(x) for _, x, _ in points]
    secs = [y for _, _, y in points]
    fixed, per = 0.0, statistics.median(y / x for x, y in zip(sims, secs))
    if len(points) >= 3 and len(set(sims)) >= 2:
        from scipy.stats import theilslopes

        fit = theilslopes(secs, sims, method="joint")
        if fit.slope > 0 and fit.intercept >= 0:
            fixed, per = float(fit.intercept), float(fit.slope)
    ratios: dict[str, list[float]] = {}
    for group, x, y in points:
        ratios.setdefault(group, []).append(y / (fixed + per * x))
    return CostModel(fixed, per, ratios, len(points))


def time_left(runs: list[RunStatus], jobs: list[JobStatus], measure: str = "cpu") -> TimeLeft | None:
    """The seconds of what is left by ``measure``, from the finished runs' cost model; None without a finished run.

    Each job left counts its model's seconds times a ratio of the finished runs: a run's own group's (its
    strategy, or AFPO) where some have finished, else every run's; the estimate takes the median ratio, the
    range the lowest and the highest. A started run counts its simulations left and no start."""
    cm = cost_model(runs, measure)
    if cm is None:
        return None
    parts = [(cm.model(r.simulations_left, started=r.state == STARTED), cm.pool(r.group), r.simulations_left)
             for r in runs if r.state != FINISHED]
    parts += [(cm.model(j.simulations), cm.pool(None), j.simulations) for j in jobs if not j.done]
    levels = [[m * statistics.median(p) for m, p, _ in parts], [m * min(p) for m, p, _ in parts],
              [m * max(p) for m, p, _ in parts]]
    mid, low, high = (sum(level) for level in levels)
    longest = tuple(max(level, default=0.0) for level in levels)
    return TimeLeft(measure=measure, simulations=sum(s for _, _, s in parts), jobs=len(parts), seconds=(mid, low, high),
                    longest_job_s=longest, runs=cm.runs, fixed_s=cm.fixed_s,  # type: ignore[arg-type]
                    per_simulation_s=cm.per_simulation_s)


def study_status(study: StudyConfig, results: str | Path | None = None) -> StudyStatus:
    """The status of the study's results directory (``results_dir`` of the config unless given)."""
    results = Path(results if results is not None else study.results_dir)
    if not results.is_dir():
        raise FileNotFoundError(f"{results}: no results directory (the study has not started, or set --results)")
    runs = study_runs(study, results)
    jobs = study_jobs(study, results)
    cpu, wall, files = time_spent(results)
    return StudyStatus(results, runs, jobs, cpu, wall, files, {m: time_left(runs, jobs, m) for m in MEASURES})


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
    lines += ["", f"time spent: {duration(st.cpu_spent_s)} of CPU in {st.benchmark_files} finished jobs (as Snakemake "
              f"sampled it, their benchmark files), {duration(st.job_time_s)} of their wall time summed"
              + (f"; the started runs {duration(sum(r.wall_so_far_s for r in started))} of wall time so far" if started else "")]
    cpu, wall = st.left.get("cpu"), st.left.get("wall")
    if done == total:
        lines.append("time left: none, every job is done")
    elif cpu is None and wall is None:
        lines.append("time left: no finished run has a benchmark file yet to measure the cost from "
                     "(`softcoevo estimate --config CONFIG` projects one from a short benchmark)")
    else:
        ref = cpu or wall
        lines += [f"time left: {ref.jobs} jobs, {ref.simulations:,} simulations (upper bounds: the cache skips repeated pairs), "
                  f"costed by {ref.runs} finished runs"]
        for left, what in ((cpu, "of CPU"), (wall, "of the jobs' wall time, at the finished jobs' pace (the machine's load included)")):
            if left is None:
                continue
            w_mid, w_low, w_high = left.wall_s(cores)
            lines.append(f"  about {duration(left.seconds[0])} {what} ({duration(left.seconds[1])} to "
                         f"{duration(left.seconds[2])}): on {cores} cores about {duration(w_mid)} ({duration(w_low)} to "
                         f"{duration(w_high)}); a run ~ {left.fixed_s:.2g} s + {left.per_simulation_s * 1e3:.2g} ms per simulation")
        lines.append("  the range: the finished runs' slowest and fastest pace against that line; Snakemake's own "
                     "scheduling is not included")
    return "\n".join(lines)


def status_json(st: StudyStatus, *, cores: int) -> dict[str, Any]:
    """The same numbers as data (``softcoevo status --json``)."""
    left: dict[str, Any] = {}
    for measure, tl in st.left.items():
        if tl is None:
            left[measure] = None
            continue
        wall, low, high = tl.wall_s(cores)
        left[measure] = {"jobs": tl.jobs, "simulations": tl.simulations, "seconds": list(tl.seconds),
                         "wall_s_on_cores": [wall, low, high], "cores": cores, "finished_runs": tl.runs,
                         "fixed_s": tl.fixed_s, "per_simulation_s": tl.per_simulation_s}
    return {
        "results": str(st.results),
        "jobs": {rule: {"done": d, "total": t} for rule, (d, t) in st.jobs_by_rule().items()},
        "runs": [{"rule": r.rule, "run": r.label, "state": r.state, "generation": r.generation,
                  "generations": r.generations, "steps_done": r.steps_done, "steps_total": r.steps_total,
                  "simulations_left": r.simulations_left,
                  "cpu_s": None if r.benchmark is None else r.benchmark.cpu_s,
                  "wall_s": None if r.benchmark is None else r.benchmark.wall_s} for r in st.runs],
        "cpu_spent_s": st.cpu_spent_s,
        "job_time_s": st.job_time_s,
        "time_left": left,
    }
