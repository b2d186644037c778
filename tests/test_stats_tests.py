"""Tests of softcoevo.stats.tests: Shapiro-Wilk, Kruskal-Wallis, Dunn, compact letters, ranking checks."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import scikit_posthocs as sp
from hypothesis import given, settings, strategies as st
from scipy import stats as sps

from softcoevo.stats.tests import (
    compact_letters,
    dunn,
    expected_relations,
    ideal_ranking_reproducible,
    kruskal,
    parse_ranking,
    rank_groups,
    shapiro,
    shapiro_table,
)


def _separated(k: int = 12, seed: int = 0) -> dict[int, np.ndarray]:
    """Five groups in the paper's order 2 > 3 = 5 > 1 > 10, far apart, k values each."""
    rng = np.random.default_rng(seed)
    centres = {2: 100.0, 3: 50.0, 5: 50.0, 1: 0.0, 10: -50.0}
    return {n: c + rng.normal(0, 1, k) for n, c in centres.items()}


def test_pvalues_equal_direct_library_calls():
    g = _separated(k=6, seed=1)
    vals = np.concatenate(list(g.values()))
    labels = np.repeat(list(g), 6)
    frame = pd.DataFrame({"v": vals, "g": labels})
    direct = sp.posthoc_dunn(frame, val_col="v", group_col="g", p_adjust="holm")
    ours = dunn(g, p_adjust="holm")
    for a in g:
        for b in g:
            assert ours.loc[a, b] == pytest.approx(direct.loc[a, b], rel=1e-12, abs=0)
    raw = dunn(g, p_adjust="none")
    direct_raw = sp.posthoc_dunn(frame, val_col="v", group_col="g")
    assert raw.loc[2, 10] == pytest.approx(direct_raw.loc[2, 10], rel=1e-12)
    h, p, dof = kruskal(g)
    res = sps.kruskal(*g.values())
    assert (h, p, dof) == (pytest.approx(res.statistic), pytest.approx(res.pvalue), 4)
    w, pw = shapiro(g[2])
    res = sps.shapiro(g[2])
    assert (w, pw) == (pytest.approx(res.statistic), pytest.approx(res.pvalue))


def test_dunn_hand_computed_two_groups():
    # groups {1,2,3} and {4,5,6}: ranks 1..6, mean ranks 2 and 5, no ties.
    # z = 3 / sqrt(6*7/12 * (1/3 + 1/3)) = 3 / sqrt(7/3); p = 2*(1 - Phi(z))
    z = 3 / np.sqrt(7 / 3)
    expected = 2 * sps.norm.sf(z)
    p = dunn({"a": [1, 2, 3], "b": [4, 5, 6]}, p_adjust="none")
    assert p.loc["a", "b"] == pytest.approx(expected, rel=1e-12)


def test_separated_groups_give_expected_letters_and_ranking():
    g = _separated(k=40)  # with 40 runs per group even adjacent tiers separate under Holm
    table, pmat, ranking = rank_groups(g, p_adjust="holm", alpha=0.05)
    assert table["group"].tolist()[0] == 2 and table["group"].tolist()[-1] == 10
    letters = dict(zip(table["group"], table["letters"]))
    assert letters[2] == "a"
    assert letters[3] == letters[5] == "b"
    assert letters[1] == "c"
    assert letters[10] == "d"
    assert ranking.startswith("n=2 (a) > ") and ranking.endswith("> n=1 (c) > n=10 (d)")
    assert "= n=" in ranking  # 3 and 5 tied


def test_identical_groups_one_letter():
    g = {n: np.array([1.0, 2.0, 3.0, 4.0]) for n in (1, 2, 3)}
    table, pmat, ranking = rank_groups(g)
    assert set(table["letters"]) == {"a"}
    assert np.all(pmat.to_numpy() == 1.0)
    assert ranking == "n=1 (a) = n=2 (a) = n=3 (a)"
    # all values tied everywhere
    t2, _, _ = rank_groups({n: np.zeros(3) for n in (1, 2)})
    assert set(t2["letters"]) == {"a"}


