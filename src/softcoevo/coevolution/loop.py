"""The two-population round-robin loop of the authors' code (study-setup.md section 5).

Schedule for ``generations = G``:
- half-step 0: the initial full evaluation, every SAM with every controller (P x P simulations);
  each individual's fitness is the arithmetic mean over its partners, whatever the aggregation;
- half-steps 1 .. 2G+1 alternate SAMs (odd) and controllers (even), SAMs first: 2G+1 half-steps,
  G+1 SAM and G controller generations (the authors run 401 half-steps for G = 200). Each one
  reproduces the evolving population (NEAT stagnation, speciation and reproduction), chooses the
  collaborators from the other population by their latest fitness, simulates every member of the new
  population (elites included, as the authors re-evaluate them) with every collaborator, and
  aggregates.

After every half-step the whole state is checkpointed atomically; a run started on a directory that
holds a checkpoint resumes from it and gives the same files (runio describes which bytes).
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from softcoevo import runio
from softcoevo.evaluation import BatchStats
from softcoevo.coevolution.aggregation import aggregate, check_aggregation
from softcoevo.coevolution.collaborators import check_collaborators, choose_collaborators, collaborator_count
from softcoevo.coevolution.neatdata import genome_from_data, genome_to_data
from softcoevo.coevolution.neatpop import NeatPopulation
from softcoevo.layout import GENOMES_SCHEMA
from softcoevo.rundriver import CheckpointedRun, RunSettings, StepResult, check_seed, study_settings
from softcoevo.statedata import array_from_data, array_to_data, as_dict, as_float, as_int, numpy_bit_generator_from_data
from softcoevo.studyconfig import StudyConfig


def n_half_steps(generations: int) -> int:
    """Half-steps after the initial full evaluation: 2*generations + 1 (SAMs first and last)."""
    return 2 * int(generations) + 1


def half_step_population(half_step: int) -> str:
    """Which population half-step ``half_step`` evolves (0 is the initial full evaluation, logged as sam)."""
    if half_step < 0:
        raise ValueError(f"half_step must be >= 0, got {half_step}")
    return "sam" if half_step == 0 or half_step % 2 == 1 else "controller"


def expected_simulations(strategy: str, n: int, population_size: int, generations: int) -> int:
    """Pair evaluations of a whole run (before cache hits): P^2 + (2G+1) * P * k."""
    return population_size**2 + n_half_steps(generations) * population_size * collaborator_count(strategy, n)


@dataclass(frozen=True)
class CoevolutionSettings(RunSettings):
    """Everything that decides a coevolution run's numbers (threads excluded: they never do)."""

    strategy: str
    n: int
    seed: int
    generations: int
    population_size: int
    aggregation: str
    diverged_fitness: float
    mode: str
    sam_neat_config: str
    controller_neat_config: str
    physics: dict
    hyperneat: dict | None = None  # the substrate settings of a HyperNEAT controller, else None

    @classmethod
    def from_study_config(cls, study: StudyConfig, *, strategy: str, n: int, seed: int) -> "CoevolutionSettings":
        """The settings of one run; the run's own arguments (strategy, n, seed: not config values) are
        checked against the config here, ValueError naming them."""
        coev = study.coevolution
        check_collaborators(strategy, n, coev.population_size)
        check_aggregation(coev.aggregation, collaborator_count(strategy, n))
        check_seed(seed)
        return cls(strategy=strategy, n=int(n), seed=int(seed), generations=int(coev.generations),
                   population_size=coev.population_size, aggregation=coev.aggregation, **study_settings(study))


BEST_FIELDS: tuple[str, ...] = ("fitness", "genome", "partner_key", "pair_fitness", "materials", "offsets", "generation")
"""A population's best-ever record (``CoevolutionRun.best``)."""


def _best_to_data(best: Mapping[str, Any]) -> dict[str, Any]:
    return {**best, "genome": genome_to_data(best["genome"]), "materials": array_to_data(best["materials"]),
            "offsets": array_to_data(best["offsets"])}


