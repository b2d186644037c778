"""The environment study (config ``environments``): SAMs evolved in each preset, tested in every preset.

What an environment does to evolution shows in two tables. ``cross_runs.tsv``: the fittest SAM of every
run (with the controller it was evolved with) simulated in every environment, evolved-in x tested-in.
``cross_robustness.tsv``: the fittest SAM of each environment's runs driven by the robustness test's K
random controllers in every environment. ``tests.tsv`` asks, per tested-in environment, whether the SAMs
evolved there do better there than those evolved elsewhere (one-sided Mann-Whitney U over independent
runs, adjusted across pairs), which is what "the environment changes what evolves" means.

The runs of the config's own physics preset are the main study's (``results/coevolution/...``); the
others live under ``results/environments/{preset}/coevolution/...``, each with the config whose physics
is that preset's settings written out (:func:`environment_config`), so that run.json records them.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from softcoevo import layout
from softcoevo.studyconfig import environment_physics

if TYPE_CHECKING:
    from softcoevo.studyconfig import StudyConfig


@dataclass(frozen=True)
class EnvironmentStudy:
    """The ``environments`` section with what it takes from the rest of the config."""

    presets: tuple[str, ...]
    strategy: str
    n: int
    seeds: tuple[int, ...]
    home: str  # the config's own physics.preset: its runs are the main study's

    @classmethod
    def from_config(cls, study: StudyConfig) -> "EnvironmentStudy | None":
        """The study's environment study, None when the config has none."""
        env = study.environments
        if env is None:
            return None
        return cls(env.presets, env.strategy, env.n, study.coevolution.seeds, study.physics.preset)


def environment_config(study: StudyConfig, preset: str) -> StudyConfig:
    """The study config of the runs evolved in ``preset`` (the config itself for its own preset)."""
    if preset == study.physics.preset:
        return study
    return study.with_physics(environment_physics(study, preset))


def run_dir(results: str | Path, study: EnvironmentStudy, preset: str, seed: int) -> Path:
    """Directory of the run evolved in ``preset`` with ``seed``."""
    root = Path(results) if preset == study.home else layout.environment_results(results, preset)
    return layout.coevolution_run_dir(root, study.strategy, study.n, seed)


def _params(study: StudyConfig, preset: str) -> Any:
    from softcoevo.physics.presets import physics_params_from_config

    return physics_params_from_config(environment_physics(study, preset))


def _fitness(results: list, diverged_fitness: float) -> np.ndarray:
    return np.array([diverged_fitness if r.diverged or not np.isfinite(r.displacement_z) else float(r.displacement_z)
                     for r in results])


def cross_runs(study: StudyConfig, results: str | Path, *, threads: int = 1) -> pd.DataFrame:
    """Each run's fittest SAM with its own controller's offsets, simulated in every environment."""
    from softcoevo.bodies import load_best_json
    from softcoevo.physics import simulate_many

    env = EnvironmentStudy.from_config(study)
    diverged = float(study.coevolution.diverged_fitness)
    sams = [(e, k, load_best_json(run_dir(results, env, e, k) / layout.BEST_JSON)) for e in env.presets for k in env.seeds]
    rows = []
    for tested in env.presets:
        res = simulate_many([s.materials for _, _, s in sams], [s.offsets for _, _, s in sams], _params(study, tested),
                            threads=threads)
        for (evolved, seed, sam), fit in zip(sams, _fitness(res, diverged)):
            rows.append({"evolved_in": evolved, "seed": seed, "tested_in": tested, "fitness_m": float(fit),
                         "recorded_fitness_m": float(sam.fitness)})
    return pd.DataFrame(rows)


def cross_robustness(study: StudyConfig, results: str | Path, runs: pd.DataFrame, *, threads: int = 1) -> pd.DataFrame:
    """The fittest SAM evolved in each environment (highest recorded fitness over its seeds, the first seed on
    ties) under the robustness test's K random controllers, in every environment: mean, median, spread."""
    from softcoevo.bodies import load_best_json
    from softcoevo.physics import simulate_many
    from softcoevo.robustness import CHUNK, draw_offset_sets

    env = EnvironmentStudy.from_config(study)
    sets = draw_offset_sets(study.robustness.n_controllers, seed=study.robustness.seed)
    home = runs[runs["evolved_in"] == runs["tested_in"]]
    rows = []
    for evolved in env.presets:
        mine = home[home["evolved_in"] == evolved]
        seed = int(mine.loc[mine["recorded_fitness_m"].idxmax(), "seed"])
        sam = load_best_json(run_dir(results, env, evolved, seed) / layout.BEST_JSON)
        for tested in env.presets:
            params = _params(study, tested)
            fit = np.concatenate([
                _fitness(simulate_many([sam.materials] * len(chunk), list(chunk), params, threads=threads), np.nan)
                for chunk in (sets[i:i + CHUNK] for i in range(0, len(sets), CHUNK))])
            ok = fit[np.isfinite(fit)]
            rows.append({"evolved_in": evolved, "seed": seed, "tested_in": tested, "controllers": len(sets),
                         "diverged": int(len(fit) - len(ok)), "mean_m": float(np.mean(ok)) if len(ok) else np.nan,
                         "median_m": float(np.median(ok)) if len(ok) else np.nan,
                         "sd_m": float(np.std(ok, ddof=1)) if len(ok) > 1 else np.nan})
    return pd.DataFrame(rows)


