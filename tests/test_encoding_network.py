"""compile_genome (softcoevo.encoding.network), the native program evaluator it feeds and the fallback,
against neat-python's own networks and hand-computed values."""

from __future__ import annotations

import math
import sys
import warnings
from pathlib import Path

import neat
import numpy as np
import pytest

from softcoevo.encoding.decode import query_sites
from softcoevo.encoding.fallback import network_outputs
from softcoevo.encoding.neatconfig import load_neat_config
from softcoevo.encoding.network import compile_genome

from genome_helpers import hand_genome
from genome_samples import evolved_genomes
from native_program import feedforward_grid, recurrent_rows

EXACT_SUM = sys.version_info < (3, 12)  # the native recurrent evaluator needs Python's plain float sum
needs_exact_sum = pytest.mark.skipif(not EXACT_SUM, reason="recurrent programs take the fallback on Python >= 3.12")

CFG = Path(__file__).parents[1] / "config" / "neat"
MORPH_OPTIONS = "sin neg_sin abs neg_abs square neg_square sqrt_abs neg_sqrt_abs sigmoid".split()
CTRL_OPTIONS = MORPH_OPTIONS + (
    "clamped cube exp gauss hat identity inv log relu selu elu lelu tanh softplus".split()
)


def _points(kind: str) -> np.ndarray:
    """Query points: the morphology interior, or every site with random material ids."""
    if kind == "morphology":
        return query_sites()[0]
    coords = query_sites(shell=False)[0]
    mats = np.random.default_rng(5).choice([0.0, 1.0, 3.0], size=len(coords))
    return np.column_stack([coords, mats])


@pytest.fixture(scope="module", params=["morphology", "controller"])
def ff_sample(request):
    config, genomes = evolved_genomes(CFG / f"{request.param}.cfg", n=200, generations=20, seed=11)
    return request.param, config, genomes


@pytest.fixture(scope="module", params=["morphology", "controller"])
def rec_sample(request):
    config, genomes = evolved_genomes(CFG / "authors" / f"{request.param}.cfg", n=200, generations=20, seed=12)
    return request.param, config, genomes


def _assert_sample_is_rich(config, genomes, options):
    assert len(genomes) >= 200
    with_hidden = sum(any(k not in config.genome_config.output_keys for k in g.nodes) for g in genomes)
    assert with_hidden >= 50, with_hidden
    used = {n.activation for g in genomes for n in g.nodes.values()}
    assert used == set(options)


def _grid_of(kind: str, pts: np.ndarray) -> tuple[tuple[np.ndarray, ...], np.ndarray | None]:
    """The grid axes of ``_points(kind)`` (scan order) and, for controllers, the (z, y, x) material ids."""
    axes = tuple(np.unique(pts[:, i]) for i in range(3))
    extra = None if kind == "morphology" else pts[:, 3].reshape(len(axes[2]), len(axes[1]), len(axes[0]))
    return axes, extra


def test_feedforward_parity_with_neat(ff_sample):
    kind, config, genomes = ff_sample
    _assert_sample_is_rich(config, genomes, MORPH_OPTIONS if kind == "morphology" else CTRL_OPTIONS)
    pts = _points(kind)
    rows = pts.tolist()  # Python floats, as in the authors' code
    axes, extra = _grid_of(kind, pts)
    for g in genomes:
        net = neat.nn.FeedForwardNetwork.create(g, config)
        ref = np.array([net.activate(r) for r in rows])
        ours = feedforward_grid(compile_genome(g, config.genome_config, recurrent=False), *axes, extra=extra)
        ours = ours.reshape(ours.shape[0], -1).T  # (z, y, x) grid raveled = scan order
        assert ours.shape == ref.shape
        if EXACT_SUM:
            assert np.array_equal(ours, ref, equal_nan=True), f"genome {g.key}"
        np.testing.assert_array_equal(np.isnan(ours), np.isnan(ref), err_msg=f"genome {g.key}")
        ok = ~np.isnan(ref)
        np.testing.assert_allclose(ours[ok], ref[ok], rtol=1e-12, atol=0, err_msg=f"genome {g.key}")


