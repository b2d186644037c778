"""neat-python 2.0.0 driven by hand: the one module that touches its internal state.

``NeatPopulation`` is one population driven step by step, with a checkpointable state; the
functions below read and restore the counters and innovation tracker of a genome config, which the
AFPO loop evolves without a population.

neat-python's ``Population.run`` evaluates, reproduces and speciates in one call; coevolution needs
the three steps apart (the other population's collaborators are chosen between them), so this class
builds the same parts ``Population.__init__`` builds (stagnation, ``DefaultReproduction``,
``DefaultSpeciesSet``) and calls ``reproduce`` and ``speciate`` itself, as ``Population.run`` does.

Checkpointing: an ``itertools.count`` cannot be read without advancing it, so the checkpoint stores
each counter's next value as an int (the live counter is replaced by one at the same position) and
resuming rebuilds the counters; everything else is written as data by softcoevo.coevolution.neatdata.
"""

from __future__ import annotations

from itertools import count
from typing import Any

import neat
from neat.reporting import ReporterSet

from softcoevo.coevolution import neatdata
from softcoevo.statedata import as_dict, as_int, as_opt_int


def _read_counter(counter: count | None) -> tuple[int | None, count | None]:
    """(the value ``next(counter)`` would give, a counter at the same position to use instead).

    An ``itertools.count`` cannot be read without advancing it, so it is advanced twice (which also
    checks its step is 1) and replaced by a fresh one; None (no counter yet) stays None.
    """
    if counter is None:
        return None, None
    first, second = next(counter), next(counter)
    if second != first + 1:
        raise TypeError(f"expected an itertools.count with step 1, got one with step {second - first}")
    return first, count(first)


def _counter_at(value: int | None) -> count | None:
    return None if value is None else count(value)


def load_population_config(path: str, population_size: int) -> neat.Config:
    """A NEAT config (custom activations registered) with pop_size overridden by the study config."""
    from softcoevo.encoding import load_neat_config

    cfg = load_neat_config(path)
    cfg.pop_size = int(population_size)
    return cfg


def next_node_key(genome_config: Any) -> int | None:
    """The node key the config hands out next (None before its first new node), for a checkpoint."""
    value, genome_config.node_indexer = _read_counter(genome_config.node_indexer)
    return value


def restore_node_key(genome_config: Any, value: int | None) -> None:
    """Undo :func:`next_node_key` on a freshly loaded config."""
    genome_config.node_indexer = _counter_at(value)


def use_innovation_tracker(genome_config: Any, tracker: Any) -> None:
    """Make the config's genomes number their new connections with ``tracker`` (neat's
    ``DefaultReproduction`` does this for a population; AFPO keeps one tracker per genome kind)."""
    genome_config.innovation_tracker = tracker


class NeatPopulation:
    """A NEAT population: genomes, species, reproduction and the generation counter."""

    def __init__(self, config: neat.Config, *, create: bool = True) -> None:
        self.config = config
        self.reporters = ReporterSet()
        stagnation = config.stagnation_type(config.stagnation_config, self.reporters)
        self.reproduction = config.reproduction_type(config.reproduction_config, self.reporters, stagnation)
        self.species = config.species_set_type(config.species_set_config, self.reporters)
        self.generation = 0
        self.population: dict[int, Any] = {}
        if create:
            self.population = self.reproduction.create_new(config.genome_type, config.genome_config, config.pop_size)
            self.species.speciate(config, self.population, self.generation)

    # -- evolution ---------------------------------------------------------------------------------
    def fitness_map(self) -> dict[int, float]:
        """Genome key -> latest assigned fitness (every genome must have one)."""
        out = {}
        for key, genome in self.population.items():
            if genome.fitness is None:
                raise RuntimeError(f"genome {key} has no fitness yet")
            out[key] = float(genome.fitness)
        return out

    def reproduce(self) -> None:
        """One NEAT generation: stagnation, offspring allocation, crossover+mutation, speciation."""
        cfg = self.config
        new = self.reproduction.reproduce(cfg, self.species, cfg.pop_size, self.generation)
        if not self.species.species:
            if not cfg.reset_on_extinction:
                raise RuntimeError(
                    f"NEAT population went extinct at generation {self.generation} (reset_on_extinction=False)"
                )
            new = self.reproduction.create_new(cfg.genome_type, cfg.genome_config, cfg.pop_size)
        self.population = new
        self.species.speciate(cfg, self.population, self.generation)
        self.generation += 1

    def n_species(self) -> int:
        return len(self.species.species)

    # -- checkpoint --------------------------------------------------------------------------------
    def get_state(self) -> dict[str, Any]:
        """Everything that evolves, as JSON data (softcoevo.coevolution.neatdata); the config itself is
        reloaded from its file on resume."""
        species_next, self.species.indexer = _read_counter(self.species.indexer)
        genome_next, self.reproduction.genome_indexer = _read_counter(self.reproduction.genome_indexer)
        return {
            "population": neatdata.population_to_data(self.population),
            "species": neatdata.species_to_data(self.species.species, self.species.genome_to_species, self.population),
            "species_next": species_next,
            "generation": self.generation,
            "genome_indexer": genome_next,
            "innovation_tracker": neatdata.tracker_to_data(self.reproduction.innovation_tracker),
            "node_indexer": next_node_key(self.config.genome_config),
        }

    @classmethod
    def from_state(cls, config: neat.Config, state: Any, where: str) -> "NeatPopulation":
        """Rebuild a population saved by :meth:`get_state` around a freshly loaded ``config``;
        StateError naming the entry (under ``where``) that is not what get_state writes."""
        d = as_dict(state, where, keys=("population", "species", "species_next", "generation", "genome_indexer",
                                        "innovation_tracker", "node_indexer"))
        self = cls(config, create=False)
        self.population = neatdata.population_from_data(d["population"], f"{where}.population")
        self.species.species, self.species.genome_to_species = neatdata.species_from_data(
            d["species"], f"{where}.species", self.population)
        self.species.indexer = _counter_at(as_opt_int(d["species_next"], f"{where}.species_next"))
        self.generation = as_int(d["generation"], f"{where}.generation")
        self.reproduction.genome_indexer = count(as_int(d["genome_indexer"], f"{where}.genome_indexer"))
        tracker = neatdata.tracker_from_data(d["innovation_tracker"], f"{where}.innovation_tracker")
        self.reproduction.innovation_tracker = tracker
        use_innovation_tracker(config.genome_config, tracker)
        restore_node_key(config.genome_config, as_opt_int(d["node_indexer"], f"{where}.node_indexer"))
        return self
