"""The robustness of the methods compared with their runs as the unit (``methods_robustness/bodies.tsv``).

Each run's best SAM has one value, its mean displacement over the same M random controllers; the K
controllers of one body are technical replicates and never count as samples. Two methods are compared
by a Mann-Whitney U test of those per-body values (one-sided: is the first method's more robust?),
the Hodges-Lehmann shift with its distribution-free 95 % interval, and an equivalence test (two one-sided
Mann-Whitney tests against a margin) so that "no difference shown" and "shown to be equivalent" are told
apart. Runs of one seed share their generation-0 populations across strategies and n, so the same
comparison is also made with one value per seed (the mean of that seed's bodies).

Under a reading at rest (the bending task) bodies.tsv also holds each body's mean, median and sd of the end
slab's readings (``mean_end_rise``, ...) and ``n_not_at_rest`` (softcoevo.method_robustness): the study's
reading is then the first metric compared, the displacements beside it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from scipy import stats as sps

from softcoevo import layout, stored

METRICS: dict[str, str] = {"displacement_yz": "mean_yz", "displacement_z": "mean_z"}
"""Robustness metric -> its per-body column of bodies.tsv (the paper's metrics; every bodies.tsv has them)."""


def reading_column(reading: str) -> str:
    """The per-body column of bodies.tsv with a body's mean of one end-slab reading (``mean_end_rise``)."""
    return f"mean_{reading}"


def methods_metrics(bodies: pd.DataFrame, reading: str = "corner_rise") -> dict[str, str]:
    """The metrics compared: with the study's reading's column (a reading at rest), that reading first, the
    other end-slab readings present, then the paper's; else the paper's."""
    from softcoevo.physics.readings import READINGS

    if reading_column(reading) not in bodies.columns:
        return dict(METRICS)
    others = [r for r in READINGS if r != reading and reading_column(r) in bodies.columns]
    return {r: reading_column(r) for r in (reading, *others)} | METRICS

COLUMNS = ["group_a", "group_b", "unit", "metric", "n_a", "n_b", "median_a", "median_b", "shift", "ci_low", "ci_high",
           "U", "p_greater", "p_two_sided", "margin", "p_equivalence", "method"]


def read_bodies(path: str | Path) -> pd.DataFrame:
    """Read ``bodies.tsv`` (or its .gz); FileNotFoundError / ValueError naming the file and the problem."""
    df = stored.read_tsv(path)
    missing = [c for c in layout.METHODS_BODY_COLUMNS if c not in df.columns]
    if missing:
        raise ValueError(f"{path}: missing column(s) {missing}; expected {list(layout.METHODS_BODY_COLUMNS)}")
    methods = set(df["method"].astype(str))
    if not methods <= {"coevolution", "afpo"}:
        raise ValueError(f"{path}: column 'method' holds {sorted(methods - {'coevolution', 'afpo'})}; expected coevolution or afpo")
    extra = [c for c in df.columns if c not in layout.METHODS_BODY_COLUMNS]  # a reading at rest's columns
    for col in [*layout.METHODS_BODY_COLUMNS[4:], *extra]:
        values = pd.to_numeric(df[col], errors="coerce")
        if values.isna().sum() > df[col].isna().sum():
            raise ValueError(f"{path}: column {col!r} holds non-numeric values")
        df[col] = values
    return df


def hodges_lehmann(x: np.ndarray, y: np.ndarray, *, confidence: float = 0.95) -> tuple[float, float, float]:
    """The Hodges-Lehmann shift (median of every x_i - y_j) and its distribution-free interval: the order
    statistics k+1 and nm-k of the nm differences, k the lower alpha/2 quantile of U (normal approximation)."""
    d = np.sort(np.subtract.outer(np.asarray(x, np.float64), np.asarray(y, np.float64)).ravel())
    n, m = len(x), len(y)
    z = sps.norm.ppf(0.5 + confidence / 2)
    k = int(np.floor(n * m / 2 - z * np.sqrt(n * m * (n + m + 1) / 12.0)))
    if k < 0:
        return (float(np.median(d)), float("nan"), float("nan"))
    return (float(np.median(d)), float(d[k]), float(d[n * m - k - 1]))


def _mwu(x: np.ndarray, y: np.ndarray, alternative: str) -> tuple[float, float, str]:
    """Exact where cheap, also with ties (identical bodies give identical values; softcoevo.stats.seeds)."""
    from softcoevo.stats.seeds import mann_whitney

    return mann_whitney(x, y, alternative=alternative)


def compare(x: np.ndarray, y: np.ndarray, *, margin: float) -> dict[str, float | str | int]:
    """Per-body values of method a (``x``) against method b (``y``): medians, shift and interval, Mann-Whitney U
    (one-sided a greater, two-sided) and the equivalence p (largest of the two one-sided tests that the shift
    exceeds -margin and stays under +margin; small means equivalent within the margin)."""
    x, y = np.asarray(x, np.float64), np.asarray(y, np.float64)
    x, y = x[np.isfinite(x)], y[np.isfinite(y)]
    out: dict[str, float | str | int] = {"n_a": len(x), "n_b": len(y), "median_a": float(np.median(x)) if len(x) else np.nan,
                                         "median_b": float(np.median(y)) if len(y) else np.nan, "margin": margin}
    if len(x) == 0 or len(y) == 0:
        return out | {k: np.nan for k in ("shift", "ci_low", "ci_high", "U", "p_greater", "p_two_sided", "p_equivalence")} | {"method": ""}
    shift, low, high = hodges_lehmann(x, y)
    u, p_greater, method = _mwu(x, y, "greater")
    _, p_two, _ = _mwu(x, y, "two-sided")
    p_lower = _mwu(x + margin, y, "greater")[1]  # H0: shift <= -margin
    p_upper = _mwu(x - margin, y, "less")[1]  # H0: shift >= +margin
    return out | {"shift": shift, "ci_low": low, "ci_high": high, "U": u, "p_greater": p_greater, "p_two_sided": p_two,
                  "p_equivalence": max(p_lower, p_upper), "method": method}


def per_seed(bodies: pd.DataFrame, column: str) -> np.ndarray:
    """One value per seed: the mean of that seed's per-body values (the seed is the independent unit)."""
    return bodies.groupby("seed", sort=True)[column].mean().to_numpy(np.float64)


def methods_table(bodies: pd.DataFrame, *, strategies: list[str], reference: str, margin_fraction: float,
                  metrics: dict[str, str] | None = None) -> pd.DataFrame:
    """Every strategy's bodies against AFPO's (runs as the unit), and ``reference`` with one value per seed, for
    each metric (``methods_metrics``; the paper's two by default). The equivalence margin is ``margin_fraction``
    x the size of AFPO's median per-body value of the metric (its absolute value: a margin is a distance)."""
    afpo = bodies[bodies["method"] == "afpo"]
    rows = []
    for metric, col in (METRICS if metrics is None else metrics).items():
        y = afpo[col].to_numpy(np.float64)
        y = y[np.isfinite(y)]
        margin = float(margin_fraction * abs(np.median(y))) if len(y) else np.nan
        for s in strategies:
            sub = bodies[(bodies["method"] == "coevolution") & (bodies["strategy"] == s)]
            if sub.empty:
                continue
            rows.append({"group_a": s, "group_b": "AFPO", "unit": "run", "metric": metric,
                         **compare(sub[col].to_numpy(np.float64), y, margin=margin)})
            if s == reference:
                rows.append({"group_a": s, "group_b": "AFPO", "unit": "seed", "metric": metric,
                             **compare(per_seed(sub, col), y, margin=margin)})
    return pd.DataFrame(rows, columns=COLUMNS)
