"""`softcoevo restore`: unpack a published folder's runs into a results directory, to continue its study."""

from __future__ import annotations

import argparse

from softcoevo.commands._args import add_published_arguments, published_config


def _main(args: argparse.Namespace) -> int:
    from softcoevo.published import confined_results_dir, restore_runs

    study = published_config(args)
    results = args.results or confined_results_dir(study)  # a published config cannot send the runs elsewhere
    n = restore_runs(study, published=args.published, results=results)
    print(f"softcoevo restore: {n} runs unpacked into {results}; Snakemake now counts them as done")
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("restore", help="unpack a published folder's runs into a results directory (continue a study)")
    add_published_arguments(p, what="to unpack")
    p.add_argument("--results", default=None, help="results directory (default: the config's results_dir)")
    p.set_defaults(func=_main)
