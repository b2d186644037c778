"""The robustness of the methods (softcoevo.stats.methods and its claim) on per-body values with known answers."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import synthetic_results as syn

from softcoevo import layout
from softcoevo.method_robustness import write_bodies
from softcoevo.stats.analysis import analyse
from softcoevo.stats.claims import NOT_SUPPORTED, NOT_TESTABLE, SUPPORTED, all_claims
from softcoevo.stats.methods import compare, hodges_lehmann, read_bodies


def test_hodges_lehmann_by_hand() -> None:
    # differences x_i - y_j: 1-0, 2-0, 3-0, 1-1, 2-1, 3-1 -> sorted 0 1 1 2 2 3, median 1.5
    assert hodges_lehmann(np.array([1.0, 2, 3]), np.array([0.0, 1]))[0] == 1.5
    # 10 vs 10: k = floor(50 - 1.96 * sqrt(100 * 21 / 12)) = floor(24.07) = 24; the interval is d[24], d[75]
    x, y = np.arange(10.0) + 0.5, np.arange(10.0)
    d = np.sort(np.subtract.outer(x, y).ravel())
    assert hodges_lehmann(x, y)[1:] == (d[24], d[75])


def _bodies(nf: list[float], afpo: list[float]) -> pd.DataFrame:
    rows = [{"method": "coevolution", "strategy": "NF", "n": 2, "seed": k, "mean_yz": v} for k, v in enumerate(nf)]
    rows += [{"method": "afpo", "strategy": "AFPO", "n": 0, "seed": k, "mean_yz": v} for k, v in enumerate(afpo)]
    df = pd.DataFrame(rows)
    for col in layout.METHODS_BODY_COLUMNS:
        if col not in df:
            df[col] = 0.5 * df["mean_yz"] if col in ("mean_z", "median_yz", "median_z") else 0
    return df.assign(fitness=0.005, n_sets=50, sd_yz=1e-4, sd_z=1e-4)


AFPO = [0.0010 + 1e-4 * k for k in range(10)]


def _claim(tmp_path: Path, nf: list[float], afpo: list[float] = AFPO):
    cfg = syn.make_study(tmp_path, seeds=tuple(range(10)), generations=2, strategies=("NF",), n_values=(2,),
                         afpo_seeds=tuple(range(10)))
    write_bodies(layout.methods_robustness_dir(tmp_path), _bodies(nf, afpo))
    a = analyse(tmp_path, config=syn.study(cfg))
    return {c.key: c for c in all_claims(a)}["robustness_methods"], a


def test_every_body_more_robust_is_supported(tmp_path: Path) -> None:
    c, a = _claim(tmp_path, [v + 0.002 for v in AFPO])
    assert c.verdict == SUPPORTED
    # the samples do not overlap: the exact one-sided p is 1 / C(20, 10)
    assert c.p == pytest.approx(1 / 184756)
    row = a.methods_tests[(a.methods_tests["unit"] == "run") & (a.methods_tests["metric"] == "displacement_yz")].iloc[0]
    assert row["shift"] == pytest.approx(0.002) and row["ci_low"] > 0


def test_one_outlier_body_does_not_make_a_method_more_robust(tmp_path: Path) -> None:
    nf = [0.0005 + 1e-5 * k for k in range(9)] + [0.05]  # the mean of NF's bodies is far above AFPO's, nine of ten below
    assert np.mean(nf) > np.mean(AFPO)
    c, _ = _claim(tmp_path, nf)
    assert c.verdict == NOT_SUPPORTED
    assert c.p > 0.9


def test_equivalent_methods_are_called_equivalent(tmp_path: Path) -> None:
    afpo = [0.003 + 1e-6 * k for k in range(10)]
    c, _ = _claim(tmp_path, [v + 5e-7 for v in afpo], afpo)
    assert c.verdict == NOT_SUPPORTED and c.note.startswith("verdict with the seed as the unit: equivalent within")


def test_equivalence_needs_the_interval_inside_the_margin() -> None:
    rng = np.random.default_rng(0)
    y = rng.normal(1.0, 0.5, size=10)
    assert compare(y + 0.01, y, margin=0.1)["p_equivalence"] > 0.05  # wide spread: no equivalence shown
    assert compare(y + 0.01, y, margin=5.0)["p_equivalence"] < 0.05


def test_missing_or_broken_bodies_are_named(tmp_path: Path) -> None:
    cfg = syn.make_study(tmp_path, seeds=(0, 1, 2), generations=2, strategies=("NF",), n_values=(2,))
    a = analyse(tmp_path, config=syn.study(cfg))
    assert {c.key: c for c in all_claims(a)}["robustness_methods"].verdict == NOT_TESTABLE
    assert any("bodies.tsv: file is missing" in g for g in a.gaps)
    path = layout.methods_robustness_dir(tmp_path) / layout.METHODS_BODIES_TSV
    path.parent.mkdir(parents=True)
    path.write_text("method\tstrategy\nrobot\tNF\n")
    with pytest.raises(ValueError, match=r"bodies.tsv: missing column"):
        read_bodies(path)


def test_the_verdict_reads_the_seed_as_the_unit(tmp_path: Path) -> None:
    """Five bodies per seed (one per n), each seed's five nearly alike: counted as 50 independent bodies they
    are more robust than AFPO's 10 (exact one-sided p = 0.014), but the 10 seed means are not (p = 0.053, the
    exact U = 72 of 100 by hand: seed k's mean exceeds AFPO's k + 3 smallest, at most 10)."""
    nf_seed = [a + 2.5e-4 for a in AFPO]
    rows = [{"method": "coevolution", "strategy": "NF", "n": n, "seed": k, "mean_yz": v + 1e-7 * j}
            for k, v in enumerate(nf_seed) for j, n in enumerate((1, 2, 3, 5, 10))]
    rows += [{"method": "afpo", "strategy": "AFPO", "n": 0, "seed": k, "mean_yz": v} for k, v in enumerate(AFPO)]
    df = pd.DataFrame(rows)
    for col in layout.METHODS_BODY_COLUMNS:
        if col not in df:
            df[col] = 0.5 * df["mean_yz"] if col in ("mean_z", "median_yz", "median_z") else 0
    cfg = syn.make_study(tmp_path, seeds=tuple(range(10)), generations=2, strategies=("NF",), n_values=(1, 2, 3, 5, 10),
                         afpo_seeds=tuple(range(10)))
    write_bodies(layout.methods_robustness_dir(tmp_path), df.assign(fitness=0.005, n_sets=50, sd_yz=1e-4, sd_z=1e-4))
    a = analyse(tmp_path, config=syn.study(cfg))
    c = {x.key: x for x in all_claims(a)}["robustness_methods"]
    t = a.methods_tests[a.methods_tests["metric"] == "displacement_yz"].set_index("unit")
    assert t.loc["seed", "U"] == 72 and sum(min(k + 3, 10) for k in range(10)) == 72
    assert t.loc["run", "p_greater"] < 0.05 < t.loc["seed", "p_greater"]
    assert c.verdict == NOT_SUPPORTED and c.p == pytest.approx(t.loc["seed", "p_greater"])
    assert "with runs as the unit: NF's bodies more robust" in c.note
