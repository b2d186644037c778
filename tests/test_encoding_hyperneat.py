"""HyperNEAT controllers against an independent construction with neat-python's own networks (the way the
authors built theirs), a hand-worked substrate, and the behaviour each variant must show."""

from __future__ import annotations

import math
from pathlib import Path

import neat
import numpy as np
import pytest

from genome_helpers import hand_genome
from genome_samples import evolved_genomes
from softcoevo.encoding import load_neat_config
from softcoevo.encoding.hyperneat import build_substrate, decode_hyperneat_controller
from softcoevo.studyconfig import hyperneat_settings

REPO = Path(__file__).resolve().parents[1]
CONFIGS = {"standard": REPO / "config/neat/hyperneat_controller.cfg",
           "authors": REPO / "config/neat/authors/hyperneat_controller.cfg"}
SETTINGS = {"standard": hyperneat_settings(), "authors": hyperneat_settings(substrate="authors")}

# The substrate of ../shared/notes/hyperneat.md, written out again here from the notes
IN = [(-1.0, -1.0), (-0.5, -1.0), (0.5, -1.0), (1.0, -1.0)]
LAYERS = [[(x, 0.0) for x in (-2, -1, 0, 1, 2)], [(x, 1.0) for x in (-1, 0, 1)], [(x, 2.0) for x in (-2, -1, 0, 1, 2)],
          [(0.0, 3.0)]]


def _weight(w: float, variant: str) -> float | None:
    if not math.isfinite(w) or abs(w) <= 0.2:
        return None
    if variant == "authors":
        return 3.0 if w > 1 else (-3.0 if w < -1 else 3.0 * w)
    return math.copysign(1.0 if abs(w) > 1 else (abs(w) - 0.2) / 0.8 * 1.0, w)


def _bias(b: float, variant: str) -> float:
    if not math.isfinite(b):
        return 0.0
    if variant == "authors":
        return max(-3.0, min(3.0, b)) if abs(b) > 3 else 3.0 * b
    return max(-1.0, min(1.0, b)) * 1.0


def reference_offsets(genome, config, materials: np.ndarray, variant: str) -> np.ndarray:
    """Per point, with neat-python's networks: the CPPN queried link by link, the substrate built as a
    neat FeedForwardNetwork (node ids: inputs -1..-4, then 0.. in layer order) and activated per site."""
    cppn = neat.nn.FeedForwardNetwork.create(genome, config)
    keys = {p: -(i + 1) for i, p in enumerate(IN)}
    wired = IN if variant == "standard" else IN[:3]
    node = 0
    earlier: list[tuple[float, float]] = []
    evals = []
    # standard: sin hidden, identity output; authors: ReLU throughout (neat-python's own functions)
    hidden = config.genome_config.activation_defs.get("sin" if variant == "standard" else "relu")
    out_act = config.genome_config.activation_defs.get("identity" if variant == "standard" else "relu")
    for li, layer in enumerate(LAYERS):
        ids = {}
        for (xb, yb) in layer:
            links = []
            for src in [*wired, *earlier]:
                w = _weight(cppn.activate([src[0], src[1], xb, yb])[0], variant)
                if w is not None:
                    links.append((keys[src], w))
            b = _bias(cppn.activate([xb, yb if variant == "standard" else xb, 0.0, 0.0])[0], variant)
            act = out_act if li == len(LAYERS) - 1 else hidden
            evals.append((node, act, sum, b, 1.0, links))
            ids[(xb, yb)] = node
            node += 1
        keys.update(ids)
        earlier += layer
    net = neat.nn.FeedForwardNetwork([-1, -2, -3, -4], [node - 1], evals)
    nx, ny, nz = materials.shape
    out = np.zeros(materials.shape)
    for x in range(nx):
        for y in range(ny):
            for z in range(nz):
                m = float(materials[x, y, z])
                if variant == "standard":
                    v = [x * 2 / (nx - 1) - 1, y * 2 / (ny - 1) - 1, z * 2 / (nz - 1) - 1, m / 4]
                else:  # material id on the third input neuron (overwriting z), the fourth never wired
                    v = [float(x), float(y), m, 0.0]
                o = net.activate(v)[0]
                out[x, y, z] = 0.0 if math.isnan(o) else max(-2 * math.pi, min(2 * math.pi, o))
    return out


