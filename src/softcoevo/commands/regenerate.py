"""`softcoevo regenerate`: the statistics and figures of a published folder, rebuilt without evolving anything."""

from __future__ import annotations

import argparse


def _main(args: argparse.Namespace) -> int:
    from softcoevo.published import read_manifest, regenerate
    from softcoevo.studyconfig import load_study_config

    config = load_study_config(args.config or read_manifest(args.published)["config"])
    for path in regenerate(config, published=args.published, out=args.out):
        print(f"softcoevo regenerate: wrote {path}")
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("regenerate", help="rebuild stats/ and figures/ of a published folder from its runs")
    p.add_argument("--config", default=None, help="study config YAML (default: the one named in the folder's published.json)")
    p.add_argument("--published", required=True, help="published folder, e.g. reproduction/paper")
    p.add_argument("--out", default=None, help="where stats/ and figures/ go (default: the published folder itself)")
    p.set_defaults(func=_main)
