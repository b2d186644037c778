"""Bridge to the native CPPN evaluator (``softcoevo._cppn``, C++ in src/cppn).

A compiled program (``compiled.CompiledGenome``) is flattened into slots -- inputs first, then
the evaluated nodes in program order -- and handed to C++, which repeats neat-python's
arithmetic operation by operation (links summed from 0.0 left to right, ``act(bias + response *
sum)``, the same clamps and the same glibc calls as Python's math module). Its results are
therefore bit-identical to neat's networks on Python < 3.12, for both network kinds.

The decoders hand the genomes themselves to C++ (``_cppn.*_from_genome(s)`` read the network
the way ``compile_genome`` does, and reject whatever it would reject or cannot be run natively:
the caller then compiles in Python, which raises the error or evaluates in numpy/Python);
``to_native`` converts an already compiled program (``compiled.run_recurrent`` uses it whenever
it can; ``feedforward_grid`` is the feed-forward counterpart on a grid).

A program can run natively only when every activation is one the C++ table implements *and*
the activation registered under that name is still the function the table reproduces; anything
else (a user-registered or replaced activation) makes ``to_native`` return None, and the caller
takes the Python path. Recurrent programs also need Python's plain left-to-right float ``sum``
(Python >= 3.12 compensates it), so there they are not run natively either.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from .. import _cppn
from .activations import SCALAR

if TYPE_CHECKING:
    from .compiled import CompiledGenome

__all__ = ["NATIVE_IDS", "SEQUENTIAL_SUM", "NativeProgram", "feedforward_grid", "native_mode", "to_native"]

#: (num_inputs, activation ids, biases, responses, link starts, link source slots, weights,
#: output slots): the flat form the C++ module reads.
NativeProgram = tuple[int, list[int], list[float], list[float], list[int], list[int], list[float], list[int]]

#: Python's float sum is plain left-to-right addition before 3.12 (compensated from 3.12 on).
SEQUENTIAL_SUM = sys.version_info < (3, 12)

#: The function each native activation reproduces (captured at import) -> its native id: a node
#: runs natively only while SCALAR[its activation] is still one of these very objects.
NATIVE_IDS: dict[Callable[[float], float], int] = {}
for _i, _name in enumerate(_cppn.ACTIVATIONS):
    if _name not in SCALAR:
        raise ImportError(f"softcoevo._cppn implements activation {_name!r}, which activations.SCALAR lacks")
    NATIVE_IDS[SCALAR[_name]] = _i
del _i, _name


def native_mode(recurrent: bool) -> bool:
    """Whether programs of this kind may run natively at all (recurrent ones need Python's
    plain left-to-right float sum, i.e. Python < 3.12)."""
    return SEQUENTIAL_SUM or not recurrent


def to_native(program: CompiledGenome) -> NativeProgram | None:
    """The flat native form of ``program``, or None when it must run in Python (an activation
    outside the native table, or a recurrent program on Python >= 3.12)."""
    if not native_mode(program.recurrent):
        return None
    n_in = program.num_inputs
    nodes = program.nodes
    slot = {nd.key: n_in + j for j, nd in enumerate(nodes)}
    for j, k in enumerate(program.zero_nodes, start=n_in + len(nodes)):
        slot[k] = j
    acts, bias, resp, start, src, wts = [], [], [], [0], [], []
    ids = NATIVE_IDS
    for nd in nodes:
        a = ids.get(SCALAR.get(nd.activation))  # type: ignore[arg-type]
        if a is None:
            return None
        acts.append(a)
        bias.append(nd.bias)
        resp.append(nd.response)
        src.extend([-s - 1 if s < 0 else slot[s] for s in nd.sources])
        wts.extend(nd.weights)
        start.append(len(src))
    nz = len(program.zero_nodes)
    if nz:  # never evaluated, 0.0 throughout (RecurrentNetwork's unfed nodes)
        acts += [_cppn.ZERO] * nz
        bias += [0.0] * nz
        resp += [1.0] * nz
        start += [len(src)] * nz
    return (n_in, acts, bias, resp, start, src, wts, [slot[k] for k in program.output_keys])


def feedforward_grid(
    program: CompiledGenome, xs: np.ndarray, ys: np.ndarray, zs: np.ndarray, *, extra: np.ndarray | None = None
) -> np.ndarray:
    """Feed-forward outputs at every grid point (x = xs[i], y = ys[j], z = zs[k] and, for a
    4-input program, ``extra[k, j, i]``): float64 (num_outputs, len(zs), len(ys), len(xs)).

    The evaluator the decoders run; bit-identical to FeedForwardNetwork.activate point by point
    (Python < 3.12). Raises ValueError when the program cannot run natively.
    """
    if program.recurrent:
        raise ValueError(f"genome {program.genome_key!r}: program was compiled as recurrent")
    cols = [np.ascontiguousarray(a, dtype=np.float64) for a in (xs, ys, zs)]
    ext = None if extra is None else np.ascontiguousarray(extra, dtype=np.float64)
    native = to_native(program)
    if native is None:
        raise ValueError(f"genome {program.genome_key!r}: an activation is outside the native table")
    return _cppn.feedforward_grid(native, *cols, ext)
