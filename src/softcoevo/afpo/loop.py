"""Age-Fitness Pareto Optimisation (Schmidt and Lipson 2010) on (morphology, controller) genome pairs.

An individual is one SAM CPPN genome plus one controller CPPN genome (the coevolution NEAT configs,
decoders, physics and fitness), evolved as a unit. Generation 0 is ``population_size`` random
individuals of age 0. Each later generation:

1. every individual's age grows by 1;
2. every individual (in id order) produces one copy, both genomes mutated by neat-python's
   ``DefaultGenome.mutate``; the copy inherits the parent's (incremented) age;
3. one new random individual of age 0 joins;
4. only the new individuals are simulated (one batch);
5. Pareto selection (fitness max, age min, optionally active voxels min) keeps ``population_size``.

Ids: one counter numbers individuals; both genomes of an individual carry its id as their key.
Checkpointing, resume and reproducibility are as for coevolution (see softcoevo.runio).
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from neat.innovation import InnovationTracker

from softcoevo import runio
from softcoevo.afpo.pareto import pareto_fronts, pareto_select
from softcoevo.canvas import is_active
from softcoevo.coevolution.neatdata import (genome_from_data, genome_to_data, individual_from_data, individual_to_data,
                                            tracker_from_data, tracker_to_data)
from softcoevo.coevolution.neatpop import next_node_key, restore_node_key, use_innovation_tracker
from softcoevo.layout import GENOMES_SCHEMA
from softcoevo.evaluation import BatchStats
from softcoevo.rundriver import CheckpointedRun, RunSettings, StepResult, check_seed, study_settings
from softcoevo.statedata import array_from_data, array_to_data, as_dict, as_float, as_int, as_list, as_opt_int
from softcoevo.studyconfig import StudyConfig



@dataclass(frozen=True)
class AfpoSettings(RunSettings):
    """Everything that decides an AFPO run's numbers (threads excluded)."""

    seed: int
    generations: int
    population_size: int
    active_voxels_objective: bool
    diverged_fitness: float
    mode: str
    sam_neat_config: str
    controller_neat_config: str
    physics: dict
    hyperneat: dict | None = None  # the substrate settings of a HyperNEAT controller, else None

    @classmethod
    def from_study_config(cls, study: StudyConfig, *, seed: int) -> "AfpoSettings":
        """The settings of one run; the seed (an argument, not a config value) is checked, ValueError naming it."""
        check_seed(seed)
        afpo = study.afpo
        return cls(seed=seed, generations=afpo.generations, population_size=afpo.population_size,
                   active_voxels_objective=afpo.active_voxels_objective, **study_settings(study))


@dataclass
class Individual:
    """One AFPO individual; ``sam.key == controller.key == id``."""

    id: int
    age: int
    sam: Any
    controller: Any
    fitness: float | None = None
    n_active: int | None = None


def _best_from_data(value: Any, where: str) -> dict[str, Any]:
    d = as_dict(value, where, keys=("fitness", "id", "sam", "controller", "materials", "offsets", "generation"))
    return {"fitness": as_float(d["fitness"], f"{where}.fitness"), "id": as_int(d["id"], f"{where}.id"),
            "sam": genome_from_data(d["sam"], f"{where}.sam"),
            "controller": genome_from_data(d["controller"], f"{where}.controller"),
            "materials": array_from_data(d["materials"], f"{where}.materials"),
            "offsets": array_from_data(d["offsets"], f"{where}.offsets"),
            "generation": as_int(d["generation"], f"{where}.generation")}


