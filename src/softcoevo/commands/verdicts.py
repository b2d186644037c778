"""`softcoevo verdicts`: the README's verdict matrix from the published claims tables."""

from __future__ import annotations

import argparse
import sys


def _main(args: argparse.Namespace) -> int:
    from softcoevo import verdicts
    from softcoevo.runio import atomic_write_text

    if args.write is None and args.check is None:
        print(verdicts.block(args.published))
        return 0
    path = args.write or args.check
    fresh = verdicts.updated_readme(path, args.published)
    current = open(path, encoding="utf-8").read()
    if args.check is not None:
        if fresh != current:
            print(f"softcoevo verdicts: {path}'s verdict matrix differs from the claims tables under "
                  f"{args.published}; run `softcoevo verdicts --write {path}`", file=sys.stderr)
            return 1
        print(f"softcoevo verdicts: {path} is up to date")
        return 0
    if fresh != current:
        atomic_write_text(path, fresh)
    print(f"softcoevo verdicts: {'wrote' if fresh != current else 'unchanged'} {path}")
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "verdicts", help="the README's verdict matrix (claims x published arms) from the claims tables",
        description="Read stats/claims.tsv of every published folder and print the verdict matrix (a row per "
        "claim of the paper, a column per folder, each cell a verdict and at most one number), or write it "
        "between the marker comments of a README, or check that the README holds it.",
    )
    p.add_argument("--published", default="reproduction", metavar="DIR",
                   help="the folder of published studies (default: reproduction)")
    what = p.add_mutually_exclusive_group()
    what.add_argument("--write", metavar="README", help="replace the block between the README's markers")
    what.add_argument("--check", metavar="README", help="exit 1 when the README's block differs from a fresh one")
    p.set_defaults(func=_main)
