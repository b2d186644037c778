"""The whole statistical analysis of a results directory, as tables (no file writing here).

Reads every run the config expects and the robustness output, applies the threshold rule, tests the
n values of each strategy that passes it, and the robustness pairs. What cannot be computed (missing
files, too few runs) is recorded in ``gaps`` rather than raised, so a partial study still gets a report.

The n-group tests run once per *reading* of the paper's "all the data collected" (``stats.samples``,
docs/statistics.md): ``final`` (one value per run, the default), ``pooled`` (every generation of every
run, pseudo-replicated) and ``auc`` (one value per run, its mean best-ever fitness over generations).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from softcoevo import layout
from softcoevo.layout import read_sams_json
from softcoevo.stored import read_tsv
from softcoevo.stats.groups import Collected, collect_runs, strategies_reaching, threshold_metres, threshold_table
from softcoevo.stats.measure import PAPER, Measure, measure_of
from softcoevo.stats.blocked import block_matrix, blocked_ranking, friedman
from softcoevo.stats.robust import METRICS, metrics_for, pairwise_table, read_robustness, summary_table
from softcoevo.stats.tests import kruskal, pairwise_long, rank_groups, shapiro_table, dunn
from softcoevo.stats.threshold import curve_peaks, reach_tests, runs_reaching

if TYPE_CHECKING:
    from softcoevo.studyconfig import StudyConfig


READINGS: tuple[str, ...] = ("final", "pooled", "auc")
"""The readings of "all the data collected" that ``stats.samples`` can ask for."""



def reading_values(collected: Collected, reading: str) -> pd.DataFrame:
    """One row per value the reading tests: method, strategy, n, seed, generation (-1 for per-run values), value.

    - ``final``: best-ever fitness at the run's last generation;
    - ``pooled``: best-ever fitness at every generation of every run (values of one run are not independent);
    - ``auc``: the run's mean best-ever fitness over its generations (the area under its best-ever curve
      divided by the number of generations, in metres).
    """
    keys = ["method", "strategy", "n", "seed"]
    if reading == "final":
        df = collected.finals[keys + ["final_best_fitness"]].rename(columns={"final_best_fitness": "value"})
        return df.assign(generation=-1)[keys + ["generation", "value"]]
    curves = collected.curves
    usable = curves.merge(collected.finals[keys], on=keys)  # runs the final reading keeps (finite last value)
    if reading == "pooled":
        return usable.rename(columns={"best_ever_fitness": "value"})[keys + ["generation", "value"]].reset_index(drop=True)
    if reading == "auc":
        df = usable.groupby(keys, sort=False)["best_ever_fitness"].mean().rename("value").reset_index()
        return df.assign(generation=-1)[keys + ["generation", "value"]]
    raise ValueError(f"stats.samples: unknown reading {reading!r}; expected one of {list(READINGS)}")


@dataclass
class GroupTests:
    """The n-group tests of every strategy under one reading."""

    reading: str
    values: pd.DataFrame  # reading_values()
    shapiro: pd.DataFrame
    kruskal: pd.DataFrame
    dunn: pd.DataFrame  # strategy group_a group_b p_raw p_adjusted p_adjust
    ranking: pd.DataFrame  # strategy position n n_obs median mean letters passes_threshold
    ranking_strings: dict[str, str]
    groups: dict[str, dict[int, np.ndarray]]  # strategy -> n -> values
    dunn_matrices: dict[str, pd.DataFrame]
    gaps: list[str] = field(default_factory=list)
    blocked: BlockedTests | None = None  # the same comparisons with the seed as the block


@dataclass
class BlockedTests:
    """Friedman (seed as the block) across the groups of each strategy or of the strategies, and Conover's post hoc."""

    omnibus: pd.DataFrame  # scope test blocks k statistic p
    posthoc: pd.DataFrame  # scope group_a group_b p_raw p_adjusted p_adjust
    ranking: pd.DataFrame  # scope position group n_blocks median mean mean_rank letters
    ranking_strings: dict[str, str]
    matrices: dict[str, pd.DataFrame]  # scope -> adjusted post hoc p-values
    blocks: dict[str, pd.DataFrame]  # scope -> blocks x groups values (complete blocks)


