"""The claims table: each claim of the paper, our numbers, p-values and a verdict (summary.md).

Verdicts are one of ``supported``, ``not supported`` and ``not testable at this scale``; the last is
used when the data needed is absent, or when even perfectly separated data of our sample sizes could
not reach significance (so a non-significant result says nothing). A claim that is about another
measurement than the study makes gets ``not applicable``: the paper's threshold claims in a study whose
fitness is not the paper's corner rise (softcoevo.stats.measure; docs/statistics.md).
"""

from __future__ import annotations

from dataclasses import dataclass
from math import comb

import numpy as np
import pandas as pd

from softcoevo.stats.analysis import SEED_SCOPE, Analysis, GroupTests
from softcoevo.stats.groups import LATTICE_M
from softcoevo.stats.tests import expected_relations, ideal_ranking_reproducible, observed_relation, parse_ranking

SUPPORTED = "supported"
NOT_SUPPORTED = "not supported"
NOT_TESTABLE = "not testable at this scale"
NOT_APPLICABLE = "not applicable"

PAPER_STRATEGIES: tuple[str, ...] = ("NF", "NW", "NFW", "NR")
PAPER_RANKING = "2 > 3 = 5 > 1 > 10"
"""NF ranking of the paper: n=2 > (n=3 = n=5) > n=1 > n=10 (Dunn, p < 0.05)."""

VALUE_NAMES: dict[str, str] = {
    "final": "final best fitness",
    "pooled": "best-ever fitness of every generation pooled over runs",
    "auc": "mean best-ever fitness over generations",
}
"""What the n-group claims test under each reading of "all the data collected" (stats.samples)."""

READING_INDEPENDENT: frozenset[str] = frozenset({"threshold", "threshold_interval", "threshold_median", "threshold_runs",
                                                 "normality_robustness", "versus"})
"""Claims whose verdict does not depend on the reading (with every ``robustness_*`` claim): the threshold rule
reads the mean best-ever curve, which every reading shares, and the robustness claims read robustness.tsv."""

READING_TITLES: dict[str, str] = {
    "final": "final",
    "pooled": "pooled (pseudo-replicated)",
    "auc": "auc",
}


@dataclass(frozen=True)
class Claim:
    """One row of the claims table."""

    key: str
    claim: str
    numbers: str
    p_values: str
    verdict: str
    note: str = ""
    p: float = float("nan")  # the p-value that decides the verdict (the largest a composite claim needs); nan without a test


def _fmt(x: float, unit: str = "") -> str:
    if x is None or not np.isfinite(x):
        return "n/a"
    return f"{x:.4g}{unit}"


def _p(x: float) -> str:
    if x is None or not np.isfinite(x):
        return "n/a"
    return f"{x:.3g}"


THRESHOLD_CLAIM = "NF is the only strategy reaching the displacement threshold"


def _threshold_verdict(states: dict[str, bool | None], missing: list[str]) -> tuple[str, str]:
    """The threshold claim's verdict from each strategy's state (True reaches, False stays below, None the
    reading cannot tell) and the strategies without runs; (verdict, what decided it)."""
    others = [s for s in PAPER_STRATEGIES if s != "NF" and states.get(s) is True]
    if "NF" in missing:
        return NOT_TESTABLE, f"no data for {', '.join(missing)}"
    if others:
        return NOT_SUPPORTED, f"also reached by {', '.join(others)}"
    if states["NF"] is False:
        return NOT_SUPPORTED, "NF does not reach the threshold"
    undecided = [s for s in PAPER_STRATEGIES if states.get(s) is None and s not in missing]
    if undecided:
        return NOT_TESTABLE, f"the reading cannot tell for {', '.join(undecided)}"
    if missing:
        return NOT_TESTABLE, f"no data for {', '.join(missing)}"
    return SUPPORTED, "NF only"


def _threshold_rows(a: Analysis) -> tuple[dict[str, pd.DataFrame], list[str]]:
    t = a.thresholds
    rows = {s: t[t["strategy"] == s] for s in PAPER_STRATEGIES if len(t) and (t["strategy"] == s).any()}
    return rows, [s for s in PAPER_STRATEGIES if s not in rows]


def _head(a: Analysis) -> str:
    return f"threshold {_fmt(a.threshold_m, ' m')} ({_fmt(a.threshold_m / LATTICE_M)} voxel lengths); "


def _not_applicable(a: Analysis, key: str, text: str) -> Claim | None:
    """The threshold claim ``key`` as not applicable where the study's reading is not the paper's; else None."""
    from softcoevo.stats.measure import threshold_not_applicable

    why = threshold_not_applicable(a.measure)
    if not why:
        return None
    return Claim(key, text, f"the study's fitness is {a.measure.describe}; no threshold is read", "—", NOT_APPLICABLE, why)


def _unit(metric: str) -> str:
    """The unit of a robustness metric: a reading's (softcoevo.physics.readings.UNITS), metres for a displacement."""
    from softcoevo.physics.readings import UNITS

    return f" {UNITS.get(metric, 'm')}"


def claim_threshold(a: Analysis) -> Claim:
    """The paper's rule: NF is the only strategy whose mean best curve reaches the threshold (for some n)."""
    text = f"{THRESHOLD_CLAIM} (mean best curve, the paper's rule)"
    if (na := _not_applicable(a, "threshold", text)) is not None:
        return na
    rows, missing = _threshold_rows(a)
    states = {s: bool(r["reaches"].any()) for s, r in rows.items()}
    parts = [f"{s}: peak {_fmt(float(r['peak_mean_best_m'].max()), ' m')} ({_fmt(float(r['peak_mean_best_m'].max()) / LATTICE_M)} vl)"
             f"{' reaches' if states[s] else ''}" for s, r in rows.items()]
    verdict, why = _threshold_verdict(states, missing)
    seeds = sorted(set(a.thresholds["n_seeds"].tolist())) if len(a.thresholds) else []
    note = f"{why}; mean over {', '.join(map(str, seeds)) or 0} seeds per (strategy, n); descriptive rule, no test"
    return Claim("threshold", text, _head(a) + "; ".join(parts), "—", verdict, note)


