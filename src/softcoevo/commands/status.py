"""`softcoevo status`: how far a running or finished study has got and how long it has left."""

from __future__ import annotations

import argparse
import json
import os


def _positive_int(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {text}")
    return value


def _main(args: argparse.Namespace) -> int:
    from softcoevo import studyconfig, studystatus

    study = studyconfig.load(args.config)
    status = studystatus.study_status(study, args.results)
    if args.json:
        print(json.dumps(studystatus.status_json(status, cores=args.cores), indent=1))
    else:
        print(f"study config: {args.config}")
        print(studystatus.format_status(status, cores=args.cores))
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "status", help="a study's progress: jobs done, running runs' generations, CPU spent, time left",
        description="Read a study's results directory (while it runs or after): the jobs done of each rule, the "
        "generation of every started run, the CPU time of the finished jobs (Snakemake's benchmark files) and the "
        "time left, from the simulations left and the CPU cost per simulation of the finished runs, with the "
        "range their lowest and highest costs give. Reads only; safe beside a running study.",
    )
    p.add_argument("--config", default="config/config.yaml",
                   help="the study config the workflow runs (default: config/config.yaml, as snakemake's)")
    p.add_argument("--results", default=None, help="results directory (default: the config's results_dir)")
    p.add_argument("--cores", type=_positive_int, default=os.cpu_count() or 1,
                   help="cores the study runs on, for the wall time left (default: this machine's)")
    p.add_argument("--json", action="store_true", help="print the numbers as JSON")
    p.set_defaults(func=_main)