OMNIBUS_COLUMNS = ["scope", "test", "blocks", "k", "statistic", "p"]
POSTHOC_COLUMNS = ["scope", "test", "group_a", "group_b", "p_raw", "p_adjusted", "p_adjust"]
RANKING_COLUMNS = ["scope", "position", "group", "n_blocks", "median", "mean", "mean_rank", "letters"]


def blocked_tests(values: pd.DataFrame, *, scopes: dict[str, pd.DataFrame], group_col: str, block_cols: list[str],
                  alpha: float, p_adjust: str, name: str) -> BlockedTests:
    """Friedman and its post hoc within each scope (name -> its rows of ``values``), blocks ``block_cols``."""
    from softcoevo.stats.blocked import posthoc

    om, ph, rk, strings, mats, blocks = [], [], [], {}, {}, {}
    for scope, sub in scopes.items():
        mat = block_matrix(sub, group_col=group_col, block_cols=block_cols)
        mat = mat.reindex(columns=sorted(mat.columns, key=lambda g: (str(type(g)), g)))
        k = mat.shape[1]
        stat, p, b = friedman(mat)
        om.append({"scope": scope, "test": "wilcoxon_paired" if k == 2 else "friedman", "blocks": b, "k": k, "statistic": stat, "p": p})
        if k < 2 or b < 2:
            continue
        table, pmat, ranking = blocked_ranking(mat, p_adjust=p_adjust, alpha=alpha, name=name)
        raw = posthoc(mat[list(pmat.index)], p_adjust="none")
        keys = list(pmat.index)
        for i, ga in enumerate(keys):
            for gb in keys[i + 1:]:
                ph.append({"scope": scope, "test": "wilcoxon_paired" if k == 2 else "conover_friedman", "group_a": ga,
                           "group_b": gb, "p_raw": float(raw.loc[ga, gb]), "p_adjusted": float(pmat.loc[ga, gb]), "p_adjust": p_adjust})
        rk.append(table.assign(scope=scope))
        strings[scope], mats[scope], blocks[scope] = ranking, pmat, mat
    ranking_df = pd.concat(rk, ignore_index=True)[RANKING_COLUMNS] if rk else pd.DataFrame(columns=RANKING_COLUMNS)
    return BlockedTests(pd.DataFrame(om, columns=OMNIBUS_COLUMNS), pd.DataFrame(ph, columns=POSTHOC_COLUMNS), ranking_df,
                        strings, mats, blocks)


