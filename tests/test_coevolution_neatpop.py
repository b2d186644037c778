"""Driving neat-python 2.0.0 by hand: generation loop and pickle-and-resume equivalence."""

import os
import pickle
import random
from itertools import count

import neat
import pytest

from softcoevo.coevolution.neatpop import NeatPopulation, peek_count

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _config(pop=10):
    cfg = neat.Config(neat.DefaultGenome, neat.DefaultReproduction, neat.DefaultSpeciesSet,
                      neat.DefaultStagnation, os.path.join(ROOT, "config", "neat", "controller.cfg"))
    cfg.pop_size = pop
    return cfg


def test_peek_count_does_not_advance():
    c = count(5)
    assert peek_count(c) == 5 and next(c) == 5 and peek_count(c) == 6
    assert peek_count(None) is None
    with pytest.raises(TypeError):
        peek_count(count(0, 2))


def _run(steps, *, resume_at=None):
    random.seed(3)
    pop = NeatPopulation(_config())
    trace = []
    for i in range(steps):
        for key in sorted(pop.population):
            pop.population[key].fitness = random.random()
        if resume_at == i:
            with pop.counters_detached():
                blob = pickle.dumps((pop.get_state(), random.getstate()))
            state, rnd = pickle.loads(blob)
            pop = NeatPopulation.from_state(_config(), state)
            random.setstate(rnd)
        pop.reproduce()
        trace.append((sorted(pop.population), sorted(pop.species.species), pop.generation,
                      [str(pop.population[k]) for k in sorted(pop.population)]))
    return trace


def test_resume_gives_the_same_genomes_ids_and_species():
    full = _run(8)
    assert full == _run(8, resume_at=4)
    assert all(len(t[0]) == 10 for t in full)  # 2.0.0 keeps the exact pop_size
    assert full[-1][2] == 8


def test_plain_pickle_of_live_species_would_break_equivalence():
    # Documents the neat-python 2.0.0 quirk the class works around: pickling advances the counter.
    pop = NeatPopulation(_config())
    before = peek_count(pop.species.indexer)
    pickle.dumps(pop.species)
    assert peek_count(pop.species.indexer) == before + 1
    with pop.counters_detached():
        pickle.dumps(pop.species)
    assert peek_count(pop.species.indexer) == before + 1


def test_fitness_map_requires_fitness():
    random.seed(0)
    pop = NeatPopulation(_config())
    with pytest.raises(RuntimeError, match="no fitness"):
        pop.fitness_map()
