"""The native evaluator (softcoevo._cppn via encoding.native) against neat-python's networks, and the
decoders' choice between it and the fallback (neat's networks, encoding.fallback)."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import neat
import numpy as np
import pytest

from softcoevo import _cppn
from softcoevo.encoding import activations, decode, native
from softcoevo.encoding.activations import SCALAR
from softcoevo.encoding.decode import (
    decode_controller,
    decode_controllers,
    decode_morphologies,
    decode_morphology,
    query_sites,
)
from softcoevo.encoding.neatconfig import load_neat_config
from softcoevo.encoding.network import compile_genome

from genome_helpers import hand_genome as _genome
from genome_samples import evolved_genomes
from native_program import feedforward_grid, recurrent_rows, to_native
from neat_reference import neat_decode_controller, neat_decode_morphology

CFG = Path(__file__).parents[1] / "config" / "neat"
EXACT_SUM = sys.version_info < (3, 12)  # neat's sum() is plain addition there
MORPH_GRID = (np.arange(1.0, 19.0), np.arange(1.0, 7.0), np.arange(1.0, 7.0))
CTRL_GRID = (np.arange(20.0), np.arange(8.0), np.arange(8.0))


def _mats(seed: int = 5) -> np.ndarray:
    """Random material ids, [x, y, z] uint8."""
    return np.random.default_rng(seed).choice(np.array([0, 1, 3], dtype=np.uint8), size=(20, 8, 8))


def _scan_rows(kind: str, mats: np.ndarray | None = None) -> np.ndarray:
    """Query points in scan order (z, y, x): morphology interior, or every site + material."""
    if kind == "morphology":
        return query_sites()[0]
    coords = query_sites(shell=False)[0]
    m = mats[coords[:, 0].astype(int), coords[:, 1].astype(int), coords[:, 2].astype(int)]
    return np.column_stack([coords, m.astype(np.float64)])


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    """Bit-for-bit equality up to NaN payloads (zeros must agree in sign too)."""
    a, b = np.asarray(a, np.float64), np.asarray(b, np.float64)
    if a.shape != b.shape or not np.array_equal(a, b, equal_nan=True):
        return False
    return bool(np.array_equal(np.signbit(a[a == 0]), np.signbit(b[b == 0])))


@pytest.fixture(scope="module", params=["morphology", "controller"])
def ff_sample(request):
    config, genomes = evolved_genomes(CFG / f"{request.param}.cfg", n=120, generations=20, seed=41)
    return request.param, config, genomes


@pytest.fixture(scope="module", params=["morphology", "controller"])
def rec_sample(request):
    config, genomes = evolved_genomes(CFG / "authors" / f"{request.param}.cfg", n=120, generations=20, seed=42)
    return request.param, config, genomes


# --- evolved genomes: native vs neat ----------------------------------------------------------
def test_feedforward_grid_equals_neat(ff_sample):
    kind, config, genomes = ff_sample
    mats = _mats()
    if kind == "morphology":
        xs, ys, zs = MORPH_GRID
        extra, rows = None, _scan_rows(kind)
    else:
        xs, ys, zs = CTRL_GRID
        extra = mats.transpose(2, 1, 0).astype(np.float64)  # (z, y, x)
        rows = _scan_rows(kind, mats)
    hidden = 0
    for g in genomes:
        prog = compile_genome(g, config.genome_config, recurrent=False)
        hidden += len(prog.nodes) > config.genome_config.num_outputs
        ours = feedforward_grid(prog, xs, ys, zs, extra=extra)
        net = neat.nn.FeedForwardNetwork.create(g, config)
        ref = np.array([net.activate(r) for r in rows.tolist()]).T.reshape(ours.shape)
        if EXACT_SUM:
            assert _same(ours, ref), f"genome {g.key}"
        ok = ~np.isnan(ref)
        np.testing.assert_array_equal(np.isnan(ours), ~ok, err_msg=f"genome {g.key}")
        np.testing.assert_allclose(ours[ok], ref[ok], rtol=1e-12, atol=0, err_msg=f"genome {g.key}")
    assert hidden >= 30  # the sample exercises hidden nodes, not only direct links


@pytest.mark.skipif(not EXACT_SUM, reason="recurrent programs take the fallback on Python >= 3.12")
def test_recurrent_rows_equal_neat(rec_sample):
    kind, config, genomes = rec_sample
    rows = _scan_rows(kind, _mats())
    cyclic = 0
    for g in genomes:
        prog = compile_genome(g, config.genome_config, recurrent=True)
        ours = recurrent_rows(prog, rows)
        net = neat.nn.RecurrentNetwork.create(g, config)  # state carried across all queries
        ref = np.array([net.activate(r) for r in rows.tolist()])
        assert _same(ours, ref), f"genome {g.key}"
        cyclic += any(i == o for (i, o), c in g.connections.items() if c.enabled)
    assert cyclic >= 15  # self-loops: the state matters


@pytest.mark.parametrize("mode", ["feedforward", "authors"])
def test_decoders_equal_fallback_and_neat_on_evolved_genomes(mode):
    """The native decoders, the fallback and the per-point neat reference agree bit for bit."""
    base = CFG / "authors" if mode == "authors" else CFG
    mcfg, mgen = evolved_genomes(base / "morphology.cfg", n=60, generations=20, seed=43)
    ccfg, cgen = evolved_genomes(base / "controller.cfg", n=60, generations=20, seed=44)
    rec = mode == "authors"
    bodies = decode_morphologies(mgen, mcfg, mode)
    for g, body in zip(mgen, bodies):
        prog = compile_genome(g, mcfg.genome_config, recurrent=rec)
        assert to_native(prog) is not None or not EXACT_SUM
        fallback = decode._morphology_python(g, mcfg, rec, (20, 8, 8), True, 0.5, 0.5)
        np.testing.assert_array_equal(body, fallback, err_msg=f"genome {g.key}")
        np.testing.assert_array_equal(fallback, neat_decode_morphology(g, mcfg, mode), err_msg=f"genome {g.key}")
        np.testing.assert_array_equal(decode_morphology(g, mcfg, mode), body)
    mats = [bodies[i % len(bodies)] for i in range(len(cgen))]
    offs = decode_controllers(cgen, ccfg, mats, mode)
    for g, m, off in zip(cgen, mats, offs):
        fallback = decode._controller_python(g, ccfg, rec, m, 2 * math.pi)
        assert _same(fallback, neat_decode_controller(g, ccfg, m, mode)), f"genome {g.key}"
        if EXACT_SUM:
            assert _same(off, fallback), f"genome {g.key}"
        np.testing.assert_allclose(off, fallback, rtol=1e-12, atol=0, err_msg=f"genome {g.key}")
        np.testing.assert_array_equal(decode_controller(g, ccfg, m, mode), off)
        # float64 material ids decode like uint8 ones
        np.testing.assert_array_equal(decode_controller(g, ccfg, m.astype(np.float64), mode), off)


# --- every activation, including overflow, inf and NaN -----------------------------------------
SPECIAL = [0.0, -0.0, 5e-324, -5e-324, 1e-300, 1e-7, -1e-7, 0.2, -0.2, 0.5, 1.0, -1.0, 3.4, -3.4,
           3.5, 11.9, 12.0, 12.1, -12.1, 60.0, 61.0, -61.0, 709.0, 710.0, -745.0, 1e20, 5e20,
           -5e20, 6e20, -6e20, 1e154, -1e155, 1e200, -1e200, 1.7e308, -1.7e308, 1.2e307, -1.2e307,
           math.inf, -math.inf, math.nan]


def _values() -> np.ndarray:
    rng = np.random.default_rng(7)
    rand = np.concatenate([rng.normal(0, 3, 300), rng.normal(0, 100, 60),
                           10.0 ** rng.uniform(-10, 300, 60) * rng.choice([-1, 1], 60)])
    return np.concatenate([np.array(SPECIAL), rand])


@pytest.mark.parametrize("name", list(_cppn.ACTIVATIONS))
def test_every_native_activation_equals_python_function(name):
    """out = act(bias + 1.0 * (0.0 + x * w)) at special and random x, against the Python
    definitions evaluated the way neat's networks do (never an exception, inf/NaN kept)."""
    config = load_neat_config(CFG / "morphology.cfg")
    xs = _values()
    f = SCALAR[name]
    for bias, w in ((0.0, 1.0), (0.25, -3.0), (-1e300, 1e10)):
        g = _genome(1, {0: (name, bias), 1: ("identity", 0.0)}, [(-1, 0, w), (-2, 1, 1.0)])
        prog = compile_genome(g, config.genome_config, recurrent=False)
        out = feedforward_grid(prog, xs, np.zeros(1), np.zeros(1))[0, 0, 0]
        ref = np.array([f(bias + 1.0 * (0.0 + x * w)) for x in xs.tolist()])
        assert _same(out, ref), (name, bias, w)
    # in a recurrent self-loop the state runs away to +-inf and NaN: still no exception
    rcfg = load_neat_config(CFG / "authors" / "morphology.cfg")
    g = _genome(2, {0: (name, 0.5), 1: ("identity", 0.0)}, [(-1, 0, 1.5), (0, 0, 7.0), (-3, 1, 1.0)])
    prog = compile_genome(g, rcfg.genome_config, recurrent=True)
    rows = np.column_stack([xs, np.zeros_like(xs), xs[::-1]])
    v, ref = 0.0, []
    for x in xs.tolist():
        v = f(0.5 + 1.0 * (0.0 + x * 1.5 + v * 7.0))
        ref.append(v)
    if EXACT_SUM:
        got = recurrent_rows(prog, rows)
        assert _same(got[:, 0], np.array(ref)), name
        assert _same(got[:, 1], np.array([0.0 + 1.0 * (0.0 + z * 1.0) for z in xs[::-1].tolist()]))


