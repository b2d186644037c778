"""`softcoevo regenerate`: the statistics and figures of a published folder, rebuilt without evolving anything."""

from __future__ import annotations

import argparse

from softcoevo.commands._args import add_published_arguments, published_config


def _main(args: argparse.Namespace) -> int:
    from softcoevo.published import regenerate

    for path in regenerate(published_config(args), published=args.published, out=args.out):
        print(f"softcoevo regenerate: wrote {path}")
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("regenerate", help="rebuild stats/ and figures/ of a published folder from its runs")
    add_published_arguments(p, what="to rebuild")
    p.add_argument("--out", default=None, help="where stats/ and figures/ go (default: the published folder itself)")
    p.set_defaults(func=_main)
