"""`softcoevo figures`: Fig. 1-3, the animation and the phase map from a results directory."""

from __future__ import annotations

import argparse

from softcoevo.commands._args import add_results_arguments


def _main(args: argparse.Namespace) -> int:
    from softcoevo import studyconfig
    from softcoevo.figures.build import build_figures

    written, gaps = build_figures(studyconfig.load(args.config), results=args.results, out=args.out)
    for gap in gaps:
        print(f"softcoevo figures: warning: {gap}")
    for path in written:
        print(f"softcoevo figures: wrote {path}")
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("figures", help="paper figures, animation and phase map from a results directory")
    add_results_arguments(p, out_example="RESULTS/figures")
    p.set_defaults(func=_main)