def test_native_table_covers_every_builtin():
    assert set(_cppn.ACTIVATIONS) == set(SCALAR)
    assert len(_cppn.ACTIVATIONS) == len(set(_cppn.ACTIVATIONS))


# --- fall back to Python where native cannot reproduce the registered function ---------------
def _triple(z: float) -> float:
    return 3.0 * z


@pytest.mark.parametrize("mode", ["feedforward", "authors"])
def test_custom_activation_falls_back_to_python(mode):
    """An activation registered on the NEAT config only (outside the native table) takes the fallback."""
    cfg = load_neat_config(CFG / ("authors/morphology.cfg" if mode == "authors" else "morphology.cfg"))
    cfg.genome_config.add_activation("triple", _triple)
    # out0 = triple(x - 5.1): |out0| < 0.5 (empty) only at x == 5; out1 = z - 3
    g = _genome(7, {0: ("triple", -5.1), 1: ("identity", -3.0)}, [(-1, 0, 1.0), (-3, 1, 1.0)])
    prog = compile_genome(g, cfg.genome_config, recurrent=mode == "authors")
    assert to_native(prog) is None
    m = decode_morphology(g, cfg, mode)
    expect = np.ones((20, 8, 8), dtype=np.uint8)
    for x in range(1, 19):
        for y in range(1, 7):
            for z in range(1, 7):
                expect[x, y, z] = 0 if abs(3.0 * (x - 5.1)) < 0.5 else (1 if z == 3 else 3)
    np.testing.assert_array_equal(m, expect)
    assert (m == 0).sum() == 36
    # a batch mixing native and Python programs equals the single decodes
    plain = _genome(8, {0: ("identity", -5.0), 1: ("identity", -3.0)}, [(-1, 0, 1.0), (-3, 1, 1.0)])
    batch = decode_morphologies([g, plain, g], cfg, mode)
    np.testing.assert_array_equal(batch, np.stack([m, decode_morphology(plain, cfg, mode), m]))
    ccfg = load_neat_config(CFG / ("authors/controller.cfg" if mode == "authors" else "controller.cfg"))
    ccfg.genome_config.add_activation("triple", _triple)
    cg = _genome(9, {0: ("triple", 0.0)}, [(-4, 0, 0.5)])
    mats = _mats(3)
    offs = decode_controllers([cg, cg], ccfg, [mats, mats], mode)
    np.testing.assert_array_equal(offs[0], np.minimum(1.5 * mats, 2 * math.pi))
    np.testing.assert_array_equal(offs[1], offs[0])


