"""Driving neat-python 2.0.0 by hand: generation loop and pickle-and-resume equivalence."""

import os
import pickle
import random
from itertools import count

import neat
import pytest

from softcoevo.coevolution.neatpop import NeatPopulation, _read_counter, next_node_key, restore_node_key

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _config(pop=10):
    cfg = neat.Config(neat.DefaultGenome, neat.DefaultReproduction, neat.DefaultSpeciesSet,
                      neat.DefaultStagnation, os.path.join(ROOT, "config", "neat", "controller.cfg"))
    cfg.pop_size = pop
    return cfg


def test_reading_a_counter_leaves_one_at_the_same_position():
    value, fresh = _read_counter(count(5))
    assert value == 5 and next(fresh) == 5 and next(fresh) == 6
    assert _read_counter(None) == (None, None)
    with pytest.raises(TypeError):
        _read_counter(count(0, 2))


def test_node_key_survives_a_checkpoint_round_trip():
    cfg = _config()
    assert next_node_key(cfg.genome_config) is None  # no node created yet
    assert cfg.genome_config.get_new_node_key({0: None, 3: None}) == 4
    assert next_node_key(cfg.genome_config) == 5
    assert next_node_key(cfg.genome_config) == 5  # reading does not advance it
    fresh = _config()
    restore_node_key(fresh.genome_config, 5)
    assert fresh.genome_config.get_new_node_key({}) == 5
    assert cfg.genome_config.get_new_node_key({}) == 5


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
    before = pop.get_state()["species_next"]
    pickle.dumps(pop.species)
    assert pop.get_state()["species_next"] == before + 1
    with pop.counters_detached():
        pickle.dumps(pop.species)
    assert pop.get_state()["species_next"] == before + 1


def test_fitness_map_requires_fitness():
    random.seed(0)
    pop = NeatPopulation(_config())
    with pytest.raises(RuntimeError, match="no fitness"):
        pop.fitness_map()
