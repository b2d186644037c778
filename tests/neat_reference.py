"""Per-point decoding with neat-python's own networks (not a test module): the baseline the fast decoders are measured
against (benchmarks/encoding.py) and the independent implementation the tests compare them with.

It follows the authors' rules literally: one `activate` call per site in scan order z, y, x (x
fastest), interior sites of the paper canvas for morphologies, every site for controllers.
"""

from __future__ import annotations

import math

import neat
import numpy as np


def _network(genome, config: neat.Config, mode: str):
    kind = neat.nn.RecurrentNetwork if mode == "authors" else neat.nn.FeedForwardNetwork
    return kind.create(genome, config)


def neat_decode_morphology(genome, config: neat.Config, mode: str = "feedforward") -> np.ndarray:
    """The 20x8x8 body from one network query per interior site; the shell stays passive."""
    net = _network(genome, config, mode)
    body = np.ones((20, 8, 8), dtype=np.uint8)
    for z in range(1, 7):
        for y in range(1, 7):
            for x in range(1, 19):
                out0, out1 = net.activate([float(x), float(y), float(z)])
                body[x, y, z] = 0 if abs(out0) < 0.5 else (1 if abs(out1) < 0.5 else 3)
    return body


def neat_decode_controller(genome, config: neat.Config, materials: np.ndarray, mode: str = "feedforward") -> np.ndarray:
    """Phase offsets from one network query per site, clamped to [-2pi, 2pi]; NaN becomes 0.0."""
    net = _network(genome, config, mode)
    limit = 2 * math.pi
    offsets = np.zeros((20, 8, 8))
    for z in range(8):
        for y in range(8):
            for x in range(20):
                (value,) = net.activate([float(x), float(y), float(z), float(materials[x, y, z])])
                offsets[x, y, z] = 0.0 if value != value else min(max(value, -limit), limit)
    return offsets
