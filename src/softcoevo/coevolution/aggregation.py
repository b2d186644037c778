"""Turning one individual's results with its k collaborators into a single fitness.

The paper uses the arithmetic mean. The authors' follow-up also used a rank-weighted mean and the
geometric and harmonic means; the weight tables and their pair-averaging rule for k = 4, 6 and 20 are
those of study-setup.md section 5.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

AGGREGATIONS: tuple[str, ...] = ("arithmetic", "weighted", "geometric", "harmonic")

# Weights applied to the results sorted in descending order (study-setup.md section 5).
WEIGHTS: dict[int, tuple[float, ...]] = {
    2: (0.6, 0.4),
    3: (0.5, 0.3, 0.2),
    5: (0.4, 0.3, 0.15, 0.1, 0.05),
    7: (0.35, 0.25, 0.15, 0.12, 0.07, 0.04, 0.02),
    10: (0.3, 0.2, 0.15, 0.12, 0.08, 0.05, 0.04, 0.03, 0.02, 0.01),
}
# k values handled by first averaging adjacent sorted pairs (k -> k/2 weights): NFW with n = 2, 3, 10.
PAIRED_K: tuple[int, ...] = (4, 6, 20)
# Geometric and harmonic means are undefined for values <= 0; the authors replace them with this.
POSITIVE_FLOOR = 1e-5


def weighted_k_values() -> tuple[int, ...]:
    """Numbers of collaborator results the weighted mean is defined for (1, the table, the paired k)."""
    return tuple(sorted({1, *WEIGHTS, *PAIRED_K}))


def check_aggregation(name: str, k: int) -> None:
    """Raise ValueError unless aggregation ``name`` can combine ``k`` results (before any simulation)."""
    if name not in AGGREGATIONS:
        raise ValueError(
            f"coevolution.aggregation: unknown aggregation {name!r}; allowed values: {', '.join(AGGREGATIONS)}"
        )
    if not isinstance(k, (int, np.integer)) or isinstance(k, bool) or k < 1:
        raise ValueError(f"aggregation needs a number of collaborators k >= 1, got {k!r}")
    if name == "weighted" and k not in weighted_k_values():
        raise ValueError(
            f"coevolution.aggregation: 'weighted' has no weight vector for k={k} collaborator results; "
            f"allowed k: {', '.join(map(str, weighted_k_values()))}"
        )


def aggregate(values: Sequence[float] | np.ndarray, method: str) -> float:
    """Fitness of one individual from its results with each collaborator, by ``method``."""
    x = np.asarray(values, dtype=np.float64).ravel()
    check_aggregation(method, int(x.size))
    if np.isnan(x).any():
        raise ValueError(f"aggregate: values contain NaN ({x.tolist()}); diverged results must be replaced first")
    if method == "arithmetic":
        return float(np.mean(x))
    if method == "weighted":
        if x.size == 1:
            return float(x[0])
        s = np.sort(x)[::-1]
        if x.size in PAIRED_K:
            s = 0.5 * (s[0::2] + s[1::2])
        w = np.asarray(WEIGHTS[s.size], dtype=np.float64)
        return float(np.dot(w, s))
    p = np.where(x <= 0.0, POSITIVE_FLOOR, x)
    if method == "geometric":
        return float(np.exp(np.mean(np.log(p))))
    return float(p.size / np.sum(1.0 / p))  # harmonic


def aggregate_rows(matrix: np.ndarray, method: str) -> np.ndarray:
    """Aggregate each row of a (individuals, collaborators) result matrix."""
    m = np.asarray(matrix, dtype=np.float64)
    if m.ndim != 2:
        raise ValueError(f"aggregate_rows: expected a 2-D (individuals, collaborators) array, got shape {m.shape}")
    return np.array([aggregate(row, method) for row in m], dtype=np.float64)