def test_replaced_builtin_is_not_run_natively(monkeypatch):
    """If 'sin' is re-registered with another function, the native sin must not be used."""
    cfg = load_neat_config(CFG / "morphology.cfg")
    g = _genome(10, {0: ("sin", 0.0), 1: ("identity", 0.0)}, [(-1, 0, 1.0), (-2, 1, 1.0)])
    assert to_native(compile_genome(g, cfg.genome_config, recurrent=False)) is not None
    monkeypatch.setitem(activations.SCALAR, "sin", _triple)
    assert to_native(compile_genome(g, cfg.genome_config, recurrent=False)) is None
    assert _cppn.morphology_from_genome(g, False, (20, 8, 8), True, 0.5, 0.5, SCALAR, native.NATIVE_IDS) is None


def test_recurrent_programs_take_the_fallback_without_sequential_sum(monkeypatch):
    cfg = load_neat_config(CFG / "authors" / "morphology.cfg")
    g = _genome(11, {0: ("sin", 0.0), 1: ("identity", 0.0)}, [(-1, 0, 1.0), (0, 0, 0.5), (-2, 1, 1.0)])
    prog = compile_genome(g, cfg.genome_config, recurrent=True)
    assert to_native(prog) is not None or not EXACT_SUM
    monkeypatch.setattr(native, "SEQUENTIAL_SUM", False)
    assert to_native(prog) is None
    # the decoders then take the fallback, which is neat's own network
    np.testing.assert_array_equal(decode_morphology(g, cfg, "authors"), neat_decode_morphology(g, cfg, "authors"))
    np.testing.assert_array_equal(decode_morphologies([g, g], cfg, "authors")[1], neat_decode_morphology(g, cfg, "authors"))
    # feed-forward programs still run natively (their contract is 1e-12, not bit equality)
    g.connections[(0, 0)].enabled = False
    assert to_native(compile_genome(g, cfg.genome_config, recurrent=False)) is not None


