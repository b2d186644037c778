"""Readings of the threshold claim ("NF is the only strategy reaching the displacement threshold").

The paper's rule reads one summary, the mean best curve over seeds. On bimodal data (gap bodies and
solid ones) a mean can cross the threshold through a few runs, so the claim is read four ways
(docs/statistics.md): the mean curve (the paper's rule), the mean curve with its 95 % t-interval, the
median curve, and per run (how many runs reach it, with tests between strategies that respect the seed
blocks: every strategy of one (n, seed) starts from the same generation-0 populations). The per-run tests
are made twice: over the (n, seed) blocks (Cochran's Q, McNemar) and with the seed as the unit (each
seed's share of its runs reaching it; the 50 blocks are 10 seed clusters, softcoevo.stats.seeds), which
the verdict reads.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy import stats as sps

from softcoevo.stats.groups import mean_curve

REFERENCE = "NF"
"""The strategy the claim singles out."""


def curve_peaks(curves: pd.DataFrame) -> pd.DataFrame:
    """Per coevolution (strategy, n): the peaks over generations of the mean curve, of its 95 % interval's
    bounds and of the median curve (best-ever values are monotone per run, so the peaks are the last
    generation's wherever every seed reaches it)."""
    rows = []
    coev = curves[curves["method"] == "coevolution"]
    for (strategy, n), sub in coev.groupby(["strategy", "n"], sort=True):
        mc = mean_curve(sub)
        med = sub.groupby("generation", sort=True)["best_ever_fitness"].median()
        rows.append({"strategy": strategy, "n": int(n), "peak_ci_low_m": _peak(mc["ci_low"]), "peak_ci_high_m": _peak(mc["ci_high"]),
                     "peak_median_m": _peak(med)})
    return pd.DataFrame(rows, columns=["strategy", "n", "peak_ci_low_m", "peak_ci_high_m", "peak_median_m"])


def _peak(values: pd.Series) -> float:
    x = values.to_numpy(np.float64)
    x = x[np.isfinite(x)]
    return float(x.max()) if x.size else float("nan")


def runs_reaching(finals: pd.DataFrame, *, threshold_m: float) -> pd.DataFrame:
    """Per coevolution (strategy, n): runs and how many of them reach the threshold (final best-ever >= it)."""
    coev = finals[finals["method"] == "coevolution"]
    rows = [{"strategy": s, "n": int(n), "runs": int(len(sub)), "runs_reaching": int((sub["final_best_fitness"] >= threshold_m).sum())}
            for (s, n), sub in coev.groupby(["strategy", "n"], sort=True)]
    return pd.DataFrame(rows, columns=["strategy", "n", "runs", "runs_reaching"])


def reach_blocks(finals: pd.DataFrame, *, threshold_m: float, strategies: list[str]) -> pd.DataFrame:
    """0/1 outcome (run reaches the threshold) per block (n, seed) and strategy, complete blocks only."""
    coev = finals[(finals["method"] == "coevolution") & finals["strategy"].isin(strategies)]
    wide = (coev.assign(reach=(coev["final_best_fitness"] >= threshold_m).astype(int))
            .pivot_table(index=["n", "seed"], columns="strategy", values="reach", aggfunc="first"))
    wide = wide.reindex(columns=[s for s in strategies if s in wide.columns])
    return wide.dropna().astype(int)


def cochran_q(table: np.ndarray) -> tuple[float, int, float]:
    """Cochran's Q of a blocks x treatments 0/1 table: (Q, degrees of freedom, p from chi-square).

    Q = (k-1) (k sum_j C_j^2 - N^2) / (k N - sum_i R_i^2), with C_j the treatment totals, R_i the block
    totals and N the grand total; blocks where every treatment agrees add nothing. p = 1 when no block
    is discordant (the statistic is 0/0)."""
    x = np.asarray(table, dtype=np.int64)
    b, k = x.shape
    if k < 2 or b < 1:
        return (float("nan"), max(k - 1, 0), float("nan"))
    col, row, total = x.sum(axis=0), x.sum(axis=1), int(x.sum())
    denom = k * total - int((row**2).sum())
    if denom == 0:
        return (0.0, k - 1, 1.0)
    q = (k - 1) * (k * int((col**2).sum()) - total**2) / denom
    return (float(q), k - 1, float(sps.chi2.sf(q, k - 1)))


def mcnemar_exact(a: np.ndarray, b: np.ndarray, *, alternative: str = "greater") -> tuple[int, int, float]:
    """Exact McNemar test of paired 0/1 outcomes: (blocks where only a is 1, blocks where only b is 1, p).

    Under no difference the discordant blocks split as Binomial(n10 + n01, 1/2); ``greater`` tests that
    a succeeds more often than b. p = 1 without a discordant block."""
    a, b = np.asarray(a, dtype=np.int64), np.asarray(b, dtype=np.int64)
    n10, n01 = int(((a == 1) & (b == 0)).sum()), int(((a == 0) & (b == 1)).sum())
    if n10 + n01 == 0:
        return (n10, n01, 1.0)
    return (n10, n01, float(sps.binomtest(n10, n10 + n01, 0.5, alternative=alternative).pvalue))


def reach_tests(finals: pd.DataFrame, *, threshold_m: float, strategies: list[str], p_adjust: str,
                reference: str = REFERENCE) -> pd.DataFrame:
    """Tests between strategies of how often their runs reach the threshold, with (n, seed) as the block:
    Cochran's Q over every strategy, then the exact one-sided McNemar test of ``reference`` against each
    other strategy (``p_adjust`` across those comparisons)."""
    from statsmodels.stats.multitest import multipletests

    cols = ["test", "strategy_a", "strategy_b", "blocks", "statistic", "dof", "only_a", "only_b", "p_raw", "p_adjusted", "p_adjust"]
    wide = reach_blocks(finals, threshold_m=threshold_m, strategies=strategies)
    if wide.shape[1] < 2 or reference not in wide.columns or len(wide) == 0:
        return pd.DataFrame(columns=cols)
    q, dof, p = cochran_q(wide.to_numpy())
    rows = [{"test": "cochran_q", "strategy_a": "all", "strategy_b": "all", "blocks": len(wide), "statistic": q, "dof": dof,
             "only_a": np.nan, "only_b": np.nan, "p_raw": p, "p_adjusted": p, "p_adjust": "none"}]
    pairs = []
    for other in [c for c in wide.columns if c != reference]:
        n10, n01, pm = mcnemar_exact(wide[reference].to_numpy(), wide[other].to_numpy())
        pairs.append({"test": "mcnemar_exact_greater", "strategy_a": reference, "strategy_b": other, "blocks": len(wide),
                      "statistic": float(n10), "dof": np.nan, "only_a": n10, "only_b": n01, "p_raw": pm})
    raw = np.array([r["p_raw"] for r in pairs])
    adj = raw if p_adjust == "none" else multipletests(raw, method=p_adjust)[1]
    rows += [{**r, "p_adjusted": float(pa), "p_adjust": p_adjust} for r, pa in zip(pairs, adj)]
    rows += seed_reach_rows(wide, reference=reference, p_adjust=p_adjust)
    return pd.DataFrame(rows, columns=cols)


SEED_TESTS: tuple[str, str] = ("friedman_seeds", "sign_flip_exact_greater_seeds")
"""The test names of ``threshold_tests.tsv``'s rows with the seed as the unit (omnibus, pairs)."""


def seed_reach_rows(wide: pd.DataFrame, *, reference: str, p_adjust: str) -> list[dict]:
    """The same comparison with the seed as the unit (softcoevo.stats.seeds): each seed's share of its runs
    (its n values) that reach the threshold, per strategy; Friedman over the seeds, then the exact one-sided
    sign-flip test of ``reference`` against each other strategy (``p_adjust`` across them). ``only_a`` /
    ``only_b`` count the seeds where the reference's share is higher / lower; ``statistic`` is the mean
    difference of the shares."""
    from softcoevo.stats.seeds import friedman_seeds, seed_matrix, seed_pairs

    long = wide.reset_index().melt(id_vars=["n", "seed"], var_name="strategy", value_name="value")
    matrix = seed_matrix(long, group_col="strategy")
    matrix = matrix.reindex(columns=[c for c in wide.columns if c in matrix.columns])
    if len(matrix) < 2:
        return []
    stat, p = friedman_seeds(matrix)
    rows = [{"test": SEED_TESTS[0], "strategy_a": "all", "strategy_b": "all", "blocks": len(matrix), "statistic": stat,
             "dof": matrix.shape[1] - 1, "only_a": np.nan, "only_b": np.nan, "p_raw": p, "p_adjusted": p, "p_adjust": "none"}]
    pairs = seed_pairs(matrix, [(reference, c) for c in matrix.columns if c != reference], alternative="greater", p_adjust=p_adjust)
    rows += [{"test": SEED_TESTS[1], "strategy_a": r.a, "strategy_b": r.b, "blocks": r.seeds, "statistic": r.mean_difference,
              "dof": np.nan, "only_a": r.seeds_a_higher, "only_b": r.seeds_b_higher, "p_raw": r.p_raw,
              "p_adjusted": r.p_adjusted, "p_adjust": p_adjust} for r in pairs.itertuples()]
    return rows
