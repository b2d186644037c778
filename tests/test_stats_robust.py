"""Tests of softcoevo.stats.robust: reading robustness.tsv, summaries, paired tests and effect sizes."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy import stats as sps

from softcoevo.stats.robust import paired_arrays, paired_tests, pairwise_table, read_robustness, summary_table
from synthetic_results import write_robustness


def test_paired_tests_equal_scipy():
    rng = np.random.default_rng(0)
    a = rng.gamma(3, 1, 300)
    b = a - 0.4 + rng.normal(0, 0.5, 300)
    r = paired_tests(a, b)
    w = sps.wilcoxon(a, b)
    t = sps.ttest_rel(a, b)
    assert r["wilcoxon_p"] == pytest.approx(w.pvalue, rel=1e-12) and r["wilcoxon_stat"] == w.statistic
    assert r["t_p"] == pytest.approx(t.pvalue, rel=1e-12) and r["t_stat"] == pytest.approx(t.statistic)
    d = a - b
    assert r["cohen_dz"] == pytest.approx(d.mean() / d.std(ddof=1))
    assert r["mean_diff"] == pytest.approx(0.4, abs=0.1)


def test_rank_biserial_hand_computed():
    # differences 1, 2, -3: ranks 1, 2, 3; W+ = 3, W- = 3 -> r = 0
    r = paired_tests(np.array([2.0, 4.0, 0.0]), np.array([1.0, 2.0, 3.0]))
    assert r["rank_biserial"] == pytest.approx(0.0)
    # all differences positive -> r = 1
    r = paired_tests(np.array([2.0, 4.0, 5.0]), np.array([1.0, 2.0, 3.0]))
    assert r["rank_biserial"] == pytest.approx(1.0)


def test_identical_samples_give_nan_not_error():
    x = np.array([1.0, 2.0, 3.0])
    r = paired_tests(x, x)
    assert np.isnan(r["wilcoxon_p"]) and np.isnan(r["t_p"]) and r["mean_diff"] == 0


def test_pairing_by_set_index_and_diverged_dropped(tmp_path):
    df = pd.DataFrame({
        "sam": ["a"] * 4 + ["b"] * 4,
        "set_index": [0, 1, 2, 3, 3, 2, 1, 0],  # b in reverse order: pairing must follow set_index
        "displacement_z": [1.0, 2, 3, 4, 40, 30, 20, 10],
        "displacement_yz": [1.0, 2, 3, 4, 40, 30, 20, 10],
        "diverged": [False, True, False, False, False, False, False, False],
    })
    a, b = paired_arrays(df, "a", "b", metric="displacement_yz")
    assert a.tolist() == [1.0, 3.0, 4.0] and b.tolist() == [10.0, 30.0, 40.0]
    with pytest.raises(ValueError, match="no robustness rows for SAM 'c'"):
        paired_arrays(df, "a", "c", metric="displacement_yz")


def test_read_and_summarise(tmp_path):
    write_robustness(tmp_path, k=100)
    df = read_robustness(tmp_path / "robustness" / "robustness.tsv")
    assert df["diverged"].dtype == bool and int(df["diverged"].sum()) == 1
    s = summary_table(df)
    afpo = s[(s.sam == "afpo") & (s.metric == "displacement_yz")].iloc[0]
    ok = df[(df.sam == "afpo") & ~df.diverged]["displacement_yz"]
    assert afpo["n_sets"] == 100 and afpo["n_diverged"] == 1
    assert afpo["mean"] == pytest.approx(ok.mean()) and afpo["median"] == pytest.approx(ok.median())
    assert afpo["shapiro_p"] == pytest.approx(sps.shapiro(ok).pvalue)
    t = pairwise_table(df)
    assert len(t) == 2 and set(t["metric"]) == {"displacement_yz", "displacement_z"}
    assert t.iloc[0]["n_pairs"] == 99


def test_read_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match=r"r\.tsv: file is missing"):
        read_robustness(tmp_path / "r.tsv")
    (tmp_path / "r.tsv").write_text("")
    with pytest.raises(ValueError, match=r"r\.tsv: file is empty"):
        read_robustness(tmp_path / "r.tsv")
    (tmp_path / "r.tsv").write_text("sam\tset_index\n")
    with pytest.raises(ValueError, match=r"missing column\(s\)"):
        read_robustness(tmp_path / "r.tsv")
