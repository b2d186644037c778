"""How much simulation a study configuration asks for, and what it will cost on this machine.

Users size a run (and cluster jobs their runtime requests) before spending hours on it: this module
counts the simulations each workflow rule performs from the config alone, and measures the cost of one
simulation with a short benchmark of :func:`softcoevo.physics.simulate_many` on study-shaped random
bodies. Counts are upper bounds: the evaluation cache skips repeated (SAM, controller) pairs.
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from softcoevo.canvas import DIMS
from softcoevo.coevolution.collaborators import collaborator_count

if TYPE_CHECKING:
    from softcoevo.studyconfig import StudyConfig


def _check_count(name: str, value: Any, *, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ValueError(f"{name} must be an int >= {minimum}, got {value!r}")
    return int(value)


def coevolution_simulations(*, strategy: str, n: int, population_size: int, generations: int) -> int:
    """Simulations of one coevolution run (why: job runtime requests and the study total).

    The initial full evaluation pairs every SAM with every controller (P*P); then each of the
    2*generations+1 half-steps simulates the P new individuals of one population with each of its
    k collaborators (k = n, or 2n for NFW); finally the best SAM is resimulated once for best.json.
    """
    n = _check_count("n", n, minimum=1)
    p = _check_count("population_size", population_size, minimum=2)
    g = _check_count("generations", generations, minimum=0)
    k = collaborator_count(strategy, n)
    return p * p + (2 * g + 1) * p * k + 1


def afpo_simulations(*, population_size: int, generations: int) -> int:
    """Simulations of one AFPO run: the initial population, then per generation one mutated clone
    per individual plus one random newcomer, then one resimulation of the best SAM."""
    p = _check_count("population_size", population_size, minimum=2)
    g = _check_count("generations", generations, minimum=0)
    return p + g * (p + 1) + 1


def robustness_simulations(*, n_controllers: int, n_sams: int) -> int:
    """Simulations of the robustness test: every tested SAM with each of the K offset sets."""
    k = _check_count("n_controllers", n_controllers, minimum=1)
    s = _check_count("n_sams", n_sams, minimum=1)
    return k * s


def robustness_sam_count(study: StudyConfig) -> int:
    """SAMs the robustness test drives: the fittest coevolution SAM, the fittest AFPO SAM, and the
    published AFPO SAM when robustness.published_sams names an existing file."""
    published = study.robustness.published_sams
    return 2 + (1 if published and os.path.isfile(published) else 0)


def methods_robustness_simulations(study: StudyConfig) -> int:
    """Simulations of the robustness of the methods: every planned run's best SAM (coevolution and AFPO)
    with each of its M offset sets; 0 when methods_robustness.enabled is false."""
    if not study.methods_robustness.enabled:
        return 0
    from softcoevo.method_robustness import controller_count

    coev = study.coevolution
    bodies = len(coev.strategies) * len(coev.n_values) * len(coev.seeds) + len(study.afpo.seeds)
    return bodies * controller_count(study)


@dataclass(frozen=True)
class RuleEstimate:
    """Simulation count of one workflow rule: its jobs and the simulations of each."""

    rule: str
    jobs: int
    simulations: int
    largest_job: int


def study_simulations(study: StudyConfig) -> list[RuleEstimate]:
    """Per-rule simulation counts of a study config.

    Statistics and figures run no simulations of the study (the figures' animation reruns one
    recorded simulation, counted here for completeness).
    """
    coev, afpo = study.coevolution, study.afpo
    per_run = [
        coevolution_simulations(strategy=s, n=n, population_size=coev.population_size, generations=coev.generations)
        for s in coev.strategies
        for n in coev.n_values
    ]
    n_seeds = len(coev.seeds)
    afpo_run = afpo_simulations(population_size=afpo.population_size, generations=afpo.generations)
    rob_sims = robustness_simulations(n_controllers=study.robustness.n_controllers, n_sams=robustness_sam_count(study))
    return [
        RuleEstimate("coevolution", len(per_run) * n_seeds, sum(per_run) * n_seeds, max(per_run)),
        RuleEstimate("afpo", len(afpo.seeds), afpo_run * len(afpo.seeds), afpo_run),
        RuleEstimate("robustness", 1, rob_sims, rob_sims),
        *([RuleEstimate("methods_robustness", 1, m, m)] if (m := methods_robustness_simulations(study)) else []),
        *_environment_estimates(study),
        RuleEstimate("stats", 1, 0, 0),
        RuleEstimate("figures", 1, 1, 1),
    ]


def _environment_estimates(study: StudyConfig) -> list[RuleEstimate]:
    """The environment study's rules (config ``environments``), their simulations counted in lengths of
    the main study's (a bench run settles first: each of its simulations counts for its simulated time
    over the main study's). Settled states that the engine restores make the real cost lower."""
    from softcoevo.environments import EnvironmentStudy, environment_config

    env = EnvironmentStudy.from_config(study)
    if env is None:
        return []
    coev = study.coevolution
    base = duration_factor(study)
    factor = {p: duration_factor(environment_config(study, p)) / base for p in env.presets}
    run = coevolution_simulations(strategy=env.strategy, n=env.n, population_size=coev.population_size,
                                  generations=coev.generations)
    away = [p for p in env.presets if p != env.home]
    runs = [round(run * factor[p]) for p in away]
    tested = sum(factor.values())
    cross = round(tested * (len(env.presets) * len(env.seeds) + len(env.presets) * study.robustness.n_controllers))
    out = [RuleEstimate("environment_coevolution", len(away) * len(env.seeds), sum(runs) * len(env.seeds), max(runs))] if away else []
    return out + [RuleEstimate("environments", 1, cross, cross)]


