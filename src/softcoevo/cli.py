"""Command-line entry point: `softcoevo <command> ...`.

Each subcommand lives in its own module under `softcoevo.commands`, exposing
`register(subparsers)` (adds its parser and sets `func`) so that commands stay independent.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import os
import signal
import sys
from collections.abc import Iterator

from softcoevo.errors import SoftcoevoError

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
    "methods-robustness": "methods_robustness",
    "stats": "stats",
    "figures": "figures",
    "estimate": "estimate",
    "publish": "publish",
    "regenerate": "regenerate",
    "evidence": "evidence",
    "restore": "restore",
    "environments": "environments",
    "view": "view",
    "verdicts": "verdicts",
    "status": "status",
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


@contextlib.contextmanager
def _interrupts_deferred() -> Iterator[list[int]]:
    """While the command's modules load and the arguments are parsed: a SIGINT is noted, not raised.

    A KeyboardInterrupt raised inside an import can be turned by the imported library into another
    error, or swallowed by its fallback for an optional module (numpy's C import of ``datetime`` turns it
    into an ImportError), and the command then runs for hours after the user's Ctrl-C. Noted here, the
    interrupt is acted on as soon as the imports are done. A SIGINT that the process ignores (a job
    started in the background) stays ignored.
    """
    pending: list[int] = []
    try:
        previous = signal.getsignal(signal.SIGINT)
        if previous is not signal.default_int_handler:
            yield pending
            return
        signal.signal(signal.SIGINT, lambda signum, frame: pending.append(signum))
    except ValueError:  # not the main thread: signals are not this call's to handle
        yield pending
        return
    try:
        yield pending
    finally:
        signal.signal(signal.SIGINT, previous)


def main(argv: list[str] | None = None) -> int:
    """Run one command. Its bad inputs (a SoftcoevoError or ValueError, a missing or unreadable file) are
    reported as one line naming the file or option, exit status 2; Ctrl-C gives status 130 whenever it
    comes; anything else is a bug and keeps its traceback."""
    argv = sys.argv[1:] if argv is None else list(argv)
    wanted = argv[0] if argv and argv[0] in COMMANDS else None
    name = f"softcoevo {wanted}" if wanted else "softcoevo"
    try:
        with _interrupts_deferred() as pending:
            parser = build_parser(only=wanted)
            args = parser.parse_args(argv)
        if pending:
            raise KeyboardInterrupt
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print(f"{name}: interrupted; finished work is kept (an evolution run resumes from its "
              "last checkpoint when started again)", file=sys.stderr)
        return 130
    except (SoftcoevoError, ValueError, FileNotFoundError) as exc:  # bad input: one line naming it
        print(f"{name}: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        if exc.filename is None:
            raise  # not about a file the user named: a bug, with its traceback
        print(f"{name}: error: {exc.filename}: {exc.strerror}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