# --- the flat program and bad input ----------------------------------------------------------
def test_flat_program_layout():
    cfg = load_neat_config(CFG / "authors" / "morphology.cfg")
    # node 5 is relevant but has no enabled input: a zero slot; output 1 reads it
    g = _genome(12, {0: ("sin", 0.5), 1: ("abs", -1.0), 5: ("tanh", 9.0)},
                [(-2, 0, 2.0), (0, 0, 0.5), (5, 1, 3.0)])
    prog = compile_genome(g, cfg.genome_config, recurrent=True)
    n_in, acts, bias, resp, start, src, wts, outs = to_native(prog)
    names = [_cppn.ACTIVATIONS[a] if a >= 0 else None for a in acts]
    assert (n_in, names, bias, start, src, wts, outs) == (
        3, ["sin", "abs", None], [0.5, -1.0, 0.0], [0, 2, 3, 3], [1, 3, 5], [2.0, 0.5, 3.0], [3, 4])
    out = recurrent_rows(prog, np.array([[0.0, 1.0, 0.0], [0.0, 2.0, 0.0]]))
    s0 = math.sin(max(-60.0, min(60.0, 5.0 * (0.5 + 2.0))))
    s1 = math.sin(max(-60.0, min(60.0, 5.0 * (0.5 + (4.0 + s0 * 0.5)))))
    np.testing.assert_array_equal(out, [[s0, 1.0], [s1, 1.0]])  # abs(-1 + 3 * 0.0)