@needs_exact_sum
def test_recurrent_parity_with_neat_in_scan_order(rec_sample):
    kind, config, genomes = rec_sample
    _assert_sample_is_rich(config, genomes, MORPH_OPTIONS if kind == "morphology" else CTRL_OPTIONS)
    # recurrent structure beyond the initial output self-loops: hidden self-loops or 2-cycles
    n_out = config.genome_config.num_outputs
    assert any(
        i >= n_out and ((i, i) == (i, o) or (o, i) in g.connections)
        for g in genomes for (i, o) in g.connections
    )
    pts = _points(kind)
    rows = pts.tolist()
    for g in genomes:
        net = neat.nn.RecurrentNetwork.create(g, config)  # state carried across all queries
        ref = np.array([net.activate(r) for r in rows])
        ours = recurrent_rows(compile_genome(g, config.genome_config, recurrent=True), pts)
        assert np.array_equal(ours, ref, equal_nan=True), f"genome {g.key}"


def _genome(config, key, nodes, conns):
    """Hand-built genome: nodes {key: (activation, bias)}, conns [(in, out, weight, enabled)]."""
    return hand_genome(key, nodes, conns)


def test_recurrent_square_overflow_gives_inf_not_exception():
    """study-setup section 4 'Hazard': neat's own square raises OverflowError; ours gives inf, natively and
    in the fallback (neat's network with the guarded square registered)."""
    config = load_neat_config(CFG / "authors" / "morphology.cfg")
    g = _genome(config, 3, {0: ("square", 1.0), 1: ("identity", 0.0)},
                [(-1, 0, 1.0, True), (0, 0, 2.0, True), (-2, 1, 1.0, True)])
    pts = query_sites()[0]
    out = network_outputs(g, config, pts, recurrent=True)
    if EXACT_SUM:
        assert np.array_equal(recurrent_rows(compile_genome(g, config.genome_config, recurrent=True), pts), out)
    # hand recurrence: v_t = (1 + x_t + 2 v_{t-1})^2 until it overflows to inf, then stays inf
    v, expect = 0.0, []
    for x in pts[:, 0].tolist():
        try:
            v = (1.0 + x + 2.0 * v) ** 2
        except OverflowError:
            v = math.inf
        expect.append(v)
    assert np.array_equal(out[:, 0], np.array(expect))
    assert np.isinf(out[-1, 0]) and np.isfinite(out[0, 0])
    np.testing.assert_array_equal(out[:, 1], pts[:, 1])  # identity of y, no delay from inputs
    stock = neat.Config(neat.DefaultGenome, neat.DefaultReproduction, neat.DefaultSpeciesSet,
                        neat.DefaultStagnation, str(CFG / "authors" / "morphology.cfg"))
    net = neat.nn.RecurrentNetwork.create(g, stock)
    with pytest.raises(OverflowError):
        for r in pts.tolist():
            net.activate(r)


