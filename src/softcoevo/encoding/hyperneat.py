"""HyperNEAT controllers: a 4-input CPPN paints the weights and biases of a small substrate network, and the
substrate maps each lattice site's (x, y, z, material id) to its phase offset.

The substrate is the authors' (../shared/notes/hyperneat.md): a 2-D sheet of neurons, four inputs at
y = -1 (x = -1, -0.5, 0.5, 1), hidden layers at y = 0, 1, 2 with x over [-2, 2], [-1, 1], [-2, 2], one
output at (0, 3). Every hidden neuron hears every input and every neuron of every earlier hidden layer;
the output hears all of them. The weight of the link A -> B is CPPN(xA, yA, xB, yB).

Two variants (docs/deviations.md E8):

- ``standard``: the four inputs on the four input neurons, scaled to [-1, 1]; bias of B = CPPN(xB, yB,
  0, 0); links with |w| <= threshold are absent and the others rescaled, sign(w) * (|w| - threshold) /
  (1 - threshold) * weight_max (|w| > 1 saturates); biases clamp(b, -1, 1) * bias_max; a CPPN without
  cycles; by default sin hidden neurons (a ReLU layer is often all zero, which makes the output constant)
  and an identity output, so that offsets reach the whole [-2 pi, 2 pi] range (a ReLU output never gives a
  negative offset), with weights and biases in [-1, 1] so that the sums of 13 neurons stay mostly inside
  it (measured on 100 evolved genomes: 81 % give offsets that vary over the active voxels, 10 % of the
  offsets at the clamp; with ReLU and +-3 it was 49 % and 66 %).
- ``authors``: their code's quirks, for replaying their study: the material id overwrites z on the
  third input neuron and the fourth is never wired; bias of B = CPPN(xB, xB, 0, 0); weights 3w (|w| <=
  0.2 absent, saturating at +-3); biases 3b (clamped to +-3 only when |b| > 3); ReLU output; the CPPN
  evaluated as neat-python's FeedForwardNetwork even when the genome has cycles (an output behind a cycle
  is then 0.0 everywhere: the degenerate constant controllers of their study). The settings' ranges and
  activations do not apply to it: its own are fixed.

Exactness and speed: C++ (src/cppn/substrate.cpp) reads the genome, queries it at the substrate's
candidate links and biases, maps the outputs to weights and biases, and evaluates the substrate at the
sites, each neuron's links summed from 0.0 left to right in link order, act(bias + 1.0 * sum), as
neat-python's FeedForwardNetwork does: a decode equals the per-point construction with neat's own
networks bit for bit (tests/test_encoding_hyperneat.py). A CPPN the C++ reader rejects (an activation
outside its table, another aggregation) is queried with neat's network instead, and the authors'
variant always is. In a study only the sites whose material actuates are evaluated (the engine reads
no other offset); the best pair's record gets every site.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .activations import SCALAR

SUBSTRATES: tuple[str, ...] = ("standard", "authors")
INPUT_X: tuple[float, ...] = (-1.0, -0.5, 0.5, 1.0)
INPUT_Y = -1.0
HIDDEN_X: tuple[tuple[float, ...], ...] = ((-2.0, -1.0, 0.0, 1.0, 2.0), (-1.0, 0.0, 1.0), (-2.0, -1.0, 0.0, 1.0, 2.0))
OUTPUT_XY = (0.0, 3.0)
ACTIVATIONS: tuple[str, ...] = ("relu", "identity", "tanh", "sigmoid", "sin")
"""Activations a substrate neuron may use (neat-python's definitions, SCALAR)."""


@dataclass(frozen=True)
class HyperNeatSettings:
    """The ``hyperneat`` section of the study config. Its defaults are the schema's
    (``studyconfig.hyperneat_settings``, the config layer), not restated here."""

    substrate: str
    link_threshold: float
    weight_max: float
    bias_max: float
    hidden_activation: str
    output_activation: str

    def __post_init__(self) -> None:
        if self.substrate not in SUBSTRATES:
            raise ValueError(f"hyperneat.substrate: unknown substrate {self.substrate!r}; allowed: {', '.join(SUBSTRATES)}")
        if not 0 <= self.link_threshold < 1:
            raise ValueError(f"hyperneat.link_threshold must be in [0, 1), got {self.link_threshold!r}")
        for name in ("weight_max", "bias_max"):
            if not (math.isfinite(getattr(self, name)) and getattr(self, name) > 0):
                raise ValueError(f"hyperneat.{name} must be a positive number, got {getattr(self, name)!r}")
        for name in ("hidden_activation", "output_activation"):
            if getattr(self, name) not in ACTIVATIONS:
                raise ValueError(f"hyperneat.{name}: {getattr(self, name)!r} is not one of {', '.join(ACTIVATIONS)}")

    @classmethod
    def from_config(cls, section: dict[str, Any]) -> "HyperNeatSettings":
        return cls(**section)

    @property
    def activations(self) -> tuple[str, str]:
        """(hidden, output) activations in effect: the authors' substrate is ReLU throughout."""
        if self.substrate == "authors":
            return ("relu", "relu")
        return (self.hidden_activation, self.output_activation)


def neurons() -> list[tuple[float, float]]:
    """Substrate neurons (x, y) in evaluation order: inputs, hidden layers, output."""
    out = [(x, INPUT_Y) for x in INPUT_X]
    for layer, xs in enumerate(HIDDEN_X):
        out += [(x, float(layer)) for x in xs]
    return out + [OUTPUT_XY]


def _layer_bounds() -> list[tuple[int, int]]:
    """[start, end) of each non-input layer in neurons() order."""
    bounds, start = [], len(INPUT_X)
    for xs in HIDDEN_X:
        bounds.append((start, start + len(xs)))
        start += len(xs)
    return bounds + [(start, start + 1)]


def _layer_rows(substrate: str) -> list[tuple[list[int], int, int]]:
    """Per non-input layer: its source neurons (in link order), and its [start, end)."""
    n_in = len(INPUT_X)
    inputs = list(range(n_in if substrate == "standard" else 3))  # authors: the fourth input is never wired
    return [(inputs + list(range(n_in, start)), start, end) for start, end in _layer_bounds()]


def _queries(substrate: str) -> tuple[np.ndarray, list[tuple[int, int]], np.ndarray]:
    """CPPN query points of every possible link (rows (xA, yA, xB, yB)) with their (source, target)
    indices, and of every bias (in neurons() order)."""
    pos = neurons()
    pts, pairs = [], []
    for sources, start, end in _layer_rows(substrate):
        for b in range(start, end):
            for a in sources:
                pts.append((*pos[a], *pos[b]))
                pairs.append((a, b))
    bias_pts = [(pos[b][0], pos[b][1] if substrate == "standard" else pos[b][0], 0.0, 0.0)
                for b in range(len(INPUT_X), len(pos))]
    return np.array(pts, dtype=np.float64), pairs, np.array(bias_pts, dtype=np.float64)


@functools.lru_cache(maxsize=None)
def _layout(substrate: str) -> Any:
    """The native form of a variant's candidate links and bias queries (_queries() order)."""
    from .. import _cppn

    pts, pairs, bias_pts = _queries(substrate)
    return _cppn.SubstrateLayout(len(INPUT_X), len(neurons()), [a for a, _ in pairs], [b for _, b in pairs],
                                 pts.reshape(-1).tolist(), bias_pts.reshape(-1).tolist())


def _rules(settings: HyperNeatSettings) -> tuple[bool, float, float, float, int, int]:
    """The settings as the native painter reads them (activation ids of the native table)."""
    from .native import NATIVE_IDS

    hidden, output = (NATIVE_IDS[SCALAR[name]] for name in settings.activations)
    return (settings.substrate == "authors", settings.link_threshold, settings.weight_max, settings.bias_max,
            hidden, output)


def neat_cppn_values(genome: Any, config: Any, substrate: str) -> np.ndarray:
    """The CPPN's output at every query of the substrate (_queries() order: links, then biases), from
    neat-python's FeedForwardNetwork (an output behind a cycle stays 0.0, as in the authors' code)."""
    import neat

    pts, _, bias_pts = _queries(substrate)
    net = neat.nn.FeedForwardNetwork.create(genome, config)
    # Python floats, as neat's own code gets them (numpy scalars would make 1/0 inf instead of neat's 0.0)
    return np.array([net.activate(p)[0] for p in np.vstack([pts, bias_pts]).tolist()], dtype=np.float64)


def build_substrate(genome: Any, config: Any, settings: HyperNeatSettings) -> Any:
    """The substrate a CPPN genome paints (about 140 CPPN queries), as a native ``Substrate`` (its
    ``biases`` and ``links`` per non-input neuron are readable). ValueError: a ``standard`` CPPN with
    cycles."""
    from .. import _cppn

    layout, rules = _layout(settings.substrate), _rules(settings)
    if settings.substrate == "standard":
        from .native import NATIVE_IDS

        sub = _cppn.substrate_from_genome(genome, layout, rules, SCALAR, NATIVE_IDS)
        if sub is not None:
            return sub
        from .network import compile_genome

        compile_genome(genome, config.genome_config, recurrent=False)  # raises for a CPPN with cycles
    return _cppn.substrate_from_values(neat_cppn_values(genome, config, settings.substrate), layout, rules)


def decode_hyperneat_controller(genome: Any, config: Any, materials: np.ndarray, settings: HyperNeatSettings, *,
                                clamp: float = 2.0 * math.pi, substrate: Any = None,
                                actuated: np.ndarray | None = None) -> np.ndarray:
    """Phase offsets (float64, shape of ``materials``, cycles): the substrate queried at every site,
    clamped to [-clamp, clamp], NaN -> 0.0 (as the CPPN controller). With ``actuated`` (material ids),
    only the sites of those materials are queried and the others get 0.0."""
    sub = build_substrate(genome, config, settings) if substrate is None else substrate
    m = np.ascontiguousarray(materials, dtype=np.uint8)
    ids = None if actuated is None else np.ascontiguousarray(actuated, dtype=np.uint8)
    return sub.offsets(m, ids, clamp)


class HyperNeatDecoder:
    """A controller decoder for the Evaluator: builds each genome's substrate once (it does not depend on
    the SAM), then queries it on each body, at the actuated sites only when the Evaluator asks so."""

    queries_actuated_sites = True  # the Evaluator may pass ``actuated`` (see decode_hyperneat_controller)

    def __init__(self, settings: HyperNeatSettings) -> None:
        self.settings = settings
        self._substrates: dict[int, Any] = {}

    def __call__(self, genome: Any, config: Any, materials: np.ndarray, mode: str = "feedforward", *,
                 actuated: np.ndarray | None = None) -> np.ndarray:
        sub = self._substrates.get(genome.key)
        if sub is None:
            if len(self._substrates) > 256:  # genomes of long-gone generations
                self._substrates.clear()
            sub = self._substrates[genome.key] = build_substrate(genome, config, self.settings)
        return decode_hyperneat_controller(genome, config, materials, self.settings, substrate=sub, actuated=actuated)