def claim_threshold_interval(a: Analysis) -> Claim:
    """The mean curve with its 95 % t-interval: a strategy reaches when the lower bound does, stays below
    when the upper bound never reaches, and is undecided in between."""
    text = f"{THRESHOLD_CLAIM} (mean best curve with its 95 % t-interval)"
    if (na := _not_applicable(a, "threshold_interval", text)) is not None:
        return na
    rows, missing = _threshold_rows(a)
    thr = a.threshold_m
    states: dict[str, bool | None] = {}
    parts = []
    for s, r in rows.items():
        low, high = float(r["peak_ci_low_m"].max()), float(r["peak_ci_high_m"].max())
        states[s] = True if low >= thr else (False if np.isfinite(high) and high < thr else None)
        word = {True: "reaches", False: "stays below", None: "interval spans it"}[states[s]]
        parts.append(f"{s}: peak lower bound {_fmt(low, ' m')}, peak upper bound {_fmt(high, ' m')} ({word})")
    verdict, why = _threshold_verdict(states, missing)
    return Claim("threshold_interval", text, _head(a) + "; ".join(parts),
                 "—", verdict, f"{why}; per generation the interval over seeds (docs/statistics.md), its bounds' peaks over n")


def claim_threshold_median(a: Analysis) -> Claim:
    """The median curve over seeds instead of the mean (robust to a few gap-body runs)."""
    text = f"{THRESHOLD_CLAIM} (median best curve)"
    if (na := _not_applicable(a, "threshold_median", text)) is not None:
        return na
    rows, missing = _threshold_rows(a)
    states = {s: bool(float(r["peak_median_m"].max()) >= a.threshold_m) for s, r in rows.items()}
    parts = [f"{s}: peak {_fmt(float(r['peak_median_m'].max()), ' m')}{' reaches' if states[s] else ''}" for s, r in rows.items()]
    verdict, why = _threshold_verdict(states, missing)
    return Claim("threshold_median", text, _head(a) + "; ".join(parts), "—", verdict,
                 f"{why}; descriptive rule, no test")


def claim_threshold_runs(a: Analysis) -> Claim:
    """Per run: NF's runs reach the threshold more often than each other strategy's. The verdict reads the
    tests with the seed as the unit (each seed's share of its runs reaching it; exact one-sided sign-flip
    tests, adjusted across the comparisons; softcoevo.stats.seeds); the exact McNemar tests and Cochran's Q
    over the (n, seed) blocks stand beside them (those blocks are seed clusters, not independent)."""
    from softcoevo.stats.threshold import SEED_TESTS

    text = (f"{THRESHOLD_CLAIM} (per run: NF's runs reach it more often than every other strategy's; the seed as the unit, "
            f"exact sign-flip tests of each seed's share of runs reaching it, {a.p_adjust}, p < {a.alpha}; exact McNemar "
            "on the (n, seed) blocks beside it)")
    if (na := _not_applicable(a, "threshold_runs", text)) is not None:
        return na
    rows, missing = _threshold_rows(a)
    parts = [f"{s}: {int(r['runs_reaching'].sum())} of {int(r['runs'].sum())} runs" for s, r in rows.items()]
    t = a.threshold_tests
    pairs = t[t["test"] == "mcnemar_exact_greater"] if len(t) else t
    seed_pairs = t[t["test"] == SEED_TESTS[1]] if len(t) else t
    if "NF" in missing or len(pairs) == 0:
        return Claim("threshold_runs", text, _head(a) + "; ".join(parts), "—", NOT_TESTABLE,
                     f"no data for {', '.join(missing) or 'a second strategy'}: no comparison between strategies")
    q = t[t["test"] == "cochran_q"].iloc[0]
    blocks_pv = (f"(n, seed) blocks: Cochran's Q={_fmt(q['statistic'])} ({int(q['blocks'])} blocks), p={_p(q['p_raw'])}; "
                 f"McNemar ({a.p_adjust}): " + "; ".join(f"NF vs {r.strategy_b}: {int(r.only_a)}:{int(r.only_b)} discordant, "
                                                         f"{_p(r.p_adjusted)}" for r in pairs.itertuples()))
    if len(seed_pairs) == 0:  # fewer than two seeds: only the blocks can be read
        return Claim("threshold_runs", text, _head(a) + "; ".join(parts), blocks_pv, NOT_TESTABLE,
                     "fewer than 2 seeds with every strategy's runs: no test with the seed as the unit")
    fr = t[t["test"] == SEED_TESTS[0]].iloc[0]
    seed_pv = (f"seed as the unit ({int(fr['blocks'])} seeds): Friedman p={_p(fr['p_raw'])}; sign-flip ({a.p_adjust}): "
               + "; ".join(f"NF vs {r.strategy_b}: higher in {int(r.only_a)}, lower in {int(r.only_b)} seeds, {_p(r.p_adjusted)}"
                           for r in seed_pairs.itertuples()))
    pv = seed_pv + "; " + blocks_pv
    weaker = [r.strategy_b for r in seed_pairs.itertuples() if not r.p_adjusted < a.alpha]
    p_claim = float(seed_pairs["p_adjusted"].max())
    if missing:
        return Claim("threshold_runs", text, _head(a) + "; ".join(parts), pv, NOT_TESTABLE, f"no data for {', '.join(missing)}", p_claim)
    blocks_weaker = [r.strategy_b for r in pairs.itertuples() if not r.p_adjusted < a.alpha]
    note = "NF more often than every other strategy" if not weaker else f"not more often than {', '.join(weaker)}"
    note += " (the seed as the unit"
    note += ")" if set(weaker) == set(blocks_weaker) else f"; over the (n, seed) blocks: not more often than {', '.join(blocks_weaker) or 'none'})"
    return Claim("threshold_runs", text, _head(a) + "; ".join(parts), pv, NOT_SUPPORTED if weaker else SUPPORTED,
                 note + "; only complete blocks count (every strategy's run of that n and seed present)", p_claim)


THRESHOLD_KEYS: tuple[str, ...] = ("threshold", "threshold_interval", "threshold_median", "threshold_runs")
"""The claims table's readings of the threshold claim, in its order."""


def threshold_disagreement(claims: list[Claim]) -> str:
    """A plain sentence when the threshold readings give different verdicts; empty when they agree."""
    got = [(c.claim[len(THRESHOLD_CLAIM):].strip(" ()").split(";")[0], c.verdict) for c in claims if c.key in THRESHOLD_KEYS]
    if len({v for _, v in got}) <= 1:
        return ""
    return ("The readings of the threshold claim disagree: " + "; ".join(f"{r}: **{v}**" for r, v in got) + ". The paper's "
            "rule reads the mean curve only; the per-run reading and the median are not moved by a few runs far from the rest.")


def _reading_key(base: str, reading: str) -> str:
    """Claim keys of the final reading keep their names; other readings add theirs (``ranking_pooled``)."""
    if reading == "final":
        return "normality_final" if base == "normality" else base
    return f"{base}_{reading}"