def group_tests(values: pd.DataFrame, *, reading: str, strategies: list[str], n_values: list[int], kept: set[str],
                alpha: float, p_adjust: str) -> GroupTests:
    """Shapiro-Wilk per group, Kruskal-Wallis, Dunn and the ranking of the n values of each strategy."""
    shap = shapiro_table(values, group_cols=["method", "strategy", "n"], value_col="value", alpha=alpha) if len(values) else pd.DataFrame()
    kw_rows, dunn_rows, rank_rows, gaps = [], [], [], []
    ranking_strings: dict[str, str] = {}
    groups_by: dict[str, dict[int, np.ndarray]] = {}
    matrices: dict[str, pd.DataFrame] = {}
    coev = values[values["method"] == "coevolution"]
    for strategy in strategies:
        sub = coev[coev["strategy"] == strategy]
        groups = {int(n): g["value"].to_numpy(np.float64) for n, g in sub.groupby("n", sort=True)}
        groups_by[strategy] = groups
        absent = [n for n in n_values if int(n) not in groups]
        if absent:
            gaps.append(f"{strategy}: no usable run for n = {absent}; they are left out of its tests")
        h, p, dof = kruskal(groups)
        kw_rows.append(
            {
                "strategy": strategy,
                "n_groups": len(groups),
                "n_obs": int(sum(len(v) for v in groups.values())),
                "H": h,
                "dof": dof,
                "p": p,
                "significant": (None if not np.isfinite(p) else bool(p < alpha)),
                "passes_threshold": strategy in kept,
            }
        )
        if len(groups) < 2:
            gaps.append(f"{strategy}: fewer than 2 n values with data; no Dunn test or ranking")
            continue
        table, pmat, ranking = rank_groups(groups, p_adjust=p_adjust, alpha=alpha)
        raw = dunn({g: groups[g] for g in pmat.index}, p_adjust="none")
        matrices[strategy] = pmat
        dunn_rows.append(pairwise_long(pmat, raw).assign(strategy=strategy, p_adjust=p_adjust))
        rank_rows.append(table.rename(columns={"group": "n"}).assign(strategy=strategy, passes_threshold=strategy in kept))
        ranking_strings[strategy] = ranking
    dunn_df = pd.concat(dunn_rows, ignore_index=True) if dunn_rows else pd.DataFrame(columns=["strategy", "group_a", "group_b", "p_adjusted", "p_raw", "p_adjust"])
    if len(dunn_df):
        dunn_df = dunn_df[["strategy", "group_a", "group_b", "p_raw", "p_adjusted", "p_adjust"]]
    ranking_df = pd.concat(rank_rows, ignore_index=True) if rank_rows else pd.DataFrame(columns=["strategy", "n", "n_obs", "median", "mean", "letters", "position", "passes_threshold"])
    if len(ranking_df):
        ranking_df = ranking_df[["strategy", "position", "n", "n_obs", "median", "mean", "letters", "passes_threshold"]]
    scopes = {s: coev[coev["strategy"] == s] for s in strategies}
    blocked = blocked_tests(coev, scopes=scopes, group_col="n", block_cols=["seed", "generation"], alpha=alpha,
                            p_adjust=p_adjust, name="n")
    return GroupTests(reading=reading, values=values, shapiro=shap, kruskal=pd.DataFrame(kw_rows), dunn=dunn_df,
                      ranking=ranking_df, ranking_strings=ranking_strings, groups=groups_by, dunn_matrices=matrices, gaps=gaps,
                      blocked=blocked)


@dataclass
class Analysis:
    """Every table of the statistics step; ``gaps`` lists what was missing or could not be computed."""

    config: StudyConfig
    results_dir: Path
    threshold_m: float
    alpha: float
    p_adjust: str
    collected: Collected
    thresholds: pd.DataFrame  # per (strategy, n): every reading of the threshold (stats.threshold)
    threshold_tests: pd.DataFrame  # runs reaching it compared between strategies, (n, seed) blocks
    shapiro_final: pd.DataFrame
    kruskal: pd.DataFrame
    dunn: pd.DataFrame  # strategy group_a group_b p_adjusted p_raw
    ranking: pd.DataFrame  # strategy group(n) n_obs median mean letters position
    ranking_strings: dict[str, str]
    groups: dict[str, dict[int, np.ndarray]]  # strategy -> n -> final values
    dunn_matrices: dict[str, pd.DataFrame]
    robustness: pd.DataFrame | None
    robustness_summary: pd.DataFrame | None
    robustness_tests: pd.DataFrame | None
    sam_roles: dict[str, str]  # label -> coevolution | afpo | published | user
    same_bodies: frozenset[frozenset[str]] = frozenset()  # pairs of robustness SAMs with every site's material equal
    readings: dict[str, GroupTests] = field(default_factory=dict)  # stats.samples, in the config's order
    final_tests: GroupTests | None = None  # the final reading's tests (also when stats.samples leaves it out)
    strategy_tests: StrategyTests | None = None  # the strategies compared, unblocked and blocked
    methods_bodies: pd.DataFrame | None = None  # methods_robustness/bodies.tsv: every run's best SAM, per-body means
    methods_tests: pd.DataFrame | None = None  # stats.methods.methods_table of those bodies
    versus: pd.DataFrame | None = None  # stats.compare_with: per n, this study against the other
    environment_tests: pd.DataFrame | None = None  # environments: softcoevo.environments' tests.tsv
    gaps: list[str] = field(default_factory=list)
    measure: Measure = PAPER  # the study's reading (physics.reading): the threshold claims, the robustness metric
    robustness_metrics: tuple[str, ...] = METRICS  # the robustness tables' metrics, the study's reading first

    @property
    def robustness_metric(self) -> str:
        """The metric the robustness claims read: the study's reading where robustness.tsv has it."""
        return self.robustness_metrics[0]


