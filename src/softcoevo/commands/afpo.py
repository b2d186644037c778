"""`softcoevo afpo`: one Age-Fitness Pareto Optimisation run (a seed) into a run directory."""

from __future__ import annotations

import argparse


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the `afpo` subcommand."""
    p = subparsers.add_parser(
        "afpo",
        help="run the AFPO baseline on (morphology, controller) genome pairs (resumes from a checkpoint)",
        description="Age-Fitness Pareto Optimisation with the coevolution's encodings, physics and fitness. "
        "Starting on a directory that holds a checkpoint resumes the run; a finished run is left alone.",
    )
    p.add_argument("--config", required=True, help="study config YAML (e.g. config/paper.yaml)")
    p.add_argument("--seed", required=True, type=int, help="random seed")
    p.add_argument("--out", required=True, help="run directory (e.g. results/afpo/seed0)")
    p.add_argument("--threads", type=int, default=None, help="simulation threads (default: the config's threads)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Validate the config and arguments, then run or resume."""
    from softcoevo.afpo.loop import run_afpo
    from softcoevo.studyconfig import load_study_config

    config = load_study_config(args.config)
    threads = config["threads"] if args.threads is None else args.threads
    if threads < 1:
        raise ValueError(f"--threads: expected an integer >= 1, got {threads}")
    info = run_afpo(config, args.out, seed=args.seed, threads=threads)
    print(f"best fitness {info['best_fitness']:.6g} m; outputs in {args.out}")
    return 0