def _pseudo_note(t: GroupTests, strategy: str) -> str:
    """The pooled reading's warning: its values are not independent, so its p-values are too small."""
    if t.reading != "pooled":
        return ""
    sub = t.values[(t.values["method"] == "coevolution") & (t.values["strategy"] == strategy)]
    runs = sub.groupby("n")["seed"].nunique()
    per = sorted(set(sub.groupby("n").size().tolist()))
    return (f"pseudo-replicated: {per} values per group from {sorted(set(runs.tolist()))} runs, treated as independent "
            "although the generations of one run are not; ")


def claim_normality(a: Analysis, t: GroupTests, *, strategy: str = "NF") -> Claim:
    """The NF group values are not normal (Shapiro-Wilk p < alpha) under the reading ``t``."""
    sh = t.shapiro
    key = _reading_key("normality", t.reading)
    text = f"{strategy} {VALUE_NAMES[t.reading]} is not normally distributed (Shapiro-Wilk p < {a.alpha})"
    if sh is None or sh.empty:
        return Claim(key, text, "no runs", "—", NOT_TESTABLE, "no final fitness values")
    sub = sh[(sh["method"] == "coevolution") & (sh["strategy"] == strategy)]
    testable = sub[np.isfinite(sub["p"].astype(float))]
    if testable.empty:
        return Claim(key, text, f"{len(sub)} groups, each under 3 distinct values", "—", NOT_TESTABLE,
                     "Shapiro-Wilk needs at least 3 non-identical values per group")
    rej = int(testable["normality_rejected"].astype(bool).sum())
    ps = "; ".join(f"n={int(r.n)}: {_p(r.p)}" for r in testable.itertuples())
    verdict = SUPPORTED if rej == len(sub) else NOT_SUPPORTED
    if len(testable) < len(sub):
        verdict = NOT_TESTABLE if rej == len(testable) else NOT_SUPPORTED
    note = "with few runs per group Shapiro-Wilk has little power" if t.reading != "pooled" else (
        _pseudo_note(t, strategy) + "with so many values Shapiro-Wilk rejects even slight departures from normality")
    return Claim(key, text, f"normality rejected in {rej} of {len(testable)} testable groups ({len(sub)} groups)", ps, verdict, note,
                 float(testable["p"].astype(float).max()))


def claim_normality_final(a: Analysis, *, strategy: str = "NF") -> Claim:
    """Final best fitness values are not normal (Shapiro-Wilk p < alpha) for the NF groups."""
    return claim_normality(a, a.readings.get("final") or _final_tests(a), strategy=strategy)


def _final_tests(a: Analysis) -> GroupTests:
    """The final reading's tests as the Analysis holds them (also when stats.samples leaves it out)."""
    if a.final_tests is not None:
        return a.final_tests
    return GroupTests(reading="final", values=a.collected.finals, shapiro=a.shapiro_final, kruskal=a.kruskal, dunn=a.dunn,
                      ranking=a.ranking, ranking_strings=a.ranking_strings, groups=a.groups, dunn_matrices=a.dunn_matrices)



def _compare_relations(rel: dict, groups: dict, pmat, *, alpha: float) -> tuple[list[str], list[str], list[str]]:
    """The claimed relations of a ranking against the observed ones (one post hoc p-value matrix): the
    mismatched relations, those the data contradict (the other way round), and each pair's p-value."""
    mismatched, contradicted, pairs = [], [], []
    for (x, y), want in rel.items():
        got = observed_relation(x, y, groups, pmat, alpha=alpha)
        pairs.append(f"{x} vs {y}: {_p(float(pmat.loc[x, y]))}")
        if got != want:
            mismatched.append(f"{x}{want}{y} (ours {x}{got}{y})")
            if got != "=":
                contradicted.append(f"{x}{got}{y}")
    return mismatched, contradicted, pairs

def claim_ranking(a: Analysis, t: GroupTests | None = None, *, strategy: str = "NF", ranking: str = PAPER_RANKING) -> Claim:
    """The paper's ranking of n for NF, checked pair by pair against Dunn's test (under the reading ``t``)."""
    t = _final_tests(a) if t is None else t
    key = _reading_key("ranking", t.reading)
    text = f"{strategy} ranking n={ranking.replace(' > ', ' > n=').replace(' = ', ' = n=')} (Dunn, p < {a.alpha})"
    if t.reading != "final":
        text += f" on the {VALUE_NAMES[t.reading]}"
    tiers = parse_ranking(ranking)
    wanted = [g for tier in tiers for g in tier]
    groups = t.groups.get(strategy, {})
    absent = [g for g in wanted if g not in groups]
    if absent:
        return Claim(key, text, f"no runs for n = {absent}", "—", NOT_TESTABLE,
                     f"n values {absent} are not in the config or have no usable run")
    pmat = t.dunn_matrices[strategy]
    ours = t.ranking_strings.get(strategy, "")
    rk = t.ranking[t.ranking["strategy"] == strategy]
    letters = ", ".join(f"n={int(r.n)} {r.letters} (median {_fmt(r.median)})" for r in rk.itertuples())
    rel = expected_relations(tiers)
    mismatched, contradicted, pairs = _compare_relations(rel, groups, pmat, alpha=a.alpha)
    strict = [(x, y) for (x, y), want in rel.items() if want == ">"]
    agree = sum(1 for x, y in strict if np.median(groups[x]) > np.median(groups[y]))
    sizes = {g: int(np.isfinite(groups[g]).sum()) for g in wanted}
    kw = t.kruskal[t.kruskal["strategy"] == strategy]
    kw_txt = f"Kruskal-Wallis H={_fmt(float(kw['H'].iloc[0]))}, p={_p(float(kw['p'].iloc[0]))}" if len(kw) else ""
    runs_word = "runs" if t.reading != "pooled" else "values"
    numbers = (f"ours: {ours}; letters: {letters}; {runs_word} per n: {sorted(set(sizes.values()))}; medians ordered as "
               f"claimed in {agree} of {len(strict)} claimed '>' pairs")
    pv = f"{kw_txt}; Dunn ({a.p_adjust}): " + "; ".join(pairs)
    note = "" if (strategy in set(a.thresholds.loc[a.thresholds["reaches"], "strategy"]) or not a.measure.is_paper) else \
        f"{strategy} does not reach the threshold; "
    note += _pseudo_note(t, strategy)
    p_claim = max((float(pmat.loc[x, y]) for x, y in strict), default=float("nan"))  # every claimed '>' must be significant
    if not mismatched:
        return Claim(key, text, numbers, pv, SUPPORTED, note + "every pair as claimed", p_claim)
    if contradicted:
        return Claim(key, text, numbers, pv, NOT_SUPPORTED, note + "significant in another direction: " + ", ".join(contradicted), p_claim)
    if not ideal_ranking_reproducible(tiers, sizes, p_adjust=a.p_adjust, alpha=a.alpha):
        return Claim(key, text, numbers, pv, NOT_TESTABLE,
                     note + f"even perfectly separated groups of {sorted(set(sizes.values()))} {runs_word} could not reach "
                     f"p < {a.alpha} for every claimed '>' with Dunn ({a.p_adjust}); not matched: " + ", ".join(mismatched), p_claim)
    return Claim(key, text, numbers, pv, NOT_SUPPORTED, note + "not matched: " + ", ".join(mismatched), p_claim)


