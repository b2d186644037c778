"""`softcoevo environments`: the environment study's cross tables, tests and figure (softcoevo.environments)."""

from __future__ import annotations

import argparse

from softcoevo.commands._args import add_results_arguments, load_config_and_threads


def _main(args: argparse.Namespace) -> int:
    from softcoevo.environments import write_environment_study

    study, threads = load_config_and_threads(args)
    if study.environments is None:
        raise ValueError(f"{args.config}: no 'environments' section: nothing to compare")
    for path in write_environment_study(study, args.results, args.out, threads=threads):
        print(f"softcoevo environments: wrote {path}")
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("environments", help="SAMs evolved in each environment, tested in every environment")
    add_results_arguments(p, out_example="RESULTS/environments")
    p.add_argument("--threads", type=int, default=None, help="simulation threads (default: the config's threads)")
    p.set_defaults(func=_main)
