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

Exactness: the CPPN queries run through the native evaluator (bit-identical to neat-python's
FeedForwardNetwork) where they can, and the substrate sums each neuron's links from 0.0 left to right in
link order, act(bias + 1.0 * sum), as neat-python's FeedForwardNetwork does: a decode equals the
per-point construction with neat's own networks bit for bit (tests/test_encoding_hyperneat.py).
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
    """The ``hyperneat`` section of the study config (every field has a schema default)."""

    substrate: str = "standard"
    link_threshold: float = 0.2
    weight_max: float = 1.0
    bias_max: float = 1.0
    hidden_activation: str = "sin"
    output_activation: str = "identity"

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


@dataclass(frozen=True)
class Substrate:
    """A built substrate: per non-input neuron its bias and links (source index, weight) in order."""

    biases: tuple[float, ...]  # one per non-input neuron, in neurons() order
    links: tuple[tuple[tuple[int, float], ...], ...]
    wired_inputs: int  # input neurons that carry a value (4 standard, 3 authors)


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


def map_weight(w: float, s: HyperNeatSettings) -> float | None:
    """The substrate weight of a CPPN output, or None for no link."""
    if not math.isfinite(w) or abs(w) <= s.link_threshold:
        return None
    if s.substrate == "authors":
        return 3.0 if w > 1 else -3.0 if w < -1 else 3.0 * w
    if abs(w) > 1:
        return math.copysign(s.weight_max, w)
    return math.copysign((abs(w) - s.link_threshold) / (1.0 - s.link_threshold) * s.weight_max, w)


def map_bias(b: float, s: HyperNeatSettings) -> float:
    """The substrate bias of a CPPN output."""
    if not math.isfinite(b):
        return 0.0
    if s.substrate == "authors":
        return max(-3.0, min(3.0, b)) if abs(b) > 3 else 3.0 * b
    return max(-1.0, min(1.0, b)) * s.bias_max


def _native_queries(native: Any, substrate: str) -> np.ndarray:
    """The standard substrate's queries (in _queries() order) by grid calls of the native evaluator: the
    links between two layers form a grid (xA over the sources, xB over the targets, yA and yB fixed)."""
    from .. import _cppn

    pos = neurons()
    links, biases = [], []
    for sources, start, end in _layer_rows(substrate):
        targets = range(start, end)
        yb = pos[start][1]
        w = np.empty((end - start, len(sources)))
        col = 0
        for ya in sorted({pos[a][1] for a in sources}):  # the sources by layer (their y)
            group = [a for a in sources if pos[a][1] == ya]
            xs = np.array([pos[a][0] for a in group])
            zs = np.array([pos[b][0] for b in targets])
            out = _cppn.feedforward_grid(native, xs, np.array([ya]), zs, np.full((len(zs), 1, len(xs)), yb))
            w[:, col:col + len(group)] = out[0, :, 0, :]
            col += len(group)
        links.append(w.reshape(-1))
        xb = np.array([pos[b][0] for b in targets])
        biases.append(_cppn.feedforward_grid(native, xb, np.array([yb]), np.zeros(1), np.zeros((1, 1, len(xb))))[0, 0, 0, :])
    return np.concatenate(links + biases)


def cppn_values(genome: Any, config: Any, points: np.ndarray | None, *, substrate: str) -> np.ndarray:
    """The CPPN's output at each query point of the substrate (_queries() order, links then biases), or at
    the rows of ``points`` (N, 4) when given.

    ``standard``: the native evaluator (bit-identical to neat's FeedForwardNetwork; a cyclic genome is an
    error). ``authors``: neat-python's FeedForwardNetwork itself, as their code built it (an output
    behind a cycle stays 0.0).
    """
    if points is None and substrate == "standard":
        from .compiled import compile_genome
        from .native import to_native

        native = to_native(compile_genome(genome, config.genome_config, recurrent=False))
        if native is not None:
            return _native_queries(native, substrate)
    if points is None:
        pts, _, bias_pts = _queries(substrate)
        points = np.vstack([pts, bias_pts])
    import neat

    net = neat.nn.FeedForwardNetwork.create(genome, config)
    return np.array([net.activate(list(p))[0] for p in points], dtype=np.float64)


def build_substrate(genome: Any, config: Any, settings: HyperNeatSettings) -> Substrate:
    """The substrate a CPPN genome paints (about 140 CPPN queries)."""
    pts, pairs, bias_pts = _queries(settings.substrate)
    values = cppn_values(genome, config, None, substrate=settings.substrate)
    n_in = len(INPUT_X)
    n = len(neurons())
    links: list[list[tuple[int, float]]] = [[] for _ in range(n - n_in)]
    for (a, b), w in zip(pairs, values[: len(pts)]):
        mapped = map_weight(float(w), settings)
        if mapped is not None:
            links[b - n_in].append((a, mapped))
    biases = tuple(map_bias(float(b), settings) for b in values[len(pts):])
    return Substrate(biases, tuple(tuple(x) for x in links), n_in if settings.substrate == "standard" else 3)


def site_inputs(materials: np.ndarray, substrate: str) -> np.ndarray:
    """The inputs of _grid_inputs() at every site, as (4, n_sites) in flat site order x + nx*(y + ny*z)."""
    nx, ny, nz = materials.shape
    xs, ys, zs, extra = _grid_inputs(materials, substrate)
    x, y, z, e = (g.reshape(-1) for g in np.broadcast_arrays(xs[None, None, :], ys[None, :, None], zs[:, None, None], extra))
    # input neuron i reads row i: the authors' third neuron takes the per-point input (their material id)
    return np.stack([x, y, z, e] if substrate == "standard" else [x, y, e, z])