def claim_ranking_blocked(a: Analysis, t: GroupTests | None = None, *, strategy: str = "NF", ranking: str = PAPER_RANKING) -> Claim:
    """The paper's ranking of n checked against Conover's post hoc test of a Friedman design with the seed as
    the block (docs/statistics.md): the same pairs and verdict rule as :func:`claim_ranking`."""
    from softcoevo.stats.blocked import ideal_blocked_reproducible

    t = _final_tests(a) if t is None else t
    key = _reading_key("ranking_blocked", t.reading)
    text = (f"{strategy} ranking n={ranking.replace(' > ', ' > n=').replace(' = ', ' = n=')} with the seed as the block "
            f"(Friedman, Conover's post hoc, p < {a.alpha})")
    if t.reading != "final":
        text += f" on the {VALUE_NAMES[t.reading]}"
    tiers = parse_ranking(ranking)
    wanted = [g for tier in tiers for g in tier]
    b = t.blocked
    mat = b.blocks.get(strategy) if b is not None else None
    absent = [g for g in wanted if mat is None or g not in mat.columns]
    if absent or mat is None or len(mat) < 2:
        return Claim(key, text, f"no complete seed blocks for n = {absent or wanted}", "—", NOT_TESTABLE,
                     "a block needs a usable run of every n of that seed")
    pmat = b.matrices[strategy]
    groups = {g: mat[g].to_numpy() for g in mat.columns}
    rel = expected_relations(tiers)
    mismatched, contradicted, pairs = _compare_relations(rel, groups, pmat, alpha=a.alpha)
    strict = [(x, y) for (x, y), want in rel.items() if want == ">"]
    om = b.omnibus[b.omnibus["scope"] == strategy].iloc[0]
    rk = b.ranking[b.ranking["scope"] == strategy]
    letters = ", ".join(f"n={r.group} {r.letters} (mean rank {_fmt(r.mean_rank)})" for r in rk.itertuples())
    blocks_word = "blocks (seeds)" if t.reading != "pooled" else "blocks (seed x generation)"
    numbers = f"ours: {b.ranking_strings[strategy]}; letters: {letters}; {len(mat)} complete {blocks_word}"
    pv = f"Friedman chi2={_fmt(om['statistic'])}, p={_p(om['p'])}; Conover ({a.p_adjust}): " + "; ".join(pairs)
    note = _pseudo_note(t, strategy)
    p_claim = max((float(pmat.loc[x, y]) for x, y in strict), default=float("nan"))
    if not mismatched:
        return Claim(key, text, numbers, pv, SUPPORTED, note + "every pair as claimed", p_claim)
    if contradicted:
        return Claim(key, text, numbers, pv, NOT_SUPPORTED, note + "significant in another direction: " + ", ".join(contradicted), p_claim)
    if not ideal_blocked_reproducible(tiers, len(mat), p_adjust=a.p_adjust, alpha=a.alpha):
        return Claim(key, text, numbers, pv, NOT_TESTABLE,
                     note + f"even {len(mat)} blocks each ordered exactly as claimed could not reach p < {a.alpha} for every "
                     f"claimed '>' with Conover ({a.p_adjust}); not matched: " + ", ".join(mismatched), p_claim)
    return Claim(key, text, numbers, pv, NOT_SUPPORTED, note + "not matched: " + ", ".join(mismatched), p_claim)


def _role_label(a: Analysis, role: str) -> str | None:
    for label, r in a.sam_roles.items():
        if r == role:
            return label
    return None


def _not_at_rest(a: Analysis, labels: list[str]) -> str:
    """Where robustness.tsv records rest: how many sets of each SAM were not at rest when read (left out like
    diverged ones); empty for the paper's table."""
    s = a.robustness_summary
    if s is None or "n_not_at_rest" not in s.columns:
        return ""
    first = s.drop_duplicates("sam").set_index("sam")
    return ("; not at rest when read (left out like diverged sets): " +
            ", ".join(f"{x} {int(first.loc[x, 'n_not_at_rest'])} of {int(first.loc[x, 'n_sets'])}" for x in labels if x in first.index))


