"""Tests of softcoevo.stats.claims (verdicts) on synthetic studies with known answers."""

from __future__ import annotations

import synthetic_results as syn
from softcoevo.stats.analysis import analyse
from softcoevo.stats.claims import NOT_SUPPORTED, NOT_TESTABLE, SUPPORTED, all_claims, render_summary


def _claims(a):
    return {c.key: c for c in all_claims(a)}


def test_small_study_verdicts(tmp_path):
    cfg = syn.make_study(tmp_path, seeds=(0, 1, 2), generations=4, spread=2e-4)
    syn.write_robustness(tmp_path, k=150)
    c = _claims(analyse(tmp_path, config=syn.study(cfg)))
    assert c["threshold"].verdict == SUPPORTED
    assert "NF: peak 0.01 m (0.2 vl) reaches" in c["threshold"].numbers
    # 3 runs per n: even ideal data could not reach Holm-adjusted significance
    assert c["ranking"].verdict == NOT_TESTABLE
    assert "even perfectly separated groups" in c["ranking"].note
    assert c["robustness_afpo"].verdict == SUPPORTED
    assert "Wilcoxon p=" in c["robustness_afpo"].p_values
    assert "robustness_published" not in c


def test_ranking_supported_with_many_runs(tmp_path):
    cfg = syn.make_study(tmp_path, seeds=tuple(range(40)), generations=2, strategies=("NF",), afpo_seeds=(), spread=1e-5)
    c = _claims(analyse(tmp_path, config=syn.study(cfg)))
    assert c["ranking"].verdict == SUPPORTED, c["ranking"]
    assert "n=2 (a) > n=" in c["ranking"].numbers
    assert "medians ordered as claimed in 9 of 9" in c["ranking"].numbers
    # only NF was run: the threshold claim about four strategies cannot be checked
    assert c["threshold"].verdict == NOT_TESTABLE and "NW, NFW, NR" in c["threshold"].note
    assert c["robustness_afpo"].verdict == NOT_TESTABLE


def test_ranking_contradicted(tmp_path, monkeypatch):
    monkeypatch.setattr(syn, "NF_FINALS", {2: 0.004, 3: 0.008, 5: 0.008, 1: 0.006, 10: 0.010})
    cfg = syn.make_study(tmp_path, seeds=tuple(range(40)), generations=2, strategies=("NF",), afpo_seeds=(), spread=1e-5)
    c = _claims(analyse(tmp_path, config=syn.study(cfg)))
    assert c["ranking"].verdict == NOT_SUPPORTED
    assert "medians ordered as claimed in 2 of 9" in c["ranking"].numbers  # only 3>1 and 5>1 hold
    assert "2<10" in c["ranking"].note  # n=2 significantly worse than n=10
    assert c["ranking"].numbers.startswith("ours: n=10 (a) >")


def test_threshold_not_supported_when_another_strategy_reaches(tmp_path, monkeypatch):
    monkeypatch.setattr(syn, "OTHER_FINAL", 0.006)
    cfg = syn.make_study(tmp_path, seeds=(0, 1), generations=2, n_values=(1, 2, 3, 5, 10), afpo_seeds=())
    c = _claims(analyse(tmp_path, config=syn.study(cfg)))
    assert c["threshold"].verdict == NOT_SUPPORTED
    assert "also reached by NW, NFW, NR" in c["threshold"].note


def test_robustness_not_supported_when_afpo_better(tmp_path):
    cfg = syn.make_study(tmp_path, seeds=(0, 1), generations=2, strategies=("NF",), n_values=(2, 3))
    syn.write_robustness(tmp_path, k=150, coev_shift=-0.001)
    c = _claims(analyse(tmp_path, config=syn.study(cfg)))
    assert c["robustness_afpo"].verdict == NOT_SUPPORTED and "afpo is the more robust" in c["robustness_afpo"].note
    # ranking claim needs n = 1, 5, 10 too
    assert c["ranking"].verdict == NOT_TESTABLE and "[5, 1, 10]" in c["ranking"].numbers


def test_summary_states_gaps(tmp_path):
    cfg = syn.make_study(tmp_path, seeds=(0, 1, 2), generations=3, strategies=("NF", "NW"), n_values=(1, 2))
    (tmp_path / "coevolution/NF/n1/seed1/generations.tsv").unlink()
    (tmp_path / "coevolution/NW/n2/seed0/generations.tsv").write_text("")
    a = analyse(tmp_path, config=syn.study(cfg))
    md = render_summary(a, all_claims(a))
    assert "## Gaps in the inputs" in md
    assert "NF/n1/seed1/generations.tsv: file is missing" in md
    assert "NW/n2/seed0/generations.tsv: file is empty" in md
    assert "robustness.tsv: file is missing" in md
    # what can be computed still is: NF n=1 has 2 runs, n=2 has 3
    r = a.ranking[a.ranking.strategy == "NF"]
    assert dict(zip(r["n"], r["n_obs"])) == {1: 2, 2: 3}
    assert "| 1 | NF is the only strategy" in md


def test_threshold_partial_strategies(tmp_path, monkeypatch):
    # only NF and NFW run: NF reaching and NFW not cannot settle "NF is the only one" (NW, NR unknown)
    cfg = syn.make_study(tmp_path / "a", seeds=(0, 1), generations=2, strategies=("NF", "NFW"), n_values=(1, 2), afpo_seeds=())
    c = _claims(analyse(tmp_path / "a", config=syn.study(cfg)))
    assert c["threshold"].verdict == NOT_TESTABLE and "no data for NW, NR" in c["threshold"].note
    # ...but NF failing to reach it refutes the claim whatever the missing strategies do
    monkeypatch.setattr(syn, "NF_FINALS", {1: 0.004, 2: 0.0045})
    cfg = syn.make_study(tmp_path / "b", seeds=(0, 1), generations=2, strategies=("NF", "NFW"), n_values=(1, 2), afpo_seeds=())
    c = _claims(analyse(tmp_path / "b", config=syn.study(cfg)))
    assert c["threshold"].verdict == NOT_SUPPORTED and "NF does not reach the threshold" in c["threshold"].note
