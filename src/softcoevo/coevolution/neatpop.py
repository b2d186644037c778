"""One neat-python 2.0.0 population driven step by step, with a checkpointable state.

neat-python's ``Population.run`` evaluates, reproduces and speciates in one call; coevolution needs
the three steps apart (the other population's collaborators are chosen between them), so this class
builds the same parts ``Population.__init__`` builds (stagnation, ``DefaultReproduction``,
``DefaultSpeciesSet``) and calls ``reproduce`` and ``speciate`` itself, as ``Population.run`` does.

Checkpointing: neat-python 2.0.0's ``__getstate__`` of ``DefaultGenomeConfig`` and
``DefaultSpeciesSet`` *consume* one value of their ``itertools.count`` while pickling, so a live run
would skip ids a resumed one does not. ``get_state`` therefore reads every counter without advancing
it, the species counter is detached while pickling, and ``from_state`` rebuilds them.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from contextlib import contextmanager
from itertools import count
from typing import Any

import neat
from neat.reporting import ReporterSet

_COUNT_RE = re.compile(r"^count\((-?\d+)\)$")


def peek_count(counter: Any) -> int | None:
    """The value ``next(counter)`` would return, without advancing an ``itertools.count`` (step 1)."""
    if counter is None:
        return None
    match = _COUNT_RE.match(repr(counter))
    if match is None:
        raise TypeError(f"peek_count: expected itertools.count with step 1, got {counter!r}")
    return int(match.group(1))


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
        """Everything that evolves (the config itself is reloaded from its file on resume).

        Pickle the result inside :meth:`counters_detached`, in one ``pickle.dumps`` together with
        anything else that shares genome objects (species members *are* population genomes).
        """
        return {
            "population": self.population,
            "species": self.species,
            "species_next": peek_count(self.species.indexer),
            "generation": self.generation,
            "genome_indexer": peek_count(self.reproduction.genome_indexer),
            "innovation_tracker": self.reproduction.innovation_tracker,
            "node_indexer": peek_count(self.config.genome_config.node_indexer),
        }

    @contextmanager
    def counters_detached(self) -> Iterator[None]:
        """Detach the species counter while pickling, so that pickling does not advance it."""
        counter = self.species.indexer
        self.species.indexer = None
        try:
            yield
        finally:
            self.species.indexer = counter

    @classmethod
    def from_state(cls, config: neat.Config, state: dict[str, Any]) -> "NeatPopulation":
        """Rebuild a population saved by :meth:`get_state` around a freshly loaded ``config``."""
        self = cls(config, create=False)
        self.population = state["population"]
        self.species = state["species"]
        nxt = state["species_next"]
        self.species.indexer = None if nxt is None else count(nxt)
        self.species.reporters = self.reporters
        self.generation = state["generation"]
        self.reproduction.genome_indexer = count(state["genome_indexer"])
        self.reproduction.innovation_tracker = state["innovation_tracker"]
        config.genome_config.innovation_tracker = state["innovation_tracker"]
        nxt = state["node_indexer"]
        config.genome_config.node_indexer = None if nxt is None else count(nxt)
        return self