def claim_robustness(a: Analysis, *, other_role: str = "afpo", metric: str | None = None) -> Claim:
    """Coevolution's SAM is more robust (higher mean of the study's reading, the paper's displacement_yz, over the
    same offset sets) than the other."""
    metric = a.robustness_metric if metric is None else metric
    u = _unit(metric)
    names = {"afpo": "our AFPO SAM", "published": "the authors' AFPO SAM (catheter_1)"}
    text = f"coevolution's fittest SAM is more robust than {names.get(other_role, other_role)} (mean {metric}; Wilcoxon and paired t, p < {a.alpha})"
    key = f"robustness_{other_role}"
    if a.robustness_tests is None:
        return Claim(key, text, "no robustness results", "—", NOT_TESTABLE, "robustness.tsv missing or with one SAM")
    coev = _role_label(a, "coevolution")
    other = _role_label(a, other_role)
    if coev is None or other is None:
        return Claim(key, text, "SAM absent", "—", NOT_TESTABLE,
                     f"robustness.tsv has no {'coevolution' if coev is None else other_role} SAM (SAMs: {sorted(a.sam_roles)})")
    rt = a.robustness_tests
    row = rt[(rt["metric"] == metric) & (((rt["sam_a"] == coev) & (rt["sam_b"] == other)) | ((rt["sam_a"] == other) & (rt["sam_b"] == coev)))]
    r = row.iloc[0]
    sign = 1.0 if r["sam_a"] == coev else -1.0
    mean_c, mean_o = (r["mean_a"], r["mean_b"]) if sign > 0 else (r["mean_b"], r["mean_a"])
    med_c, med_o = (r["median_a"], r["median_b"]) if sign > 0 else (r["median_b"], r["median_a"])
    dz, rb = sign * r["cohen_dz"], sign * r["rank_biserial"]
    numbers = (f"{coev}: mean {_fmt(mean_c, u)}, median {_fmt(med_c, u)}; {other}: mean {_fmt(mean_o, u)}, "
               f"median {_fmt(med_o, u)}; {int(r['n_pairs'])} paired sets; Cohen's d_z {_fmt(dz)}, rank-biserial {_fmt(rb)}"
               + _not_at_rest(a, [coev, other]))
    pv = f"Wilcoxon p={_p(r['wilcoxon_p'])}; paired t p={_p(r['t_p'])}"
    if frozenset((coev, other)) in a.same_bodies:  # every paired difference is 0: not more robust, and no test applies
        return Claim(key, text, f"{coev} and {other} are the same body (every site's material equal, sams.json); " + numbers,
                     pv, NOT_SUPPORTED, "the same body: equal under every offset set, so neither is the more robust")
    sig = bool(r["wilcoxon_p"] < a.alpha and r["t_p"] < a.alpha)
    ok = sig and mean_c > mean_o
    note = "" if ok else ("difference not significant in both tests" if not sig else f"{other} is the more robust")
    return Claim(key, text, numbers, pv, SUPPORTED if ok else NOT_SUPPORTED, note, float(max(r["wilcoxon_p"], r["t_p"])))


def claim_robustness_methods(a: Analysis, *, metric: str | None = None) -> Claim:
    """The methods compared by their runs: every run's best SAM of robustness.strategy against every AFPO run's,
    one value per body (its mean over the same random controllers), one-sided Mann-Whitney U. The verdict reads
    the test with the seed as the unit (one value per seed: the mean of its bodies; the runs of one seed share
    their generation-0 populations) where the table has it, the test over runs beside it. The metric is the
    study's reading where bodies.tsv has it (a reading at rest), else displacement_yz."""
    if metric is None:
        t = a.methods_tests
        metric = a.measure.name if t is not None and (t["metric"] == a.measure.name).any() else "displacement_yz"
    u = _unit(metric)
    s = a.config.robustness.strategy
    text = (f"coevolution ({s}) discovers more robust SAMs than AFPO (every run's best SAM, its mean {metric} under "
            f"the same random controllers; the seed as the unit, runs beside it; one-sided Mann-Whitney U, p < {a.alpha})")
    t = a.methods_tests
    if t is None or t.empty:
        return Claim("robustness_methods", text, "no robustness of the methods", "—", NOT_TESTABLE,
                     "methods_robustness/bodies.tsv missing or methods_robustness.enabled false")
    rows = t[(t["group_a"] == s) & (t["metric"] == metric)].set_index("unit")
    if "run" not in rows.index or not np.isfinite(rows.loc["run", "p_greater"]):
        return Claim("robustness_methods", text, f"no bodies of {s} or of AFPO", "—", NOT_TESTABLE, "")

    def reading(r: pd.Series) -> str:
        if r["p_greater"] < a.alpha:
            return f"{s}'s bodies more robust"
        if r["p_equivalence"] < a.alpha:
            return f"equivalent within ±{_fmt(r['margin'], u)} ({a.config.methods_robustness.equivalence_margin:g} x AFPO's median)"
        if r["p_two_sided"] < a.alpha and r["shift"] < 0:
            return "AFPO's bodies more robust"
        return "no difference shown, nor equivalence within the margin"

    def numbers_of(r: pd.Series, unit: str) -> str:
        return (f"{unit}: {s} {int(r['n_a'])}, median {_fmt(r['median_a'], u)}; AFPO {int(r['n_b'])}, {_fmt(r['median_b'], u)}; "
                f"shift (Hodges-Lehmann) {_fmt(r['shift'], u)}, 95 % interval [{_fmt(r['ci_low'])}, {_fmt(r['ci_high'])}]{u}")

    def p_of(r: pd.Series, unit: str) -> str:
        return (f"{unit}: Mann-Whitney ({r['method']}) p (greater)={_p(r['p_greater'])}, two-sided {_p(r['p_two_sided'])}; "
                f"equivalence (±{_fmt(r['margin'], u)}) p={_p(r['p_equivalence'])}")

    run = rows.loc["run"]
    units = [("seed", "seeds (one value per seed)")] if "seed" in rows.index and np.isfinite(rows.loc["seed", "p_greater"]) else []
    units.append(("run", "runs (per-body means)"))
    decisive = rows.loc[units[0][0]]
    numbers = "; ".join(numbers_of(rows.loc[unit], label) for unit, label in units)
    pv = "; ".join(p_of(rows.loc[unit], label) for unit, label in units)
    numbers += _not_at_rest_bodies(a)
    ok = bool(decisive["p_greater"] < a.alpha)
    note = f"verdict with the {units[0][0]} as the unit: {reading(decisive)}"
    if len(units) > 1:
        note += f"; with runs as the unit: {reading(run)}"
    n_a, n_b = int(decisive["n_a"]), int(decisive["n_b"])
    if not ok and 1 / comb(n_a + n_b, n_a) >= a.alpha:  # the smallest exact one-sided p: complete separation
        return Claim("robustness_methods", text, numbers, pv, NOT_TESTABLE,
                     f"even completely separated values of {n_a} against {n_b} could not reach p < {a.alpha} (smallest exact "
                     f"one-sided p 1 / C({n_a + n_b}, {n_a}) = {_p(1 / comb(n_a + n_b, n_a))}); " + note, float(decisive["p_greater"]))
    return Claim("robustness_methods", text, numbers, pv, SUPPORTED if ok else NOT_SUPPORTED, note, float(decisive["p_greater"]))


def _not_at_rest_bodies(a: Analysis) -> str:
    """Where bodies.tsv records rest: the sets not at rest when read, summed over the bodies of each method."""
    b = a.methods_bodies
    if b is None or "n_not_at_rest" not in b.columns:
        return ""
    s = a.config.robustness.strategy
    parts = [(name, sub) for name, sub in ((s, b[(b["method"] == "coevolution") & (b["strategy"] == s)]),
                                          ("AFPO", b[b["method"] == "afpo"])) if len(sub)]
    return ("; sets not at rest when read (left out like diverged ones): " +
            ", ".join(f"{name} {int(sub['n_not_at_rest'].sum())} of {int(sub['n_sets'].sum())}" for name, sub in parts))


