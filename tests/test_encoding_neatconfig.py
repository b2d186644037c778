"""NEAT configuration files and load_neat_config (softcoevo.encoding.neatconfig)."""

from __future__ import annotations

import configparser
import pickle
from pathlib import Path

import neat
import pytest

from softcoevo.encoding.activations import SCALAR
from softcoevo.encoding.neatconfig import load_neat_config

CFG = Path(__file__).parents[1] / "config" / "neat"
MORPH9 = "sin neg_sin abs neg_abs square neg_square sqrt_abs neg_sqrt_abs sigmoid".split()
CTRL23 = MORPH9 + "clamped cube exp gauss hat identity inv log relu selu elu lelu tanh softplus".split()

# study-setup.md section 4, written out independently of the files
EXPECTED = {
    "morphology": dict(num_inputs=3, num_outputs=2, conn_add_prob=0.3, conn_delete_prob=0.15,
                       node_add_prob=0.3, node_delete_prob=0.15, activation_options=MORPH9),
    "controller": dict(num_inputs=4, num_outputs=1, conn_add_prob=0.2, conn_delete_prob=0.1,
                       node_add_prob=0.2, node_delete_prob=0.1, activation_options=CTRL23),
}
COMMON = dict(num_hidden=0, initial_connection="full", single_structural_mutation=False,
              activation_default="random", activation_mutate_rate=0.4,
              aggregation_options=["sum"], aggregation_mutate_rate=0.0,
              bias_init_mean=0.0, bias_init_stdev=1.0, bias_min_value=-30.0, bias_max_value=30.0,
              bias_mutate_power=0.5, bias_mutate_rate=0.3, bias_replace_rate=0.3,
              compatibility_disjoint_coefficient=1.0, compatibility_weight_coefficient=0.5,
              enabled_default="True", enabled_mutate_rate=0.5,
              response_init_mean=1.0, response_init_stdev=0.0, response_min_value=-3.0,
              response_max_value=3.0, response_mutate_rate=0.0, response_replace_rate=0.0,
              weight_init_mean=0.0, weight_init_stdev=1.0, weight_min_value=-30.0,
              weight_max_value=30.0, weight_mutate_power=0.5, weight_mutate_rate=0.8,
              weight_replace_rate=0.1, bias_init_type="gaussian", weight_init_type="gaussian")


@pytest.mark.parametrize("kind", ["morphology", "controller"])
@pytest.mark.parametrize("authors", [True, False])
def test_config_values(kind, authors):
    path = CFG / ("authors" if authors else "") / f"{kind}.cfg"
    c = load_neat_config(path)
    gc = c.genome_config
    assert gc.feed_forward is (not authors)
    for k, v in {**COMMON, **EXPECTED[kind]}.items():
        assert getattr(gc, k) == v, (path, k)
    assert (c.pop_size, c.fitness_criterion, c.fitness_threshold, c.reset_on_extinction) == (25, "max", 0.5, False)
    assert c.species_set_config.compatibility_threshold == 3.0
    s = c.stagnation_config
    assert (s.species_fitness_func, s.max_stagnation, s.species_elitism) == ("max", 20, 2)
    r = c.reproduction_config
    assert (r.elitism, r.survival_threshold, r.min_species_size) == (2, 0.4, 1)
    for name in gc.activation_options:
        assert gc.activation_defs.get(name) is SCALAR[name]


def test_feedforward_files_differ_from_authors_only_in_feed_forward():
    for kind in ("morphology", "controller"):
        a, b = configparser.ConfigParser(), configparser.ConfigParser()
        a.read(CFG / "authors" / f"{kind}.cfg")
        b.read(CFG / f"{kind}.cfg")
        da = {(s, k): v for s in a.sections() for k, v in a[s].items()}
        db = {(s, k): v for s in b.sections() for k, v in b[s].items()}
        assert set(da) == set(db)
        assert {k for k in da if da[k] != db[k]} == {("DefaultGenome", "feed_forward")}
        assert ("DefaultGenome", "single_structural_mutation") in da


def test_every_accepted_key_is_written():
    """neat 2.0.0 fills defaults for missing optional keys; every one is written explicitly."""
    for path in sorted(CFG.rglob("*.cfg")):
        p = configparser.ConfigParser()
        p.read(path)
        c = load_neat_config(path)
        written = set(p["DefaultGenome"])
        accepted = {q.name for q in c.genome_config._params}
        assert accepted <= written, (path, accepted - written)


def test_initial_recurrent_genomes_have_output_self_loops():
    c = load_neat_config(CFG / "authors" / "morphology.cfg")
    c.genome_config.innovation_tracker = neat.innovation.InnovationTracker()
    g = neat.DefaultGenome(1)
    g.configure_new(c.genome_config)
    assert set(g.connections) == {(i, o) for i in (-1, -2, -3) for o in (0, 1)} | {(0, 0), (1, 1)}


def test_unknown_activation_names_file(tmp_path):
    text = (CFG / "morphology.cfg").read_text().replace("neg_sqrt_abs sigmoid", "neg_sqrt_abs sigmoid cos")
    bad = tmp_path / "bad.cfg"
    bad.write_text(text)
    with pytest.raises(ValueError, match=r"bad\.cfg.*unknown activation.*'cos'"):
        load_neat_config(bad)


def test_missing_single_structural_mutation_rejected(tmp_path):
    text = "\n".join(l for l in (CFG / "morphology.cfg").read_text().splitlines()
                     if not l.startswith("single_structural_mutation"))
    bad = tmp_path / "nossm.cfg"
    bad.write_text(text)
    with pytest.raises(ValueError, match=r"nossm\.cfg.*single_structural_mutation"):
        load_neat_config(bad)


def test_missing_file_and_missing_key(tmp_path):
    with pytest.raises(ValueError, match="not found"):
        load_neat_config(tmp_path / "nope.cfg")
    text = "\n".join(l for l in (CFG / "controller.cfg").read_text().splitlines()
                     if not l.startswith("conn_add_prob"))
    bad = tmp_path / "nokey.cfg"
    bad.write_text(text)
    with pytest.raises(ValueError, match=r"nokey\.cfg.*conn_add_prob"):
        load_neat_config(bad)


def test_loaded_config_pickles():
    c = load_neat_config(CFG / "authors" / "controller.cfg")
    c2 = pickle.loads(pickle.dumps(c))
    assert c2.genome_config.activation_defs.get("neg_sin") is SCALAR["neg_sin"]