@dataclass
class StrategyTests:
    """The strategies compared on their runs' final best fitness: the paper's kind of test (Kruskal-Wallis,
    Dunn; runs as independent samples) beside Friedman and Conover with (n, seed) as the block."""

    kruskal: pd.DataFrame  # scope test k n_obs statistic p
    dunn: pd.DataFrame  # scope test group_a group_b p_raw p_adjusted p_adjust
    blocked: BlockedTests
    seeds: BlockedTests | None = None  # the seed as the unit: each seed's mean over its n values, Friedman and Conover


SEED_SCOPE = "strategies (seed means)"
"""The scope of the strategies' comparison with the seed as the unit (strategies.tsv, strategies_posthoc.tsv)."""


def strategy_tests(values: pd.DataFrame, *, strategies: list[str], alpha: float, p_adjust: str) -> StrategyTests:
    """Kruskal-Wallis + Dunn and Friedman + Conover between the strategies (every n pooled; blocks (n, seed))."""
    coev = values[values["method"] == "coevolution"]
    groups = {s: coev.loc[coev["strategy"] == s, "value"].to_numpy(np.float64) for s in strategies if (coev["strategy"] == s).any()}
    h, p, _ = kruskal(groups)
    kw = pd.DataFrame([{"scope": "strategies", "test": "kruskal", "k": len(groups), "n_obs": int(sum(len(v) for v in groups.values())),
                        "statistic": h, "p": p}])
    dunn_rows = []
    if len(groups) >= 2:
        adj, raw = dunn(groups, p_adjust=p_adjust), dunn(groups, p_adjust="none")
        dunn_rows = [pairwise_long(adj, raw).assign(scope="strategies", test="dunn", p_adjust=p_adjust)]
    cols = ["scope", "test", "group_a", "group_b", "p_raw", "p_adjusted", "p_adjust"]
    dunn_df = pd.concat(dunn_rows, ignore_index=True)[cols] if dunn_rows else pd.DataFrame(columns=cols)
    blocked = blocked_tests(coev, scopes={"strategies": coev}, group_col="strategy", block_cols=["n", "seed", "generation"],
                            alpha=alpha, p_adjust=p_adjust, name="")
    # the (n, seed) blocks are seed clusters (their runs share generation 0): one value per seed and strategy, its mean over n
    complete = block_matrix(coev, group_col="strategy", block_cols=["n", "seed", "generation"]).stack().rename("value").reset_index()
    means = complete.groupby(["seed", "strategy"], sort=True)["value"].mean().reset_index()
    return StrategyTests(kw, dunn_df, blocked, seed_unit_tests(means, scope=SEED_SCOPE, alpha=alpha, p_adjust=p_adjust))


