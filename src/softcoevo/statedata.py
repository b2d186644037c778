"""Data-only files of a run's state (``checkpoint.json``, ``genomes.json``): JSON values, nothing else.

Why: a pickle names code to run while it loads, and an allow-list of names is no boundary (numpy's own
reconstruction functions can be made to read raw bytes as object pointers). A JSON file can only ever
become dicts, lists, strings, numbers, booleans and None, whatever its bytes. The helpers here turn the
state's other parts (numpy arrays, Python's and numpy's random states, byte-string keys) into JSON values
and back, exactly: floats are written as ``repr`` writes them (the shortest string that reads back to the
same double), NaN and infinities in Python's JSON dialect (``NaN``, ``Infinity``), and long numeric
columns (the simulation cache) as base64 of their little-endian bytes, so that a resumed run is
bit-identical to an uninterrupted one.

Readers check the type of every value they take and raise :class:`StateError` naming where the value
sits (``where`` is a path such as ``sam.population[3].nodes[0].bias``); the file's reader adds the file.
Parsing is linear in the file's size (JSON has no references, so nothing in it can be shared and
multiplied), and a nesting deeper than the parser's recursion limit is a named error too.
"""

from __future__ import annotations

import base64
import binascii
import json
import math
import random
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from softcoevo.brief import brief


class StateError(ValueError):
    """A value of a state file is not what softcoevo writes there; the message says where."""


