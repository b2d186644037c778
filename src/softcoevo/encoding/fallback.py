"""The Python fallback of the decoders: neat-python's own networks, queried point by point.

The decoders run a genome natively whenever the C++ reader accepts it (``native.py``); this module
evaluates what it does not: a node whose activation is outside the native table or registered under
a native name with another function, or a recurrent network on Python >= 3.12 (where ``sum`` over
floats is compensated and C++ would differ). It is slow (one ``activate`` call per query) and exact
by construction: it *is* neat's arithmetic, with the functions the config registers.
"""

from __future__ import annotations

from typing import Any

import neat
import numpy as np

from .network import compile_genome

__all__ = ["network_outputs"]


def network_outputs(genome: Any, config: Any, rows: np.ndarray, *, recurrent: bool) -> np.ndarray:
    """Outputs (float64, (len(rows), num_outputs)) of ``genome``'s network queried once per row, in order.

    A recurrent network starts from a zero state and carries it from row to row. The genome is first
    checked by ``compile_genome`` (ValueError naming it for a genome that does not fit the config or,
    in feed-forward mode, has a cycle neat's network would silently skip).
    """
    compile_genome(genome, config.genome_config, recurrent=recurrent)
    kind = neat.nn.RecurrentNetwork if recurrent else neat.nn.FeedForwardNetwork
    net = kind.create(genome, config)
    n_out = len(config.genome_config.output_keys)
    out = [net.activate(r) for r in np.asarray(rows, dtype=np.float64).tolist()]
    return np.array(out, dtype=np.float64).reshape(len(out), n_out)
