"""Collecting run outputs (``generations.tsv``) into per-seed curves and final best fitness values.

Every statistic and Fig. 1 start from the same tables built here, so a missing or broken run is
detected once, reported once (as a *gap* naming the file) and left out of everything downstream,
while the runs that are present are still used.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable

import numpy as np
import pandas as pd
from scipy import stats as sps

from softcoevo.layout import GENERATIONS_TSV, afpo_run_dir, coevolution_run_dir
from softcoevo.stored import read_tsv
from softcoevo.runio import GENERATION_COLUMNS  # the generations.tsv columns; only the first seven are used here
from softcoevo.stored import AlteredFileError

_NEEDED = ("population", "generation", "best_ever_fitness")

LATTICE_M = 0.05
"""Voxel edge length of the study in metres (Lattice_Dim of the authors' VXA)."""


def threshold_metres(threshold_voxel_lengths: float, *, lattice_m: float = LATTICE_M) -> float:
    """The paper's displacement threshold converted from voxel lengths to metres (our fitness unit)."""
    if not np.isfinite(threshold_voxel_lengths) or threshold_voxel_lengths < 0:
        raise ValueError(f"threshold_voxel_lengths must be a finite number >= 0, got {threshold_voxel_lengths!r}")
    return float(threshold_voxel_lengths) * float(lattice_m)


def read_generations(path: str | Path, *, population: str) -> pd.DataFrame:
    """Read one ``generations.tsv`` and return its ``population`` rows as (generation, best_ever_fitness).

    One row per generation (the last row wins if a generation repeats, e.g. after a resume), sorted.
    Raises FileNotFoundError / ValueError with the file name when the file is missing, empty, lacks a
    column or has no row of that population.
    """
    path = Path(path)
    try:
        df = read_tsv(path)
    except (pd.errors.ParserError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: not a readable tab-separated file ({exc})") from None
    missing = [c for c in _NEEDED if c not in df.columns]
    if missing:
        raise ValueError(f"{path}: missing column(s) {missing}; expected the columns {list(GENERATION_COLUMNS)}")
    rows = df[df["population"].astype(str) == population]
    if rows.empty:
        raise ValueError(f"{path}: no rows with population == {population!r} (the file has a header only or other populations)")
    gen = pd.to_numeric(rows["generation"], errors="coerce")
    fit = pd.to_numeric(rows["best_ever_fitness"], errors="coerce")
    if gen.isna().any():
        raise ValueError(f"{path}: column 'generation' holds non-numeric values")
    out = pd.DataFrame({"generation": gen.astype(np.int64).to_numpy(), "best_ever_fitness": fit.to_numpy(np.float64)})
    out = out.drop_duplicates("generation", keep="last").sort_values("generation").reset_index(drop=True)
    return out


@dataclass
class Collected:
    """Per-seed curves and final values of every run found, and the gaps (runs that could not be used)."""

    curves: pd.DataFrame  # method strategy n seed generation best_ever_fitness
    finals: pd.DataFrame  # method strategy n seed final_best_fitness last_generation path
    gaps: list[str] = field(default_factory=list)


_CURVE_COLS = ["method", "strategy", "n", "seed", "generation", "best_ever_fitness"]
_FINAL_COLS = ["method", "strategy", "n", "seed", "final_best_fitness", "last_generation", "path"]


def collect_runs(
    results_dir: str | Path,
    *,
    strategies: Iterable[str],
    n_values: Iterable[int],
    seeds: Iterable[int],
    afpo_seeds: Iterable[int] = (),
    coevolution_generations: int | None = None,
    afpo_generations: int | None = None,
) -> Collected:
    """Read every expected run of the study; unusable runs become gaps, the rest are tabulated.

    The final best fitness of a run is ``best_ever_fitness`` at its last generation. A run that stops
    before the configured number of generations is used but reported as a gap (partial run).
    """
    curves: list[pd.DataFrame] = []
    finals: list[dict] = []
    gaps: list[str] = []
    jobs: list[tuple[str, str, int, int, Path, str, int | None]] = []
    for strategy in strategies:
        for n in n_values:
            for seed in seeds:
                path = coevolution_run_dir(results_dir, strategy, n, seed) / GENERATIONS_TSV
                jobs.append(("coevolution", str(strategy), int(n), int(seed), path, "sam", coevolution_generations))
    for seed in afpo_seeds:
        path = afpo_run_dir(results_dir, seed) / GENERATIONS_TSV
        jobs.append(("afpo", "AFPO", 0, int(seed), path, "afpo", afpo_generations))
    for method, strategy, n, seed, path, population, expected in jobs:
        try:
            df = read_generations(path, population=population)
        except AlteredFileError:
            raise
        except (FileNotFoundError, ValueError) as exc:
            gaps.append(str(exc))
            continue
        df = df.assign(method=method, strategy=strategy, n=n, seed=seed)[_CURVE_COLS]
        curves.append(df)
        last = df.iloc[-1]
        if expected is not None and int(last["generation"]) < expected:
            gaps.append(f"{path}: partial run, last generation {int(last['generation'])} of {expected}; its final value is used as is")
        if not np.isfinite(last["best_ever_fitness"]):
            gaps.append(f"{path}: best_ever_fitness at the last generation is not a number; run left out")
            continue
        finals.append(
            {
                "method": method,
                "strategy": strategy,
                "n": n,
                "seed": seed,
                "final_best_fitness": float(last["best_ever_fitness"]),
                "last_generation": int(last["generation"]),
                "path": str(path),
            }
        )
    curves_df = pd.concat(curves, ignore_index=True) if curves else pd.DataFrame(columns=_CURVE_COLS)
    finals_df = pd.DataFrame(finals, columns=_FINAL_COLS)
    return Collected(curves=curves_df, finals=finals_df, gaps=gaps)


def t_interval(values: np.ndarray, *, confidence: float = 0.95) -> tuple[float, float, float]:
    """Mean and two-sided Student-t confidence interval of ``values``; (mean, nan, nan) for one value."""
    x = np.asarray(values, dtype=np.float64)
    x = x[np.isfinite(x)]
    if x.size == 0:
        return (float("nan"), float("nan"), float("nan"))
    mean = float(x.mean())
    if x.size < 2:
        return (mean, float("nan"), float("nan"))
    half = float(sps.t.ppf(0.5 + confidence / 2, x.size - 1) * x.std(ddof=1) / np.sqrt(x.size))
    return (mean, mean - half, mean + half)


def mean_curve(curves: pd.DataFrame, *, confidence: float = 0.95) -> pd.DataFrame:
    """Mean over seeds of best_ever_fitness per generation, with a t-interval band (NaN for one seed).

    ``curves`` holds the rows of one group (one strategy and n). Each generation uses the seeds that
    reached it, and ``n_seeds`` says how many those were.
    """
    rows = []
    for gen, sub in curves.groupby("generation", sort=True):
        mean, lo, hi = t_interval(sub["best_ever_fitness"].to_numpy(), confidence=confidence)
        rows.append({"generation": int(gen), "mean": mean, "ci_low": lo, "ci_high": hi, "n_seeds": int(sub["best_ever_fitness"].notna().sum())})
    return pd.DataFrame(rows, columns=["generation", "mean", "ci_low", "ci_high", "n_seeds"])


def threshold_table(curves: pd.DataFrame, *, threshold_m: float) -> pd.DataFrame:
    """Per coevolution strategy and n: the peak of the mean best curve and whether it reaches the threshold.

    The paper's rule: a strategy whose mean best curve never reaches the threshold (for any n) is left
    out of the ranking. ``strategy_reaches`` repeats the strategy-level answer on each of its rows.
    """
    rows = []
    coev = curves[curves["method"] == "coevolution"]
    for (strategy, n), sub in coev.groupby(["strategy", "n"], sort=True):
        mc = mean_curve(sub)
        finite = mc["mean"].to_numpy()
        finite = finite[np.isfinite(finite)]
        peak = float(finite.max()) if finite.size else float("nan")
        first = mc.loc[mc["mean"] >= threshold_m, "generation"]
        rows.append(
            {
                "strategy": strategy,
                "n": int(n),
                "n_seeds": int(sub["seed"].nunique()),
                "peak_mean_best_m": peak,
                "threshold_m": threshold_m,
                "reaches": bool(np.isfinite(peak) and peak >= threshold_m),
                "first_generation_reached": int(first.iloc[0]) if len(first) else -1,
            }
        )
    df = pd.DataFrame(rows, columns=["strategy", "n", "n_seeds", "peak_mean_best_m", "threshold_m", "reaches", "first_generation_reached"])
    df["strategy_reaches"] = df.groupby("strategy")["reaches"].transform("any").astype(bool) if len(df) else pd.Series(dtype=bool)
    return df


def strategies_reaching(table: pd.DataFrame) -> list[str]:
    """Strategies kept by the threshold rule (their mean best curve reaches it for at least one n)."""
    if table.empty:
        return []
    return sorted(table.loc[table["reaches"], "strategy"].unique().tolist())
