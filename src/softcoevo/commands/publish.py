"""`softcoevo publish`: copy a study's finished runs into a tracked folder and rebuild its stats and figures."""

from __future__ import annotations

import argparse


def _main(args: argparse.Namespace) -> int:
    from softcoevo import studyconfig
    from softcoevo.published import publish_runs, regenerate, write_manifest

    study = studyconfig.load(args.config)
    report = publish_runs(study, results=args.results, out=args.out)
    write_manifest(args.out, config_path=args.config)
    print(f"softcoevo publish: {report.runs} finished runs copied into {args.out}")
    if report.incomplete:
        print(f"softcoevo publish: {len(report.incomplete)} planned runs not finished, left out: "
              + ", ".join(report.incomplete[:10]) + (" ..." if len(report.incomplete) > 10 else ""))
    if not report.robustness:
        print("softcoevo publish: no robustness test in the results yet")
    for path in regenerate(study, published=args.out):
        print(f"softcoevo publish: wrote {path}")
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("publish", help="copy finished runs into a published folder (reproduction/...) and rebuild its stats and figures")
    p.add_argument("--config", required=True, help="study config YAML the results were made with")
    p.add_argument("--results", required=True, help="results directory of the study")
    p.add_argument("--out", required=True, help="published folder, e.g. reproduction/paper")
    p.set_defaults(func=_main)
