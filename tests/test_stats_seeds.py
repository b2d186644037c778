"""Tests with the seed as the unit (softcoevo.stats.seeds and the claims that read them) on cases with known answers."""

from __future__ import annotations

from math import comb
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import synthetic_results as syn

from softcoevo.stats.analysis import SEED_SCOPE, analyse, seed_unit_tests
from softcoevo.stats.claims import NOT_SUPPORTED, all_claims
from softcoevo.stats.seeds import friedman_seeds, mann_whitney, seed_matrix, seed_pairs, sign_flip_exact


def test_sign_flip_by_hand() -> None:
    x, y = np.ones(10), np.zeros(10)
    # 10 seeds all in one direction: only the observed pattern is as extreme, p = 1 / 2^10 (two-sided 2 / 2^10)
    assert sign_flip_exact(x, y) == pytest.approx(2.0**-10)
    assert sign_flip_exact(x, y, alternative="two-sided") == pytest.approx(2.0**-9)
    assert sign_flip_exact(x, y, alternative="less") == pytest.approx(1.0)
    # two tied seeds have no sign: 2^2 of the 2^10 patterns give the observed mean, p = 2^-8
    x[:2] = 0.0
    assert sign_flip_exact(x, y) == pytest.approx(2.0**-8)
    # differences +3, +1, -1 (8 patterns, means (+-3 +-1 +-1)/3): as large as the observed 1: (3,1,-1), (3,-1,1), (3,1,1)
    assert sign_flip_exact(np.array([3.0, 1, -1]), np.zeros(3)) == pytest.approx(3 / 8)
    assert sign_flip_exact(np.zeros(4), np.zeros(4)) == 1.0
    with pytest.raises(ValueError, match="matched"):
        sign_flip_exact(np.zeros(3), np.zeros(4))


def test_mann_whitney_is_exact_for_ten_against_ten() -> None:
    a, b = np.arange(10.0), np.arange(10.0) + 20
    u, p, method = mann_whitney(a, b, alternative="two-sided")
    assert (u, method) == (0.0, "exact") and p == pytest.approx(2 / comb(20, 10))  # 1.08e-5, not the normal tail 1.8e-4
    # with ties (identical bodies): the exact permutation distribution, still 2 / C(20, 10) for complete separation
    tied = np.repeat(np.arange(5.0), 2)
    u, p, method = mann_whitney(tied, tied + 10, alternative="two-sided")
    assert method.startswith("exact permutation") and p == pytest.approx(2 / comb(20, 10))
    # one tie across the samples: U of x = {1, 2} against y = {2, 3} is 0.5 (only 2 vs 2, a half); the permutation
    # p is the share of the C(4, 2) = 6 splits of {1, 2, 2, 3} whose U is as small, enumerated here by hand
    u, p, _ = mann_whitney(np.array([1.0, 2]), np.array([2.0, 3]), alternative="less")
    assert u == 0.5 and p == pytest.approx(2 / 6)  # {1, 2} and {1, 2'}: the two splits that hold 1 and one of the 2s
    splits = [(s, [v for i, v in enumerate([1.0, 2, 2, 3]) if i not in s]) for s in [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)]]
    us = [sum((xi > yj) + 0.5 * (xi == yj) for xi in [[1.0, 2, 2, 3][i] for i in s] for yj in rest) for s, rest in splits]
    assert sum(v <= 0.5 for v in us) / 6 == pytest.approx(p)


def test_seed_matrix_means_over_a_seeds_runs() -> None:
    df = pd.DataFrame({"seed": [0, 0, 0, 0, 1, 1, 2], "group": ["a", "a", "b", "b", "a", "b", "a"],
                       "value": [1.0, 3.0, 5.0, 7.0, 2.0, 4.0, 9.0]})
    m = seed_matrix(df, group_col="group")
    assert m.index.tolist() == [0, 1]  # seed 2 has no b: dropped
    assert m.loc[0].tolist() == [2.0, 6.0] and m.loc[1].tolist() == [2.0, 4.0]
    with pytest.raises(ValueError, match="missing column"):
        seed_matrix(df, group_col="strategy")


def test_friedman_seeds_and_pairs_by_hand() -> None:
    # 4 seeds ranking (a, b, c) as 3, 2, 1 every time: chi2 = 8 (tests/test_stats_blocked.py), p = exp(-4)
    m = pd.DataFrame({"a": [3.0, 30, 7, 9], "b": [2.0, 20, 6, 8], "c": [1.0, 10, 5, 7]})
    chi2, p = friedman_seeds(m)
    assert chi2 == pytest.approx(8.0) and p == pytest.approx(np.exp(-4.0))
    pairs = seed_pairs(m, [("a", "b"), ("a", "c")], alternative="greater", p_adjust="holm")
    assert pairs["p_raw"].tolist() == pytest.approx([1 / 16, 1 / 16]) and pairs["p_adjusted"].tolist() == pytest.approx([1 / 8, 1 / 8])
    assert pairs["seeds_a_higher"].tolist() == [4, 4]


