"""Readings of the threshold claim (softcoevo.stats.threshold and its claims) on data with known answers."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import synthetic_results as syn
from scipy.stats import binom
from statsmodels.stats.contingency_tables import cochrans_q as statsmodels_cochrans_q

from softcoevo.stats.analysis import analyse
from softcoevo.stats.claims import NOT_SUPPORTED, NOT_TESTABLE, SUPPORTED, all_claims, render_summary
from softcoevo.stats.threshold import cochran_q, mcnemar_exact

STRATEGIES = ("NF", "NW", "NFW", "NR")


def test_cochran_q_matches_statsmodels_and_a_hand_value() -> None:
    rng = np.random.default_rng(3)
    table = (rng.random((30, 4)) < [0.8, 0.3, 0.4, 0.5]).astype(int)
    q, dof, p = cochran_q(table)
    ref = statsmodels_cochrans_q(table)
    assert dof == 3 and q == pytest.approx(ref.statistic) and p == pytest.approx(ref.pvalue)
    # by hand: 2 treatments, 3 blocks (1,0), 1 block (0,1): C = (3, 1), R = (1, 1, 1, 1), N = 4
    # Q = 1 * (2 * (9 + 1) - 16) / (2 * 4 - 4) = 1 (= McNemar's chi-square without correction, (3-1)^2/4)
    q, dof, _ = cochran_q(np.array([[1, 0], [1, 0], [1, 0], [0, 1]]))
    assert (q, dof) == (1.0, 1)
    assert cochran_q(np.ones((5, 3), dtype=int))[2] == 1.0  # every block concordant: no evidence


def test_exact_mcnemar_is_the_binomial_tail_of_the_discordant_blocks() -> None:
    a = np.array([1] * 7 + [0] * 1 + [1, 0] * 3)
    b = np.array([0] * 7 + [1] * 1 + [1, 0] * 3)
    n10, n01, p = mcnemar_exact(a, b)
    assert (n10, n01) == (7, 1)
    assert p == pytest.approx(binom.sf(6, 8, 0.5))  # P(X >= 7), X ~ Bin(8, 1/2) = 9/256
    assert mcnemar_exact(a, a)[2] == 1.0


def _study(root: Path, finals: dict[str, list[float]], *, generations: int = 4) -> dict:
    """One n (2), ten seeds; finals[strategy][seed] is each run's final best-ever value."""
    seeds = list(range(len(next(iter(finals.values())))))
    for s, values in finals.items():
        for seed, final in enumerate(values):
            d = root / "coevolution" / s / "n2" / f"seed{seed}"
            syn.write_generations(d / "generations.tsv", syn.curve(final, generations))
            syn.write_best(d / "best.json", method="coevolution", fitness=final, strategy=s, n=2, seed=seed)
    cfg = syn.make_study(root / "unused", seeds=(0,), generations=1, strategies=("NF",), n_values=(2,), afpo_seeds=())
    cfg["results_dir"] = str(root)
    cfg["coevolution"].update(strategies=list(finals), n_values=[2], seeds=seeds, generations=generations)
    return cfg


def test_readings_built_to_disagree(tmp_path: Path) -> None:
    """NF: every run just over 5 mm. NR: two runs far over it, eight far under, so that its mean curve
    crosses 5 mm (0.0054 m) while its median (0.003 m) and its runs (2 of 10) do not. NW, NFW: below."""
    finals = {"NF": [0.0051] * 10, "NW": [0.002] * 10, "NFW": [0.002] * 10, "NR": [0.015, 0.015] + [0.003] * 8}
    a = analyse(tmp_path, config=syn.study(_study(tmp_path, finals)))
    c = {x.key: x for x in all_claims(a)}
    assert c["threshold"].verdict == NOT_SUPPORTED and "also reached by NR" in c["threshold"].note
    assert c["threshold_median"].verdict == SUPPORTED
    # NR's interval (mean 0.0054, sd 0.0051 over 10 seeds: half-width 0.0036) spans the threshold
    assert c["threshold_interval"].verdict == NOT_TESTABLE and "NR" in c["threshold_interval"].note
    # per run: NF 10 of 10, NR 2 of 10 (8 blocks discordant for NF): p = 2^-8, Holm over 3 comparisons
    runs = c["threshold_runs"]
    assert runs.verdict == SUPPORTED
    assert "NR: 2 of 10 runs" in runs.numbers and "NF vs NR: 8:0 discordant" in runs.p_values
    # Holm over NW, NFW (10:0, p = 2^-10 each) and NR (2^-8): 3 * 2^-10, 2 * 2^-10 made monotone, then 2^-8 itself
    assert runs.p == pytest.approx(2.0**-8)
    tt = a.threshold_tests
    mcnemar = tt[tt["test"] == "mcnemar_exact_greater"]
    assert sorted(mcnemar["p_adjusted"]) == pytest.approx([3 * 2.0**-10, 3 * 2.0**-10, 2.0**-8])
    # one n per seed: a seed's share is its one run's outcome, so the seed-level sign-flip test is McNemar's
    seeds = tt[tt["test"] == "sign_flip_exact_greater_seeds"]
    assert sorted(seeds["p_adjusted"]) == pytest.approx(sorted(mcnemar["p_adjusted"]))
    text = render_summary(a, all_claims(a))
    assert "The readings of the threshold claim disagree" in text
    tests = mcnemar.set_index("strategy_b")
    assert tests.loc["NR", "only_a"] == 8 and tests.loc["NR", "only_b"] == 0


def test_readings_agree_without_a_disagreement_sentence(tmp_path: Path) -> None:
    finals = {"NF": [0.006] * 10, "NW": [0.002] * 10, "NFW": [0.002] * 10, "NR": [0.002] * 10}
    a = analyse(tmp_path, config=syn.study(_study(tmp_path, finals)))
    c = {x.key: x for x in all_claims(a)}
    assert [c[k].verdict for k in ("threshold", "threshold_interval", "threshold_median", "threshold_runs")] == [SUPPORTED] * 4
    assert "disagree" not in render_summary(a, all_claims(a))


def test_per_run_reading_not_supported_when_another_strategy_reaches_as_often(tmp_path: Path) -> None:
    finals = {"NF": [0.006] * 10, "NW": [0.002] * 10, "NFW": [0.002] * 10, "NR": [0.006] * 9 + [0.002]}
    c = {x.key: x for x in all_claims(analyse(tmp_path, config=syn.study(_study(tmp_path, finals))))}
    assert c["threshold_runs"].verdict == NOT_SUPPORTED and "not more often than NR" in c["threshold_runs"].note
    assert c["threshold_median"].verdict == NOT_SUPPORTED