def test_compact_letters_hand_example():
    # a differs from c only: a-b and b-c not significant -> a: "a", b: "ab", c: "b"
    order = ["a", "b", "c"]
    p = pd.DataFrame(1.0, index=order, columns=order)
    p.loc["a", "c"] = p.loc["c", "a"] = 0.01
    assert compact_letters(order, p, alpha=0.05) == {"a": "a", "b": "ab", "c": "b"}
    # a chain: only a-c, a-d, b-d differ -> letter sets {a,b}, {b,c}, {c,d}
    o4 = list("abcd")
    p4 = pd.DataFrame(1.0, index=o4, columns=o4)
    for x, y in [("a", "c"), ("a", "d"), ("b", "d")]:
        p4.loc[x, y] = p4.loc[y, x] = 0.001
    assert compact_letters(o4, p4, alpha=0.05) == {"a": "a", "b": "ab", "c": "bc", "d": "c"}
    # every pair significant -> three letters
    p2 = pd.DataFrame(0.001, index=order, columns=order)
    assert compact_letters(order, p2, alpha=0.05) == {"a": "a", "b": "b", "c": "c"}


def test_p_adjust_validated():
    with pytest.raises(ValueError, match="p_adjust must be one of"):
        dunn({1: [1, 2], 2: [3, 4]}, p_adjust="tukey")
    p_bonf = dunn({1: [1, 2, 3], 2: [4, 5, 6], 3: [7, 8, 9]}, p_adjust="bonferroni")
    p_raw = dunn({1: [1, 2, 3], 2: [4, 5, 6], 3: [7, 8, 9]}, p_adjust="none")
    assert p_bonf.loc[1, 3] == pytest.approx(min(1.0, 3 * p_raw.loc[1, 3]))


def test_shapiro_small_and_table():
    assert np.isnan(shapiro([1.0, 2.0])[0])
    assert np.isnan(shapiro([1.0, 1.0, 1.0])[1])
    rng = np.random.default_rng(3)
    df = pd.DataFrame({"g": ["u"] * 200 + ["e"] * 200, "v": np.r_[rng.normal(size=200), rng.exponential(size=200)]})
    t = shapiro_table(df, group_cols=["g"], value_col="v")
    rej = dict(zip(t["g"], t["normality_rejected"]))
    assert rej["e"] is True  # exponential: clearly non-normal at n = 200
    assert t.loc[t["g"] == "u", "p"].iloc[0] == pytest.approx(sps.shapiro(df[df.g == "u"]["v"]).pvalue)


def test_parse_ranking_and_relations():
    tiers = parse_ranking("2 > 3 = 5 > 1 > 10")
    assert tiers == [[2], [3, 5], [1], [10]]
    rel = expected_relations(tiers)
    assert rel[(3, 5)] == "=" and rel[(2, 10)] == ">" and rel[(5, 1)] == ">"
    assert len(rel) == 10
    with pytest.raises(ValueError, match="empty tier"):
        parse_ranking("2 > > 3")


def test_ideal_ranking_power_check():
    tiers = parse_ranking("2 > 3 = 5 > 1 > 10")
    # 2 runs per group: even perfect separation cannot reach significance under Holm
    assert not ideal_ranking_reproducible(tiers, {n: 2 for n in (1, 2, 3, 5, 10)}, p_adjust="holm", alpha=0.05)
    # 10 runs (the paper's scale): adjacent tiers differ by 10 mean ranks among 50, z ~ 1.5, still not
    assert not ideal_ranking_reproducible(tiers, {n: 10 for n in (1, 2, 3, 5, 10)}, p_adjust="holm", alpha=0.05)
    assert ideal_ranking_reproducible(tiers, {n: 40 for n in (1, 2, 3, 5, 10)}, p_adjust="holm", alpha=0.05)
    # two groups of 5 perfectly separated: raw Dunn p = 2*(1-Phi(5/sqrt(55/6*0.4))) < 0.05
    assert ideal_ranking_reproducible([[1], [2]], {1: 5, 2: 5}, p_adjust="none", alpha=0.05)


@settings(max_examples=200, deadline=None)
@given(st.integers(min_value=2, max_value=7).flatmap(lambda k: st.tuples(st.just(k), st.lists(st.booleans(), min_size=k * (k - 1) // 2, max_size=k * (k - 1) // 2))))
def test_compact_letters_property(case):
    """For any pattern of significant pairs: a pair shares a letter exactly when it does not differ."""
    k, flags = case
    order = list(range(k))
    p = pd.DataFrame(1.0, index=order, columns=order)
    pairs = [(i, j) for i in range(k) for j in range(i + 1, k)]
    for (i, j), sig in zip(pairs, flags):
        if sig:
            p.loc[i, j] = p.loc[j, i] = 0.001
    letters = compact_letters(order, p, alpha=0.05)
    assert all(letters[g] for g in order)
    for (i, j), sig in zip(pairs, flags):
        shares = bool(set(letters[i]) & set(letters[j]))
        assert shares == (not sig), (i, j, sig, letters)