def test_seed_unit_letters_use_the_exact_pairs() -> None:
    # ten seeds, a above b above c in every seed: every pair 2 / 2^10 two-sided, Holm x3: three letters
    rows = [{"seed": s, "strategy": g, "value": v + s} for s in range(10) for g, v in (("a", 3.0), ("b", 2.0), ("c", 1.0))]
    t = seed_unit_tests(pd.DataFrame(rows), scope="x", alpha=0.05, p_adjust="holm")
    assert t.ranking_strings["x"] == "a (a) > b (b) > c (c)"
    assert t.posthoc["p_adjusted"].tolist() == pytest.approx([3 * 2.0**-9] * 3)


def _study(root: Path, finals: dict[str, dict[tuple[int, int], float]], *, n_values=(1, 2, 3, 5, 10), seeds=10) -> dict:
    """finals[strategy][(n, seed)]: each run's final best-ever value."""
    for s, values in finals.items():
        for (n, seed), final in values.items():
            d = root / "coevolution" / s / f"n{n}" / f"seed{seed}"
            syn.write_generations(d / "generations.tsv", syn.curve(final, 3))
            syn.write_best(d / "best.json", method="coevolution", fitness=final, strategy=s, n=n, seed=seed)
    cfg = syn.make_study(root / "unused", seeds=(0,), generations=1, strategies=("NF",), n_values=(2,), afpo_seeds=())
    cfg["results_dir"] = str(root)
    cfg["coevolution"].update(strategies=list(finals), n_values=list(n_values), seeds=list(range(seeds)), generations=3)
    return cfg


def test_threshold_per_run_verdict_reads_the_seeds(tmp_path: Path) -> None:
    """NF reaches 5 mm in every run. NR reaches it in every run of seeds 3..9 and in none of seeds 0..2: over the
    50 (n, seed) blocks McNemar sees 15 : 0 discordant blocks (p = 2^-15), but those are three seeds, and the
    exact sign-flip test of three seeds cannot go below 2^-3 = 0.125: not supported with the seed as the unit."""
    keys = [(n, s) for n in (1, 2, 3, 5, 10) for s in range(10)]
    finals = {"NF": {k: 0.006 for k in keys}, "NW": {k: 0.002 for k in keys}, "NFW": {k: 0.002 for k in keys},
              "NR": {k: 0.002 if k[1] < 3 else 0.006 for k in keys}}
    a = analyse(tmp_path, config=syn.study(_study(tmp_path, finals)))
    t = a.threshold_tests.set_index(["test", "strategy_b"])
    assert t.loc[("mcnemar_exact_greater", "NR"), "p_raw"] == pytest.approx(2.0**-15)
    assert t.loc[("sign_flip_exact_greater_seeds", "NR"), "p_raw"] == pytest.approx(2.0**-3)
    assert t.loc[("sign_flip_exact_greater_seeds", "NW"), "p_raw"] == pytest.approx(2.0**-10)
    c = {x.key: x for x in all_claims(a)}["threshold_runs"]
    assert c.verdict == NOT_SUPPORTED and c.note.startswith("not more often than NR (the seed as the unit; over the (n, seed) "
                                                            "blocks: not more often than none)")
    assert c.p == pytest.approx(2.0**-3)


def test_strategies_with_the_seed_as_the_unit(tmp_path: Path) -> None:
    """NF above NR by 0.1 mm in every run of every seed: each seed's mean differs in the same direction, the exact
    two-sided sign-flip p of 10 seeds is 2^-9 (the 50-block Friedman/Wilcoxon p is far smaller)."""
    keys = [(n, s) for n in (1, 2) for s in range(10)]
    finals = {"NF": {k: 0.005 + 1e-4 * k[1] + 1e-4 for k in keys}, "NR": {k: 0.005 + 1e-4 * k[1] + 1e-6 * k[0] for k in keys}}
    a = analyse(tmp_path, config=syn.study(_study(tmp_path, finals, n_values=(1, 2))))
    sd = a.strategy_tests.seeds
    assert sd.omnibus.iloc[0]["blocks"] == 10 and sd.omnibus.iloc[0]["p"] == pytest.approx(2.0**-9)
    assert sd.posthoc.iloc[0]["p_adjusted"] == pytest.approx(2.0**-9)
    assert sd.ranking_strings[SEED_SCOPE] == "NF (a) > NR (b)"
    assert a.strategy_tests.blocked.omnibus.iloc[0]["blocks"] == 20  # the (n, seed) blocks beside it


