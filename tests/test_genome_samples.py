"""Evolved genome samples (tests/genome_samples.py)."""

from __future__ import annotations

import random
from pathlib import Path

import pytest

from genome_samples import evolved_genomes

CFG = Path(__file__).parents[1] / "config" / "neat"


def _signature(genomes):
    return [(g.key, sorted((k, n.activation, n.bias) for k, n in g.nodes.items()),
             sorted((k, c.weight, c.enabled) for k, c in g.connections.items())) for g in genomes]


def test_deterministic_and_seed_dependent():
    random.seed(123)
    before = random.random()
    random.seed(123)
    _, a = evolved_genomes(CFG / "morphology.cfg", n=20, generations=5, seed=4)
    assert random.random() == before  # global random state restored
    _, b = evolved_genomes(CFG / "morphology.cfg", n=20, generations=5, seed=4)
    _, c = evolved_genomes(CFG / "morphology.cfg", n=20, generations=5, seed=5)
    assert _signature(a) == _signature(b)
    assert _signature(a) != _signature(c)


def test_generations_grow_structure():
    _, g0 = evolved_genomes(CFG / "controller.cfg", n=30, generations=0, seed=1)
    _, g20 = evolved_genomes(CFG / "controller.cfg", n=30, generations=20, seed=1)
    assert all(set(g.nodes) == {0} for g in g0)  # initial genomes: the output node only
    assert sum(len(g.nodes) > 1 for g in g20) >= 10


def test_bad_sizes():
    with pytest.raises(ValueError, match="n must be >= 2"):
        evolved_genomes(CFG / "controller.cfg", n=1)
