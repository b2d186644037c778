"""Statistics of the robustness test: per-SAM summaries and paired tests on the same offset sets.

Every SAM was driven by the same K offset sets, so the samples are paired by ``set_index``: the paper's
Wilcoxon signed-rank test and paired t-test apply, and the effect sizes are paired ones (Cohen's d_z on
the differences, and the matched-pairs rank-biserial correlation).

Under a reading at rest (the bending task) robustness.tsv also holds the end slab's readings and ``at_rest``
(softcoevo.robustness.simulate_arms): the study's reading is then the first metric, the displacements beside
it, and a set whose body was not at rest when read is left out of every metric like a diverged one, and
counted (``n_not_at_rest``); a table without ``at_rest`` (the paper's) is read as before.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from scipy import stats as sps

from softcoevo.stored import read_tsv
from softcoevo.stats.tests import shapiro

ROBUSTNESS_COLUMNS: tuple[str, ...] = ("sam", "set_index", "displacement_z", "displacement_yz", "diverged")
METRICS: tuple[str, ...] = ("displacement_yz", "displacement_z")
"""The paper's robustness metrics (every robustness.tsv has them)."""
AT_REST = "at_rest"
"""The column of a reading at rest: whether the body was at rest when read (absent in the paper's tables)."""


def metrics_for(df: pd.DataFrame, reading: str = "corner_rise") -> tuple[str, ...]:
    """The metrics of a robustness table: with the study's reading's column (a reading at rest), that reading
    first, the other end-slab readings present, then the paper's displacements; else the paper's metrics."""
    from softcoevo.physics.readings import READINGS

    if reading not in df.columns:
        return METRICS
    others = [r for r in READINGS if r != reading and r in df.columns]
    return (reading, *others, *METRICS)


def usable(df: pd.DataFrame) -> pd.Series:
    """Rows whose simulation counts: not diverged, and at rest when read where the table records rest."""
    ok = ~df["diverged"]
    return ok & df[AT_REST] if AT_REST in df.columns else ok


def read_robustness(path: str | Path) -> pd.DataFrame:
    """Read ``robustness.tsv``; ValueError/FileNotFoundError naming the file when missing or malformed."""
    path = Path(path)
    df = read_tsv(path, dtype={"sam": str})
    missing = [c for c in ROBUSTNESS_COLUMNS if c not in df.columns]
    if missing:
        raise ValueError(f"{path}: missing column(s) {missing}; expected {list(ROBUSTNESS_COLUMNS)}")
    if df.empty:
        raise ValueError(f"{path}: header only, no rows")
    div = df["diverged"]
    if div.dtype != bool:
        div = div.astype(str).str.strip().str.lower().map({"true": True, "false": False, "1": True, "0": False})
        if div.isna().any():
            raise ValueError(f"{path}: column 'diverged' must hold true/false values")
    df = df.assign(diverged=div.astype(bool))
    if AT_REST in df.columns:
        rest = df[AT_REST].astype(str).str.strip().str.lower().map({"true": True, "false": False, "1": True, "0": False})
        if rest.isna().any():
            raise ValueError(f"{path}: column {AT_REST!r} must hold true/false values")
        df[AT_REST] = rest.astype(bool)
    from softcoevo.physics.readings import READINGS

    for col in ("displacement_z", "displacement_yz", *(r for r in READINGS if r in df.columns)):
        values = pd.to_numeric(df[col], errors="coerce")
        if col not in METRICS and (values.isna() & df[col].notna()).any():  # read_csv has made "nan" NaN already
            raise ValueError(f"{path}: column {col!r} holds non-numeric values")
        df[col] = values
    return df


def summary_table(df: pd.DataFrame, *, alpha: float = 0.05, metrics: tuple[str, ...] = METRICS) -> pd.DataFrame:
    """Per SAM and metric: count, diverged (and, with a rest rule, not at rest), mean, median, sd, min, max,
    Shapiro-Wilk W and p."""
    rows = []
    rest = AT_REST in df.columns
    for sam, sub in df.groupby("sam", sort=False):
        ok = sub[usable(sub)]
        for metric in metrics:
            x = ok[metric].to_numpy(np.float64)
            x = x[np.isfinite(x)]
            w, p = shapiro(x)
            rows.append(
                {
                    "sam": sam,
                    "metric": metric,
                    "n_sets": int(len(sub)),
                    "n_diverged": int(sub["diverged"].sum()),
                    **({"n_not_at_rest": int((~sub["diverged"] & ~sub[AT_REST]).sum())} if rest else {}),
                    "mean": float(x.mean()) if x.size else float("nan"),
                    "median": float(np.median(x)) if x.size else float("nan"),
                    "sd": float(x.std(ddof=1)) if x.size > 1 else float("nan"),
                    "min": float(x.min()) if x.size else float("nan"),
                    "max": float(x.max()) if x.size else float("nan"),
                    "shapiro_W": w,
                    "shapiro_p": p,
                    "normality_rejected": (None if not np.isfinite(p) else bool(p < alpha)),
                }
            )
    return pd.DataFrame(rows)


