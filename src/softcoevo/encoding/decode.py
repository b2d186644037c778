"""Decoding CPPN genomes into a body: the morphology (materials) and the controller (phase offsets).

The mapping rules are the authors' (study-setup.md sections 1 and 2):

* Morphology: the outer shell (z=0, z=nz-1 layers, x=0, x=nx-1, y=0, y=ny-1 walls) is forced
  passive (1) and not queried; each interior site is queried with its raw integer coordinates
  (x, y, z). |out0| < 0.5 -> empty (0); otherwise |out1| < 0.5 -> passive (1), else active (3).
  A NaN output compares False, so it decodes as present/active (as in the authors' code).
* Controller: every site is queried with (x, y, z, material id as a float); the output is
  clamped to [-2pi, 2pi] and NaN becomes 0.0. The values are phase offsets in cycles.

``mode="feedforward"`` evaluates the stateless network at all sites at once;
``mode="authors"`` reproduces the authors' RecurrentNetwork queried in scan order z, then y,
then x (x fastest): the morphology network is never reset within a body, the controller network
starts from a zero state for each body and carries its state across all its sites.

Both modes decode natively (``softcoevo._cppn`` reads the genome, evaluates it and applies the
thresholds or the clamp in C++; results bit-identical to neat's networks) whenever the network
can run there (``native.py``); otherwise (activations outside the native table, invalid genomes,
authors mode on Python >= 3.12) the fallback queries neat's own network at every site in scan
order (``fallback.py``, which raises the errors) and applies the same rules.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from functools import lru_cache

import numpy as np

from .. import _cppn
from ..canvas import ACTIVE_PLUS, DIMS, EMPTY, PASSIVE_SOFT
from . import native
from .activations import SCALAR
from .fallback import network_outputs

__all__ = [
    "MODES",
    "PHASE_CLAMP",
    "decode_controller",
    "decode_controllers",
    "decode_morphologies",
    "decode_morphology",
    "materials_from_outputs",
    "offsets_from_outputs",
    "query_sites",
]

#: Controller outputs are clamped to [-PHASE_CLAMP, PHASE_CLAMP].
PHASE_CLAMP = 2.0 * math.pi
MODES = ("feedforward", "authors")

# the two materials a CPPN draws (src/cppn/body.cpp draws the same), indexed by 2*empty + passive
_MATERIAL_LUT = np.array([ACTIVE_PLUS, PASSIVE_SOFT, EMPTY, EMPTY], dtype=np.uint8)


def _check_dims(dims: Sequence[int]) -> tuple[int, int, int]:
    if type(dims) is tuple and dims == DIMS:
        return DIMS
    try:
        d = tuple(int(v) for v in dims)
    except TypeError as exc:
        raise TypeError(f"dims: expected three positive ints, got {dims!r}") from exc
    if len(d) != 3 or min(d) < 1 or any(int(a) != a for a in dims):
        raise ValueError(f"dims: expected three positive ints (nx, ny, nz), got {dims!r}")
    return d  # type: ignore[return-value]


def _check_mode(mode: str) -> str:
    if mode not in MODES:
        raise ValueError(f"mode: expected one of {MODES}, got {mode!r}")
    return mode


@lru_cache(maxsize=32)
def _sites(dims: tuple[int, int, int], shell: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(coords (Q, 3) raw x, y, z in scan order; flat indices x + nx*(y + ny*z); indices into
    the C-order [x, y, z] array)."""
    nx, ny, nz = dims
    z, y, x = np.meshgrid(np.arange(nz), np.arange(ny), np.arange(nx), indexing="ij")
    flat = np.stack([x.ravel(), y.ravel(), z.ravel()], axis=1)  # flat order x + nx*(y + ny*z)
    if shell:
        inner = (
            (flat[:, 0] > 0) & (flat[:, 0] < nx - 1)
            & (flat[:, 1] > 0) & (flat[:, 1] < ny - 1)
            & (flat[:, 2] > 0) & (flat[:, 2] < nz - 1)
        )
    else:
        inner = np.ones(len(flat), dtype=bool)
    idx = np.flatnonzero(inner)
    coords = flat[idx].astype(np.float64)
    pos = (flat[idx, 0] * ny + flat[idx, 1]) * nz + flat[idx, 2]
    for a in (coords, idx, pos):
        a.flags.writeable = False
    return coords, idx, pos


@lru_cache(maxsize=32)
def _passive_block(dims: tuple[int, int, int]) -> np.ndarray:
    block = np.full(dims, PASSIVE_SOFT, dtype=np.uint8)
    block.flags.writeable = False
    return block


@lru_cache(maxsize=32)
def _interior(dims: tuple[int, int, int], shell: bool) -> tuple[slice, slice, slice]:
    lo = 1 if shell else 0
    return tuple(slice(lo, n - lo) for n in dims)  # type: ignore[return-value]