class AfpoRun(CheckpointedRun):
    """One AFPO run, checkpointed after every generation."""

    method = "afpo"
    step_field = "generation"
    step_label = "generation"

    s: AfpoSettings

    @property
    def total(self) -> int:
        return self.s.generations

    @property
    def prefix(self) -> str:
        return f"afpo seed={self.s.seed}"

    # -- state -------------------------------------------------------------------------------------
    def _fresh_state(self) -> None:
        self.trackers = {"sam": InnovationTracker(), "controller": InnovationTracker()}
        self._attach_trackers()
        self.next_id = 1
        self.population: list[Individual] = []
        self.best: dict[str, Any] | None = None

    def _attach_trackers(self) -> None:
        use_innovation_tracker(self.sam_cfg.genome_config, self.trackers["sam"])
        use_innovation_tracker(self.ctrl_cfg.genome_config, self.trackers["controller"])

    def _state(self) -> dict[str, Any]:
        return {
            "population": [individual_to_data(ind) for ind in self.population],
            "next_id": self.next_id,
            "trackers": {k: tracker_to_data(t) for k, t in self.trackers.items()},
            "node_indexers": {"sam": next_node_key(self.sam_cfg.genome_config),
                              "controller": next_node_key(self.ctrl_cfg.genome_config)},
            "best": None if self.best is None else {
                **self.best, "sam": genome_to_data(self.best["sam"]), "controller": genome_to_data(self.best["controller"]),
                "materials": array_to_data(self.best["materials"]), "offsets": array_to_data(self.best["offsets"])},
        }

    def _restore_state(self, state: Mapping[str, Any]) -> None:
        d = as_dict(state, "checkpoint", keys=("population", "next_id", "trackers", "node_indexers", "best"))
        self.population = [Individual(**individual_from_data(v, f"population[{i}]"))
                           for i, v in enumerate(as_list(d["population"], "population"))]
        self.next_id = as_int(d["next_id"], "next_id")
        trackers = as_dict(d["trackers"], "trackers", keys=("sam", "controller"))
        self.trackers = {k: tracker_from_data(trackers[k], f"trackers.{k}") for k in ("sam", "controller")}
        self._attach_trackers()
        indexers = as_dict(d["node_indexers"], "node_indexers", keys=("sam", "controller"))
        for which, cfg in (("sam", self.sam_cfg), ("controller", self.ctrl_cfg)):
            restore_node_key(cfg.genome_config, as_opt_int(indexers[which], f"node_indexers.{which}"))
        self.best = None if d["best"] is None else _best_from_data(d["best"], "best")

    # -- variation ---------------------------------------------------------------------------------
    def _new_id(self) -> int:
        i = self.next_id
        self.next_id += 1
        return i

    def _random_individual(self) -> Individual:
        i = self._new_id()
        sam = self.sam_cfg.genome_type(i)
        sam.configure_new(self.sam_cfg.genome_config)
        ctrl = self.ctrl_cfg.genome_type(i)
        ctrl.configure_new(self.ctrl_cfg.genome_config)
        return Individual(id=i, age=0, sam=sam, controller=ctrl)

    def _mutant(self, parent: Individual) -> Individual:
        i = self._new_id()
        sam = copy.deepcopy(parent.sam)
        ctrl = copy.deepcopy(parent.controller)
        for g, cfg in ((sam, self.sam_cfg), (ctrl, self.ctrl_cfg)):
            g.key = i
            g.fitness = None
            g.mutate(cfg.genome_config)
        return Individual(id=i, age=parent.age, sam=sam, controller=ctrl)

    def _evaluate(self, individuals: list[Individual]) -> BatchStats:
        res = self.evaluator.evaluate([(ind.sam, ind.controller) for ind in individuals])
        for k, ind in enumerate(individuals):
            ind.fitness = float(res.fitness[k])
            ind.sam.fitness = ind.controller.fitness = ind.fitness
            ind.n_active = int(is_active(res.materials[k]).sum())
            if self.best is None or ind.fitness > self.best["fitness"]:
                self.best = {"fitness": ind.fitness, "id": ind.id, "sam": copy.deepcopy(ind.sam),
                             "controller": copy.deepcopy(ind.controller), "materials": res.materials[k].copy(),
                             "offsets": res.offsets[k].copy(), "generation": self.step}
        return res.stats

    def _select(self, pool: list[Individual]) -> list[Individual]:
        active = [ind.n_active for ind in pool] if self.s.active_voxels_objective else None
        keep = pareto_select([ind.fitness for ind in pool], [ind.age for ind in pool], [ind.id for ind in pool],
                             self.s.population_size, active=active)
        return sorted((pool[i] for i in keep), key=lambda ind: ind.id)

    def _step(self) -> BatchStats:
        if self.step < 0:
            self.step = 0
            self.population = [self._random_individual() for _ in range(self.s.population_size)]
            return self._evaluate(self.population)
        self.step += 1
        for tracker in self.trackers.values():
            tracker.reset_generation()
        for ind in self.population:
            ind.age += 1
        new = [self._mutant(ind) for ind in self.population]
        new.append(self._random_individual())
        stats = self._evaluate(new)
        self.population = self._select(self.population + new)
        return stats

    def _row(self, stats: BatchStats) -> dict[str, Any]:
        fit = np.array([ind.fitness for ind in self.population])
        active = [ind.n_active for ind in self.population] if self.s.active_voxels_objective else None
        front0 = pareto_fronts(fit, [ind.age for ind in self.population], active=active)[0]
        return {
            "half_step": self.step, "population": "afpo", "generation": self.step,
            "best_fitness": float(fit.max()), "mean_fitness": float(fit.mean()),
            "median_fitness": float(np.median(fit)), "best_ever_fitness": self.best["fitness"],
            "n_species": len(front0),  # AFPO has no species: the size of the first Pareto front
            "n_simulations": stats.n_simulations, "n_cache_hits": stats.n_cache_hits,
            "n_diverged": stats.n_diverged,
        }

    # -- driver hooks ------------------------------------------------------------------------------
    def _advance(self) -> StepResult:
        stats = self._step()
        return StepResult(stats, self._row(stats))

    def _remaining_pairs(self, step: int) -> int:
        return (self.s.generations - step) * (self.s.population_size + 1)

    def _finalize(self) -> dict[str, Any]:
        b = self.best
        self._write_best(
            b["materials"], b["offsets"], recorded=b["fitness"], what="best individual",
            strategy=None, n=None, fitness=b["fitness"], sam_genome_key=b["id"], controller_genome_key=b["id"],
            generation=b["generation"],
        )
        runio.write_genomes_json(self.out, {
            "schema": GENOMES_SCHEMA,
            "best_sam": genome_to_data(b["sam"]),
            "best_controller": genome_to_data(b["controller"]),
            "population": [individual_to_data(ind) for ind in self.population],
        })
        return self._write_run_json(strategy=None, n=None, counts={"generations": self.s.generations},
                                    best_fitness=b["fitness"])


def run_afpo(study_config: StudyConfig, out_dir: str | Path, *, seed: int, threads: int = 1,
             log: Callable[[str], None] | None = None, attempt: str | None = None) -> dict[str, Any]:
    """Check the seed, then run (or resume) one AFPO run into ``out_dir`` (``attempt``: the workflow job's
    digest, see CheckpointedRun)."""
    settings = AfpoSettings.from_study_config(study_config, seed=seed)
    return AfpoRun(settings, out_dir, threads=threads, log=log, study_config=study_config, attempt=attempt).run()
