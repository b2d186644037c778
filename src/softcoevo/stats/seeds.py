"""Tests with the seed as the unit: one value per seed and group, the seed the independent replicate.

Every run of one seed, whatever its strategy or n, starts from the same generation-0 populations (the seed
draws them before the strategy plays any part), so the 50 (n, seed) blocks of a comparison between
strategies are 10 clusters of 5 correlated blocks. A test over the 50 blocks (Friedman, Cochran's Q,
McNemar) counts each cluster five times and overstates its precision. Here a seed gives one value per
group, the mean over its runs (its n values), and the groups are compared over the seeds:

- pairs of groups matched by seed: the exact sign-flip permutation test of the mean per-seed difference
  (every one of the 2^s sign patterns; a zero difference has no sign to flip), which needs no assumption
  on the shape of the differences and stays exact with ties (shares of runs reaching a threshold);
- every group at once: Friedman's test over the seeds (chi-square reference, tie-corrected);
- two independent samples (AFPO's seeds against a strategy's): :func:`mann_whitney`, exact.
"""

from __future__ import annotations

import inspect
from math import comb

import numpy as np
import pandas as pd
from scipy import stats as sps

EXACT_SIGN_FLIP_SEEDS = 20
"""Most seeds whose 2^s sign patterns are enumerated (about a million); beyond, a seeded Monte Carlo draw."""
EXACT_PARTITIONS = 200_000
"""Most partitions C(n+m, n) the exact permutation distribution of U is enumerated over when there are ties."""


def seed_matrix(values: pd.DataFrame, *, group_col: str, value_col: str = "value", seed_col: str = "seed") -> pd.DataFrame:
    """Seeds x groups: the mean of each seed's values (its runs of every n) per group; a seed missing a group is
    dropped (the comparison is matched by seed)."""
    missing = [c for c in (group_col, value_col, seed_col) if c not in values.columns]
    if missing:
        raise ValueError(f"seed_matrix: missing column(s) {missing}; the frame has {list(values.columns)}")
    wide = values.groupby([seed_col, group_col], sort=True)[value_col].mean().unstack(group_col)
    return wide.dropna().astype(np.float64)


def sign_flip_exact(x: np.ndarray, y: np.ndarray, *, alternative: str = "greater") -> float:
    """p of the paired permutation test of mean(x - y) over matched seeds: the share of sign patterns of the
    differences whose mean is at least as extreme (exact up to ``EXACT_SIGN_FLIP_SEEDS`` seeds); 1 when every
    difference is zero. ``greater``: x above y."""
    x, y = np.asarray(x, np.float64), np.asarray(y, np.float64)
    if x.shape != y.shape or x.ndim != 1:
        raise ValueError(f"sign_flip_exact: x and y must be 1-d and matched, got shapes {x.shape} and {y.shape}")
    if alternative not in ("greater", "less", "two-sided"):
        raise ValueError(f"sign_flip_exact: alternative must be greater, less or two-sided, got {alternative!r}")
    if len(x) == 0 or not np.any(x != y):
        return 1.0
    if len(x) == 1:  # scipy's permutation_test wants two seeds; one seed has two sign patterns, +d and -d
        d = float(x[0] - y[0])
        return _p_from_null(np.array([d, -d]), d, alternative)
    kwargs: dict = {"n_resamples": np.inf}
    if len(x) > EXACT_SIGN_FLIP_SEEDS:  # a seeded draw; the generator's keyword changed name in scipy 1.15
        rng_key = "rng" if "rng" in inspect.signature(sps.permutation_test).parameters else "random_state"
        kwargs = {"n_resamples": 99_999, rng_key: np.random.default_rng(0)}
    res = sps.permutation_test((x, y), lambda a, b, axis: np.mean(a - b, axis=axis), permutation_type="samples",
                               vectorized=True, alternative=alternative, **kwargs)
    return float(res.pvalue)


def _u_statistic(x: np.ndarray, y: np.ndarray, axis: int = -1) -> np.ndarray:
    """Mann-Whitney U of x (ties counted a half) from the midranks of the pooled sample, along ``axis``."""
    n = x.shape[axis]
    ranks = sps.rankdata(np.concatenate([x, y], axis=axis), axis=axis)
    return np.take(ranks, np.arange(n), axis=axis).sum(axis=axis) - n * (n + 1) / 2


def _p_from_null(null: np.ndarray, observed: float, alternative: str) -> float:
    """p of ``observed`` against an enumerated null distribution, by scipy.stats.permutation_test's rules (its
    relative tolerance 100 eps for equal values; two-sided twice the smaller tail, at most 1)."""
    gamma = abs(np.finfo(np.float64).eps * 100 * observed)
    less = float(np.mean(null <= observed + gamma))
    greater = float(np.mean(null >= observed - gamma))
    return {"less": less, "greater": greater, "two-sided": min(1.0, 2 * min(less, greater))}[alternative]


