"""Tests with the seed as the block (softcoevo.stats.blocked) on designs with known answers."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import synthetic_results as syn
from scipy import stats as sps

from softcoevo.stats.analysis import analyse
from softcoevo.stats.blocked import friedman, ideal_blocked_reproducible, posthoc
from softcoevo.stats.claims import NOT_TESTABLE, SUPPORTED, all_claims
from softcoevo.stats.tests import kruskal, parse_ranking


def test_friedman_by_hand() -> None:
    # 4 blocks that each rank the groups (a, b, c) as 3, 2, 1: rank sums 12, 8, 4
    # chi2 = 12 / (b k (k+1)) * sum R^2 - 3 b (k+1) = 12 / 48 * 224 - 48 = 8
    m = pd.DataFrame({"a": [3.0, 30, 7, 9], "b": [2.0, 20, 6, 8], "c": [1.0, 10, 5, 7]})
    chi2, p, blocks = friedman(m)
    assert (chi2, blocks) == (pytest.approx(8.0), 4)
    assert p == pytest.approx(np.exp(-8.0 / 2))  # chi-square with 2 degrees of freedom: sf(x) = exp(-x/2)
    assert friedman(pd.DataFrame({"a": [1.0, 2], "b": [1.0, 2]}))[1] == 1.0  # every block tied


def test_two_groups_use_the_paired_wilcoxon_test() -> None:
    rng = np.random.default_rng(1)
    x = rng.normal(size=12)
    m = pd.DataFrame({"a": x + 0.5, "b": x + rng.normal(scale=0.3, size=12)})
    p = posthoc(m, p_adjust="holm").loc["a", "b"]
    assert p == pytest.approx(sps.wilcoxon(m["a"], m["b"]).pvalue)


def test_how_many_ideal_blocks_a_claimed_order_needs() -> None:
    # two groups: the exact paired Wilcoxon test of b blocks all in one direction gives p = 2 / 2^b, under 0.05 from b = 6
    two = parse_ranking("2 > 1")
    assert [ideal_blocked_reproducible(two, b, p_adjust="holm", alpha=0.05) for b in (5, 6)] == [False, True]
    # the paper's five groups: blocks that all agree on the order are strong evidence from three blocks on
    tiers = parse_ranking("2 > 3 = 5 > 1 > 10")
    assert [ideal_blocked_reproducible(tiers, b, p_adjust="holm", alpha=0.05) for b in (1, 2, 3, 10)] == [False, False, True, True]


EFFECT = {2: 4e-5, 3: 2e-5, 5: 2e-5, 1: 0.0, 10: -2e-5}
"""A small shift per n in the paper's order (n=3 and n=5 tied), the same in every seed."""


def _blocked_study(root: Path, *, seeds: int = 10, generations: int = 3) -> dict:
    """NF only: each seed adds 1 mm to all its runs (the block), the n values differ by tens of micrometres."""
    for n, shift in EFFECT.items():
        for seed in range(seeds):
            tie = (1e-6 if seed % 2 else -1e-6) * (1 if n == 3 else -1 if n == 5 else 0)  # 3 and 5 alternate
            final = 0.005 + 1e-3 * seed + shift + tie
            d = root / "coevolution" / "NF" / f"n{n}" / f"seed{seed}"
            syn.write_generations(d / "generations.tsv", syn.curve(final, generations))
            syn.write_best(d / "best.json", method="coevolution", fitness=final, strategy="NF", n=n, seed=seed)
    cfg = syn.make_study(root / "unused", seeds=(0,), generations=1, strategies=("NF",), n_values=(2,), afpo_seeds=())
    cfg["results_dir"] = str(root)
    cfg["coevolution"].update(n_values=list(EFFECT), seeds=list(range(seeds)), generations=generations)
    return cfg


def test_only_the_blocked_test_detects_an_effect_hidden_by_the_seed_blocks(tmp_path: Path) -> None:
    a = analyse(tmp_path, config=syn.study(_blocked_study(tmp_path)))
    groups = a.groups["NF"]
    assert kruskal(groups)[1] > 0.5  # the 1 mm spread between seeds swamps a 60 micrometre effect
    c = {x.key: x for x in all_claims(a)}
    assert c["ranking"].verdict == NOT_TESTABLE  # Dunn on 10 runs per n: no pair significant
    assert c["ranking_blocked"].verdict == SUPPORTED, c["ranking_blocked"]
    om = a.final_tests.blocked.omnibus.set_index("scope")
    assert om.loc["NF", "p"] < 1e-6 and om.loc["NF", "blocks"] == 10
    assert a.final_tests.blocked.ranking_strings["NF"].startswith("n=2 (a) > ")