def test_bad_programs_and_arrays_raise_value_errors():
    xs, ys, zs = np.arange(3.0), np.arange(2.0), np.arange(2.0)
    good = (3, [9, 9], [0.0, 0.0], [1.0, 1.0], [0, 1, 2], [0, 1], [1.0, 1.0], [3, 4])
    out = _cppn.feedforward_grid(good, xs, ys, zs)
    np.testing.assert_array_equal(out[0], np.broadcast_to(xs, (2, 2, 3)))
    np.testing.assert_array_equal(out[1], np.broadcast_to(ys.reshape(-1, 1), (2, 2, 3)))
    bad = {
        "unknown activation": (3, [99, 9], [0.0, 0.0], [1.0, 1.0], [0, 1, 2], [0, 1], [1.0, 1.0], [3, 4]),
        "link count": (3, [9, 9], [0.0, 0.0], [1.0, 1.0], [0, 1, 3], [0, 1], [1.0, 1.0], [3, 4]),
        "source slot": (3, [9, 9], [0.0, 0.0], [1.0, 1.0], [0, 1, 2], [0, 7], [1.0, 1.0], [3, 4]),
        "later node": (3, [9, 9], [0.0, 0.0], [1.0, 1.0], [0, 1, 2], [4, 1], [1.0, 1.0], [3, 4]),
        "output slot": (3, [9, 9], [0.0, 0.0], [1.0, 1.0], [0, 1, 2], [0, 1], [1.0, 1.0], [3, 9]),
        "bias length": (3, [9, 9], [0.0], [1.0, 1.0], [0, 1, 2], [0, 1], [1.0, 1.0], [3, 4]),
    }
    for what, prog in bad.items():
        with pytest.raises(ValueError, match="program"):
            _cppn.feedforward_grid(prog, xs, ys, zs)
    # a recurrent program may read later nodes (the previous query's value)
    rec = _cppn.recurrent_rows(bad["later node"], np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]))
    np.testing.assert_array_equal(rec, [[0.0, 2.0], [2.0, 5.0]])
    with pytest.raises(ValueError, match="inputs"):
        _cppn.recurrent_rows(good, np.zeros((4, 2)))
    cfg = load_neat_config(CFG / "controller.cfg")
    g = _genome(13, {0: ("identity", 0.0)}, [(-4, 0, 1.0)])
    with pytest.raises(ValueError, match="shape"):
        _cppn.controllers_from_genomes([g, g], False, [np.zeros((2, 2, 2), np.uint8), np.zeros((2, 2, 3), np.uint8)],
                                       1.0, SCALAR, native.NATIVE_IDS)
    with pytest.raises(TypeError, match="uint8 or float64"):
        _cppn.controller_from_genome(g, False, np.zeros((2, 2, 2), np.int32), 1.0, SCALAR, native.NATIVE_IDS)
    off = _cppn.controller_from_genome(g, False, np.full((2, 2, 2), 3, np.uint8), 1.0, SCALAR, native.NATIVE_IDS)
    np.testing.assert_array_equal(off, np.ones((2, 2, 2)))  # material 3 clamped to 1.0
    with pytest.raises(ValueError, match="genome 13: program was compiled as feed-forward"):
        recurrent_rows(compile_genome(g, cfg.genome_config, recurrent=False), np.zeros((2, 4)))
    with pytest.raises(ValueError, match="genome 13: program was compiled as recurrent"):
        feedforward_grid(compile_genome(g, cfg.genome_config, recurrent=True), xs, ys, zs, extra=np.zeros((2, 2, 3)))


