"""Tests of softcoevo.stats.analysis and the `softcoevo stats` command (files written, gaps reported)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import scikit_posthocs as sp

import synthetic_results as syn
from softcoevo.stats.report import run_stats
from softcoevo.stats.analysis import analyse

REPO = Path(__file__).parents[1]


def test_analysis_tables_match_direct_computation(tmp_path):
    cfg = syn.make_study(tmp_path, seeds=(0, 1, 2, 3), generations=3, strategies=("NF", "NW"), n_values=(1, 2, 5), spread=3e-4)
    cfg["stats"]["p_adjust"] = "bonferroni"
    a = analyse(tmp_path, config=syn.study(cfg))
    # finals: NF n=2 seeds at 0.01 + 3e-4*(seed-1.5)
    nf2 = a.groups["NF"][2]
    assert np.allclose(np.sort(nf2), 0.01 + 3e-4 * (np.arange(4) - 1.5))
    # Dunn p-values equal a direct scikit-posthocs call with the configured adjustment
    f = a.collected.finals
    nf = f[(f.method == "coevolution") & (f.strategy == "NF")]
    direct = sp.posthoc_dunn(nf, val_col="final_best_fitness", group_col="n", p_adjust="bonferroni")
    d = a.dunn[a.dunn.strategy == "NF"]
    for row in d.itertuples():
        assert row.p_adjusted == pytest.approx(direct.loc[row.group_a, row.group_b], rel=1e-12)
    assert set(d["p_adjust"]) == {"bonferroni"}
    # threshold rule: NF kept, NW excluded (but still ranked, flagged)
    kw = a.kruskal.set_index("strategy")
    assert kw.loc["NF", "passes_threshold"] and not kw.loc["NW", "passes_threshold"]
    assert a.gaps == [f"{tmp_path}/robustness/robustness.tsv: file is missing",
                      f"{tmp_path}/methods_robustness/bodies.tsv: file is missing (softcoevo methods-robustness); "
                      "no comparison of the methods' runs"]


def test_run_stats_writes_tables_and_summary(tmp_path):
    cfg = syn.make_study(tmp_path, seeds=(0, 1, 2), generations=3, strategies=("NF",), n_values=(1, 2))
    syn.write_robustness(tmp_path, k=60)
    out = tmp_path / "stats"
    summary = run_stats(syn.study(cfg), results=tmp_path, out=out)
    names = {p.name for p in out.iterdir()}
    assert names == {"final_fitness.tsv", "threshold.tsv", "threshold_tests.tsv", "shapiro_final.tsv", "kruskal.tsv", "dunn.tsv", "ranking.tsv",
                     "friedman.tsv", "friedman_posthoc.tsv", "ranking_blocked.tsv", "strategies.tsv", "strategies_posthoc.tsv",
                     "robustness_summary.tsv", "robustness_tests.tsv", "claims.tsv", "methods_robustness.tsv", "summary.md"}
    final = pd.read_csv(out / "final_fitness.tsv", sep="\t")
    assert len(final) == 6 + 2  # 2 n x 3 seeds + 2 AFPO seeds
    claims = pd.read_csv(out / "claims.tsv", sep="\t")
    assert claims["verdict"].isin(["supported", "not supported", "not testable at this scale"]).all()
    assert "| Claim of the paper |" in summary.read_text()


def test_cli_with_missing_inputs_reports_not_traceback(tmp_path, monkeypatch, capsys):
    from softcoevo.cli import main

    cfg = tmp_path / "cfg.yaml"
    cfg.write_text("coevolution:\n  strategies: [NF]\n  n_values: [1, 2]\n  seeds: [0, 1, 2]\n  generations: 3\nafpo:\n  seeds: [0]\n")
    syn.make_study(tmp_path / "res", seeds=(0, 1), generations=3, strategies=("NF",), n_values=(1, 2), afpo_seeds=())
    monkeypatch.chdir(REPO)  # the default NEAT config paths are relative to the repository
    rc = main(["stats", "--config", str(cfg), "--results", str(tmp_path / "res"), "--out", str(tmp_path / "res" / "stats")])
    assert rc == 0
    out = capsys.readouterr().out
    assert "NF/n1/seed2/generations.tsv: file is missing" in out
    assert "afpo/seed0/generations.tsv: file is missing" in out
    md = (tmp_path / "res" / "stats" / "summary.md").read_text()
    assert "seed2/generations.tsv: file is missing" in md