def evaluate_substrate(sub: Substrate, inputs: np.ndarray, settings: HyperNeatSettings) -> np.ndarray:
    """Output of the substrate at every site (inputs (4, n_sites)): neat's node arithmetic, vectorised over sites."""
    n_in = len(INPUT_X)
    values: list[np.ndarray] = [inputs[i] for i in range(n_in)]
    hidden, output = (SCALAR[name] for name in settings.activations)
    last = len(sub.links) - 1
    with np.errstate(all="ignore"):
        for j, (bias, links) in enumerate(zip(sub.biases, sub.links)):
            s = np.zeros(inputs.shape[1])
            for a, w in links:
                s = s + values[a] * w
            z = bias + 1.0 * s
            f = output if j == last else hidden
            if f is SCALAR["relu"]:
                values.append(np.where(z > 0.0, z, 0.0))  # neat: z if z > 0.0 else 0.0
            elif f is SCALAR["identity"]:
                values.append(z)
            else:  # neat's own scalar function, point by point (exact, slower)
                values.append(np.fromiter((f(v) for v in z.tolist()), dtype=np.float64, count=z.size))
    return values[-1]


@functools.lru_cache(maxsize=512)
def _native_substrate(sub: Substrate, settings: HyperNeatSettings) -> Any:
    """The substrate as a native program (the CPPN evaluator's flat form, encoding/native.py): four
    input slots, then one node per non-input neuron in order. The evaluator's grid gives inputs 0-2 as
    the x, y, z coordinates and input 3 per point; the authors' substrate reads the material id (per
    point) on its third input neuron, so there input neurons 2 and 3 swap slots."""
    from .native import NATIVE_IDS

    hidden, output = (NATIVE_IDS.get(SCALAR[name]) for name in settings.activations)
    if hidden is None or output is None:
        return None
    n_in = len(INPUT_X)
    slot = {0: 0, 1: 1, 2: 2, 3: 3} if settings.substrate == "standard" else {0: 0, 1: 1, 2: 3, 3: 2}
    acts, start, src, wts = [], [0], [], []
    for j, links in enumerate(sub.links):
        acts.append(output if j == len(sub.links) - 1 else hidden)
        src.extend(slot.get(a, a) for a, _ in links)
        wts.extend(w for _, w in links)
        start.append(len(src))
    n_nodes = len(sub.links)
    return (n_in, acts, list(sub.biases), [1.0] * n_nodes, start, src, wts, [n_in + n_nodes - 1])


def _grid_inputs(materials: np.ndarray, substrate: str) -> tuple[np.ndarray, ...]:
    """The substrate's inputs as the native grid takes them: x, y, z coordinate columns and the per-point
    input (nz, ny, nx).

    ``standard``: x, y, z scaled to [-1, 1] across the lattice and the material id over 4 (the largest),
    so that no input alone saturates the substrate (with raw indices up to 19 and weights up to 3 most
    genomes clamp every offset to +-2 pi). ``authors``: raw x, y and the material id on the third input
    (the grid's z column, 0, feeds the fourth input neuron, which has no links).
    """
    nx, ny, nz = materials.shape
    m = materials.transpose(2, 1, 0).astype(np.float64)  # (nz, ny, nx)
    if substrate == "authors":
        return (np.arange(nx, dtype=np.float64), np.arange(ny, dtype=np.float64), np.zeros(nz), m)

    def unit(n: int) -> np.ndarray:
        return np.arange(n, dtype=np.float64) * 2.0 / (n - 1) - 1.0 if n > 1 else np.zeros(n)

    return (unit(nx), unit(ny), unit(nz), m / 4.0)


def decode_hyperneat_controller(genome: Any, config: Any, materials: np.ndarray, settings: HyperNeatSettings,
                                *, clamp: float = 2.0 * math.pi, substrate: Substrate | None = None) -> np.ndarray:
    """Phase offsets (float64, shape of ``materials``, cycles): the substrate queried at every site,
    clamped to [-clamp, clamp], NaN -> 0.0 (as the CPPN controller)."""
    from .decode import offsets_from_outputs

    sub = build_substrate(genome, config, settings) if substrate is None else substrate
    m = np.asarray(materials)
    nx, ny, nz = m.shape
    native = _native_substrate(sub, settings)
    if native is not None:  # the substrate on the native evaluator (bit-identical, fast)
        from .. import _cppn

        xs, ys, zs, extra = _grid_inputs(m, settings.substrate)
        out = _cppn.feedforward_grid(native, xs, ys, zs, np.ascontiguousarray(extra))[0]
    else:
        out = evaluate_substrate(sub, site_inputs(m, settings.substrate), settings).reshape(nz, ny, nx)
    return offsets_from_outputs(out, clamp=clamp).transpose(2, 1, 0).copy()


class HyperNeatDecoder:
    """A controller decoder for the Evaluator: builds each genome's substrate once (it does not depend on
    the SAM), then queries it on each body."""

    def __init__(self, settings: HyperNeatSettings) -> None:
        self.settings = settings
        self._substrates: dict[int, Substrate] = {}

    def __call__(self, genome: Any, config: Any, materials: np.ndarray, mode: str = "feedforward") -> np.ndarray:
        sub = self._substrates.get(genome.key)
        if sub is None:
            if len(self._substrates) > 256:  # genomes of long-gone generations
                self._substrates.clear()
            sub = self._substrates[genome.key] = build_substrate(genome, config, self.settings)
        return decode_hyperneat_controller(genome, config, materials, self.settings, substrate=sub)
