"""Pareto selection for AFPO: maximise fitness, minimise age (and optionally active voxels).

Selection fills the survivors front by front (non-dominated sorting). The front that does not fit
entirely is cut deterministically: its members are ordered by fitness descending, then age
ascending, then active-voxel count ascending (when that objective is on), then individual id
ascending, and the first ones are kept. The fittest individual is therefore never lost.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def _objective_matrix(
    fitness: Sequence[float], age: Sequence[int], active: Sequence[int] | None
) -> np.ndarray:
    f = np.asarray(fitness, dtype=np.float64)
    a = np.asarray(age, dtype=np.float64)
    if f.ndim != 1 or a.shape != f.shape:
        raise ValueError(f"pareto: fitness and age must be 1-D of equal length, got shapes {f.shape} and {a.shape}")
    if not np.all(np.isfinite(f)):
        raise ValueError(f"pareto: fitness must be finite, got {f[~np.isfinite(f)].tolist()}")
    cols = [-f, a]
    if active is not None:
        v = np.asarray(active, dtype=np.float64)
        if v.shape != f.shape:
            raise ValueError(f"pareto: active has shape {v.shape}, expected {f.shape}")
        cols.append(v)
    return np.stack(cols, axis=1)  # every column is minimised


def dominates(a: np.ndarray, b: np.ndarray) -> bool:
    """True if objective vector ``a`` (minimised) is no worse than ``b`` everywhere and better somewhere."""
    return bool(np.all(a <= b) and np.any(a < b))


def pareto_fronts(
    fitness: Sequence[float], age: Sequence[int], *, active: Sequence[int] | None = None
) -> list[list[int]]:
    """Indices grouped into successive non-dominated fronts (front 0 first), each in ascending index order."""
    obj = _objective_matrix(fitness, age, active)
    m = obj.shape[0]
    # dom[i, j]: i dominates j.
    le = np.all(obj[:, None, :] <= obj[None, :, :], axis=2)
    lt = np.any(obj[:, None, :] < obj[None, :, :], axis=2)
    dom = le & lt
    n_dominators = dom.sum(axis=0)
    remaining = np.ones(m, dtype=bool)
    fronts: list[list[int]] = []
    while remaining.any():
        front = np.flatnonzero(remaining & (n_dominators == 0))
        fronts.append(front.tolist())
        remaining[front] = False
        n_dominators = n_dominators - dom[front].sum(axis=0)
        n_dominators[~remaining] = -1
    return fronts


def pareto_select(
    fitness: Sequence[float],
    age: Sequence[int],
    ids: Sequence[int],
    size: int,
    *,
    active: Sequence[int] | None = None,
) -> list[int]:
    """Indices of the ``size`` survivors, front by front, the last front cut deterministically.

    ``ids`` (unique individual ids) break ties between identical objective vectors.
    """
    ids_arr = np.asarray(ids)
    if ids_arr.shape != (len(fitness),) or len(set(ids_arr.tolist())) != len(ids_arr):
        raise ValueError(f"pareto_select: ids must be {len(fitness)} unique values, got {list(ids)}")
    if not isinstance(size, (int, np.integer)) or size < 0 or size > len(fitness):
        raise ValueError(f"pareto_select: size must be an integer in [0, {len(fitness)}], got {size!r}")
    obj = _objective_matrix(fitness, age, active)

    def order_key(i: int) -> tuple:
        return (*obj[i].tolist(), int(ids_arr[i]))

    chosen: list[int] = []
    for front in pareto_fronts(fitness, age, active=active):
        ordered = sorted(front, key=order_key)
        room = size - len(chosen)
        if room <= 0:
            break
        chosen.extend(ordered[:room])
    return chosen