# -- typed access ---------------------------------------------------------------------------------
def as_int(value: Any, where: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise StateError(f"{where}: expected an integer, got {brief(value)}")
    return value


def as_opt_int(value: Any, where: str) -> int | None:
    return None if value is None else as_int(value, where)


def as_float(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise StateError(f"{where}: expected a number, got {brief(value)}")
    return float(value)


def as_finite_float(value: Any, where: str) -> float:
    """A number that is neither NaN nor infinite (a gene: neat draws and mutates only finite values)."""
    x = as_float(value, where)
    if not math.isfinite(x):
        raise StateError(f"{where}: {value!r} is not a finite number")
    return x


def as_opt_float(value: Any, where: str) -> float | None:
    return None if value is None else as_float(value, where)


def as_bool(value: Any, where: str) -> bool:
    if not isinstance(value, bool):
        raise StateError(f"{where}: expected true or false, got {brief(value)}")
    return value


def as_str(value: Any, where: str) -> str:
    if not isinstance(value, str):
        raise StateError(f"{where}: expected a string, got {brief(value)}")
    return value


def as_list(value: Any, where: str, *, length: int | None = None) -> list[Any]:
    if not isinstance(value, list):
        raise StateError(f"{where}: expected a list, got {brief(value)}")
    if length is not None and len(value) != length:
        raise StateError(f"{where}: expected {length} entries, got {len(value)}")
    return value


def as_dict(value: Any, where: str, *, keys: tuple[str, ...] = ()) -> dict[str, Any]:
    """``value`` as a dict holding at least ``keys``."""
    if not isinstance(value, dict):
        raise StateError(f"{where}: expected an object, got {brief(value)}")
    missing = [k for k in keys if k not in value]
    if missing:
        raise StateError(f"{where}: lacks the key(s) {', '.join(missing)}")
    return value


# -- numpy arrays ---------------------------------------------------------------------------------
ARRAY_DTYPES: frozenset[str] = frozenset({"uint8", "int64", "float64", "bool"})
"""The dtypes a state file's arrays may have (numeric only: never ``object``)."""


def array_to_data(array: np.ndarray) -> dict[str, Any]:
    """``{"dtype", "shape", "data"}``, ``data`` the values in C order."""
    a = np.asarray(array)
    if a.dtype.name not in ARRAY_DTYPES:
        raise TypeError(f"array of dtype {a.dtype} cannot go into a state file (allowed: {sorted(ARRAY_DTYPES)})")
    return {"dtype": a.dtype.name, "shape": list(a.shape), "data": a.ravel().tolist()}


def array_from_data(value: Any, where: str) -> np.ndarray:
    d = as_dict(value, where, keys=("dtype", "shape", "data"))
    dtype = as_str(d["dtype"], f"{where}.dtype")
    if dtype not in ARRAY_DTYPES:
        raise StateError(f"{where}.dtype: expected one of {sorted(ARRAY_DTYPES)}, got {brief(dtype)}")
    shape = [as_int(n, f"{where}.shape[{i}]") for i, n in enumerate(as_list(d["shape"], f"{where}.shape"))]
    data = as_list(d["data"], f"{where}.data")
    size = 1
    for n in shape:
        if n < 0:
            raise StateError(f"{where}.shape: negative extent {n}")
        size *= n
    if size != len(data):
        raise StateError(f"{where}: shape {shape} needs {size} values, the file has {len(data)}")
    check = as_bool if dtype == "bool" else as_float if dtype == "float64" else as_int
    for i, v in enumerate(data):
        check(v, f"{where}.data[{i}]")
    try:
        return np.array(data, dtype=dtype).reshape(shape)
    except OverflowError:
        raise StateError(f"{where}.data: a value does not fit {dtype}") from None


def packed_to_data(array: np.ndarray) -> str:
    """A large numeric column as base64 of its little-endian bytes (exact, and fast to write; the reader
    knows the dtype, so the file still holds no type)."""
    return base64.b64encode(np.ascontiguousarray(array).tobytes()).decode("ascii")


def packed_from_data(value: Any, where: str, *, dtype: str, count: int) -> np.ndarray:
    """The ``count`` values of :func:`packed_to_data` as ``dtype`` (``<f8``, ``u1``, ...)."""
    try:
        raw = base64.b64decode(as_str(value, where), validate=True)
    except (binascii.Error, ValueError):
        raise StateError(f"{where}: not base64 data") from None
    dt = np.dtype(dtype)
    if len(raw) != count * dt.itemsize:
        raise StateError(f"{where}: expected {count} values of {dt.itemsize} bytes, got {len(raw)} bytes")
    return np.frombuffer(raw, dtype=dt)


# -- random number generators -----------------------------------------------------------------------
def python_random_to_data(state: tuple) -> dict[str, Any]:
    """``random.getstate()`` as data: version, the 625 words of the Mersenne Twister, gauss_next."""
    version, internal, gauss_next = state
    return {"version": version, "internal": list(internal), "gauss_next": gauss_next}


def python_random_from_data(value: Any, where: str) -> tuple:
    d = as_dict(value, where, keys=("version", "internal", "gauss_next"))
    internal = as_list(d["internal"], f"{where}.internal", length=625)
    words = tuple(as_int(w, f"{where}.internal[{i}]") for i, w in enumerate(internal))
    state = (as_int(d["version"], f"{where}.version"), words, as_opt_float(d["gauss_next"], f"{where}.gauss_next"))
    try:
        random.Random().setstate(state)
    except (ValueError, TypeError, OverflowError) as exc:
        raise StateError(f"{where}: not a state of Python's random generator ({brief(str(exc))})") from None
    return state


def _plain_ints(value: Any, where: str) -> Any:
    """A numpy bit generator's state: nested objects of strings and integers only."""
    if isinstance(value, dict):
        return {as_str(k, where): _plain_ints(v, f"{where}.{k}") for k, v in value.items()}
    if isinstance(value, str):
        return value
    return as_int(value, where)


def numpy_bit_generator_from_data(value: Any, where: str) -> np.random.Generator:
    """A ``numpy.random.Generator`` whose bit generator has the state ``bit_generator.state`` gave."""
    state = _plain_ints(as_dict(value, where, keys=("bit_generator",)), where)
    rng = np.random.default_rng()
    try:
        rng.bit_generator.state = state
    except (ValueError, TypeError, KeyError, OverflowError) as exc:
        raise StateError(f"{where}: not a state of numpy's {type(rng.bit_generator).__name__} ({brief(str(exc))})") from None
    return rng


# -- whole files ----------------------------------------------------------------------------------
def dumps(data: Any, *, indent: int | None = None) -> bytes:
    """JSON bytes of ``data`` (keys in insertion order, floats exact)."""
    separators = (",", ":") if indent is None else (",", ": ")
    return (json.dumps(data, indent=indent, separators=separators, allow_nan=True) + "\n").encode("utf-8")


PICKLE_MAGIC = b"\x80"
"""The first byte of every pickle of protocol 2 or later (what softcoevo wrote before its JSON files)."""


def loads(data: bytes, path: str | Path) -> Any:
    """Parse a state file's bytes; StateError naming ``path`` when they are not JSON."""
    if data[:1] == PICKLE_MAGIC:
        raise StateError(f"{path}: a pickle, which softcoevo no longer reads (loading one can run code)")
    try:
        return json.loads(data.decode("utf-8"))
    except UnicodeDecodeError:
        raise StateError(f"{path}: not a softcoevo state file (not UTF-8 text)") from None
    except json.JSONDecodeError as exc:
        raise StateError(f"{path}: not valid JSON ({exc.msg} at line {exc.lineno} column {exc.colno}); "
                         "it may be truncated") from None
    except RecursionError:
        raise StateError(f"{path}: nested deeper than any softcoevo file") from None


def schema_of(data: Any) -> str | None:
    """The ``schema`` entry of a parsed state file, None when it has none."""
    return data.get("schema") if isinstance(data, Mapping) and isinstance(data.get("schema"), str) else None
