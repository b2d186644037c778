"""The project's one error base class: a bad input, named.

Every error a user can cause with an input (a config, a case file, a checkpoint, a results file, an
option) is a :class:`SoftcoevoError` whose message starts with what it names (the file or the option)
and says what is wrong; the CLI prints it as one line and exits with status 2 (softcoevo.cli). It is a
ValueError, so callers that handle bad values keep handling it. Standard library only.
"""

from __future__ import annotations

from pathlib import Path


class SoftcoevoError(ValueError):
    """A bad input of the project's own, its message naming the file (or option) and the problem."""


class InputFileError(SoftcoevoError):
    """A file whose content cannot be used: ``PATH: problem``."""

    def __init__(self, path: str | Path, problem: str) -> None:
        super().__init__(f"{path}: {problem}")
        self.path = str(path)
        self.problem = problem
