"""`softcoevo methods-robustness`: every run's best SAM under the robustness test's random controllers."""

from __future__ import annotations

import argparse
import time


def _main(args: argparse.Namespace) -> int:
    from softcoevo.commands._args import load_config_and_threads
    from softcoevo.method_robustness import body_table, controller_count, write_bodies

    study, threads = load_config_and_threads(args)
    t0 = time.perf_counter()
    table, notes = body_table(study, args.results, threads=threads)
    for note in notes:
        print(f"softcoevo methods-robustness: warning: {note}")
    if table.empty:
        raise ValueError(f"{args.results}: no run's best.json found; nothing to test")
    path = write_bodies(args.out, table)
    print(f"softcoevo methods-robustness: {len(table)} bodies x {controller_count(study)} offset sets in "
          f"{time.perf_counter() - t0:.1f} s on {threads} thread(s); wrote {path}")
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("methods-robustness",
                              help="every run's best SAM under the robustness test's random controllers")
    p.add_argument("--config", required=True, help="study config YAML")
    p.add_argument("--results", required=True, help="results directory or published folder holding the runs")
    p.add_argument("--out", required=True, help="output directory, e.g. RESULTS/methods_robustness")
    p.add_argument("--threads", type=int, default=None, help="simulation threads (default: the config's threads)")
    p.set_defaults(func=_main)