def query_sites(dims: Sequence[int] = DIMS, *, shell: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """The morphology query points in scan order (z, then y, then x; x fastest).

    Returns (coords float64 (Q, 3) of raw (x, y, z), flat indices (Q,) into x + nx*(y + ny*z)).
    With ``shell=True`` only the interior is queried (the shell is forced passive).
    """
    coords, idx, _ = _sites(_check_dims(dims), bool(shell))
    return coords, idx


def _require_counts(config: object, n_in: int, n_out: int, what: str) -> None:
    gc = getattr(config, "genome_config", None)
    if gc is None:
        raise TypeError(f"config: expected a neat.Config, got {type(config).__name__}")
    if gc.num_inputs != n_in or gc.num_outputs != n_out:
        raise ValueError(
            f"config: the {what} CPPN needs {n_in} inputs and {n_out} outputs, but the NEAT "
            f"config has num_inputs={gc.num_inputs}, num_outputs={gc.num_outputs} "
            f"(is it the other population's config?)"
        )


def materials_from_outputs(
    out0: np.ndarray, out1: np.ndarray, *, presence_threshold: float = 0.5, material_threshold: float = 0.5
) -> np.ndarray:
    """The authors' thresholds: |out0| < t0 -> 0, else |out1| < t1 -> 1, else 3 (NaN -> 3).

    The two arrays broadcast together (the result has their broadcast shape).
    """
    # code = 2*(|out0| < t0) + (|out1| < t1); comparisons with NaN are False (no warning)
    empty = np.less(np.abs(out0), presence_threshold).view(np.uint8)
    passive = np.less(np.abs(out1), material_threshold).view(np.uint8)
    return _MATERIAL_LUT.take(np.bitwise_or(empty << 1, passive))


def offsets_from_outputs(out: np.ndarray, *, clamp: float = PHASE_CLAMP) -> np.ndarray:
    """Clamp to [-clamp, clamp] (values at or beyond the bound become the bound); NaN -> 0.0."""
    r = np.clip(np.asarray(out, dtype=np.float64), -clamp, clamp)  # keeps NaN
    np.copyto(r, 0.0, where=np.isnan(r))
    return r


def _grid_shape(dims: tuple[int, int, int], shell: bool) -> tuple[int, int, int]:
    lo = 2 if shell else 0
    nx, ny, nz = dims
    return (max(nz - lo, 0), max(ny - lo, 0), max(nx - lo, 0))


def _morphology_python(genome: object, config: object, recurrent: bool, d: tuple[int, int, int], shell: bool,
                       presence_threshold: float, material_threshold: float) -> np.ndarray:
    """The fallback decode of a morphology genome: neat's network at every queried site in scan order."""
    out = network_outputs(genome, config, _sites(d, shell)[0], recurrent=recurrent)
    gshape = _grid_shape(d, shell)
    codes = materials_from_outputs(
        out[:, 0].reshape(gshape), out[:, 1].reshape(gshape),
        presence_threshold=presence_threshold, material_threshold=material_threshold,
    )
    result = _passive_block(d).copy()
    result[_interior(d, shell)] = codes.transpose(2, 1, 0)  # (z, y, x) -> [x, y, z]
    return result


def decode_morphology(
    genome: object,
    config: object,
    mode: str = "feedforward",
    *,
    dims: Sequence[int] = DIMS,
    shell: bool = True,
    presence_threshold: float = 0.5,
    material_threshold: float = 0.5,
) -> np.ndarray:
    """Materials (uint8, shape dims, indexed [x, y, z]) of a morphology (SAM) CPPN genome.

    The genome must have 3 inputs (x, y, z) and 2 outputs (presence, material).
    """
    d = _check_dims(dims)
    _check_mode(mode)
    _require_counts(config, 3, 2, "morphology")
    shell = bool(shell)
    recurrent = mode == "authors"
    if native.native_mode(recurrent):
        body = _cppn.morphology_from_genome(genome, recurrent, d, shell, presence_threshold,
                                            material_threshold, SCALAR, native.NATIVE_IDS)
        if body is not None:
            return body
    return _morphology_python(genome, config, recurrent, d, shell, presence_threshold, material_threshold)


def _checked_materials(materials: np.ndarray, d: tuple[int, int, int]) -> np.ndarray:
    """``materials`` as a C-contiguous uint8 or float64 array of shape d (ids validated)."""
    m = np.asarray(materials)
    if m.shape != d:
        raise ValueError(f"materials: expected shape {d}, got {m.shape}")
    if m.dtype == np.uint8:
        return np.ascontiguousarray(m)
    if not (np.issubdtype(m.dtype, np.integer) or np.issubdtype(m.dtype, np.floating)):
        raise TypeError(f"materials: expected an integer array of material ids, got dtype {m.dtype}")
    if m.size and (not np.all(np.isfinite(m)) or np.any(m != np.round(m)) or m.min() < 0):
        raise ValueError(
            "materials: expected non-negative integer material ids (0 empty, 1 passive, 3 active)"
        )
    return np.ascontiguousarray(m, dtype=np.float64)


def _controller_python(genome: object, config: object, recurrent: bool, m: np.ndarray, clamp: float) -> np.ndarray:
    """The fallback decode of a controller genome: neat's network at every site in scan order,
    queried with (x, y, z, material id)."""
    nx, ny, nz = d = m.shape
    rows = np.column_stack([_sites(d, False)[0], m.transpose(2, 1, 0).reshape(-1).astype(np.float64)])
    out = network_outputs(genome, config, rows, recurrent=recurrent)[:, 0].reshape(nz, ny, nx)
    result = np.empty(d)
    result[...] = offsets_from_outputs(out, clamp=clamp).transpose(2, 1, 0)
    return result


def decode_controller(
    genome: object,
    config: object,
    materials: np.ndarray,
    mode: str = "feedforward",
    *,
    clamp: float = PHASE_CLAMP,
) -> np.ndarray:
    """Phase offsets (float64, shape of ``materials``, cycles) of a controller CPPN genome.

    Queried at every site with (x, y, z, material id); clamped to [-clamp, clamp]; NaN -> 0.0.
    The genome must have 4 inputs and 1 output.
    """
    _check_mode(mode)
    _require_counts(config, 4, 1, "controller")
    m = np.asarray(materials)
    if m.ndim != 3:
        raise ValueError(f"materials: expected a 3-d array [x, y, z], got shape {m.shape}")
    m = _checked_materials(m, _check_dims(m.shape))
    recurrent = mode == "authors"
    clamp = float(clamp)
    if native.native_mode(recurrent):
        off = _cppn.controller_from_genome(genome, recurrent, m, clamp, SCALAR, native.NATIVE_IDS)
        if off is not None:
            return off
    return _controller_python(genome, config, recurrent, m, clamp)


def decode_morphologies(
    genomes: Iterable[object],
    config: object,
    mode: str = "feedforward",
    *,
    dims: Sequence[int] = DIMS,
    shell: bool = True,
    presence_threshold: float = 0.5,
    material_threshold: float = 0.5,
) -> np.ndarray:
    """decode_morphology for many genomes at once: uint8 array (N, nx, ny, nz).

    Equal to stacking decode_morphology results; one native call decodes every genome that can
    run natively.
    """
    d = _check_dims(dims)
    _check_mode(mode)
    gs = list(genomes)
    if not gs:
        return np.empty((0, *d), dtype=np.uint8)
    _require_counts(config, 3, 2, "morphology")
    shell = bool(shell)
    recurrent = mode == "authors"
    if native.native_mode(recurrent):
        bodies, rejected = _cppn.morphologies_from_genomes(
            gs, recurrent, d, shell, presence_threshold, material_threshold, SCALAR, native.NATIVE_IDS
        )
    else:
        bodies, rejected = np.empty((len(gs), *d), dtype=np.uint8), range(len(gs))
    for i in rejected:
        bodies[i] = _morphology_python(gs[i], config, recurrent, d, shell, presence_threshold, material_threshold)
    return bodies


def decode_controllers(
    genomes: Iterable[object],
    config: object,
    materials_list: Sequence[np.ndarray],
    mode: str = "feedforward",
    *,
    clamp: float = PHASE_CLAMP,
) -> np.ndarray:
    """decode_controller for many (genome, materials) pairs: float64 array (N, nx, ny, nz).

    All materials arrays must have the same shape. Equal to stacking decode_controller results;
    one native call decodes every pair whose genome can run natively.
    """
    gs = list(genomes)
    if len(gs) != len(materials_list):
        raise ValueError(
            f"materials_list: expected one materials array per genome ({len(gs)}), got {len(materials_list)}"
        )
    _check_mode(mode)
    if not gs:
        return np.empty((0, *DIMS), dtype=np.float64)
    shapes = {np.shape(m) for m in materials_list}
    if len(shapes) != 1:
        raise ValueError(f"materials_list: all bodies must have the same shape, got {sorted(shapes)}")
    _require_counts(config, 4, 1, "controller")
    (shape,) = shapes
    if len(shape) != 3:
        raise ValueError(f"materials_list: expected 3-d arrays [x, y, z], got shape {shape}")
    d = _check_dims(shape)
    mats = [_checked_materials(m, d) for m in materials_list]
    recurrent = mode == "authors"
    clamp = float(clamp)
    if native.native_mode(recurrent):
        offs, rejected = _cppn.controllers_from_genomes(gs, recurrent, mats, clamp, SCALAR, native.NATIVE_IDS)
    else:
        offs, rejected = np.empty((len(gs), *d)), range(len(gs))
    for i in rejected:
        offs[i] = _controller_python(gs[i], config, recurrent, mats[i], clamp)
    return offs