def test_genome_reader_rejects_what_python_must_judge():
    """Invalid, cyclic (feed-forward) or non-native genomes come back as None (the decoders then take
    the fallback, where compile_genome raises the error naming the genome)."""
    ids = native.NATIVE_IDS
    ok = _genome(20, {0: ("sin", 0.0), 1: ("identity", 0.0)}, [(-1, 0, 1.0), (-2, 1, 1.0)])
    assert _cppn.morphology_from_genome(ok, False, (20, 8, 8), True, 0.5, 0.5, SCALAR, ids) is not None
    cases = {
        "missing output": _genome(21, {0: ("sin", 0.0)}, [(-1, 0, 1.0)]),
        "input out of range": _genome(22, {0: ("sin", 0.0), 1: ("identity", 0.0)}, [(-4, 0, 1.0)]),
        "dangling source": _genome(23, {0: ("sin", 0.0), 1: ("identity", 0.0)}, [(9, 0, 1.0)]),
        "cycle": _genome(24, {0: ("sin", 0.0), 1: ("identity", 0.0)}, [(-1, 0, 1.0), (0, 0, 0.5)]),
        "unknown activation": _genome(25, {0: ("nope", 0.0), 1: ("identity", 0.0)}, [(-1, 0, 1.0)]),
    }
    agg = _genome(26, {0: ("sin", 0.0), 1: ("identity", 0.0)}, [(-1, 0, 1.0)])
    agg.nodes[0].aggregation = "max"
    cases["aggregation"] = agg
    cfg = load_neat_config(CFG / "morphology.cfg")
    for what, g in cases.items():
        assert _cppn.morphology_from_genome(g, False, (20, 8, 8), True, 0.5, 0.5, SCALAR, ids) is None, what
        with pytest.raises(ValueError, match=rf"genome {g.key}\b"):
            decode_morphology(g, cfg)
    bodies, rejected = _cppn.morphologies_from_genomes([ok, cases["cycle"], ok], False, (20, 8, 8), True,
                                                       0.5, 0.5, SCALAR, ids)
    assert list(rejected) == [1]
    np.testing.assert_array_equal(bodies[0], decode_morphology(ok, cfg))
    np.testing.assert_array_equal(bodies[2], bodies[0])
    # the cycle is fine for a recurrent program; an unfed relevant node becomes a zero slot
    rcfg = load_neat_config(CFG / "authors" / "morphology.cfg")
    g = _genome(27, {0: ("sin", 0.0), 1: ("identity", 0.5), 4: ("tanh", 3.0)},
                [(-1, 0, 1.0), (0, 0, 0.5), (4, 1, 2.0)])
    body = _cppn.morphology_from_genome(g, True, (20, 8, 8), True, 0.5, 0.5, SCALAR, ids)
    np.testing.assert_array_equal(body, decode._morphology_python(g, rcfg, True, (20, 8, 8), True, 0.5, 0.5))


@pytest.mark.parametrize("mode", ["feedforward", "authors"])
def test_materials_views_decode_like_plain_arrays(mode):
    """Read-only, transposed and broadcast materials arrays are accepted (copied if needed)."""
    ccfg = load_neat_config(CFG / ("authors/controller.cfg" if mode == "authors" else "controller.cfg"))
    g = _genome(30, {0: ("sin", 0.1), 5: ("tanh", -0.2)}, [(-4, 5, 0.7), (-1, 5, 0.3), (5, 0, 1.5), (-2, 0, 0.2)])
    plain = _mats(9)
    ref = decode_controller(g, ccfg, plain, mode)
    assert np.any(ref != ref.flat[0])
    ro = plain.copy()
    ro.flags.writeable = False
    transposed = np.ascontiguousarray(plain.transpose(2, 1, 0)).transpose(2, 1, 0)
    assert not transposed.flags.c_contiguous
    for m in (ro, transposed, plain.astype(np.int64), plain.astype(np.float32)):
        np.testing.assert_array_equal(decode_controller(g, ccfg, m, mode), ref)
    np.testing.assert_array_equal(decode_controllers([g, g], ccfg, [ro, transposed], mode), np.stack([ref, ref]))
    ones = np.broadcast_to(np.uint8(1), (20, 8, 8))  # read-only, zero strides
    np.testing.assert_array_equal(decode_controller(g, ccfg, ones, mode),
                                  decode_controller(g, ccfg, np.ones((20, 8, 8), np.uint8), mode))


