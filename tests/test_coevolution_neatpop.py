"""Driving neat-python 2.0.0 by hand: generation loop and checkpoint-and-resume equivalence (through JSON)."""

import os
import random
from itertools import count

import neat
import pytest

from softcoevo import statedata
from softcoevo.coevolution import neatdata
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
            blob = statedata.dumps([pop.get_state(), statedata.python_random_to_data(random.getstate())])
            state, rnd = statedata.loads(blob, "blob")
            pop = NeatPopulation.from_state(_config(), state, "state")
            random.setstate(statedata.python_random_from_data(rnd, "random"))
        pop.reproduce()
        trace.append((sorted(pop.population), sorted(pop.species.species), pop.generation,
                      [str(pop.population[k]) for k in sorted(pop.population)]))
    return trace


def test_resume_gives_the_same_genomes_ids_and_species():
    full = _run(8)
    assert full == _run(8, resume_at=4)
    assert all(len(t[0]) == 10 for t in full)  # 2.0.0 keeps the exact pop_size
    assert full[-1][2] == 8


def test_a_restored_population_shares_its_genomes_with_its_species():
    # neat assigns fitness through the population and reads it through the species: the same objects
    random.seed(5)
    pop = NeatPopulation(_config())
    for key in sorted(pop.population):
        pop.population[key].fitness = random.random()
    pop.reproduce()
    back = NeatPopulation.from_state(_config(), statedata.loads(statedata.dumps(pop.get_state()), "x"), "state")
    assert list(back.population) == list(pop.population)
    assert [str(g) for g in back.population.values()] == [str(g) for g in pop.population.values()]
    assert list(back.species.species) == list(pop.species.species) and back.species.species
    for sid, s in back.species.species.items():
        assert list(s.members) == list(pop.species.species[sid].members)
        assert all(g is back.population[k] for k, g in s.members.items())
        assert s.representative is back.population[s.representative.key]
    assert back.species.genome_to_species == pop.species.genome_to_species
    assert next(back.species.indexer) == next(pop.species.indexer)


def test_a_genome_reads_back_with_every_float_bit_and_gene_order():
    random.seed(2)
    cfg = _config()
    pop = NeatPopulation(cfg)
    g = next(iter(pop.population.values()))
    nodes = list(g.nodes.values())
    nodes[0].bias, nodes[0].response = 0.1 + 0.2, 5e-324  # not short decimals; a subnormal
    g.fitness = -1 / 3
    g.nodes = dict(reversed(list(g.nodes.items())))  # an order that is not sorted
    back = neatdata.genome_from_data(statedata.loads(statedata.dumps(neatdata.genome_to_data(g)), "x"), "g")
    assert list(back.nodes) == list(g.nodes) and list(back.connections) == list(g.connections)
    for a, b in zip([*g.nodes.values(), *g.connections.values()], [*back.nodes.values(), *back.connections.values()]):
        assert vars(a) == vars(b)
    assert back.nodes[nodes[0].key].bias == 0.1 + 0.2 and back.nodes[nodes[0].key].response == 5e-324
    assert back.fitness == -1 / 3 and back.key == g.key


def test_a_genome_with_unknown_state_is_not_written():
    random.seed(2)
    g = next(iter(NeatPopulation(_config()).population.values()))
    g.extra = 1  # state the file format does not know would be lost on resume
    with pytest.raises(TypeError, match="extra"):
        neatdata.genome_to_data(g)


def test_fitness_map_requires_fitness():
    random.seed(0)
    pop = NeatPopulation(_config())
    with pytest.raises(RuntimeError, match="no fitness"):
        pop.fitness_map()
