"""The compiled evaluator against neat-python's own networks (softcoevo.encoding.compiled)."""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import neat
import numpy as np
import pytest

from softcoevo.encoding.compiled import compile_genome, evaluate_feedforward, run_recurrent
from softcoevo.encoding.decode import query_sites
from softcoevo.encoding.neatconfig import load_neat_config
from softcoevo.encoding.sample import evolved_genomes

from genome_helpers import hand_genome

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


def test_feedforward_parity_with_neat(ff_sample):
    kind, config, genomes = ff_sample
    _assert_sample_is_rich(config, genomes, MORPH_OPTIONS if kind == "morphology" else CTRL_OPTIONS)
    pts = _points(kind)
    rows = pts.tolist()  # Python floats, as in the authors' code
    cols = tuple(np.ascontiguousarray(pts[:, i]) for i in range(pts.shape[1]))
    n_nan = 0
    for g in genomes:
        net = neat.nn.FeedForwardNetwork.create(g, config)
        ref = np.array([net.activate(r) for r in rows])
        ours = evaluate_feedforward(compile_genome(g, config.genome_config, recurrent=False), cols).T
        assert ours.shape == ref.shape
        np.testing.assert_array_equal(np.isnan(ours), np.isnan(ref), err_msg=f"genome {g.key}")
        ok = ~np.isnan(ref)
        np.testing.assert_allclose(ours[ok], ref[ok], rtol=1e-12, atol=0, err_msg=f"genome {g.key}")
        n_nan += int((~ok).sum())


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
        ours = run_recurrent(compile_genome(g, config.genome_config, recurrent=True), pts)
        assert np.array_equal(ours, ref, equal_nan=True), f"genome {g.key}"


def _genome(config, key, nodes, conns):
    """Hand-built genome: nodes {key: (activation, bias)}, conns [(in, out, weight, enabled)]."""
    return hand_genome(key, nodes, conns)


def test_recurrent_square_overflow_gives_inf_not_exception():
    """study-setup section 4 'Hazard': neat's own square raises OverflowError; ours gives inf."""
    config = load_neat_config(CFG / "authors" / "morphology.cfg")
    g = _genome(config, 3, {0: ("square", 1.0), 1: ("identity", 0.0)},
                [(-1, 0, 1.0, True), (0, 0, 2.0, True), (-2, 1, 1.0, True)])
    pts = query_sites()[0]
    out = run_recurrent(compile_genome(g, config.genome_config, recurrent=True), pts)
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
        out = evaluate_feedforward(compile_genome(g, config.genome_config, recurrent=False),
                                   (x, x, x))
    assert np.all(np.isnan(out[0])) and np.all(out[1] == np.inf)


def test_feedforward_rejects_cycles():
    config = load_neat_config(CFG / "authors" / "morphology.cfg")
    g = _genome(config, 8, {0: ("identity", 0.0), 1: ("identity", 0.0)},
                [(-1, 0, 1.0, True), (0, 0, 0.5, True), (-2, 1, 1.0, True)])
    with pytest.raises(ValueError, match="genome 8.*recurrent"):
        compile_genome(g, config.genome_config, recurrent=False)
    # a disabled self-loop is no cycle
    g.connections[(0, 0)].enabled = False
    prog = compile_genome(g, config.genome_config, recurrent=False)
    out = evaluate_feedforward(prog, (np.array([2.0]), np.array([3.0]), np.array([4.0])))
    np.testing.assert_array_equal(out[:, 0], [2.0, 3.0])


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
    out = run_recurrent(compile_genome(g, config.genome_config, recurrent=True), pts)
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


@pytest.mark.parametrize("name", sorted(set(CTRL_OPTIONS)))
def test_every_activation_exact_in_cycles_and_chains(name):
    """Each activation inside a cycle loop (output self-loop), in a time-vectorised hidden node,
    and in the single straight-line loop used on Python >= 3.12, equals RecurrentNetwork."""
    from softcoevo.encoding.compiled import _run_recurrent_scc, _run_recurrent_straight

    config = load_neat_config(CFG / "authors" / "controller.cfg")
    g = _genome(config, 40, {0: (name, 0.3), 2: (name, -0.2), 3: ("sin", 0.1)},
                [(i, o, w, True) for i, o, w in [(-1, 2, 0.7), (-4, 2, -1.3), (-2, 0, 0.25), (0, 0, 0.9),
                                                  (2, 0, 1.1), (-3, 0, -0.4), (3, 0, 0.6), (0, 3, 0.8),
                                                  (3, 3, -0.5)]])
    pts = _points("controller")
    net = neat.nn.RecurrentNetwork.create(g, config)
    ref = np.array([net.activate(r) for r in pts.tolist()])
    prog = compile_genome(g, config.genome_config, recurrent=True)
    with np.errstate(all="ignore"):
        a = _run_recurrent_scc(prog, pts)
    b = _run_recurrent_straight(prog, pts)
    assert np.array_equal(a, ref, equal_nan=True)
    assert np.array_equal(b, ref, equal_nan=True)
    assert np.array_equal(run_recurrent(prog, pts), ref, equal_nan=True)
