"""Tests with the seed as the block, beside the paper's unblocked Kruskal-Wallis and Dunn.

Every strategy and every n of one seed start from the same generation-0 populations, so the groups a
comparison sets side by side (the n values of a strategy; the strategies) are matched by seed rather
than independent samples. A seed that gives good bodies whatever the strategy or n (a gap body, say)
adds the same to every group: Kruskal-Wallis counts that spread as noise, a Friedman test ranks the
groups within each block and removes it. Post hoc: Conover's test for a Friedman design (scikit-posthocs
``posthoc_conover_friedman``), with the study's p adjustment; with two groups, the paired Wilcoxon test.
"""

from __future__ import annotations

import warnings
from typing import Sequence

import numpy as np
import pandas as pd
import scikit_posthocs as sp
from scipy import stats as sps

from softcoevo.stats.tests import _check_adjust, compact_letters, expected_relations, observed_relation, ranking_string


def block_matrix(values: pd.DataFrame, *, group_col: str, block_cols: Sequence[str]) -> pd.DataFrame:
    """Blocks x groups of ``values['value']``, complete blocks only (a block missing any group is dropped)."""
    wide = values.pivot_table(index=list(block_cols), columns=group_col, values="value", aggfunc="first")
    return wide.dropna()


def friedman(matrix: pd.DataFrame) -> tuple[float, float, int]:
    """Friedman chi-square and p over the columns of a complete blocks x groups matrix (Wilcoxon signed-rank
    for two groups, its statistic then W); nan when under 2 blocks or 2 groups, p = 1 when every block ties."""
    x = np.asarray(matrix, dtype=np.float64)
    b, k = x.shape if x.ndim == 2 else (0, 0)
    if b < 2 or k < 2:
        return (float("nan"), float("nan"), int(b))
    if np.all(np.ptp(x, axis=1) == 0):
        return (0.0, 1.0, int(b))
    if k == 2:
        res = sps.wilcoxon(x[:, 0], x[:, 1])
    else:
        res = sps.friedmanchisquare(*x.T)
    return (float(res.statistic), float(res.pvalue), int(b))


def posthoc(matrix: pd.DataFrame, *, p_adjust: str) -> pd.DataFrame:
    """Pairwise p-values (symmetric, indexed by group) of a complete blocks x groups matrix: Conover's test
    for a Friedman design, or the paired Wilcoxon test for two groups; every pair p = 1 when all blocks tie."""
    method = _check_adjust(p_adjust)
    keys = list(matrix.columns)
    x = np.asarray(matrix, dtype=np.float64)
    if len(keys) < 2:
        raise ValueError(f"a post hoc test needs at least 2 groups, got {len(keys)}")
    if len(x) < 2 or np.all(np.ptp(x, axis=1) == 0):
        return pd.DataFrame(np.ones((len(keys), len(keys))), index=keys, columns=keys)
    if len(keys) == 2:
        p = friedman(matrix)[1]
        return pd.DataFrame([[1.0, p], [p, 1.0]], index=keys, columns=keys)
    with warnings.catch_warnings():  # perfectly ordered blocks: Conover's variance term is 0 and its t infinite (p = 0)
        warnings.simplefilter("ignore", RuntimeWarning)
        mat = sp.posthoc_conover_friedman(x, p_adjust=method)
    mat = mat.fillna(0.0)  # the infinite t of perfectly ordered blocks
    mat.index, mat.columns = keys, keys
    return mat.astype(np.float64)


def blocked_ranking(matrix: pd.DataFrame, *, p_adjust: str, alpha: float, name: str = "n"
                    ) -> tuple[pd.DataFrame, pd.DataFrame, str]:
    """Groups ordered by median over blocks (then mean) best first, the post hoc matrix and letters.

    Returns (table group, n_blocks, median, mean, mean_rank, letters, position; p matrix; ranking string)."""
    ranks = matrix.rank(axis=1)
    table = pd.DataFrame({"group": list(matrix.columns), "n_blocks": len(matrix),
                          "median": [float(matrix[g].median()) for g in matrix.columns],
                          "mean": [float(matrix[g].mean()) for g in matrix.columns],
                          "mean_rank": [float(ranks[g].mean()) for g in matrix.columns]})
    table = table.sort_values(["median", "mean"], ascending=False, kind="stable").reset_index(drop=True)
    order = table["group"].tolist()
    pmat = posthoc(matrix[order], p_adjust=p_adjust)
    letters = compact_letters(order, pmat, alpha=alpha)
    table["letters"] = [letters[g] for g in order]
    table["position"] = np.arange(1, len(order) + 1)
    return table, pmat, ranking_string(order, letters, name=name)


def ideal_blocked_reproducible(tiers: list[list[object]], blocks: int, *, p_adjust: str, alpha: float) -> bool:
    """Whether ``blocks`` blocks that each order the groups exactly as claimed (tied tiers alternating their
    order from block to block) would show every claimed ``>`` with the blocked post hoc test."""
    if blocks < 2:
        return False
    groups = [g for tier in tiers for g in tier]
    rows = []
    for b in range(blocks):
        row, value = {}, float(len(groups))
        for tier in tiers:
            members = tier if b % 2 == 0 else list(reversed(tier))
            for g in members:
                row[g] = value
                value -= 1.0
        rows.append(row)
    matrix = pd.DataFrame(rows, columns=groups)
    pmat = posthoc(matrix, p_adjust=p_adjust)
    medians = {g: matrix[g].to_numpy() for g in groups}
    return all(observed_relation(a, b, medians, pmat, alpha=alpha) == ">"
               for (a, b), rel in expected_relations(tiers).items() if rel == ">")