def duration_factor(study: StudyConfig) -> float:
    """How many times longer than the paper preset's one a simulation of this study runs.

    The engine's cost is per step and the step count is the simulated time over the step size (which
    depends on the body only), so a study with ``physics.stop_time_s`` 0.7 s costs 10x the 0.07 s that
    the per-simulation figures (the benchmark, ``resources.seconds_per_simulation``) are measured at.
    """
    from softcoevo.physics import PhysicsParams

    return study.physics.params().stop_time / PhysicsParams.paper().stop_time


def random_study_bodies(count: int, *, seed: int = 0) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Study-shaped random SAMs (passive enclosure, random interior of empty/passive/active) and
    per-site U[-2pi, 2pi] phase offsets, as the evolution's early generations produce."""
    count = _check_count("count", count, minimum=1)
    rng = np.random.default_rng(seed)
    materials, offsets = [], []
    for _ in range(count):
        body = np.ones(DIMS, dtype=np.uint8)
        body[1:-1, 1:-1, 1:-1] = rng.choice(np.array([0, 1, 3], dtype=np.uint8), size=(18, 6, 6))
        materials.append(body)
        offsets.append(rng.uniform(-2 * np.pi, 2 * np.pi, size=DIMS))
    return materials, offsets


def benchmark_seconds_per_simulation(*, duration_s: float = 3.0, batch: int = 25, seed: int = 0) -> float:
    """CPU seconds per study simulation on this machine: simulate_many on one thread, in batches of
    ``batch`` random bodies, until ``duration_s`` of wall time has passed (at least one batch)."""
    if not isinstance(duration_s, (int, float)) or not duration_s > 0:
        raise ValueError(f"duration_s must be a positive number, got {duration_s!r}")
    from softcoevo.physics import simulate_many

    materials, offsets = random_study_bodies(batch, seed=seed)
    simulate_many(materials[:1], offsets[:1], threads=1)  # warm-up (first call loads the engine)
    done, cpu0, wall0 = 0, time.process_time(), time.perf_counter()
    while True:
        simulate_many(materials, offsets, threads=1)
        done += batch
        if time.perf_counter() - wall0 >= duration_s:
            break
    return (time.process_time() - cpu0) / done


def runtime_minutes(
    simulations: int,
    *,
    seconds_per_simulation: float,
    threads: int = 1,
    safety_factor: float = 3.0,
    minimum_minutes: int = 10,
) -> int:
    """Wall-time request (minutes) of a job running ``simulations`` on ``threads`` threads, with a
    safety factor for the per-simulation overhead (CPPN decoding, NEAT) and slower nodes."""
    simulations = _check_count("simulations", simulations, minimum=0)
    threads = _check_count("threads", threads, minimum=1)
    if not seconds_per_simulation > 0:
        raise ValueError(f"seconds_per_simulation must be > 0, got {seconds_per_simulation!r}")
    if not safety_factor >= 1:
        raise ValueError(f"safety_factor must be >= 1, got {safety_factor!r}")
    minutes = simulations * seconds_per_simulation * safety_factor / threads / 60.0
    return max(int(minimum_minutes), math.ceil(minutes))


def cpu_hours(simulations: int, *, seconds_per_simulation: float) -> float:
    """Projected CPU-hours of ``simulations`` at ``seconds_per_simulation`` CPU seconds each."""
    return _check_count("simulations", simulations, minimum=0) * float(seconds_per_simulation) / 3600.0


def format_report(
    estimates: list[RuleEstimate], *, seconds_per_simulation: float, cores: int, source: str
) -> str:
    """A plain-text table: simulations per rule and in total, CPU-hours, and wall time on ``cores``."""
    cores = _check_count("cores", cores, minimum=1)
    w = max(12, *(len(e.rule) for e in estimates))
    lines = [
        f"study config: {source}",
        f"{'rule':<{w}} {'jobs':>6} {'simulations':>14} {'largest job':>12} {'CPU-hours':>10}",
    ]
    total = sum(e.simulations for e in estimates)
    for e in estimates:
        hours = cpu_hours(e.simulations, seconds_per_simulation=seconds_per_simulation)
        lines.append(f"{e.rule:<{w}} {e.jobs:>6} {e.simulations:>14,} {e.largest_job:>12,} {hours:>10.2f}")
    total_hours = cpu_hours(total, seconds_per_simulation=seconds_per_simulation)
    lines.append(f"{'total':<{w}} {sum(e.jobs for e in estimates):>6} {total:>14,} {'':>12} {total_hours:>10.2f}")
    critical = max(e.largest_job for e in estimates) * seconds_per_simulation / 3600.0
    wall = max(total_hours / cores, critical)
    lines += [
        "",
        f"cost of one simulation (simulate_many, 1 thread): {seconds_per_simulation * 1e3:.2f} ms CPU",
        f"projected CPU-hours (simulations only): {total_hours:.2f}",
        f"projected wall time on {cores} cores: {wall:.2f} h "
        f"(lower bound: max of CPU-hours/cores and the largest single-threaded job, {critical:.2f} h)",
        "counts are upper bounds (the evaluation cache skips repeated pairs); CPPN decoding and NEAT add",
        "overhead that the benchmark does not include.",
    ]
    return "\n".join(lines)