def test_one_value_samples_get_exact_p_values_not_an_exception() -> None:
    """scipy's permutation_test wants two values per sample; a study with one AFPO run (or one seed) still gets
    the exact p. x = {1, 1, 2} against the lone y = {0}: U of x = 3; the lone value is each of the 4 pooled
    values in turn, U = 3 only when it is the 0, so p (greater) = 1/4; two-sided 1/2."""
    u, p, method = mann_whitney(np.array([1.0, 1.0, 2.0]), np.array([0.0]), alternative="greater")
    assert (u, method) == (3.0, "exact permutation (ties)") and p == pytest.approx(1 / 4)
    assert mann_whitney(np.array([1.0, 1.0, 2.0]), np.array([0.0]), alternative="two-sided")[1] == pytest.approx(1 / 2)
    # the lone value in x, tied with one of y = {1, 1, 2}: U of x = 0.5 + 0.5 = 1; null over x in {1, 1, 1, 2}:
    # x = 1 gives 1 (three ways), x = 2 gives 3, so p (less) = 3/4 and p (greater) = 1
    u, p, _ = mann_whitney(np.array([1.0]), np.array([1.0, 1.0, 2.0]), alternative="less")
    assert u == 1.0 and p == pytest.approx(3 / 4)
    assert mann_whitney(np.array([1.0]), np.array([1.0, 1.0, 2.0]), alternative="greater")[1] == pytest.approx(1.0)
    # one seed: two sign patterns, +d and -d
    assert sign_flip_exact(np.array([2.0]), np.array([1.0])) == pytest.approx(1 / 2)
    assert sign_flip_exact(np.array([2.0]), np.array([1.0]), alternative="less") == pytest.approx(1.0)
    assert sign_flip_exact(np.array([2.0]), np.array([1.0]), alternative="two-sided") == pytest.approx(1.0)


def test_stats_of_a_study_too_small_to_test_reports_not_testable(tmp_path: Path) -> None:
    """The default study's sizes (regression: `softcoevo stats` raised scipy's "each sample in `data` must contain
    two or more observations"): one strategy, n = 1 and 2, three seeds, one AFPO run, and identical bodies in the
    methods' robustness (tied values). Every table is written; the methods' claim, whose best case (every NF
    seed above the lone AFPO body) has p = 1 / C(4, 3) = 0.25, is not testable, never an error."""
    from softcoevo.method_robustness import write_bodies
    from softcoevo.stats.claims import NOT_TESTABLE
    from softcoevo.stats.report import run_stats

    cfg = syn.make_study(tmp_path, seeds=(0, 1, 2), generations=2, strategies=("NF",), n_values=(1, 2), afpo_seeds=(0,))
    syn.write_robustness(tmp_path, k=4)
    rows = [{"method": "coevolution", "strategy": "NF", "n": n, "seed": s, "mean_yz": 5e-4 + 1e-5 * s} for n in (1, 2) for s in range(3)]
    rows.append({"method": "afpo", "strategy": "AFPO", "n": 0, "seed": 0, "mean_yz": 4e-4})
    bodies = pd.DataFrame([{**r, "fitness": 0.005, "n_empty": 0, "n_passive": 632, "n_active": 648, "n_sets": 4, "n_diverged": 0,
                            "median_yz": r["mean_yz"], "sd_yz": 1e-5, "mean_z": -r["mean_yz"] / 2, "median_z": -r["mean_yz"] / 2,
                            "sd_z": 1e-5} for r in rows])
    write_bodies(tmp_path / "methods_robustness", bodies)
    config = syn.study(cfg)
    run_stats(config, results=tmp_path, out=tmp_path / "stats")
    claims = pd.read_csv(tmp_path / "stats" / "claims.tsv", sep="\t").set_index("key")
    assert claims.loc["robustness_methods", "verdict"] == NOT_TESTABLE
    assert "1 / C(4, 3) = 0.25" in claims.loc["robustness_methods", "note"]
    methods = pd.read_csv(tmp_path / "stats" / "methods_robustness.tsv", sep="\t").set_index(["unit", "metric"])
    assert methods.loc[("run", "displacement_yz"), "p_greater"] == pytest.approx(1 / 7)  # 6 tied-in-pairs bodies above 1
    assert methods.loc[("seed", "displacement_yz"), "p_greater"] == pytest.approx(1 / 4)
