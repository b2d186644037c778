"""`softcoevo afpo`: one Age-Fitness Pareto Optimisation run (a seed) into a run directory."""

from __future__ import annotations

import argparse

from softcoevo.commands._args import add_config_argument, add_run_arguments, load_config_and_threads, print_run_summary


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the `afpo` subcommand."""
    p = subparsers.add_parser(
        "afpo",
        help="run the AFPO baseline on (morphology, controller) genome pairs (resumes from a checkpoint)",
        description="Age-Fitness Pareto Optimisation with the coevolution's encodings, physics and fitness. "
        "Starting on a directory that holds a checkpoint resumes the run; a finished run is left alone.",
    )
    add_config_argument(p)
    add_run_arguments(p, seed_help="random seed", out_example="results/afpo/seed0")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Validate the config and arguments, then run or resume."""
    from softcoevo.afpo.loop import run_afpo

    config, threads = load_config_and_threads(args)
    info = run_afpo(config, args.out, seed=args.seed, threads=threads, attempt=args.attempt)
    print_run_summary(info, args.out)
    return 0
