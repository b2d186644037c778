"""Tests of the readings of "all the data collected" (stats.samples): the values each reading tests, its
Shapiro-Wilk and Dunn p-values recomputed independently, the power check per reading, and the default
output left exactly as it was."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import scikit_posthocs as sp
from scipy import stats as sps

import synthetic_results as syn
from softcoevo.stats.report import run_stats
from softcoevo.stats.analysis import analyse
from softcoevo.stats.claims import NOT_TESTABLE, SUPPORTED, all_claims, claims_by_reading, render_summary
from softcoevo.stats.tests import ideal_ranking_reproducible, parse_ranking

GENERATIONS = 5
SEEDS = (0, 1, 2, 3)
N_VALUES = (1, 2, 3)


def _study(tmp_path, samples=None):
    cfg = syn.make_study(tmp_path, seeds=SEEDS, generations=GENERATIONS, strategies=("NF",), n_values=N_VALUES,
                         afpo_seeds=(), spread=3e-4)
    if samples is not None:
        cfg["stats"]["samples"] = samples
    return cfg


def _curve(n: int, seed: int) -> np.ndarray:
    """The best-ever curve that make_study wrote for NF n, seed (its formula, independently of the reader)."""
    final = syn.NF_FINALS[n] + 3e-4 * (seed - (len(SEEDS) - 1) / 2)
    return syn.curve(final, GENERATIONS)


def _expected(reading: str) -> dict[int, np.ndarray]:
    out = {}
    for n in N_VALUES:
        curves = [_curve(n, s) for s in SEEDS]
        if reading == "final":
            out[n] = np.array([c[-1] for c in curves])
        elif reading == "pooled":
            out[n] = np.concatenate(curves)
        else:
            out[n] = np.array([c.mean() for c in curves])
    return out


@pytest.mark.parametrize("reading", ["final", "pooled", "auc"])
def test_each_reading_tests_the_values_it_names(tmp_path, reading):
    a = analyse(tmp_path, config=syn.study(_study(tmp_path, samples=["final", "pooled", "auc"])))
    t = a.readings[reading]
    expected = _expected(reading)
    for n in N_VALUES:
        got = np.sort(t.groups["NF"][n])
        assert got.shape == expected[n].shape
        np.testing.assert_allclose(got, np.sort(expected[n]), rtol=0, atol=1e-15)
    # Shapiro-Wilk per group and Dunn (Holm) recomputed from the expected values
    sh = t.shapiro.set_index("n")
    for n in N_VALUES:
        assert sh.loc[n, "p"] == pytest.approx(sps.shapiro(expected[n]).pvalue, rel=1e-9)
    frame = pd.DataFrame({"v": np.concatenate([expected[n] for n in N_VALUES]),
                          "g": np.concatenate([[n] * len(expected[n]) for n in N_VALUES])})
    ref = sp.posthoc_dunn(frame, val_col="v", group_col="g", p_adjust="holm")
    for row in t.dunn.itertuples():
        assert row.p_adjusted == pytest.approx(float(ref.loc[row.group_a, row.group_b]), rel=1e-9)
    assert t.kruskal.iloc[0]["p"] == pytest.approx(sps.kruskal(*expected.values()).pvalue, rel=1e-9)


def test_pooled_reading_is_labelled_pseudo_replicated(tmp_path):
    a = analyse(tmp_path, config=syn.study(_study(tmp_path, samples=["final", "pooled"])))
    by = {c.key: c for c in claims_by_reading(a)["pooled"]}
    assert f"pseudo-replicated: [{len(SEEDS) * (GENERATIONS + 1)}] values per group from [{len(SEEDS)}] runs" in by["normality_pooled"].note
    summary = render_summary(a, all_claims(a))
    assert "Verdict: pooled (pseudo-replicated)" in summary and "Verdict: final" in summary


def test_pooled_values_make_the_paper_ranking_reachable_where_final_cannot(tmp_path):
    # the paper's five groups, perfectly separated in its order, 10 runs each
    cfg = syn.make_study(tmp_path, seeds=tuple(range(10)), generations=200, strategies=("NF",), afpo_seeds=(), spread=1e-6)
    cfg["stats"]["samples"] = ["final", "pooled", "auc"]
    a = analyse(tmp_path, config=syn.study(cfg))
    ranking = {r: next(c for c in cs if c.key.startswith("ranking")) for r, cs in claims_by_reading(a).items()}
    # one value per run: even ideal data of 10 runs cannot give the four strict steps
    assert ranking["final"].verdict == NOT_TESTABLE and "even perfectly separated groups of [10] runs" in ranking["final"].note
    assert ranking["auc"].verdict == NOT_TESTABLE
    # 10 runs x 201 generations pooled per group: every claimed step comes out significant
    assert ranking["pooled"].verdict == SUPPORTED
    assert "values per n: [2010]" in ranking["pooled"].numbers
    assert "n=2 (a) > n=3 (b) = n=5 (b) > n=1 (c) > n=10 (d)" in ranking["pooled"].numbers


@pytest.mark.parametrize(("sizes", "reachable"), [(10, False), (10 * 201, True), (40, True)])
def test_power_check_per_reading(sizes, reachable):
    """Ideal, perfectly separated groups: 10 values per group (final, auc) cannot give the paper's ranking
    with Holm-adjusted Dunn; 2010 (pooled, 10 runs x 201 generations) can; so can 40 runs."""
    tiers = parse_ranking("2 > 3 = 5 > 1 > 10")
    assert ideal_ranking_reproducible(tiers, {g: sizes for t in tiers for g in t}, p_adjust="holm", alpha=0.05) is reachable


def test_default_output_is_what_final_alone_gives(tmp_path):
    cfg = _study(tmp_path / "r")
    syn.write_robustness(tmp_path / "r", k=50)
    run_stats(syn.study(cfg), results=tmp_path / "r", out=tmp_path / "default")
    cfg["stats"]["samples"] = ["final"]
    run_stats(syn.study(cfg), results=tmp_path / "r", out=tmp_path / "final")
    names = sorted(p.name for p in (tmp_path / "default").iterdir())
    assert names == sorted(p.name for p in (tmp_path / "final").iterdir())
    assert not [n for n in names if n.endswith(("_pooled.tsv", "_auc.tsv"))]
    for n in names:
        assert (tmp_path / "default" / n).read_bytes() == (tmp_path / "final" / n).read_bytes()
    text = (tmp_path / "default" / "summary.md").read_text()
    assert "| # | Claim of the paper | Our numbers | p-values | p (decisive) | p (Holm, table) | Verdict | Note |" in text


def test_unknown_reading_is_refused_by_the_schema(tmp_path):
    from softcoevo.studyconfig import StudyConfigError, from_mapping

    with pytest.raises(StudyConfigError, match="stats.samples"):
        from_mapping({"stats": {"samples": ["median"]}})


def test_comparison_with_another_study(tmp_path, monkeypatch):
    # this study's NF runs all above the other's (10 vs 10, separated): U = 100 and the exact one-sided
    # p-value is 1 / C(20, 10) (only one of the C(20, 10) equally likely rank splits is as extreme)
    import math

    from softcoevo.stats.claims import all_claims

    other = tmp_path / "other"
    syn.make_study(other, seeds=tuple(range(10)), generations=3, strategies=("NF",), n_values=(1, 2), afpo_seeds=())
    monkeypatch.setattr(syn, "NF_FINALS", {1: 0.02, 2: 0.002})  # n=1 higher here, n=2 lower
    cfg = syn.make_study(tmp_path / "ours", seeds=tuple(range(10)), generations=3, strategies=("NF",), n_values=(1, 2),
                         afpo_seeds=())
    cfg["stats"]["compare_with"] = {"label": "CPPN controllers", "results": str(other)}
    cfg["encoding"] = {"controller": "hyperneat"}
    a = analyse(tmp_path / "ours", config=syn.study(cfg))
    v = a.versus.set_index("n")
    assert v.loc[1, "U"] == 100.0 and v.loc[1, "p_greater"] == pytest.approx(1 / math.comb(20, 10), rel=1e-9)
    assert v.loc[2, "U"] == 0.0
    claim = {c.key: c for c in all_claims(a)}["versus"]
    assert claim.claim.startswith("HyperNEAT controllers reach a higher final best fitness than CPPN controllers")
    assert claim.verdict == "not supported" and "higher for n = [1]; lower for n = [2]" in claim.note