def _u_single(x: np.ndarray, y: np.ndarray, *, alternative: str) -> tuple[float, float, str]:
    """U of x and its exact permutation p when one sample holds a single value, with ties (scipy's
    permutation_test needs two values per sample): each of the n + m pooled values is the lone one in turn."""
    pooled = np.concatenate([x, y])
    lone_is_x = len(x) == 1
    null = []
    for i in range(len(pooled)):
        rest = np.delete(pooled, i)
        split = (pooled[i:i + 1], rest) if lone_is_x else (rest, pooled[i:i + 1])
        null.append(float(_u_statistic(*split)))
    observed = float(_u_statistic(x, y))
    return (observed, _p_from_null(np.array(null), observed, alternative), "exact permutation (ties)")


def mann_whitney(x: np.ndarray, y: np.ndarray, *, alternative: str) -> tuple[float, float, str]:
    """(U of x, p, method) of two independent samples: the exact distribution of U without ties (any sizes);
    with ties the exact permutation distribution of U when there are at most ``EXACT_PARTITIONS`` partitions,
    else the normal approximation (tie-corrected). A U = 0 of 10 against 10 gets 2 / C(20, 10), not the
    normal tail. An empty sample gives nan (no test)."""
    x, y = np.asarray(x, np.float64), np.asarray(y, np.float64)
    if len(x) == 0 or len(y) == 0:
        return (float("nan"), float("nan"), "")
    if len(np.unique(np.concatenate([x, y]))) == len(x) + len(y):
        res = sps.mannwhitneyu(x, y, alternative=alternative, method="exact")
        return (float(res.statistic), float(res.pvalue), "exact")
    if min(len(x), len(y)) == 1:
        return _u_single(x, y, alternative=alternative)
    if comb(len(x) + len(y), len(x)) <= EXACT_PARTITIONS:  # every split of the pooled values, enumerated
        res = sps.permutation_test((x, y), _u_statistic, permutation_type="independent", vectorized=True,
                                   alternative=alternative, n_resamples=np.inf)
        return (float(res.statistic), float(res.pvalue), "exact permutation (ties)")
    res = sps.mannwhitneyu(x, y, alternative=alternative, method="asymptotic")
    return (float(res.statistic), float(res.pvalue), "asymptotic (ties)")


def friedman_seeds(matrix: pd.DataFrame) -> tuple[float, float]:
    """Friedman chi-square and p over the columns of a seeds x groups matrix; (0, 1) when every seed ties its
    groups, nan with fewer than 2 seeds or groups."""
    x = np.asarray(matrix, np.float64)
    if x.ndim != 2 or x.shape[0] < 2 or x.shape[1] < 2:
        return (float("nan"), float("nan"))
    if np.all(np.ptp(x, axis=1) == 0):
        return (0.0, 1.0)
    if x.shape[1] == 2:  # scipy's Friedman needs three groups; with two, the exact sign-flip test
        return (float(np.mean(x[:, 0] - x[:, 1])), sign_flip_exact(x[:, 0], x[:, 1], alternative="two-sided"))
    res = sps.friedmanchisquare(*x.T)
    return (float(res.statistic), float(res.pvalue))


PAIR_COLUMNS = ["a", "b", "seeds", "mean_a", "mean_b", "mean_difference", "seeds_a_higher", "seeds_b_higher", "p_raw",
                "p_adjusted", "p_adjust", "alternative"]


def seed_pairs(matrix: pd.DataFrame, pairs: list[tuple[object, object]], *, alternative: str, p_adjust: str) -> pd.DataFrame:
    """The exact sign-flip test of each pair (a, b) of columns of a seeds x groups matrix, adjusted by
    ``p_adjust`` (a statsmodels method, or ``none``) across the pairs."""
    from statsmodels.stats.multitest import multipletests

    rows = []
    for a, b in pairs:
        x, y = matrix[a].to_numpy(np.float64), matrix[b].to_numpy(np.float64)
        rows.append({"a": a, "b": b, "seeds": len(x), "mean_a": float(x.mean()), "mean_b": float(y.mean()),
                     "mean_difference": float(np.mean(x - y)), "seeds_a_higher": int((x > y).sum()),
                     "seeds_b_higher": int((x < y).sum()), "p_raw": sign_flip_exact(x, y, alternative=alternative)})
    raw = np.array([r["p_raw"] for r in rows], dtype=np.float64)
    adj = raw if p_adjust == "none" or len(raw) == 0 else multipletests(raw, method=p_adjust)[1]
    return pd.DataFrame([{**r, "p_adjusted": float(p), "p_adjust": p_adjust, "alternative": alternative}
                         for r, p in zip(rows, adj)], columns=PAIR_COLUMNS)