def _body(seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    m = np.ones((20, 8, 8), dtype=np.uint8)
    m[1:-1, 1:-1, 1:-1] = rng.choice(np.array([0, 1, 3], dtype=np.uint8), size=(18, 6, 6))
    return m


@pytest.mark.slow
@pytest.mark.parametrize("variant", ["standard", "authors"])
def test_decode_equals_neat_networks_per_point_on_200_evolved_genomes(variant):
    config, genomes = evolved_genomes(CONFIGS[variant], n=200, generations=8, seed=3)
    body = _body(1)
    for g in genomes:
        ours = decode_hyperneat_controller(g, config, body, SETTINGS[variant])
        theirs = reference_offsets(g, config, body, variant)
        assert np.array_equal(ours, theirs), f"genome {g.key}"


def test_a_hand_worked_substrate():
    # a CPPN with no links and bias 0.5 on an identity output: every query returns 0.5, so every link
    # weight is (0.5 - 0.2) / 0.8 * 1 = 0.375 and every bias clamp(0.5, -1, 1) * 1 = 0.5; hidden neurons
    # are neat's sin (sin(5 z), 5 z clamped to +-60), the output the identity
    config = load_neat_config(CONFIGS["standard"])
    g = hand_genome(1, {0: ("identity", 0.5)}, [])
    w, b = 0.375, 0.5

    def sin5(z: float) -> float:
        return math.sin(max(-60.0, min(60.0, 5.0 * z)))

    m = np.full((2, 2, 2), 3, dtype=np.uint8)
    offsets = decode_hyperneat_controller(g, config, m, hyperneat_settings())
    for x, y, z in np.ndindex(m.shape):
        s_in = (2 * x - 1) + (2 * y - 1) + (2 * z - 1) + 3 / 4  # inputs scaled to [-1, 1], material / 4
        h0 = sin5(b + w * s_in)  # the five neurons of layer 0 are equal
        h1 = sin5(b + w * (s_in + 5 * h0))
        h2 = sin5(b + w * (s_in + 5 * h0 + 3 * h1))
        out = b + w * (s_in + 5 * h0 + 3 * h1 + 5 * h2)
        assert offsets[x, y, z] == pytest.approx(max(-2 * math.pi, min(2 * math.pi, out)), rel=1e-12)
    assert len(np.unique(offsets)) > 1


def test_standard_substrate_varies_across_voxels_for_typical_genomes():
    config, genomes = evolved_genomes(CONFIGS["standard"], n=100, generations=8, seed=5)
    body = _body(2)
    active = body == 3
    varying = [len(np.unique(decode_hyperneat_controller(g, config, body, SETTINGS["standard"])[active])) > 1
               for g in genomes]
    assert np.mean(varying) > 0.7  # most genomes give spatially varying offsets (0.81 measured)


def test_authors_substrate_gives_one_offset_when_the_output_is_behind_a_cycle():
    # the authors' config starts from a full genome whose output has a self-loop: neat's FeedForwardNetwork
    # never evaluates such an output (0.0), so every weight and bias is 0 and every offset the same
    config = load_neat_config(CONFIGS["authors"])
    g = hand_genome(1, {0: ("sin", 0.7)}, [(-1, 0, 1.0), (-3, 0, 0.5), (0, 0, 0.4)])
    offsets = decode_hyperneat_controller(g, config, _body(3), SETTINGS["authors"])
    assert len(np.unique(offsets)) == 1
    sub = build_substrate(g, config, SETTINGS["authors"])
    assert all(not links for links in sub.links)
    # the standard substrate refuses such a CPPN (it needs one without cycles)
    with pytest.raises(ValueError):
        build_substrate(g, config, SETTINGS["standard"])


@pytest.mark.parametrize("variant", ["standard", "authors"])
def test_querying_only_the_actuated_sites_gives_the_same_offsets_there_and_zero_elsewhere(variant):
    # what a study evaluates (the engine reads the offsets of actuated voxels only)
    config, genomes = evolved_genomes(CONFIGS[variant], n=30, generations=5, seed=2)
    body = _body(4)
    active = body == 3
    for g in genomes:
        full = decode_hyperneat_controller(g, config, body, SETTINGS[variant])
        sparse = decode_hyperneat_controller(g, config, body, SETTINGS[variant], actuated=np.array([3]))
        assert np.array_equal(sparse[active], full[active]) and not sparse[~active].any(), f"genome {g.key}"


def test_a_cppn_with_another_aggregation_is_refused_naming_the_node():
    # as the CPPN decoders: neat's sum is the only aggregation the exact evaluators reproduce
    config, genomes = evolved_genomes(CONFIGS["standard"], n=2, generations=2, seed=4)
    g = genomes[0]
    g.nodes[0].aggregation = "max"
    with pytest.raises(ValueError, match="node 0 has aggregation 'max'"):
        decode_hyperneat_controller(g, config, _body(5), SETTINGS["standard"])
