"""The project's one error base class: a bad input, named.

Every error a user can cause with an input (a config, a case file, a checkpoint, a results file, an
option) is a :class:`SoftcoevoError` whose message starts with what it names (the file or the option)
and says what is wrong; the CLI prints it as one line and exits with status 2 (softcoevo.cli). It is a
ValueError, so callers that handle bad values keep handling it. Standard library only.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from pathlib import Path


class SoftcoevoError(ValueError):
    """A bad input of the project's own, its message naming the file (or option) and the problem."""


class InputFileError(SoftcoevoError):
    """A file whose content cannot be used: ``PATH: problem``."""

    def __init__(self, path: str | Path, problem: str) -> None:
        super().__init__(f"{path}: {problem}")
        self.path = str(path)
        self.problem = problem


@contextlib.contextmanager
def naming_file(path: str | Path, *, what: str = "file") -> Iterator[None]:
    """Around the reading of one file: every error its content can cause becomes an :class:`InputFileError`
    naming ``path``. A missing key, a value of the wrong type, a number too large for a float, a structure
    nested too deeply, or a ValueError from the checks that know no file name: the user sees which file is
    bad and why, never a traceback. An error that already names the file passes unchanged."""
    try:
        yield
    except InputFileError:
        raise
    except ValueError as exc:  # SoftcoevoError included
        if str(exc).startswith(str(path)):
            raise
        raise InputFileError(path, str(exc)) from None
    except KeyError as exc:
        raise InputFileError(path, f"malformed {what}: missing key {exc}") from None
    except (TypeError, AttributeError, IndexError) as exc:
        raise InputFileError(path, f"malformed {what}: {exc}") from None
    except OverflowError as exc:
        raise InputFileError(path, f"a number out of range in the {what} ({exc})") from None
    except RecursionError:
        raise InputFileError(path, f"the {what} is nested too deeply") from None