def paired_arrays(df: pd.DataFrame, sam_a: str, sam_b: str, *, metric: str) -> tuple[np.ndarray, np.ndarray]:
    """Values of two SAMs on the offset sets where both simulations succeeded, aligned by set_index."""
    if metric not in metrics_for(df, metric):
        raise ValueError(f"metric must be one of {list(metrics_for(df))}, got {metric!r}")
    out = []
    for sam in (sam_a, sam_b):
        sub = df[(df["sam"] == sam)]
        if sub.empty:
            raise ValueError(f"no robustness rows for SAM {sam!r}; present: {sorted(df['sam'].unique())}")
        s = sub.set_index("set_index")
        s = s.loc[usable(s) & np.isfinite(s[metric]), metric]
        out.append(s)
    joined = pd.concat(out, axis=1, join="inner", keys=["a", "b"]).sort_index()
    return joined["a"].to_numpy(np.float64), joined["b"].to_numpy(np.float64)


def paired_tests(a: np.ndarray, b: np.ndarray) -> dict[str, float]:
    """Wilcoxon signed-rank and paired t-test of a vs b (two-sided), with paired effect sizes.

    ``cohen_dz`` = mean(a-b)/sd(a-b); ``rank_biserial`` = (W+ - W-)/(W+ + W-) over non-zero differences,
    in [-1, 1], positive when a tends to be larger.
    """
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    if a.shape != b.shape:
        raise ValueError(f"paired samples must have the same length, got {a.size} and {b.size}")
    d = a - b
    res = {
        "n_pairs": int(d.size),
        "mean_a": float(a.mean()) if d.size else float("nan"),
        "mean_b": float(b.mean()) if d.size else float("nan"),
        "median_a": float(np.median(a)) if d.size else float("nan"),
        "median_b": float(np.median(b)) if d.size else float("nan"),
        "mean_diff": float(d.mean()) if d.size else float("nan"),
        "median_diff": float(np.median(d)) if d.size else float("nan"),
    }
    nz = d[d != 0]
    if nz.size >= 1:
        w = sps.wilcoxon(a, b, alternative="two-sided")
        res["wilcoxon_stat"] = float(w.statistic)
        res["wilcoxon_p"] = float(w.pvalue)
        ranks = sps.rankdata(np.abs(nz))
        wp, wm = float(ranks[nz > 0].sum()), float(ranks[nz < 0].sum())
        res["rank_biserial"] = (wp - wm) / (wp + wm)
    else:
        res.update(wilcoxon_stat=float("nan"), wilcoxon_p=float("nan"), rank_biserial=float("nan"))
    if d.size >= 2 and d.std(ddof=1) > 0:
        t = sps.ttest_rel(a, b)
        res["t_stat"] = float(t.statistic)
        res["t_p"] = float(t.pvalue)
        res["cohen_dz"] = float(d.mean() / d.std(ddof=1))
    else:
        res.update(t_stat=float("nan"), t_p=float("nan"), cohen_dz=float("nan"))
    return res


def pairwise_table(df: pd.DataFrame, *, pairs: list[tuple[str, str]] | None = None,
                   metrics: tuple[str, ...] = METRICS) -> pd.DataFrame:
    """Paired tests for each pair of SAMs (all pairs by default, in file order) and each metric."""
    sams = list(dict.fromkeys(df["sam"].tolist()))
    if pairs is None:
        pairs = [(a, b) for i, a in enumerate(sams) for b in sams[i + 1 :]]
    rows = []
    for a, b in pairs:
        for metric in metrics:
            x, y = paired_arrays(df, a, b, metric=metric)
            row = {"sam_a": a, "sam_b": b, "metric": metric}
            row.update(paired_tests(x, y))
            rows.append(row)
    return pd.DataFrame(rows)
