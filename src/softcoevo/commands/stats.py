"""`softcoevo stats`: statistics and the claims table (summary.md) from a results directory."""

from __future__ import annotations

import argparse

from softcoevo.commands._args import add_results_arguments


def _main(args: argparse.Namespace) -> int:
    from softcoevo import studyconfig
    from softcoevo.stats.report import run_stats  # pandas and scipy: only when the command runs

    summary = run_stats(studyconfig.load(args.config), results=args.results, out=args.out)
    print(f"softcoevo stats: wrote {summary}")
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("stats", help="statistics and the claims table from a results directory")
    add_results_arguments(p, out_example="RESULTS/stats")
    p.set_defaults(func=_main)
