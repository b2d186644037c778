"""Decoding genomes into bodies (softcoevo.encoding.decode): the authors' mapping rules."""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest

from softcoevo.encoding.decode import (
    PHASE_CLAMP,
    decode_controller,
    decode_controllers,
    decode_morphologies,
    decode_morphology,
    materials_from_outputs,
    offsets_from_outputs,
    query_sites,
)
from softcoevo.encoding.fallback import network_outputs
from softcoevo.encoding.neatconfig import load_neat_config

from genome_helpers import hand_genome as _genome
from genome_samples import evolved_genomes
from neat_reference import neat_decode_controller, neat_decode_morphology

CFG = Path(__file__).parents[1] / "config" / "neat"
MODES = ["feedforward", "authors"]


def _cfg(kind: str, mode: str):
    return load_neat_config(CFG / (f"authors/{kind}.cfg" if mode == "authors" else f"{kind}.cfg"))


def _is_shell(x, y, z, dims=(20, 8, 8)):
    nx, ny, nz = dims
    return x in (0, nx - 1) or y in (0, ny - 1) or z in (0, nz - 1)


# --- known answers ---------------------------------------------------------------------------
@pytest.mark.parametrize("mode", MODES)
def test_known_answer_morphology(mode):
    """out0 = x - 5, out1 = z - 3 (identity): x == 5 empty, else z == 3 passive, else active."""
    g = _genome(1, {0: ("identity", -5.0), 1: ("identity", -3.0)}, [(-1, 0, 1.0), (-3, 1, 1.0)])
    m = decode_morphology(g, _cfg("morphology", mode), mode)
    assert m.dtype == np.uint8 and m.shape == (20, 8, 8)
    expect = np.empty((20, 8, 8), dtype=np.uint8)
    for x in range(20):
        for y in range(8):
            for z in range(8):
                if _is_shell(x, y, z):
                    expect[x, y, z] = 1
                elif x == 5:
                    expect[x, y, z] = 0
                elif z == 3:
                    expect[x, y, z] = 1
                else:
                    expect[x, y, z] = 3
    np.testing.assert_array_equal(m, expect)
    assert (m == 0).sum() == 6 * 6 and (m == 3).sum() == 17 * 6 * 5


@pytest.mark.parametrize("mode", MODES)
def test_known_answer_controller_is_clamped(mode):
    """offset = x - 10 + 2*material - 0.5*z, clamped to [-2pi, 2pi]."""
    g = _genome(2, {0: ("identity", -10.0)}, [(-1, 0, 1.0), (-4, 0, 2.0), (-3, 0, -0.5)])
    mats = np.random.default_rng(0).choice([0, 1, 3], size=(20, 8, 8)).astype(np.uint8)
    off = decode_controller(g, _cfg("controller", mode), mats, mode)
    assert off.dtype == np.float64 and off.shape == (20, 8, 8)
    for x, y, z in [(0, 0, 0), (19, 7, 7), (10, 3, 5), (4, 1, 2), (17, 6, 0)]:
        v = x - 10.0 + 2.0 * float(mats[x, y, z]) - 0.5 * z
        assert off[x, y, z] == min(max(v, -2 * math.pi), 2 * math.pi)
    assert off.max() == 2 * math.pi and off.min() == -2 * math.pi


def test_known_answer_small_canvas_without_shell():
    g = _genome(3, {0: ("identity", -1.0), 1: ("identity", 0.0)}, [(-2, 0, 1.0), (-1, 1, 0.25)])
    m = decode_morphology(g, _cfg("morphology", "feedforward"), dims=(4, 3, 2), shell=False,
                          presence_threshold=0.5, material_threshold=0.6)
    # out0 = y - 1: empty where y == 1; out1 = x/4: passive where x/4 < 0.6 (x <= 2)
    expect = np.array([[[0 if y == 1 else (1 if x <= 2 else 3) for z in range(2)]
                        for y in range(3)] for x in range(4)], dtype=np.uint8)
    np.testing.assert_array_equal(m, expect)
    batch = decode_morphologies([g, g], _cfg("morphology", "feedforward"), dims=(4, 3, 2), shell=False,
                                material_threshold=0.6)
    np.testing.assert_array_equal(batch, np.stack([expect, expect]))
    # with the shell on a (5, 4, 3) canvas only x 1..3, y 1..2, z == 1 are queried
    m = decode_morphology(g, _cfg("morphology", "authors"), "authors", dims=(5, 4, 3),
                          material_threshold=0.6)
    expect = np.ones((5, 4, 3), dtype=np.uint8)
    for x in range(1, 4):
        for y in range(1, 3):
            expect[x, y, 1] = 0 if y == 1 else (1 if x <= 2 else 3)
    np.testing.assert_array_equal(m, expect)


