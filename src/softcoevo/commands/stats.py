"""`softcoevo stats`: statistics and the claims table (summary.md) from a results directory."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

import pandas as pd

from softcoevo import layout
from softcoevo.commands._args import add_results_arguments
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
        "shapiro_final": a.shapiro_final,
        "kruskal": a.kruskal,
        "dunn": a.dunn,
        "ranking": a.ranking,
        "robustness_summary": a.robustness_summary,
        "robustness_tests": a.robustness_tests,
        "claims": claims_frame(claims),
        "versus": a.versus,
    }
    # the other readings of stats.samples: their own tables beside the final reading's (docs/statistics.md)
    for reading, claims_r in claims_by_reading(a).items():
        t = a.readings[reading]
        if reading != "final":
            tables |= {f"shapiro_{reading}": t.shapiro, f"kruskal_{reading}": t.kruskal, f"dunn_{reading}": t.dunn,
                       f"ranking_{reading}": t.ranking}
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


def _main(args: argparse.Namespace) -> int:
    from softcoevo import studyconfig

    summary = run_stats(studyconfig.load(args.config), results=args.results, out=args.out)
    print(f"softcoevo stats: wrote {summary}")
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("stats", help="statistics and the claims table from a results directory")
    add_results_arguments(p, out_example="RESULTS/stats")
    p.set_defaults(func=_main)