def claim_normality_robustness(a: Analysis, *, metric: str | None = None) -> Claim:
    """Robustness samples are not normal (Shapiro-Wilk), per SAM; the study's reading where robustness.tsv has it."""
    metric = a.robustness_metric if metric is None else metric
    text = f"robustness samples ({metric}) are not normally distributed (Shapiro-Wilk p < {a.alpha})"
    s = a.robustness_summary
    if s is None or s.empty:
        return Claim("normality_robustness", text, "no robustness results", "—", NOT_TESTABLE, "robustness.tsv missing")
    sub = s[s["metric"] == metric]
    sub = sub[[a.sam_roles.get(x) in ("coevolution", "afpo") for x in sub["sam"]]] if any(a.sam_roles.get(x) in ("coevolution", "afpo") for x in sub["sam"]) else sub
    testable = sub[np.isfinite(sub["shapiro_p"].astype(float))]
    if testable.empty:
        return Claim("normality_robustness", text, "too few values", "—", NOT_TESTABLE, "")
    rej = int(testable["normality_rejected"].astype(bool).sum())
    pv = "; ".join(f"{r.sam}: {_p(r.shapiro_p)}" for r in testable.itertuples())
    return Claim("normality_robustness", text, f"normality rejected for {rej} of {len(testable)} SAMs", pv,
                 SUPPORTED if rej == len(testable) else NOT_SUPPORTED, "", float(testable["shapiro_p"].astype(float).max()))


def claim_versus(a: Analysis) -> Claim:
    """This study's controllers against another study's (stats.compare_with), NF per n."""
    other = a.config.stats.compare_with
    ours = "HyperNEAT" if a.config.encoding.hyperneat else "CPPN"
    text = (f"{ours} controllers reach a higher final best fitness than {other.label} (NF, per n; "
            f"one-sided Mann-Whitney U, {a.p_adjust} across n, p < {a.alpha})")
    v = a.versus
    if v is None or v.empty:
        return Claim("versus", text, f"no runs to compare in {other.results}", "—", NOT_TESTABLE, "")
    numbers = "; ".join(f"n={int(r.n)}: median {_fmt(r.median, ' m')} vs {_fmt(r.median_other, ' m')} ({int(r.runs)} vs "
                        f"{int(r.runs_other)} runs)" for r in v.itertuples())
    pv = "; ".join(f"n={int(r.n)}: {_p(r.p_greater_adjusted)} (two-sided {_p(r.p_two_sided)})" for r in v.itertuples())
    better = [int(r.n) for r in v.itertuples() if r.p_greater_adjusted < a.alpha]
    worse = [int(r.n) for r in v.itertuples() if r.p_two_sided < a.alpha and r.median < r.median_other]
    note = f"higher for n = {better or 'none'}; lower for n = {worse or 'none'}; compared with {other.results}"
    return Claim("versus", text, numbers, pv, SUPPORTED if len(better) == len(v) else NOT_SUPPORTED, note,
                 float(v["p_greater_adjusted"].max()))


def claim_environments(a: Analysis) -> Claim:
    """The environment study: SAMs evolved in an environment do better there than those evolved elsewhere."""
    env = a.config.environments
    text = (f"SAMs evolved in an environment reach a higher fitness there than SAMs evolved in another one "
            f"({env.strategy} n={env.n}; each run's fittest SAM with its own controller; one-sided "
            f"Mann-Whitney U, {a.p_adjust} across pairs, p < {a.alpha})")
    t = a.environment_tests
    if t is None or t.empty:
        return Claim("environments", text, "no environment study results", "—", NOT_TESTABLE, "environments/tests.tsv missing")
    numbers = "; ".join(f"in {r.tested_in}: median {_fmt(r.median_home, ' m')} (evolved there) vs {_fmt(r.median_other, ' m')} "
                        f"(evolved in {r.evolved_in})" for r in t.itertuples())
    pv = "; ".join(f"{r.tested_in} vs {r.evolved_in}: {_p(r.p_greater_adjusted)}" for r in t.itertuples())
    better = [f"{r.tested_in} over {r.evolved_in}" for r in t.itertuples() if r.p_greater_adjusted < a.alpha]
    worse = [f"{r.evolved_in} in {r.tested_in}" for r in t.itertuples()
             if r.p_two_sided < a.alpha and r.median_home < r.median_other]
    note = f"home advantage: {', '.join(better) or 'none'}; SAMs better away from home: {', '.join(worse) or 'none'}"
    return Claim("environments", text, numbers, pv, SUPPORTED if len(better) == len(t) else NOT_SUPPORTED, note,
                 float(t["p_greater_adjusted"].max()))


def claims_for(a: Analysis, t: GroupTests) -> list[Claim]:
    """Every claim of the paper that our results bear on, in the paper's order, with the n-group claims
    (normality, ranking) tested under the reading ``t``; the others do not depend on the reading.
    With stats.compare_with, a last line compares this study with the other one."""
    claims = [claim_threshold(a), claim_threshold_interval(a), claim_threshold_median(a), claim_threshold_runs(a), claim_normality(a, t), claim_ranking(a, t), claim_ranking_blocked(a, t), claim_normality_robustness(a), claim_robustness(a, other_role="afpo")]
    if "published" in a.sam_roles.values():
        claims.append(claim_robustness(a, other_role="published"))
    if a.config.methods_robustness.enabled:
        claims.append(claim_robustness_methods(a))
    if a.config.stats.compare_with is not None:
        claims.append(claim_versus(a))
    if a.config.environments is not None:
        claims.append(claim_environments(a))
    return claims


def primary_reading(a: Analysis) -> str:
    """The primary reading (``final`` when listed, else the first of stats.samples; layout.stats_readings):
    its claims are claims.tsv and the table's numbers."""
    return next(iter(a.readings), "final")


def all_claims(a: Analysis) -> list[Claim]:
    """The claims under the primary reading (``final`` unless stats.samples leaves it out)."""
    return claims_for(a, a.readings.get(primary_reading(a)) or _final_tests(a))


def claims_by_reading(a: Analysis) -> dict[str, list[Claim]]:
    """The claims under every reading that stats.samples asks for, in its order."""
    return {r: claims_for(a, t) for r, t in a.readings.items()}


