"""`softcoevo coevolve`: one cooperative coevolution run (a strategy, an n, a seed) into a run directory."""

from __future__ import annotations

import argparse

from softcoevo.coevolution import STRATEGIES
from softcoevo.commands._args import add_config_argument, add_run_arguments, load_config_and_threads, print_run_summary


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the `coevolve` subcommand."""
    p = subparsers.add_parser(
        "coevolve",
        help="run cooperative coevolution of SAMs and controllers (resumes from a checkpoint)",
        description="Two NEAT populations (SAM morphologies and controllers) evolved in round-robin "
        "half-steps with the chosen collaborator strategy. Starting on a directory that holds a "
        "checkpoint resumes the run; a finished run is left alone.",
    )
    add_config_argument(p)
    p.add_argument("--strategy", required=True, help=f"collaborator strategy: {', '.join(STRATEGIES)}")
    p.add_argument("--n", required=True, type=int, help="number of collaborators (NFW uses 2n)")
    add_run_arguments(p, seed_help="random seed (neat-python's random and NR's generator)",
                      out_example="results/coevolution/NF/n2/seed0")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Validate the config and arguments, then run or resume."""
    from softcoevo.coevolution.loop import run_coevolution

    config, threads = load_config_and_threads(args)
    info = run_coevolution(config, args.out, strategy=args.strategy, n=args.n, seed=args.seed, threads=threads,
                           attempt=args.attempt)
    print_run_summary(info, args.out)
    return 0