def _best_from_data(value: Any, where: str) -> dict[str, Any]:
    d = as_dict(value, where, keys=BEST_FIELDS)
    return {"fitness": as_float(d["fitness"], f"{where}.fitness"), "genome": genome_from_data(d["genome"], f"{where}.genome"),
            "partner_key": as_int(d["partner_key"], f"{where}.partner_key"),
            "pair_fitness": as_float(d["pair_fitness"], f"{where}.pair_fitness"),
            "materials": array_from_data(d["materials"], f"{where}.materials"),
            "offsets": array_from_data(d["offsets"], f"{where}.offsets"),
            "generation": as_int(d["generation"], f"{where}.generation")}


def _stats(values: list[float]) -> tuple[float, float, float]:
    a = np.asarray(values, dtype=np.float64)
    return float(a.max()), float(a.mean()), float(np.median(a))


class CoevolutionRun(CheckpointedRun):
    """One run: two populations, an evaluator and the bookkeeping, checkpointed after every half-step."""

    method = "coevolution"
    step_field = "half_step"
    step_label = "half-step"

    s: CoevolutionSettings

    @property
    def total(self) -> int:
        return n_half_steps(self.s.generations)

    @property
    def prefix(self) -> str:
        return f"coevolve {self.s.strategy} n={self.s.n} seed={self.s.seed}"

    # -- state -------------------------------------------------------------------------------------
    def _fresh_state(self) -> None:
        self.rng = np.random.default_rng(self.s.seed)
        self.sam = NeatPopulation(self.sam_cfg)
        self.ctrl = NeatPopulation(self.ctrl_cfg)
        self.best: dict[str, dict[str, Any] | None] = {"sam": None, "controller": None}

    def _state(self) -> dict[str, Any]:
        return {"sam": self.sam.get_state(), "controller": self.ctrl.get_state(),
                "numpy_state": self.rng.bit_generator.state,
                "best": {k: None if b is None else _best_to_data(b) for k, b in self.best.items()}}

    def _restore_state(self, state: Mapping[str, Any]) -> None:
        d = as_dict(state, "checkpoint", keys=("sam", "controller", "numpy_state", "best"))
        self.sam = NeatPopulation.from_state(self.sam_cfg, d["sam"], "sam")
        self.ctrl = NeatPopulation.from_state(self.ctrl_cfg, d["controller"], "controller")
        self.rng = numpy_bit_generator_from_data(d["numpy_state"], "numpy_state")
        best = as_dict(d["best"], "best", keys=("sam", "controller"))
        self.best = {k: None if best[k] is None else _best_from_data(best[k], f"best.{k}") for k in ("sam", "controller")}

    # -- bookkeeping -------------------------------------------------------------------------------
    def _update_best(self, which: str, genomes: list[Any], fitness: np.ndarray, pair_fitness: np.ndarray,
                     materials: list[np.ndarray], offsets: list[np.ndarray], partners: list[Any],
                     generation: int, flat_index: Callable[[int, int], int] | None = None) -> None:
        """Track the best-ever individual (strictly greater fitness wins; ties keep the earlier one).

        For a SAM the record keeps the body and offsets of its best single pair (the collaborator whose
        result was highest, first in collaborator order on ties): those are what best.json stores.
        """
        i = int(np.argmax(fitness))
        current = self.best[which]
        if current is not None and not fitness[i] > current["fitness"]:
            return
        j = int(np.argmax(pair_fitness[i]))
        flat = flat_index(i, j) if flat_index is not None else i * pair_fitness.shape[1] + j
        self.best[which] = {
            "fitness": float(fitness[i]),
            "genome": copy.deepcopy(genomes[i]),
            "partner_key": int(partners[j].key),
            "pair_fitness": float(pair_fitness[i, j]),
            "materials": materials[flat].copy(),
            "offsets": offsets[flat].copy(),
            "generation": int(generation),
        }

    def _result(self, which: str, pop: NeatPopulation, fitness: np.ndarray, stats: BatchStats) -> StepResult:
        best, mean, median = _stats(fitness.tolist())
        return StepResult(stats, {
            "half_step": self.step, "population": which, "generation": pop.generation,
            "best_fitness": best, "mean_fitness": mean, "median_fitness": median,
            "best_ever_fitness": self.best[which]["fitness"], "n_species": pop.n_species(),
            "n_simulations": stats.n_simulations, "n_cache_hits": stats.n_cache_hits,
            "n_diverged": stats.n_diverged,
        })

    # -- the two kinds of step ---------------------------------------------------------------------
    def _initial(self) -> StepResult:
        sams = [self.sam.population[k] for k in sorted(self.sam.population)]
        ctrls = [self.ctrl.population[k] for k in sorted(self.ctrl.population)]
        res = self.evaluator.evaluate([(s, c) for s in sams for c in ctrls])
        m = res.fitness.reshape(len(sams), len(ctrls))
        sam_fit, ctrl_fit = m.mean(axis=1), m.mean(axis=0)  # always arithmetic (the authors' code)
        for g, f in zip(sams, sam_fit):
            g.fitness = float(f)
        for g, f in zip(ctrls, ctrl_fit):
            g.fitness = float(f)
        self.step = 0
        self._update_best("sam", sams, sam_fit, m, res.materials, res.offsets, ctrls, 0)
        # controller j's result with SAM i sits at flat index i * C + j
        self._update_best("controller", ctrls, ctrl_fit, m.T, res.materials, res.offsets, sams, 0,
                          flat_index=lambda j, i: i * len(ctrls) + j)
        return self._result("sam", self.sam, sam_fit, res.stats)

    def _half_step(self, h: int) -> StepResult:
        which = half_step_population(h)
        evolving, other = (self.sam, self.ctrl) if which == "sam" else (self.ctrl, self.sam)
        evolving.reproduce()
        chosen = choose_collaborators(other.fitness_map(), self.s.strategy, self.s.n, rng=self.rng)
        partners = [other.population[k] for k in chosen]
        members = [evolving.population[k] for k in sorted(evolving.population)]
        if which == "sam":
            pairs = [(g, c) for g in members for c in partners]
        else:
            pairs = [(s, g) for g in members for s in partners]
        res = self.evaluator.evaluate(pairs)
        m = res.fitness.reshape(len(members), len(partners))
        fit = np.array([aggregate(row, self.s.aggregation) for row in m])
        for g, f in zip(members, fit):
            g.fitness = float(f)
        self.step = h
        self._update_best(which, members, fit, m, res.materials, res.offsets, partners, evolving.generation)
        return self._result(which, evolving, fit, res.stats)

    # -- driver hooks ------------------------------------------------------------------------------
    def _advance(self) -> StepResult:
        return self._initial() if self.step < 0 else self._half_step(self.step + 1)

    def _remaining_pairs(self, step: int) -> int:
        return (self.total - step) * self.s.population_size * collaborator_count(self.s.strategy, self.s.n)

    def _finalize(self) -> dict[str, Any]:
        b = self.best["sam"]
        self._write_best(
            b["materials"], b["offsets"], recorded=b["pair_fitness"], what="best SAM pair",
            strategy=self.s.strategy, n=self.s.n, fitness=b["fitness"], sam_genome_key=b["genome"].key,
            controller_genome_key=b["partner_key"], generation=b["generation"],
        )
        runio.write_genomes_json(self.out, {
            "schema": GENOMES_SCHEMA,
            "best_sam": genome_to_data(b["genome"]),
            "best_controller": genome_to_data(self.best["controller"]["genome"]),
            "sam_population": [genome_to_data(self.sam.population[k]) for k in sorted(self.sam.population)],
            "controller_population": [genome_to_data(self.ctrl.population[k]) for k in sorted(self.ctrl.population)],
        })
        return self._write_run_json(strategy=self.s.strategy, n=self.s.n, counts={"half_steps": self.total},
                                    best_fitness=b["fitness"])


def run_coevolution(study_config: StudyConfig, out_dir: str | Path, *, strategy: str, n: int, seed: int,
                    threads: int = 1, log: Callable[[str], None] | None = None,
                    attempt: str | None = None) -> dict[str, Any]:
    """Check the run's arguments, then run (or resume) one coevolution run into ``out_dir`` (``attempt``:
    the workflow job's digest, see CheckpointedRun)."""
    settings = CoevolutionSettings.from_study_config(study_config, strategy=strategy, n=n, seed=seed)
    return CoevolutionRun(settings, out_dir, threads=threads, log=log, study_config=study_config, attempt=attempt).run()