def family_holm(claims: list[Claim]) -> list[float]:
    """Holm's adjustment across the tests of one claims table (the claims with a p-value; nan for the others).

    The verdicts read each test's own p (a claim's family is the paper's, which corrected nothing); this
    column says which of them survive a family-wise error rate of alpha over the whole table."""
    from statsmodels.stats.multitest import multipletests

    ps = np.array([c.p for c in claims], dtype=np.float64)
    out = np.full(len(claims), np.nan)
    tested = np.isfinite(ps)
    if tested.any():
        out[tested] = multipletests(ps[tested], method="holm")[1]
    return out.tolist()


def claims_frame(claims: list[Claim]) -> pd.DataFrame:
    """The claims as a table (for claims.tsv), with the family-wise Holm p beside each claim's own p."""
    return pd.DataFrame([c.__dict__ for c in claims]).assign(p_holm=family_holm(claims))


FAMILY_NOTE = ("`p (decisive)` is the p-value a claim's verdict reads (for a claim that needs several tests to succeed, the "
               "largest of them); `p (Holm, table)` adjusts those p-values by Holm across every test of the table, the family "
               "of claims (docs/statistics.md). Verdicts read the decisive p, as the paper did; the note says where Holm "
               "changes significance.")


def _holm_note(c: Claim, holm: float, alpha: float) -> str:
    """The claim's note, with a word when the family-wise adjustment takes its significance away."""
    if np.isfinite(c.p) and c.p < alpha <= holm:
        return (c.note + "; " if c.note else "") + f"not significant after Holm across the table (p {_p(holm)})"
    return c.note


def _disagreement_lines(claims: list[Claim]) -> list[str]:
    text = threshold_disagreement(claims)
    return ["", text] if text else []


def _cell(s: str) -> str:
    return s.replace("|", "\\|").replace("\n", " ")


def render_summary(a: Analysis, claims: list[Claim]) -> str:
    """summary.md: the claims table, the rankings of every strategy and the gaps in the inputs."""
    coev = a.config.coevolution
    lines = [  # the config's lists written as lists, as they read in the YAML file
        "# softcoevo: the paper's claims against our results",
        "",
        f"Results directory: `{a.results_dir}`. Strategies {list(coev.strategies)}, n values {list(coev.n_values)}, "
        f"seeds {list(coev.seeds)}; AFPO seeds {list(a.config.afpo.seeds)}. "
        f"Significance level {a.alpha}; Dunn's p-values adjusted by {a.p_adjust}. "
        + _fitness_sentence(a),
        "",
        FAMILY_NOTE,
        "",
        "| # | Claim of the paper | Our numbers | p-values | p (decisive) | p (Holm, table) | Verdict | Note |",
        "|---|---|---|---|---|---|---|---|",
    ]
    if list(a.readings) in ([], ["final"]):
        for i, (c, holm) in enumerate(zip(claims, family_holm(claims)), 1):
            lines.append(f"| {i} | {_cell(c.claim)} | {_cell(c.numbers)} | {_cell(c.p_values)} | {_p(c.p)} | {_p(holm)} | "
                         f"**{c.verdict}** | {_cell(_holm_note(c, holm, a.alpha))} |")
        lines += _disagreement_lines(claims)
        lines += ["", "## Rankings of n per strategy (Dunn, compact letter display)", ""]
        lines += _ranking_lines(a, _final_tests(a))
        lines += ["", "## Rankings of n per strategy with the seed as the block (Friedman, Conover, compact letter display)", ""]
        lines += _blocked_lines(a, _final_tests(a))
    else:
        lines = lines[:-2] + _reading_table(a)
    lines += _strategy_lines(a)
    if a.robustness_summary is not None and len(a.robustness_summary):
        lines += _robustness_lines(a)
    lines += ["", "## Gaps in the inputs", ""]
    if a.gaps:
        lines += [f"- {g}" for g in a.gaps]
    else:
        lines.append("- none: every expected file was present and readable")
    lines.append("")
    return "\n".join(lines)


def _fitness_sentence(a: Analysis) -> str:
    """The summary's sentence on the threshold and the fitness's unit (the paper's, or the study's reading)."""
    if a.measure.is_paper:
        return (f"Threshold {a.config.stats.threshold_voxel_lengths} voxel lengths = {a.threshold_m:.4g} m "
                "(see docs/statistics.md). Fitness unit: metres (free-end corner z rise).")
    from softcoevo.physics.readings import UNITS

    return (f"Fitness: {a.measure.describe}, in {'metres' if UNITS[a.measure.name] == 'm' else 'radians'}; the paper's "
            "threshold claims are not applicable (docs/statistics.md, docs/bend.md).")