def home_advantage_tests(runs: pd.DataFrame, *, p_adjust: str) -> pd.DataFrame:
    """Per tested-in environment and every other evolved-in one: do the SAMs evolved there do better there?"""
    from softcoevo.stats.analysis import compare_independent
    from statsmodels.stats.multitest import multipletests

    rows = []
    presets = list(dict.fromkeys(runs["tested_in"]))
    for tested in presets:
        here = runs[runs["tested_in"] == tested]
        x = here[here["evolved_in"] == tested]["fitness_m"].to_numpy()
        for evolved in presets:
            if evolved == tested:
                continue
            y = here[here["evolved_in"] == evolved]["fitness_m"].to_numpy()
            rows.append({"tested_in": tested, "evolved_in": evolved, "runs": len(x), "runs_other": len(y),
                         "median_home": float(np.median(x)), "median_other": float(np.median(y)),
                         **compare_independent(x, y)})
    df = pd.DataFrame(rows)
    if len(df):
        ps = df["p_greater"].to_numpy()
        df["p_greater_adjusted"] = ps if p_adjust == "none" else multipletests(ps, method=p_adjust)[1]
    return df


def cross_table(runs: pd.DataFrame, value: str = "fitness_m") -> pd.DataFrame:
    """Mean of ``value`` per evolved-in (rows) and tested-in (columns) environment, in preset order."""
    order = list(dict.fromkeys(runs["tested_in"]))
    return runs.pivot_table(index="evolved_in", columns="tested_in", values=value, aggfunc="mean").reindex(index=order, columns=order)


def render_summary(runs: pd.DataFrame, robustness: pd.DataFrame, tests: pd.DataFrame, *, alpha: float) -> str:
    """summary.md: the cross tables in millimetres and the home-advantage tests."""
    def table(df: pd.DataFrame, title: str) -> list[str]:
        cols = list(df.columns)
        out = [f"### {title}", "", "| evolved in \\ tested in | " + " | ".join(cols) + " |", "|---" * (len(cols) + 1) + "|"]
        out += [f"| {i} | " + " | ".join(f"{1e3 * v:.3f}" for v in df.loc[i]) + " |" for i in df.index]
        return out + [""]

    lines = ["# Environment study", ""]
    lines += table(cross_table(runs), "Fittest SAM of each run with its own controller: mean fitness (mm) over the runs")
    lines += table(cross_table(robustness, "mean_m"), "Fittest SAM of each environment under random controllers: mean (mm)")
    lines += ["### Do SAMs do better where they evolved? (one-sided Mann-Whitney U, adjusted)", "",
              "| tested in | against SAMs evolved in | median home (mm) | median other (mm) | p adjusted | |", "|---|---|---|---|---|---|"]
    for r in tests.itertuples():
        mark = "better at home" if r.p_greater_adjusted < alpha else ""
        lines.append(f"| {r.tested_in} | {r.evolved_in} | {1e3 * r.median_home:.3f} | {1e3 * r.median_other:.3f} | "
                     f"{r.p_greater_adjusted:.3g} | {mark} |")
    return "\n".join(lines) + "\n"


def write_environment_study(study: StudyConfig, results: str | Path, out: str | Path, *, threads: int = 1) -> list[Path]:
    """Every table of the environment study, summary.md and its figure, written under ``out``."""
    from softcoevo.runio import atomic_write_text, output_dir

    out = output_dir(out, within=results)  # a real directory, also below results (no planted link)
    runs = cross_runs(study, results, threads=threads)
    robustness = cross_robustness(study, results, runs, threads=threads)
    tests = home_advantage_tests(runs, p_adjust=study.stats.p_adjust)
    written = []
    for name, df in zip(layout.ENVIRONMENT_TABLES, (runs, robustness, tests)):
        path = out / f"{name}.tsv"
        atomic_write_text(path, df.to_csv(sep="\t", index=False, float_format="%.10g", lineterminator="\n"))
        written.append(path)
    summary = out / layout.SUMMARY_MD
    atomic_write_text(summary, render_summary(runs, robustness, tests, alpha=float(study.stats.alpha)))
    from softcoevo.figures.environments import plot_environments

    return written + [summary, *plot_environments(cross_table(runs), cross_table(robustness, "mean_m"), out)]
