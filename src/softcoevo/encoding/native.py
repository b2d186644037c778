"""What the decoders hand to the native CPPN evaluator (``softcoevo._cppn``, C++ in src/cppn).

The decoders pass a genome itself to C++ (``_cppn.*_from_genome(s)``), which reads its network the
way ``network.compile_genome`` does and repeats neat-python's arithmetic operation by operation
(links summed from 0.0 left to right, ``act(bias + response * sum)``, the same clamps and the same
glibc calls as Python's math module): the results are bit-identical to neat's networks on
Python < 3.12, for both network kinds. The reader rejects (returns None for) whatever it cannot run
or must leave to Python to judge; the decoder then takes the fallback (``fallback.py``), which
raises the error or evaluates with neat's networks.

A node runs natively only when the function registered under its activation name
(``activations.SCALAR``) is one of the very functions the C++ table reproduces (``NATIVE_IDS``);
a user-registered or replaced activation is left to Python. Recurrent networks also need Python's
plain left-to-right float ``sum`` (Python >= 3.12 compensates it), so there they are not run
natively either.
"""

from __future__ import annotations

import sys
from collections.abc import Callable

from .. import _cppn
from .activations import SCALAR

__all__ = ["NATIVE_IDS", "SEQUENTIAL_SUM", "native_mode"]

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
    """Whether networks of this kind may run natively at all (recurrent ones need Python's plain
    left-to-right float sum, i.e. Python < 3.12)."""
    return SEQUENTIAL_SUM or not recurrent
