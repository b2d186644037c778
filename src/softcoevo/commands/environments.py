"""`softcoevo environments`: the environment study's cross tables, tests and figure (softcoevo.environments)."""

from __future__ import annotations

import argparse

from softcoevo.commands._args import add_results_arguments


def _main(args: argparse.Namespace) -> int:
    from softcoevo.environments import EnvironmentStudy, write_environment_study
    from softcoevo.studyconfig import load_study_config

    config = load_study_config(args.config)
    if EnvironmentStudy.from_config(config) is None:
        raise ValueError(f"{args.config}: no 'environments' section: nothing to compare")
    threads = config["threads"] if args.threads is None else args.threads
    if threads < 1:
        raise ValueError(f"--threads: expected an integer >= 1, got {threads}")
    for path in write_environment_study(config, args.results, args.out, threads=threads):
        print(f"softcoevo environments: wrote {path}")
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("environments", help="SAMs evolved in each environment, tested in every environment")
    add_results_arguments(p, out_example="RESULTS/environments")
    p.add_argument("--threads", type=int, default=None, help="simulation threads (default: the config's threads)")
    p.set_defaults(func=_main)
