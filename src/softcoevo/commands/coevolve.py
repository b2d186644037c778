"""`softcoevo coevolve`: one cooperative coevolution run (a strategy, an n, a seed) into a run directory."""

from __future__ import annotations

import argparse

from softcoevo.coevolution.collaborators import STRATEGIES


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the `coevolve` subcommand."""
    p = subparsers.add_parser(
        "coevolve",
        help="run cooperative coevolution of SAMs and controllers (resumes from a checkpoint)",
        description="Two NEAT populations (SAM morphologies and controllers) evolved in round-robin "
        "half-steps with the chosen collaborator strategy. Starting on a directory that holds a "
        "checkpoint resumes the run; a finished run is left alone.",
    )
    p.add_argument("--config", required=True, help="study config YAML (e.g. config/paper.yaml)")
    p.add_argument("--strategy", required=True, help=f"collaborator strategy: {', '.join(STRATEGIES)}")
    p.add_argument("--n", required=True, type=int, help="number of collaborators (NFW uses 2n)")
    p.add_argument("--seed", required=True, type=int, help="random seed (neat-python's random and NR's generator)")
    p.add_argument("--out", required=True, help="run directory (e.g. results/coevolution/NF/n2/seed0)")
    p.add_argument("--threads", type=int, default=None, help="simulation threads (default: the config's threads)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Validate the config and arguments, then run or resume."""
    from softcoevo.coevolution.loop import run_coevolution
    from softcoevo.studyconfig import load_study_config

    config = load_study_config(args.config)
    threads = config["threads"] if args.threads is None else args.threads
    if threads < 1:
        raise ValueError(f"--threads: expected an integer >= 1, got {threads}")
    info = run_coevolution(config, args.out, strategy=args.strategy, n=args.n, seed=args.seed, threads=threads)
    print(f"best fitness {info['best_fitness']:.6g} m; outputs in {args.out}")
    return 0