def seed_unit_tests(means: pd.DataFrame, *, scope: str, alpha: float, p_adjust: str) -> BlockedTests:
    """The groups (column ``strategy``) compared with the seed as the unit (one ``value`` per seed and group):
    Friedman over the seeds, and for each pair the exact two-sided sign-flip test (``p_adjust`` across the
    pairs; softcoevo.stats.seeds) instead of Conover's t, whose p-values can fall far below what 10 seeds can
    show (a distribution-free paired test of 10 seeds cannot go below 2 / 2^10); letters from those pairs."""
    from itertools import combinations

    from softcoevo.stats.seeds import friedman_seeds, seed_matrix, seed_pairs
    from softcoevo.stats.tests import compact_letters, ranking_string

    mat = seed_matrix(means, group_col="strategy")
    k, b = mat.shape[1], len(mat)
    stat, p = friedman_seeds(mat)
    om = pd.DataFrame([{"scope": scope, "test": "sign_flip_exact" if k == 2 else "friedman", "blocks": b, "k": k,
                        "statistic": stat, "p": p}], columns=OMNIBUS_COLUMNS)
    if k < 2 or b < 2:
        return BlockedTests(om, pd.DataFrame(columns=POSTHOC_COLUMNS), pd.DataFrame(columns=RANKING_COLUMNS), {}, {}, {})
    ranks = mat.rank(axis=1)
    table = pd.DataFrame({"group": list(mat.columns), "n_blocks": b, "median": [float(mat[g].median()) for g in mat.columns],
                          "mean": [float(mat[g].mean()) for g in mat.columns],
                          "mean_rank": [float(ranks[g].mean()) for g in mat.columns]})
    table = table.sort_values(["median", "mean"], ascending=False, kind="stable").reset_index(drop=True)
    order = table["group"].tolist()
    pairs = seed_pairs(mat, list(combinations(order, 2)), alternative="two-sided", p_adjust=p_adjust)
    pmat = pd.DataFrame(np.ones((k, k)), index=order, columns=order)
    for r in pairs.itertuples():
        pmat.loc[r.a, r.b] = pmat.loc[r.b, r.a] = r.p_adjusted
    letters = compact_letters(order, pmat, alpha=alpha)
    table["letters"] = [letters[g] for g in order]
    table["position"] = np.arange(1, k + 1)
    ph = pd.DataFrame({"scope": scope, "test": "sign_flip_exact", "group_a": pairs["a"], "group_b": pairs["b"],
                       "p_raw": pairs["p_raw"], "p_adjusted": pairs["p_adjusted"], "p_adjust": p_adjust}, columns=POSTHOC_COLUMNS)
    return BlockedTests(om, ph, table.assign(scope=scope)[RANKING_COLUMNS], {scope: ranking_string(order, letters, name="")},
                        {scope: pmat}, {scope: mat})


def _run_seeds(results_dir: Path, strategy: str, n: int) -> list[int]:
    """The seeds of the runs a results directory (or published folder) holds for (strategy, n)."""
    import re

    base = layout.coevolution_run_dir(results_dir, strategy, n, 0).parent
    seeds = {int(m.group(1)) for p in base.glob(f"seed*/{layout.GENERATIONS_TSV}*") if (m := re.fullmatch(r"seed(\d+)", p.parent.name))}
    return sorted(seeds)


def compare_independent(x: np.ndarray, y: np.ndarray) -> dict[str, Any]:
    """Mann-Whitney U of two independent samples: U, two-sided p, one-sided p (x greater) and the method,
    the exact distribution when there are no ties (10 vs 10 runs: the normal approximation is coarse)."""
    from scipy.stats import mannwhitneyu

    method = "exact" if len(np.unique(np.concatenate([x, y]))) == len(x) + len(y) else "asymptotic"
    two = mannwhitneyu(x, y, alternative="two-sided", method=method)
    return {"U": float(two.statistic), "p_two_sided": float(two.pvalue),
            "p_greater": float(mannwhitneyu(x, y, alternative="greater", method=method).pvalue), "method": method}


