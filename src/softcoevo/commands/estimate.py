"""`softcoevo estimate`: simulations per workflow rule and in total, and the projected CPU-hours."""

from __future__ import annotations

import argparse
import json
import os


def _positive_float(text: str) -> float:
    value = float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return value


def _positive_int(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {text}")
    return value


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the `estimate` subcommand."""
    p = subparsers.add_parser(
        "estimate",
        help="count the simulations a study config runs and project its CPU-hours",
        description="Count the simulations per workflow rule and in total for a study config, "
        "benchmark simulate_many briefly on this machine and project the CPU-hours.",
    )
    p.add_argument("--config", required=True, help="study config YAML (e.g. config/paper.yaml)")
    p.add_argument(
        "--benchmark-seconds", type=_positive_float, default=3.0,
        help="wall time of the simulate_many benchmark (default 3 s)",
    )
    p.add_argument(
        "--seconds-per-simulation", type=_positive_float, default=None,
        help="skip the benchmark and use this CPU cost per simulation of this study (not scaled by physics.stop_time_s)",
    )
    p.add_argument(
        "--cores", type=_positive_int, default=os.cpu_count() or 1,
        help="cores for the wall-time projection (default: this machine's)",
    )
    p.add_argument("--json", action="store_true", help="print the numbers as JSON")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Print the estimate for ``args.config``."""
    from softcoevo import estimate, studyconfig  # numpy, jsonschema, the engine: only when the command runs

    study = studyconfig.load(args.config)
    rules = estimate.study_simulations(study)
    seconds = args.seconds_per_simulation
    measured = seconds is None
    if measured:
        # measured at the paper preset's duration, scaled to the study's (physics.stop_time_s)
        seconds = estimate.benchmark_seconds_per_simulation(duration_s=args.benchmark_seconds) * estimate.duration_factor(study)
    if args.json:
        total = sum(r.simulations for r in rules)
        print(json.dumps({
            "config": str(args.config),
            "rules": {r.rule: {"jobs": r.jobs, "simulations": r.simulations, "largest_job": r.largest_job}
                      for r in rules},
            "total_simulations": total,
            "seconds_per_simulation": seconds,
            "seconds_per_simulation_measured": measured,
            "cpu_hours": estimate.cpu_hours(total, seconds_per_simulation=seconds),
        }, indent=2))
    else:
        print(estimate.format_report(rules, seconds_per_simulation=seconds, cores=args.cores,
                                     source=str(args.config)))
    return 0
