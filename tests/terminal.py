"""Test helpers for child processes that must see Ctrl-C as they would at a terminal."""

from __future__ import annotations

import signal


def default_sigint() -> None:
    """In a child before it starts (``preexec_fn``): the default SIGINT disposition, as a terminal's Ctrl-C finds it.

    A shell without job control starts background commands with SIGINT ignored (``nohup pytest &``, a CI
    runner), an ignored signal stays ignored across exec, and Python then installs no handler for it: the
    child would never see the interrupt the test sends.
    """
    signal.signal(signal.SIGINT, signal.SIG_DFL)
