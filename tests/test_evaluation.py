"""Pair evaluation: fitness equals a direct decode+simulate, the cache saves simulations, divergence handling."""

import json
import struct
from pathlib import Path

import numpy as np
import pytest

from softcoevo.canvas import DIMS
from softcoevo.evaluation import Evaluator
from softcoevo.physics.presets import physics_params_from_config

ROOT = Path(__file__).resolve().parents[1]


def _configs():
    from softcoevo.coevolution.neatpop import load_population_config

    return (load_population_config(str(ROOT / "config/neat/morphology.cfg"), 4),
            load_population_config(str(ROOT / "config/neat/controller.cfg"), 4))


def _genomes(cfg, n, start):
    import random

    from neat.innovation import InnovationTracker

    cfg.genome_config.innovation_tracker = InnovationTracker()
    random.seed(start)
    out = []
    for key in range(start, start + n):
        g = cfg.genome_type(key)
        g.configure_new(cfg.genome_config)
        out.append(g)
    return out


@pytest.fixture(scope="module")
def setup():
    sam_cfg, ctrl_cfg = _configs()
    return sam_cfg, ctrl_cfg, _genomes(sam_cfg, 3, 1), _genomes(ctrl_cfg, 2, 101)


def test_fitness_equals_direct_decode_and_simulate(setup):
    from softcoevo.encoding import decode_controller, decode_morphology
    from softcoevo.physics import PhysicsParams, simulate

    sam_cfg, ctrl_cfg, sams, ctrls = setup
    params = PhysicsParams.paper()
    ev = Evaluator(sam_cfg, ctrl_cfg, params=params, threads=1)
    pairs = [(s, c) for s in sams for c in ctrls]
    res = ev.evaluate(pairs)
    for k, (s, c) in enumerate(pairs):
        m = decode_morphology(s, sam_cfg, mode="feedforward")
        o = decode_controller(c, ctrl_cfg, m, mode="feedforward")
        direct = simulate(m, o, params)
        assert res.fitness[k] == direct.displacement_z
        assert res.outcomes[k].displacement_yz == direct.displacement_yz
        np.testing.assert_array_equal(res.materials[k], m)
    assert res.stats.n_pairs == 6 and res.stats.n_simulations + res.stats.n_cache_hits == 6

    again = ev.evaluate(pairs[::-1])  # every body is cached now
    assert again.stats.n_simulations == 0 and again.stats.n_cache_hits == 6
    np.testing.assert_array_equal(again.fitness, res.fitness[::-1])
    assert ev.totals.n_pairs == 12


def test_duplicates_in_one_batch_simulate_once(setup):
    sam_cfg, ctrl_cfg, sams, ctrls = setup
    ev = Evaluator(sam_cfg, ctrl_cfg, threads=1)
    res = ev.evaluate([(sams[0], ctrls[0])] * 3)
    assert res.stats.n_simulations == 1 and res.stats.n_cache_hits == 2
    assert len(set(res.fitness.tolist())) == 1


def test_controllers_differing_only_on_passive_sites_cost_one_simulation(setup):
    sam_cfg, ctrl_cfg, sams, ctrls = setup
    body = np.ones(DIMS, np.uint8)
    body[5:15, 2:6, 2:6] = 3

    def offsets(genome, config, materials, mode):  # the controller's key shows on passive sites only
        o = np.where(materials == 3, 0.125, 0.01 * genome.key)
        return o

    ev = Evaluator(sam_cfg, ctrl_cfg, threads=1, decode_morphology=lambda g, c, mode: body,
                   decode_controller=offsets)
    res = ev.evaluate([(sams[0], ctrls[0]), (sams[0], ctrls[1])])
    assert res.stats.n_simulations == 1 and res.stats.n_cache_hits == 1
    assert not np.array_equal(res.offsets[0], res.offsets[1])
    assert res.fitness[0] == res.fitness[1]


def test_threads_do_not_change_results(setup):
    sam_cfg, ctrl_cfg, sams, ctrls = setup
    pairs = [(s, c) for s in sams for c in ctrls]
    a = Evaluator(sam_cfg, ctrl_cfg, threads=1).evaluate(pairs)
    b = Evaluator(sam_cfg, ctrl_cfg, threads=2).evaluate(pairs)
    assert a.fitness.tobytes() == b.fitness.tobytes()


class _Fake:
    def __init__(self, dz, dyz, diverged):
        self.displacement_z, self.displacement_yz, self.diverged = dz, dyz, diverged


def test_diverged_gets_configured_fitness_and_is_counted(setup):
    sam_cfg, ctrl_cfg, sams, ctrls = setup
    answers = [_Fake(float("nan"), float("nan"), True), _Fake(0.002, 0.003, False), _Fake(float("nan"), 1.0, False)]

    def fake_simulate_many(ms, os_, params, *, threads):
        assert len(ms) == 3 and threads == 1
        return answers

    ev = Evaluator(sam_cfg, ctrl_cfg, diverged_fitness=-0.5, simulate_many=fake_simulate_many)
    res = ev.evaluate([(sams[0], ctrls[0]), (sams[1], ctrls[0]), (sams[2], ctrls[0])])
    assert res.fitness.tolist() == [-0.5, 0.002, -0.5]  # NaN without the flag counts as diverged too
    assert res.stats.n_diverged == 2
    state = json.loads(json.dumps(ev.get_state()))  # the state is JSON data (NaN included)
    ev2 = Evaluator(sam_cfg, ctrl_cfg, diverged_fitness=-0.5, simulate_many=fake_simulate_many)
    ev2.set_state(state, "evaluator")
    assert ev2.evaluate([(sams[1], ctrls[0])]).stats.n_cache_hits == 1
    assert ev2.totals.n_diverged == 2
    bits = lambda cache: [(k, struct.pack("<dd?", *v)) for k, v in cache.items()]  # noqa: E731
    assert bits(ev2.cache)[:3] == bits(ev.cache)  # order and every bit (NaN, flags) kept
    # the cache of the first checkpoint.json layout (one list per entry) is still read
    entries = [[k.hex(), dz, dyz, div] for k, (dz, dyz, div) in ev.cache.items()]
    ev3 = Evaluator(sam_cfg, ctrl_cfg, diverged_fitness=-0.5, simulate_many=fake_simulate_many)
    ev3.set_state(json.loads(json.dumps({"cache": entries, "counts": state["counts"]})), "evaluator")
    assert bits(ev3.cache) == bits(ev.cache)


def test_params_from_config_and_bad_input(setup):
    from softcoevo.physics import PhysicsParams

    assert physics_params_from_config({"preset": "paper"}) == PhysicsParams.paper()
    assert physics_params_from_config({"preset": "paper", "stop_time_s": 0.02}).stop_time == 0.02
    with pytest.raises(ValueError, match="physics.preset.*'fast'.*paper"):
        physics_params_from_config({"preset": "fast"})
    sam_cfg, ctrl_cfg, _, _ = setup
    with pytest.raises(ValueError, match="threads"):
        Evaluator(sam_cfg, ctrl_cfg, threads=0)
    # encoding.mode and coevolution.diverged_fitness are config values: studyconfig checks them, once
    from softcoevo.studyconfig import StudyConfigError, from_mapping

    with pytest.raises(StudyConfigError, match="key 'encoding.mode'.*'cnn'"):
        from_mapping({"encoding": {"mode": "cnn"}}, check_files=False)
    with pytest.raises(StudyConfigError, match="key 'coevolution.diverged_fitness'"):
        from_mapping({"coevolution": {"diverged_fitness": float("nan")}}, check_files=False)