def test_threshold_and_nan_rules():
    out0 = np.array([0.49, -0.49, 0.5, -0.5, np.nan, np.inf, 2.0])
    out1 = np.array([9.0, 9.0, 0.49, 0.5, 0.0, np.nan, -0.4999])
    np.testing.assert_array_equal(materials_from_outputs(out0, out1), [0, 0, 1, 3, 1, 3, 1])
    off = offsets_from_outputs(np.array([np.nan, 7.0, -7.0, 2 * math.pi, 1.5, -np.inf]))
    np.testing.assert_array_equal(off, [0.0, 2 * math.pi, -2 * math.pi, 2 * math.pi, 1.5, -2 * math.pi])


@pytest.mark.parametrize("mode", MODES)
def test_overflow_decodes_by_nan_rules_without_warnings(mode):
    """A chain of squares overflows: inf - inf = NaN at out0 -> active; controller NaN -> 0.0."""
    nodes, conns, prev = {0: ("identity", 0.0), 1: ("identity", 0.0)}, [], -1
    for h in range(2, 10):
        nodes[h] = ("square", 30.0)
        conns.append((prev, h, 30.0))
        prev = h
    nodes[10] = ("square", 0.0)
    conns += [(prev, 10, 1.0), (prev, 0, 1.0), (10, 0, -1.0), (prev, 1, 1.0)]
    g = _genome(4, nodes, conns)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        m = decode_morphology(g, _cfg("morphology", mode), mode)
    interior = m[1:-1, 1:-1, 1:-1]
    if mode == "feedforward":
        assert np.all(interior == 3)
    else:
        # recurrent: the first query sees a zero state (out0 = 0 - 0: empty), then huge finite
        # values (present, active), then inf - inf = NaN (active)
        flat = interior.transpose(2, 1, 0).ravel()
        assert flat[0] == 0 and np.all(flat[1:] == 3)
        raw = network_outputs(g, _cfg("morphology", mode), query_sites()[0], recurrent=True)
        assert np.isnan(raw[-1, 0]) and np.isfinite(raw[1, 0])
    cg = _genome(5, {0: ("identity", 0.0), **{k: v for k, v in nodes.items() if k >= 2}},
                 [c for c in conns if c[1] != 1])
    mats = np.ones((20, 8, 8), dtype=np.uint8)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        off = decode_controller(cg, _cfg("controller", mode), mats, mode)
    if mode == "feedforward":
        assert np.all(off == 0.0)
    else:
        flat = off.transpose(2, 1, 0).ravel()
        assert flat[0] == 0.0 and flat[1] == 2 * math.pi and flat[-1] == 0.0
        assert set(np.unique(flat)) == {0.0, 2 * math.pi}


# --- against a per-point reference decode written with neat's networks ----------------------
@pytest.mark.parametrize("mode", MODES)
def test_decode_matches_per_point_reference(mode):
    base = CFG / ("authors" if mode == "authors" else "")
    mcfg, mgen = evolved_genomes(base / "morphology.cfg", n=40, generations=20, seed=21)
    ccfg, cgen = evolved_genomes(base / "controller.cfg", n=40, generations=20, seed=22)
    bodies = decode_morphologies(mgen, mcfg, mode)
    assert bodies.shape == (len(mgen), 20, 8, 8)
    for g, body in zip(mgen, bodies):
        ref = neat_decode_morphology(g, mcfg, mode)
        np.testing.assert_array_equal(body, ref, err_msg=f"genome {g.key}")
        np.testing.assert_array_equal(decode_morphology(g, mcfg, mode), body)
    mats = [bodies[i % len(bodies)] for i in range(len(cgen))]
    offs = decode_controllers(cgen, ccfg, mats, mode)
    n_clamped = 0
    for g, m, off in zip(cgen, mats, offs):
        ref = neat_decode_controller(g, ccfg, m, mode)
        np.testing.assert_allclose(off, ref, rtol=1e-12, atol=0, err_msg=f"genome {g.key}")
        if mode == "authors":
            assert np.array_equal(off, ref)
        np.testing.assert_array_equal(decode_controller(g, ccfg, m, mode), off)
        n_clamped += int(np.sum(np.abs(off) == 2 * math.pi))
    assert n_clamped > 0