def test_feedforward_overflow_is_silent():
    config = load_neat_config(CFG / "morphology.cfg")
    # chain of squares overflows to inf; inf + (-inf) at the output gives NaN
    nodes = {0: ("identity", 0.0), 1: ("identity", 0.0)}
    conns, prev = [], -1
    for h in range(2, 10):
        nodes[h] = ("square", 30.0)
        conns.append((prev, h, 30.0, True))
        prev = h
    nodes[10] = ("square", 0.0)
    conns += [(prev, 10, 1.0, True), (prev, 0, 1.0, True), (10, 0, -1.0, True), (prev, 1, 1.0, True)]
    g = _genome(config, 5, nodes, conns)
    x = np.arange(1.0, 19.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        out = feedforward_grid(compile_genome(g, config.genome_config, recurrent=False),
                               x, np.ones(1), np.ones(1))[:, 0, 0, :]
        fallback = network_outputs(g, config, np.column_stack([x, x, x]), recurrent=False).T
    assert np.all(np.isnan(out[0])) and np.all(out[1] == np.inf)
    assert np.array_equal(fallback, out, equal_nan=True)


def test_feedforward_rejects_cycles():
    config = load_neat_config(CFG / "authors" / "morphology.cfg")
    g = _genome(config, 8, {0: ("identity", 0.0), 1: ("identity", 0.0)},
                [(-1, 0, 1.0, True), (0, 0, 0.5, True), (-2, 1, 1.0, True)])
    with pytest.raises(ValueError, match="genome 8.*recurrent"):
        compile_genome(g, config.genome_config, recurrent=False)
    with pytest.raises(ValueError, match="genome 8.*recurrent"):
        network_outputs(g, config, np.zeros((1, 3)), recurrent=False)  # neat's network would give 0.0
    # a disabled self-loop is no cycle
    g.connections[(0, 0)].enabled = False
    prog = compile_genome(g, config.genome_config, recurrent=False)
    out = feedforward_grid(prog, np.array([2.0]), np.array([3.0]), np.array([4.0]))
    np.testing.assert_array_equal(out[:, 0, 0, 0], [2.0, 3.0])
    np.testing.assert_array_equal(network_outputs(g, config, np.array([[2.0, 3.0, 4.0]]), recurrent=False), [[2.0, 3.0]])


def test_recurrent_semantics_by_hand():
    """One-step delays through hidden nodes, zero-valued unfed nodes, and unreset state."""
    config = load_neat_config(CFG / "authors" / "morphology.cfg")
    # h2 = x (current input); out0 = h2_prev + 0.5*out0_prev; out1 reads h3 which has no inputs
    g = _genome(config, 9, {0: ("identity", 0.0), 1: ("identity", 0.25), 2: ("identity", 0.0),
                            3: ("identity", 7.0)},
                [(-1, 2, 1.0, True), (2, 0, 1.0, True), (0, 0, 0.5, True), (3, 1, 1.0, True),
                 (-3, 1, 1.0, False)])
    x = np.array([1.0, 2.0, 3.0, 4.0])
    pts = np.column_stack([x, np.zeros(4), np.full(4, 9.0)])
    out = network_outputs(g, config, pts, recurrent=True)
    if EXACT_SUM:
        assert np.array_equal(recurrent_rows(compile_genome(g, config.genome_config, recurrent=True), pts), out)
    # out0: t0: 0 ; t1: h(t0)=1 + 0 = 1 ; t2: 2 + 0.5 = 2.5 ; t3: 3 + 1.25 = 4.25
    np.testing.assert_array_equal(out[:, 0], [0.0, 1.0, 2.5, 4.25])
    # node 3 has no incoming connection: neat never evaluates it, so it stays 0.0 (not bias 7)
    np.testing.assert_array_equal(out[:, 1], [0.25] * 4)


def test_wrong_input_count_names_genome():
    ctrl = load_neat_config(CFG / "controller.cfg")
    morph = load_neat_config(CFG / "morphology.cfg")
    _, genomes = evolved_genomes(CFG / "controller.cfg", n=10, generations=0, seed=1)
    g = genomes[0]
    with pytest.raises(ValueError, match=rf"genome {g.key}\b.*other CPPN population"):
        compile_genome(g, morph.genome_config, recurrent=False)
    compile_genome(g, ctrl.genome_config, recurrent=False)  # fine with its own config


@needs_exact_sum
@pytest.mark.parametrize("name", sorted(set(CTRL_OPTIONS)))
def test_every_activation_exact_in_cycles_and_chains(name):
    """Each activation inside a cycle (output self-loop, a two-node cycle) and in a hidden node
    outside any cycle: the native recurrent evaluator equals RecurrentNetwork."""

    config = load_neat_config(CFG / "authors" / "controller.cfg")
    g = _genome(config, 40, {0: (name, 0.3), 2: (name, -0.2), 3: ("sin", 0.1)},
                [(i, o, w, True) for i, o, w in [(-1, 2, 0.7), (-4, 2, -1.3), (-2, 0, 0.25), (0, 0, 0.9),
                                                  (2, 0, 1.1), (-3, 0, -0.4), (3, 0, 0.6), (0, 3, 0.8),
                                                  (3, 3, -0.5)]])
    pts = _points("controller")
    net = neat.nn.RecurrentNetwork.create(g, config)
    ref = np.array([net.activate(r) for r in pts.tolist()])
    prog = compile_genome(g, config.genome_config, recurrent=True)
    assert np.array_equal(recurrent_rows(prog, pts), ref, equal_nan=True)
