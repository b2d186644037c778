"""Tests of softcoevo.stats.groups: reading generations.tsv, final values, mean curves, threshold rule."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy import stats as sps

from softcoevo.stats.groups import (
    collect_runs,
    mean_curve,
    read_generations,
    strategies_reaching,
    t_interval,
    threshold_metres,
    threshold_table,
)
from synthetic_results import curve, make_study, write_generations


def test_threshold_unit():
    assert threshold_metres(0.1) == pytest.approx(0.005)
    assert threshold_metres(2.0, lattice_m=0.01) == pytest.approx(0.02)
    with pytest.raises(ValueError, match="threshold_voxel_lengths"):
        threshold_metres(-1)


def test_read_generations_filters_population(tmp_path):
    p = tmp_path / "generations.tsv"
    write_generations(p, np.array([0.001, 0.002, 0.003]))
    df = read_generations(p, population="sam")
    assert df["generation"].tolist() == [0, 1, 2]
    assert df["best_ever_fitness"].tolist() == [0.001, 0.002, 0.003]  # controller rows (99.0) ignored


def test_read_generations_errors_name_file(tmp_path):
    with pytest.raises(FileNotFoundError, match=r"missing\.tsv: file is missing"):
        read_generations(tmp_path / "missing.tsv", population="sam")
    (tmp_path / "empty.tsv").write_text("")
    with pytest.raises(ValueError, match=r"empty\.tsv: file is empty"):
        read_generations(tmp_path / "empty.tsv", population="sam")
    (tmp_path / "header.tsv").write_text("half_step\tpopulation\tgeneration\tbest_ever_fitness\n")
    with pytest.raises(ValueError, match=r"header\.tsv: no rows with population == 'sam'"):
        read_generations(tmp_path / "header.tsv", population="sam")
    (tmp_path / "cols.tsv").write_text("a\tb\n1\t2\n")
    with pytest.raises(ValueError, match=r"cols\.tsv: missing column\(s\) \['population', 'generation', 'best_ever_fitness'\]"):
        read_generations(tmp_path / "cols.tsv", population="sam")


def test_collect_runs_with_gaps(tmp_path):
    make_study(tmp_path, seeds=(0, 1, 2), generations=10, strategies=("NF",), n_values=(1, 2), afpo_seeds=(0,))
    (tmp_path / "coevolution/NF/n1/seed2/generations.tsv").unlink()
    (tmp_path / "coevolution/NF/n2/seed1/generations.tsv").write_text("")
    # a partial run: only 5 of 10 generations
    write_generations(tmp_path / "coevolution/NF/n2/seed2/generations.tsv", curve(0.02, 5))
    c = collect_runs(tmp_path, strategies=["NF"], n_values=[1, 2], seeds=[0, 1, 2], afpo_seeds=[0], coevolution_generations=10)
    assert len(c.gaps) == 3
    assert any("NF/n1/seed2/generations.tsv: file is missing" in g for g in c.gaps)
    assert any("NF/n2/seed1/generations.tsv: file is empty" in g for g in c.gaps)
    assert any("n2/seed2/generations.tsv: partial run, last generation 5 of 10" in g for g in c.gaps)
    f = c.finals
    assert len(f) == 5  # 6 coevolution runs - 2 unusable + 1 AFPO
    got = f[(f.strategy == "NF") & (f.n == 2) & (f.seed == 2)]["final_best_fitness"].iloc[0]
    assert got == pytest.approx(0.02)
    assert f[f.method == "afpo"]["final_best_fitness"].iloc[0] == pytest.approx(0.004)


def test_t_interval_against_scipy():
    x = np.array([1.0, 2.0, 4.0, 7.0])
    mean, lo, hi = t_interval(x)
    ref = sps.t.interval(0.95, 3, loc=x.mean(), scale=sps.sem(x))
    assert (lo, hi) == (pytest.approx(ref[0]), pytest.approx(ref[1]))
    assert mean == pytest.approx(3.5)
    one = t_interval(np.array([2.0]))
    assert one[0] == 2.0 and np.isnan(one[1]) and np.isnan(one[2])


def _curves(rows):
    return pd.DataFrame(rows, columns=["method", "strategy", "n", "seed", "generation", "best_ever_fitness"])


def test_mean_curve_and_threshold_exclusion():
    # NF n=1: seeds 0.004 and 0.008 at gen 1 -> mean 0.006 >= 0.005 (reaches); NW: never above 0.0045
    rows = []
    for seed, (g0, g1) in enumerate([(0.001, 0.004), (0.002, 0.008)]):
        rows += [("coevolution", "NF", 1, seed, 0, g0), ("coevolution", "NF", 1, seed, 1, g1)]
    for seed, (g0, g1) in enumerate([(0.001, 0.0045), (0.002, 0.0044)]):
        rows += [("coevolution", "NW", 1, seed, 0, g0), ("coevolution", "NW", 1, seed, 1, g1)]
    # NW n=2: one seed only above the threshold, the other far below: mean 0.0035 < 0.005
    rows += [("coevolution", "NW", 2, 0, 0, 0.006), ("coevolution", "NW", 2, 1, 0, 0.001)]
    c = _curves(rows)
    mc = mean_curve(c[(c.strategy == "NF")])
    assert mc["mean"].tolist() == pytest.approx([0.0015, 0.006])
    assert mc["n_seeds"].tolist() == [2, 2]
    t = threshold_table(c, threshold_m=0.005)
    nf = t[t.strategy == "NF"].iloc[0]
    assert nf["reaches"] and nf["first_generation_reached"] == 1 and nf["peak_mean_best_m"] == pytest.approx(0.006)
    assert not t[t.strategy == "NW"]["reaches"].any()
    assert strategies_reaching(t) == ["NF"]
    # exactly at the threshold counts as reaching it
    assert strategies_reaching(threshold_table(c, threshold_m=0.006)) == ["NF"]
    assert strategies_reaching(threshold_table(c, threshold_m=0.0061)) == []
