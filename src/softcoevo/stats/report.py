"""Writing a results directory's statistics: the tables of ``layout.stats_tables`` and summary.md.

Both ``softcoevo stats`` and the regeneration of a published folder (``published.regenerate``) call
:func:`run_stats`; it lives with the statistics, below both the commands and the publishing layer.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import pandas as pd

from softcoevo import layout
from softcoevo.runio import atomic_write_text, output_dir

if TYPE_CHECKING:
    from softcoevo.studyconfig import StudyConfig


def run_stats(config: StudyConfig, *, results: str | Path, out: str | Path) -> Path:
    """Analyse ``results`` and write ``out/*.tsv`` and ``out/summary.md``; returns the summary path."""
    from softcoevo.stats.analysis import analyse
    from softcoevo.stats.claims import all_claims, claims_by_reading, claims_frame, primary_reading, render_summary

    out = output_dir(out, within=results)  # it deletes stale tables there: a real directory, no planted link
    a = analyse(results, config=config)
    claims = all_claims(a)
    tables: dict[str, pd.DataFrame | None] = {
        "final_fitness": a.collected.finals,
        "threshold": a.thresholds,
        "threshold_tests": a.threshold_tests,
        "shapiro_final": a.shapiro_final,
        "kruskal": a.kruskal,
        "dunn": a.dunn,
        "ranking": a.ranking,
        **_blocked_tables(a.final_tests, ""),
        "strategies": pd.concat([a.strategy_tests.kruskal, *[b.omnibus.assign(n_obs=lambda d: d["blocks"] * d["k"])[
            ["scope", "test", "k", "n_obs", "statistic", "p"]] for b in _strategy_blocked(a)]], ignore_index=True),
        "strategies_posthoc": pd.concat([a.strategy_tests.dunn, *[b.posthoc for b in _strategy_blocked(a)]], ignore_index=True),
        "robustness_summary": a.robustness_summary,
        "robustness_tests": a.robustness_tests,
        "claims": claims_frame(claims),
        "versus": a.versus,
        "methods_robustness": a.methods_tests,
    }
    # the other readings of stats.samples: their own tables beside the final reading's (docs/statistics.md)
    for reading, claims_r in claims_by_reading(a).items():
        t = a.readings[reading]
        if reading != "final":
            tables |= {f"shapiro_{reading}": t.shapiro, f"kruskal_{reading}": t.kruskal, f"dunn_{reading}": t.dunn,
                       f"ranking_{reading}": t.ranking, **_blocked_tables(t, f"_{reading}")}
        if reading != primary_reading(a):
            tables[f"claims_{reading}"] = claims_frame(claims_r)
    for name, df in tables.items():
        path = out / f"{name}.tsv"
        if df is None:
            path.unlink(missing_ok=True)
            continue
        atomic_write_text(path, df.to_csv(sep="\t", index=False, float_format="%.10g"))
    summary = out / layout.SUMMARY_MD
    atomic_write_text(summary, render_summary(a, claims))
    for gap in a.gaps:
        print(f"softcoevo stats: warning: {gap}")
    return summary


def _strategy_blocked(a) -> list:
    """The strategies' blocked tests: over the (n, seed) blocks, then with the seed as the unit (when computed)."""
    st = a.strategy_tests
    return [st.blocked] + ([st.seeds] if st.seeds is not None and len(st.seeds.omnibus) else [])


def _blocked_tables(t, suffix: str) -> dict[str, pd.DataFrame]:
    """The seed-blocked n-group tables of one reading (Friedman, Conover's pairs, the blocked ranking)."""
    b = t.blocked
    return {f"friedman{suffix}": b.omnibus.rename(columns={"scope": "strategy"}),
            f"friedman_posthoc{suffix}": b.posthoc.rename(columns={"scope": "strategy"}),
            f"ranking_blocked{suffix}": b.ranking.rename(columns={"scope": "strategy", "group": "n"})}
