"""Command-line entry point: `softcoevo <command> ...`.

Each subcommand lives in its own module under `softcoevo.commands`, exposing
`register(subparsers)` (adds its parser and sets `func`) so that commands stay independent.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys

# Before numpy loads: its OpenBLAS starts a worker thread per core that spins after start-up. The
# commands' numpy work is on small arrays, so these threads only take CPU from the engine's
# simulation threads and from the other jobs Snakemake runs beside this one. A user's own setting
# is kept.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

# Command name -> module under softcoevo.commands. Modules are imported lazily so that
# `softcoevo simulate` does not pay for matplotlib, and a broken command cannot break the others.
COMMANDS: dict[str, str] = {
    "simulate": "simulate",
    "coevolve": "coevolve",
    "afpo": "afpo",
    "robustness": "robustness",
    "stats": "stats",
    "figures": "figures",
    "estimate": "estimate",
    "publish": "publish",
    "regenerate": "regenerate",
    "evidence": "evidence",
    "restore": "restore",
    "environments": "environments",
    "view": "view",
}


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="softcoevo", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name, module in COMMANDS.items():
        if only is not None and name != only:
            sub.add_parser(name, help=f"(see softcoevo {name} --help)")
            continue
        try:
            mod = importlib.import_module(f"softcoevo.commands.{module}")
        except ModuleNotFoundError as exc:
            if exc.name != f"softcoevo.commands.{module}":
                raise
            continue  # command not available in this build
        mod.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    wanted = argv[0] if argv and argv[0] in COMMANDS else None
    parser = build_parser(only=wanted)
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print(f"softcoevo {args.command}: interrupted; finished work is kept (an evolution run resumes from its "
              "last checkpoint when started again)", file=sys.stderr)
        return 130
    except (ValueError, FileNotFoundError) as exc:  # bad input: one line naming it (other errors are bugs)
        print(f"softcoevo {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
