"""`softcoevo restore`: unpack a published folder's runs into a results directory, to continue its study."""

from __future__ import annotations

import argparse


def _main(args: argparse.Namespace) -> int:
    from softcoevo.published import read_manifest, restore_runs
    from softcoevo.studyconfig import load_study_config

    config = load_study_config(args.config or read_manifest(args.published)["config"])
    results = args.results or config["results_dir"]
    n = restore_runs(config, published=args.published, results=results)
    print(f"softcoevo restore: {n} runs unpacked into {results}; Snakemake now counts them as done")
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("restore", help="unpack a published folder's runs into a results directory (continue a study)")
    p.add_argument("--published", required=True, help="published folder, e.g. reproduction/paper")
    p.add_argument("--config", default=None, help="study config (default: the one named in the folder's published.json)")
    p.add_argument("--results", default=None, help="results directory (default: the config's results_dir)")
    p.set_defaults(func=_main)
