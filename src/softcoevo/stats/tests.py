"""Group comparisons of final best fitness: Shapiro-Wilk, Kruskal-Wallis, Dunn, compact letter display.

The paper tests normality (Shapiro-Wilk), then compares the n values of NF with Dunn's test and reports
a ranking. It names no omnibus test; we report Kruskal-Wallis (the rank test Dunn's procedure is the
post hoc of) next to it. Dunn's p-values come from scikit-posthocs with a configurable adjustment
(Holm by default), and the ranking is a compact letter display: groups that share a letter do not
differ significantly.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
import pandas as pd
import scikit_posthocs as sp
from scipy import stats as sps

P_ADJUST_METHODS: tuple[str, ...] = (
    "holm",
    "bonferroni",
    "sidak",
    "holm-sidak",
    "simes-hochberg",
    "hommel",
    "fdr_bh",
    "fdr_by",
    "none",
)


def _check_adjust(p_adjust: str) -> str | None:
    if p_adjust not in P_ADJUST_METHODS:
        raise ValueError(f"p_adjust must be one of {list(P_ADJUST_METHODS)}, got {p_adjust!r}")
    return None if p_adjust == "none" else p_adjust


def shapiro(values: Sequence[float]) -> tuple[float, float]:
    """Shapiro-Wilk (W, p); (nan, nan) when fewer than 3 values or all equal (the test is undefined)."""
    x = np.asarray(values, dtype=np.float64)
    x = x[np.isfinite(x)]
    if x.size < 3 or np.ptp(x) == 0:
        return (float("nan"), float("nan"))
    res = sps.shapiro(x)
    return (float(res.statistic), float(res.pvalue))


def shapiro_table(df: pd.DataFrame, *, group_cols: Sequence[str], value_col: str, alpha: float = 0.05) -> pd.DataFrame:
    """Shapiro-Wilk per group: W, p and whether normality is rejected at ``alpha`` (None if untestable)."""
    rows = []
    for key, sub in df.groupby(list(group_cols), sort=True):
        key = key if isinstance(key, tuple) else (key,)
        w, p = shapiro(sub[value_col].to_numpy())
        row = dict(zip(group_cols, key))
        row.update(
            {
                "n_obs": int(sub[value_col].notna().sum()),
                "W": w,
                "p": p,
                "normality_rejected": (None if not np.isfinite(p) else bool(p < alpha)),
            }
        )
        rows.append(row)
    return pd.DataFrame(rows, columns=[*group_cols, "n_obs", "W", "p", "normality_rejected"])


def kruskal(groups: dict[object, Sequence[float]]) -> tuple[float, float, int]:
    """Kruskal-Wallis H, p and degrees of freedom over the groups; nan when it cannot be computed."""
    samples = [np.asarray(v, dtype=np.float64) for v in groups.values()]
    samples = [s[np.isfinite(s)] for s in samples]
    samples = [s for s in samples if s.size > 0]
    if len(samples) < 2:
        return (float("nan"), float("nan"), max(len(samples) - 1, 0))
    allv = np.concatenate(samples)
    if np.ptp(allv) == 0:
        return (0.0, 1.0, len(samples) - 1)  # every value tied: no evidence of a difference
    res = sps.kruskal(*samples)
    return (float(res.statistic), float(res.pvalue), len(samples) - 1)


def dunn(groups: dict[object, Sequence[float]], *, p_adjust: str = "holm") -> pd.DataFrame:
    """Dunn's pairwise test (scikit-posthocs) as a symmetric matrix of p-values indexed by group.

    ``p_adjust`` is a statsmodels method name (``holm`` default) or ``none`` for raw p-values.
    Tied values everywhere give p = 1 for every pair.
    """
    method = _check_adjust(p_adjust)
    keys = list(groups)
    if len(keys) < 2:
        raise ValueError(f"Dunn's test needs at least 2 groups, got {len(keys)}")
    vals, labels = [], []
    for k in keys:
        v = np.asarray(groups[k], dtype=np.float64)
        v = v[np.isfinite(v)]
        if v.size == 0:
            raise ValueError(f"group {k!r} has no finite values")
        vals.append(v)
        labels += [k] * v.size
    allv = np.concatenate(vals)
    if np.ptp(allv) == 0:
        return pd.DataFrame(np.ones((len(keys), len(keys))), index=keys, columns=keys)
    frame = pd.DataFrame({"value": allv, "group": pd.Categorical(labels, categories=keys)})
    mat = sp.posthoc_dunn(frame, val_col="value", group_col="group", p_adjust=method)
    mat = mat.reindex(index=keys, columns=keys)
    return mat.astype(np.float64)


def compact_letters(order: Sequence[object], pvalues: pd.DataFrame, *, alpha: float = 0.05) -> dict[object, str]:
    """Compact letter display (insert-absorb, Piepho 2004): groups sharing a letter do not differ.

    ``order`` lists the groups best first; letters are assigned in that order so the best group gets
    ``a``. A pair is different when its (adjusted) p-value is below ``alpha``.
    """
    order = list(order)
    idx = {g: i for i, g in enumerate(order)}
    columns: list[set] = [set(order)]
    for i, gi in enumerate(order):
        for gj in order[i + 1 :]:
            if not (float(pvalues.loc[gi, gj]) < alpha):
                continue
            new_cols: list[set] = []
            for col in columns:
                if gi in col and gj in col:
                    new_cols.append(col - {gi})
                    new_cols.append(col - {gj})
                else:
                    new_cols.append(col)
            # absorb: drop columns contained in another one, and duplicates
            kept: list[set] = []
            for c in sorted(new_cols, key=len, reverse=True):
                if not c or any(c <= k for k in kept):
                    continue
                kept.append(c)
            columns = kept
    # order letters by the best group each column holds (then by the next ones)
    columns.sort(key=lambda c: sorted(idx[g] for g in c))
    letters = {g: "" for g in order}
    for li, col in enumerate(columns):
        ch = _letter(li)
        for g in order:
            if g in col:
                letters[g] += ch
    return letters


def _letter(i: int) -> str:
    alphabet = "abcdefghijklmnopqrstuvwxyz"
    return alphabet[i] if i < 26 else alphabet[i // 26 - 1] + alphabet[i % 26]


def ranking_string(order: Sequence[object], letters: dict[object, str], *, name: str = "n") -> str:
    """Ranking of groups best first with their letters, e.g. ``n=2 (a) > n=3 (b) = n=5 (b)``.

    Neighbours get ``=`` when they share a letter (no significant difference) and ``>`` otherwise;
    the letters carry the non-adjacent relations (``a`` and ``c`` differ even if ``ab``/``bc`` lie between).
    """
    parts = []
    for i, g in enumerate(order):
        if i:
            prev = order[i - 1]
            parts.append("=" if set(letters[prev]) & set(letters[g]) else ">")
        parts.append(f"{name + '=' if name else ''}{g} ({letters[g]})")
    return " ".join(parts)


def rank_groups(
    groups: dict[object, Sequence[float]], *, p_adjust: str = "holm", alpha: float = 0.05
) -> tuple[pd.DataFrame, pd.DataFrame, str]:
    """Order groups by median (then mean) best first, run Dunn, assign letters.

    Returns (table with group, n_obs, median, mean, letters, position; Dunn p-value matrix; ranking string).
    """
    stats_rows = []
    for g, v in groups.items():
        x = np.asarray(v, dtype=np.float64)
        x = x[np.isfinite(x)]
        stats_rows.append({"group": g, "n_obs": int(x.size), "median": float(np.median(x)), "mean": float(x.mean())})
    table = pd.DataFrame(stats_rows)
    table = table.sort_values(["median", "mean"], ascending=False, kind="stable").reset_index(drop=True)
    order = table["group"].tolist()
    pmat = dunn({g: groups[g] for g in order}, p_adjust=p_adjust)
    letters = compact_letters(order, pmat, alpha=alpha)
    table["letters"] = [letters[g] for g in order]
    table["position"] = np.arange(1, len(order) + 1)
    return table, pmat, ranking_string(order, letters)


def pairwise_long(pmat: pd.DataFrame, raw: pd.DataFrame | None = None) -> pd.DataFrame:
    """Upper triangle of a Dunn matrix as rows (group_a, group_b, p_adjusted[, p_raw])."""
    keys = list(pmat.index)
    rows = []
    for i, a in enumerate(keys):
        for b in keys[i + 1 :]:
            row = {"group_a": a, "group_b": b, "p_adjusted": float(pmat.loc[a, b])}
            if raw is not None:
                row["p_raw"] = float(raw.loc[a, b])
            rows.append(row)
    return pd.DataFrame(rows)


def parse_ranking(claim: str) -> list[list[object]]:
    """Parse a ranking such as ``"2 > 3 = 5 > 1 > 10"`` into tiers best first: [[2], [3, 5], [1], [10]]."""
    tiers: list[list[object]] = []
    for tier in claim.split(">"):
        members = [m.strip() for m in tier.split("=") if m.strip()]
        if not members:
            raise ValueError(f"ranking {claim!r}: empty tier; expected e.g. '2 > 3 = 5 > 1 > 10'")
        tiers.append([int(m) if m.lstrip("-").isdigit() else m for m in members])
    return tiers


def expected_relations(tiers: list[list[object]]) -> dict[tuple[object, object], str]:
    """Pairwise relations implied by ranked tiers: ``(a, b) -> '>'`` (a better) or ``'='``."""
    rel: dict[tuple[object, object], str] = {}
    for ti, tier in enumerate(tiers):
        for i, a in enumerate(tier):
            for b in tier[i + 1 :]:
                rel[(a, b)] = "="
            for lower in tiers[ti + 1 :]:
                for b in lower:
                    rel[(a, b)] = ">"
    return rel


def observed_relation(a: object, b: object, groups: dict[object, Sequence[float]], pmat: pd.DataFrame, *, alpha: float) -> str:
    """``'>'`` if a is significantly better than b (higher median), ``'<'`` if worse, ``'='`` if not significant."""
    p = float(pmat.loc[a, b])
    if not (p < alpha):
        return "="
    ma, mb = float(np.median(groups[a])), float(np.median(groups[b]))
    if ma == mb:
        ma, mb = float(np.mean(groups[a])), float(np.mean(groups[b]))
    return ">" if ma > mb else "<"


def ideal_ranking_reproducible(tiers: list[list[object]], sizes: dict[object, int], *, p_adjust: str, alpha: float) -> bool:
    """Whether perfectly separated data of these group sizes would show every ``>`` of the claim.

    Groups are given consecutive blocks of ranks in claim order (tied tiers share one block, values
    interleaved). If even this ideal data cannot reach significance, the claim is not testable with so
    few runs.
    """
    groups: dict[object, list[float]] = {}
    base = 0.0
    for tier in reversed(tiers):  # worst tier gets the lowest values
        k = max(sizes[g] for g in tier)
        for j, g in enumerate(tier):
            groups[g] = [base + i * len(tier) + j for i in range(sizes[g])]
        base += k * len(tier) + 1
    if any(len(v) == 0 for v in groups.values()):
        return False
    pmat = dunn(groups, p_adjust=p_adjust)
    for (a, b), rel in expected_relations(tiers).items():
        if rel == ">" and observed_relation(a, b, groups, pmat, alpha=alpha) != ">":
            return False
    return True