def _robustness_lines(a: Analysis) -> list[str]:
    """The summary's robustness section: per SAM and metric, with the sets not at rest where the table records rest."""
    k = a.config.robustness.n_controllers
    rob = a.robustness_summary
    if "n_not_at_rest" not in rob.columns:  # the paper's table, as published
        lines = ["", f"## Robustness per SAM (same {k} random offset sets; metres)", "",
                 "| SAM | role | metric | mean | median | min | max | diverged | Shapiro-Wilk p |", "|---|---|---|---|---|---|---|---|---|"]
        for r in rob.itertuples():
            lines.append(f"| {r.sam} | {a.sam_roles.get(r.sam, 'user')} | {r.metric} | {_fmt(r.mean)} | {_fmt(r.median)} | "
                         f"{_fmt(r.min)} | {_fmt(r.max)} | {r.n_diverged} of {r.n_sets} | {_p(r.shapiro_p)} |")
        return lines
    lines = ["", f"## Robustness per SAM (same {k} random offset sets; metres, tip_angle in radians; the study's reading "
             f"{a.robustness_metric} first; a set not at rest when read is left out of every metric like a diverged one)", "",
             "| SAM | role | metric | mean | median | min | max | diverged | not at rest | Shapiro-Wilk p |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rob.itertuples():
        lines.append(f"| {r.sam} | {a.sam_roles.get(r.sam, 'user')} | {r.metric} | {_fmt(r.mean)} | {_fmt(r.median)} | "
                     f"{_fmt(r.min)} | {_fmt(r.max)} | {r.n_diverged} of {r.n_sets} | {r.n_not_at_rest} of {r.n_sets} | "
                     f"{_p(r.shapiro_p)} |")
    return lines


def _ranking_lines(a: Analysis, t: GroupTests) -> list[str]:
    """One line per strategy: its ranking of n under the reading ``t`` and the Kruskal-Wallis test."""
    kept = set(a.thresholds.loc[a.thresholds["reaches"], "strategy"]) if len(a.thresholds) else set()
    lines = []
    for s in a.config.coevolution.strategies:
        if s not in t.ranking_strings:
            lines.append(f"- {s}: no ranking (too few groups with data)")
            continue
        tag = "passes the threshold" if s in kept else "excluded by the threshold rule (shown for completeness)"
        tag = f" ({tag})" if a.measure.is_paper else ""  # no threshold rule under another reading
        kw = t.kruskal[t.kruskal["strategy"] == s].iloc[0]
        lines.append(f"- {s}{tag}: {t.ranking_strings[s]}; Kruskal-Wallis H={_fmt(kw['H'])}, p={_p(kw['p'])}")
    return lines


def _reading_table(a: Analysis) -> list[str]:
    """The claims table with one verdict column per reading of stats.samples, then each reading's details."""
    by = claims_by_reading(a)
    primary = primary_reading(a)
    readings = list(by)
    head = ["#", "Claim of the paper", f"Our numbers ({primary})", f"p-values ({primary})", f"p (decisive, {primary})",
            f"p (Holm, table, {primary})", *[f"Verdict: {READING_TITLES[r]}" for r in readings], "Agrees with the paper under", "Note"]
    lines = [
        f"The claims about the n groups are tested under each reading of the paper's \"all the data collected\" "
        f"(stats.samples: {', '.join(readings)}; docs/statistics.md): `final` is one value per run, `pooled` every "
        "generation of every run (pseudo-replicated: its p-values treat the generations of one run as independent), "
        "`auc` one value per run summarising its whole curve. The other claims do not depend on the reading.",
        "",
        "| " + " | ".join(head) + " |",
        "|" + "---|" * len(head),
    ]
    holms = family_holm(by[primary])
    for i, c in enumerate(by[primary]):
        verdicts = [by[r][i].verdict for r in readings]
        agree = [r for r, v in zip(readings, verdicts) if v == SUPPORTED]
        if c.verdict == NOT_APPLICABLE:
            agreement = "not applicable"
        elif c.key in READING_INDEPENDENT or c.key.startswith("robustness"):
            agreement = "every reading (does not depend on it)" if agree else "no reading (does not depend on it)"
        else:
            agreement = ", ".join(agree) if agree else "no reading"
        cells = [str(i + 1), _cell(c.claim), _cell(c.numbers), _cell(c.p_values), _p(c.p), _p(holms[i]), *[f"**{v}**" for v in verdicts],
                 agreement, _cell(_holm_note(c, holms[i], a.alpha))]
        lines.append("| " + " | ".join(cells) + " |")
    lines += _disagreement_lines(by[primary])
    for r in readings:
        if r == primary:
            continue
        lines += ["", f"## The n-group claims under the {READING_TITLES[r]} reading", "",
                  "| Claim | Our numbers | p-values | Verdict | Note |", "|---|---|---|---|---|"]
        for c in by[r]:
            if c.key.startswith(("normality_", "ranking")) and c.key != "normality_robustness":  # also ranking_blocked
                lines.append(f"| {_cell(c.claim)} | {_cell(c.numbers)} | {_cell(c.p_values)} | **{c.verdict}** | {_cell(c.note)} |")
    lines += ["", "## Rankings of n per strategy (Dunn, compact letter display)", ""]
    for r in readings:
        lines += [f"{READING_TITLES[r]}:", ""] + _ranking_lines(a, a.readings[r]) + [""]
    lines += ["## Rankings of n per strategy with the seed as the block (Friedman, Conover, compact letter display)", ""]
    for r in readings:
        lines += [f"{READING_TITLES[r]}:", ""] + _blocked_lines(a, a.readings[r]) + [""]
    return lines[:-1]


def _blocked_lines(a: Analysis, t: GroupTests) -> list[str]:
    """One line per strategy: its ranking of n with the seed as the block and the Friedman test."""
    b = t.blocked
    lines = []
    for s in a.config.coevolution.strategies:
        om = b.omnibus[b.omnibus["scope"] == s] if b is not None else None
        if om is None or s not in b.ranking_strings:
            lines.append(f"- {s}: no blocked ranking (fewer than 2 complete seed blocks or n values)")
            continue
        r = om.iloc[0]
        test = "Friedman chi2" if r["test"] == "friedman" else "paired Wilcoxon W"
        lines.append(f"- {s}: {b.ranking_strings[s]}; {test}={_fmt(r['statistic'])}, p={_p(r['p'])} ({int(r['blocks'])} blocks)")
    return lines


def _strategy_lines(a: Analysis) -> list[str]:
    """The strategies compared on final best fitness: Kruskal-Wallis and Dunn beside Friedman and Conover."""
    st = a.strategy_tests
    if st is None or st.kruskal.empty or int(st.kruskal["k"].iloc[0]) < 2:
        return []
    kw = st.kruskal.iloc[0]
    lines = ["", "## The strategies compared (final best fitness, every n)", "",
             f"- runs as independent samples: Kruskal-Wallis H={_fmt(kw['statistic'])}, p={_p(kw['p'])}; Dunn ({a.p_adjust}): "
             + "; ".join(f"{r.group_a} vs {r.group_b}: {_p(r.p_adjusted)}" for r in st.dunn.itertuples())]
    b = st.blocked
    if len(b.omnibus) and "strategies" in b.ranking_strings:
        r = b.omnibus.iloc[0]
        test = "Friedman chi2" if r["test"] == "friedman" else "paired Wilcoxon W"
        lines.append(f"- (n, seed) as the block: {test}={_fmt(r['statistic'])}, p={_p(r['p'])} ({int(r['blocks'])} blocks); "
                     f"Conover ({a.p_adjust}): " + "; ".join(f"{x.group_a} vs {x.group_b}: {_p(x.p_adjusted)}" for x in b.posthoc.itertuples())
                     + f"; ranking {b.ranking_strings['strategies']}")
    sd = st.seeds
    if sd is not None and len(sd.omnibus) and SEED_SCOPE in sd.ranking_strings:
        r = sd.omnibus.iloc[0]
        test = "mean difference" if r["test"] == "sign_flip_exact" else "Friedman chi2"
        lines.append(f"- the seed as the unit (each seed's mean over its n values; the (n, seed) blocks of one seed share its "
                     f"generation-0 populations): {test}={_fmt(r['statistic'])}, p={_p(r['p'])} ({int(r['blocks'])} seeds); "
                     f"exact sign-flip ({a.p_adjust}): " + "; ".join(f"{x.group_a} vs {x.group_b}: {_p(x.p_adjusted)}" for x in sd.posthoc.itertuples())
                     + f"; ranking {sd.ranking_strings[SEED_SCOPE]}")
    return lines
