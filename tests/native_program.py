"""The flat program form of softcoevo._cppn's evaluator, for tests that drive it directly (not a test module).

The decoders hand genomes to C++; these tests instead flatten a Python-read program
(``compile_genome``) into slots -- inputs first, then the evaluated nodes in program order, then the
relevant nodes without an enabled input (always 0.0) -- and evaluate it with
``_cppn.feedforward_grid`` / ``_cppn.recurrent_rows`` at arbitrary inputs.
"""

from __future__ import annotations

import numpy as np

from softcoevo import _cppn
from softcoevo.encoding import native
from softcoevo.encoding.activations import SCALAR
from softcoevo.encoding.network import CompiledGenome

#: (num_inputs, activation ids, biases, responses, link starts, link source slots, weights,
#: output slots): the flat form the C++ module reads.
NativeProgram = tuple[int, list[int], list[float], list[float], list[int], list[int], list[float], list[int]]


def to_native(program: CompiledGenome) -> NativeProgram | None:
    """The flat native form of ``program``, or None where the decoders would take the fallback (an
    activation outside the native table, or a recurrent program on Python >= 3.12)."""
    if not native.native_mode(program.recurrent):
        return None
    n_in = program.num_inputs
    nodes = program.nodes
    slot = {nd.key: n_in + j for j, nd in enumerate(nodes)}
    for j, k in enumerate(program.zero_nodes, start=n_in + len(nodes)):
        slot[k] = j
    acts, bias, resp, start, src, wts = [], [], [], [0], [], []
    for nd in nodes:
        a = native.NATIVE_IDS.get(SCALAR.get(nd.activation))  # type: ignore[arg-type]
        if a is None:
            return None
        acts.append(a)
        bias.append(nd.bias)
        resp.append(nd.response)
        src.extend([-s - 1 if s < 0 else slot[s] for s in nd.sources])
        wts.extend(nd.weights)
        start.append(len(src))
    nz = len(program.zero_nodes)
    if nz:
        acts += [_cppn.ZERO] * nz
        bias += [0.0] * nz
        resp += [1.0] * nz
        start += [len(src)] * nz
    return (n_in, acts, bias, resp, start, src, wts, [slot[k] for k in program.output_keys])


def feedforward_grid(program: CompiledGenome, xs: np.ndarray, ys: np.ndarray, zs: np.ndarray, *,
                     extra: np.ndarray | None = None) -> np.ndarray:
    """Native feed-forward outputs at every grid point (x = xs[i], y = ys[j], z = zs[k] and, for a
    4-input program, ``extra[k, j, i]``): float64 (num_outputs, len(zs), len(ys), len(xs))."""
    if program.recurrent:
        raise ValueError(f"genome {program.genome_key!r}: program was compiled as recurrent")
    flat = to_native(program)
    assert flat is not None, "the program cannot run natively"
    cols = [np.ascontiguousarray(a, dtype=np.float64) for a in (xs, ys, zs)]
    ext = None if extra is None else np.ascontiguousarray(extra, dtype=np.float64)
    return _cppn.feedforward_grid(flat, *cols, ext)


def recurrent_rows(program: CompiledGenome, rows: np.ndarray) -> np.ndarray:
    """Native recurrent outputs, one query per row in order from a zero state: (T, num_outputs)."""
    if not program.recurrent:
        raise ValueError(f"genome {program.genome_key!r}: program was compiled as feed-forward")
    flat = to_native(program)
    assert flat is not None, "the program cannot run natively"
    return _cppn.recurrent_rows(flat, np.ascontiguousarray(rows, dtype=np.float64))