def versus_table(ours: Collected, other_dir: Path, *, strategy: str, n_values: list[int], p_adjust: str) -> pd.DataFrame:
    """Per n: final best fitness of this study's runs against the other study's (two-sided and one-sided
    Mann-Whitney U; independent runs), p-values adjusted across n."""
    from statsmodels.stats.multitest import multipletests

    rows = []
    for n in n_values:
        seeds = _run_seeds(other_dir, strategy, int(n))
        theirs = collect_runs(other_dir, strategies=[strategy], n_values=[n], seeds=seeds).finals if seeds else None
        x = ours.finals[(ours.finals["strategy"] == strategy) & (ours.finals["n"] == int(n))]["final_best_fitness"].to_numpy()
        y = theirs["final_best_fitness"].to_numpy() if theirs is not None else np.array([])
        if len(x) == 0 or len(y) == 0:
            continue
        rows.append({"strategy": strategy, "n": int(n), "runs": len(x), "runs_other": len(y), "median": float(np.median(x)),
                     "median_other": float(np.median(y)), **compare_independent(x, y)})
    df = pd.DataFrame(rows, columns=["strategy", "n", "runs", "runs_other", "median", "median_other", "U", "p_two_sided",
                                     "p_greater", "method", "p_greater_adjusted"])
    if len(df):
        ps = df["p_greater"].to_numpy()
        df["p_greater_adjusted"] = ps if p_adjust == "none" else multipletests(ps, method=p_adjust)[1]
    return df