def _random_genome(rng: np.random.Generator, key: int, n_in: int, n_out: int, *, cyclic: bool):
    """A random network over every activation: hidden nodes, disabled links, weights up to 1e6
    (so that states overflow), and (cyclic) self-loops and back links."""
    names = sorted(SCALAR)
    hidden = list(range(n_out, n_out + int(rng.integers(0, 5))))
    nodes = {k: (names[int(rng.integers(len(names)))], float(rng.normal(0, 2))) for k in [*range(n_out), *hidden]}
    order = [-i - 1 for i in range(n_in)] + hidden + list(range(n_out))  # feed-forward order
    conns = {}
    for _ in range(int(rng.integers(2, 14))):
        a, b = sorted(rng.choice(len(order), size=2, replace=False))
        src, dst = order[a], order[b]
        if cyclic and dst >= 0 and rng.random() < 0.3:
            src, dst = (dst, dst) if rng.random() < 0.5 else (dst, src if src >= 0 else dst)
        if dst < 0:
            continue
        w = float(rng.normal(0, 1.5)) * (10.0 ** int(rng.integers(0, 7)) if rng.random() < 0.2 else 1.0)
        conns[(src, dst)] = w
    g = _genome(key, nodes, [(i, o, w) for (i, o), w in conns.items()])
    for cg in g.connections.values():
        cg.enabled = bool(rng.random() < 0.85)
    for ng in g.nodes.values():
        ng.response = float(rng.choice([1.0, -0.5, 2.5]))
    return g


@pytest.mark.parametrize("kind", ["morphology", "controller"])
def test_random_networks_equal_neat_in_both_modes(kind):
    rng = np.random.default_rng(17 if kind == "morphology" else 18)
    mats = _mats(11)
    n_in, n_out = (3, 2) if kind == "morphology" else (4, 1)
    rows = _scan_rows(kind, mats)
    grid = MORPH_GRID if kind == "morphology" else CTRL_GRID
    extra = None if kind == "morphology" else mats.transpose(2, 1, 0).astype(np.float64)
    ffcfg = load_neat_config(CFG / f"{kind}.cfg")
    reccfg = load_neat_config(CFG / "authors" / f"{kind}.cfg")
    n_nonfinite = 0
    for key in range(40):
        g = _random_genome(rng, key, n_in, n_out, cyclic=False)
        prog = compile_genome(g, ffcfg.genome_config, recurrent=False)
        ours = feedforward_grid(prog, *grid, extra=extra)
        net = neat.nn.FeedForwardNetwork.create(g, ffcfg)
        ref = np.array([net.activate(r) for r in rows.tolist()]).T.reshape(ours.shape)
        if EXACT_SUM:
            assert _same(ours, ref), f"feed-forward genome {key}"
        g = _random_genome(rng, key, n_in, n_out, cyclic=True)
        prog = compile_genome(g, reccfg.genome_config, recurrent=True)
        net = neat.nn.RecurrentNetwork.create(g, reccfg)
        ref = np.array([net.activate(r) for r in rows.tolist()])
        got = recurrent_rows(prog, rows) if EXACT_SUM else ref
        assert _same(got, ref), f"recurrent genome {key}"
        n_nonfinite += int(np.sum(~np.isfinite(got)))
    assert n_nonfinite > 0  # overflow to inf/NaN happened somewhere and matched