@pytest.mark.parametrize("mode", MODES)
def test_shell_always_passive_and_offsets_bounded(mode):
    base = CFG / ("authors" if mode == "authors" else "")
    mcfg, mgen = evolved_genomes(base / "morphology.cfg", n=60, generations=20, seed=31)
    bodies = decode_morphologies(mgen, mcfg, mode)
    shell = np.ones((20, 8, 8), dtype=bool)
    shell[1:-1, 1:-1, 1:-1] = False
    assert shell.sum() == 632
    assert np.all(bodies[:, shell] == 1)
    assert set(np.unique(bodies)) <= {0, 1, 3} and {0, 3} <= set(np.unique(bodies))
    ccfg, cgen = evolved_genomes(base / "controller.cfg", n=30, generations=20, seed=32)
    offs = decode_controllers(cgen, ccfg, list(bodies[:30]), mode)
    assert np.all(np.abs(offs) <= PHASE_CLAMP) and np.all(np.isfinite(offs))


def test_authors_controller_state_resets_per_body_only():
    """Same genome, same materials: identical offsets on two calls (zero start per body), but
    within one body an offset depends on the earlier sites of the scan."""
    cfg = _cfg("controller", "authors")
    # out = 0.5*out_prev + material: with state, a site's value depends on the previous site
    g = _genome(6, {0: ("identity", 0.0)}, [(-4, 0, 1.0), (0, 0, 0.5)])
    mats = np.zeros((20, 8, 8), dtype=np.uint8)
    mats[0, 0, 0] = 3
    a = decode_controller(g, cfg, mats, "authors")
    b = decode_controller(g, cfg, mats, "authors")
    np.testing.assert_array_equal(a, b)
    flat = a.transpose(2, 1, 0).ravel()  # scan order
    np.testing.assert_array_equal(flat[:4], [3.0, 1.5, 0.75, 0.375])
    assert query_sites(shell=False)[1][1] == 1


# --- bad input ---------------------------------------------------------------------------------
def test_controller_genome_as_morphology_names_genome():
    ccfg, cgen = evolved_genomes(CFG / "controller.cfg", n=10, generations=0, seed=3)
    mcfg = _cfg("morphology", "feedforward")
    g = cgen[0]
    with pytest.raises(ValueError, match=rf"genome {g.key}\b"):
        decode_morphology(g, mcfg)
    with pytest.raises(ValueError, match="morphology CPPN needs 3 inputs and 2 outputs"):
        decode_morphology(g, ccfg)
    with pytest.raises(ValueError, match="controller CPPN needs 4 inputs and 1 outputs"):
        decode_controller(g, mcfg, np.ones((20, 8, 8), np.uint8))


def test_bad_arguments():
    ccfg, cgen = evolved_genomes(CFG / "controller.cfg", n=10, generations=0, seed=3)
    mcfg, mgen = evolved_genomes(CFG / "morphology.cfg", n=10, generations=0, seed=3)
    with pytest.raises(ValueError, match="mode"):
        decode_morphology(mgen[0], mcfg, "stateless")
    with pytest.raises(ValueError, match="materials: expected a 3-d array"):
        decode_controller(cgen[0], ccfg, np.ones((20, 64), np.uint8))
    # the materials array defines the canvas: a smaller body decodes to its own shape
    assert decode_controller(cgen[0], ccfg, np.ones((5, 4, 3), np.uint8)).shape == (5, 4, 3)
    with pytest.raises(ValueError, match="materials"):
        decode_controller(cgen[0], ccfg, np.full((20, 8, 8), -1))
    with pytest.raises(ValueError, match="dims"):
        decode_morphology(mgen[0], mcfg, dims=(20, 8))
    with pytest.raises(ValueError, match="materials_list"):
        decode_controllers(cgen[:2], ccfg, [np.ones((20, 8, 8), np.uint8)])
    with pytest.raises(TypeError, match="config"):
        decode_morphology(mgen[0], object())