def analyse(results_dir: str | Path, *, config: StudyConfig) -> Analysis:
    """Run every statistic the study config asks for on ``results_dir``."""
    results_dir = Path(results_dir)
    coev, st = config.coevolution, config.stats
    measure = measure_of(config)
    alpha = float(st.alpha)
    p_adjust = st.p_adjust
    thr = threshold_metres(float(st.threshold_voxel_lengths))
    collected = collect_runs(
        results_dir,
        strategies=coev.strategies,
        n_values=coev.n_values,
        seeds=coev.seeds,
        afpo_seeds=config.afpo.seeds,
        coevolution_generations=coev.generations,
        afpo_generations=config.afpo.generations,
    )
    gaps = list(collected.gaps)
    keys = ["strategy", "n"]
    thresholds = (threshold_table(collected.curves, threshold_m=thr)
                  .merge(curve_peaks(collected.curves), on=keys, how="left")
                  .merge(runs_reaching(collected.finals, threshold_m=thr), on=keys, how="left"))
    threshold_tests = reach_tests(collected.finals, threshold_m=thr, strategies=list(coev.strategies), p_adjust=p_adjust)
    kept = set(strategies_reaching(thresholds))
    order = layout.stats_readings(st.samples)  # also names the tables (layout.stats_tables)
    tests = {
        r: group_tests(reading_values(collected, r), reading=r, strategies=list(coev.strategies), n_values=list(coev.n_values),
                       kept=kept, alpha=alpha, p_adjust=p_adjust)
        for r in dict.fromkeys(["final", *order])  # final always: shapiro_final, kruskal, dunn, ranking are its tables
    }
    final = tests["final"]
    gaps += final.gaps
    readings = {r: tests[r] for r in order}

    rob_dir = layout.robustness_dir(results_dir)
    rob = rob_sum = rob_tests = None
    same: frozenset[frozenset[str]] = frozenset()
    rob_metrics = METRICS
    roles: dict[str, str] = {}
    try:
        rob = read_robustness(rob_dir / layout.ROBUSTNESS_TSV)
    except (FileNotFoundError, ValueError) as exc:
        gaps.append(str(exc))
    if rob is not None:
        try:
            sams = read_sams_json(rob_dir / layout.SAMS_JSON)
        except (ValueError, json.JSONDecodeError) as exc:
            gaps.append(f"{rob_dir / layout.SAMS_JSON}: {exc}")
            sams = {}
        for label in dict.fromkeys(rob["sam"].tolist()):
            roles[label] = str(sams.get(label, {}).get("role", label if label in ("coevolution", "afpo") else "user"))
        same = _same_bodies(sams)
        rob_metrics = metrics_for(rob, measure.name) if not measure.is_paper else METRICS
        if not measure.is_paper and measure.name != "corner_rise" and rob_metrics[0] != measure.name:  # the corner: displacement_z
            gaps.append(f"{rob_dir / layout.ROBUSTNESS_TSV}: no column {measure.name!r} (the study's reading); the robustness "
                        "claims read displacement_yz")
        rob_sum = summary_table(rob, alpha=alpha, metrics=rob_metrics)
        if rob["sam"].nunique() >= 2:
            rob_tests = pairwise_table(rob, metrics=rob_metrics)
        else:
            gaps.append(f"{rob_dir / layout.ROBUSTNESS_TSV}: only one SAM ({rob['sam'].iloc[0]!r}); no paired test")
    methods_bodies = methods_tests = None
    if config.methods_robustness.enabled:
        from softcoevo.stats.methods import COLUMNS, methods_metrics, methods_table, read_bodies

        methods_tests = pd.DataFrame(columns=COLUMNS)  # written (empty) also when the bodies are missing: a gap says why

        path = layout.methods_robustness_dir(results_dir) / layout.METHODS_BODIES_TSV
        try:
            methods_bodies = read_bodies(path)
        except (FileNotFoundError, ValueError) as exc:
            gaps.append(f"{exc} (softcoevo methods-robustness); no comparison of the methods' runs")
        if methods_bodies is not None:
            methods_tests = methods_table(methods_bodies, strategies=list(coev.strategies), reference=config.robustness.strategy,
                                          margin_fraction=config.methods_robustness.equivalence_margin,
                                          metrics=methods_metrics(methods_bodies, measure.name))
    versus = None
    other = st.compare_with
    if other is not None:
        other_dir = Path(other.results)
        if not other_dir.is_dir():
            gaps.append(f"stats.compare_with: {str(other_dir)!r} is not a directory; no comparison")
        else:
            versus = versus_table(collected, other_dir, strategy="NF", n_values=list(coev.n_values), p_adjust=p_adjust)
    environment_tests = None
    if config.environments is not None:
        path = layout.environments_dir(results_dir) / f"{layout.ENVIRONMENT_TESTS}.tsv"
        if layout.locate(path) is None:
            gaps.append(f"{path}: missing (softcoevo environments); no environment claim")
        else:
            environment_tests = read_tsv(path)
    return Analysis(
        versus=versus,
        environment_tests=environment_tests,
        config=config,
        results_dir=results_dir,
        threshold_m=thr,
        alpha=alpha,
        p_adjust=p_adjust,
        collected=collected,
        thresholds=thresholds,
        threshold_tests=threshold_tests,
        shapiro_final=final.shapiro,
        kruskal=final.kruskal,
        dunn=final.dunn,
        ranking=final.ranking,
        ranking_strings=final.ranking_strings,
        groups=final.groups,
        dunn_matrices=final.dunn_matrices,
        robustness=rob,
        robustness_summary=rob_sum,
        robustness_tests=rob_tests,
        sam_roles=roles,
        same_bodies=same,
        readings=readings,
        final_tests=final,
        methods_bodies=methods_bodies,
        methods_tests=methods_tests,
        strategy_tests=strategy_tests(final.values, strategies=list(coev.strategies), alpha=alpha, p_adjust=p_adjust),
        gaps=gaps,
        measure=measure,
        robustness_metrics=rob_metrics,
    )


def _same_bodies(sams: dict[str, dict]) -> frozenset[frozenset[str]]:
    """The pairs of sams.json's SAMs that are one body (the same material at every site): their paired
    differences are all zero under the same offset sets, so a robustness test between them compares a body
    with itself (the bending task's fittest coevolved and AFPO SAMs can both be the filled interior)."""
    labels = [k for k, v in sams.items() if isinstance(v.get("materials"), list)]
    return frozenset(frozenset((a, b)) for i, a in enumerate(labels) for b in labels[i + 1:]
                     if sams[a]["materials"] == sams[b]["materials"] and sams[a].get("dims") == sams[b].get("dims"))
