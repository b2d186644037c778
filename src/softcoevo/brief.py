"""A bounded rendering of any value, for error messages.

Why: an error message that shows the offending value with ``repr`` walks the whole value. A value read
from a file can be far larger than the file (a 389-byte YAML of nested aliases expands to billions of
nodes, all shared), so such a message can take gigabytes and hours to build. :func:`brief` looks at a
bounded number of elements at a bounded depth and cuts long strings, so its cost and its length are
bounded whatever the value. Standard library only (the workflow uses it while it parses).
"""

from __future__ import annotations

import reprlib
from typing import Any

_REPR = reprlib.Repr()
_REPR.maxlevel = 3
_REPR.maxtuple = _REPR.maxlist = _REPR.maxarray = _REPR.maxdict = _REPR.maxset = _REPR.maxfrozenset = 6
_REPR.maxdeque = 6
_REPR.maxstring = 80
_REPR.maxlong = 40
_REPR.maxother = 80

LIMIT = 300
"""The longest text :func:`brief` returns (characters)."""


def brief(value: Any) -> str:
    """``repr(value)`` shortened: at most 6 items per container, 3 levels, :data:`LIMIT` characters."""
    text = _REPR.repr(value)
    return text if len(text) <= LIMIT else text[: LIMIT - 3] + "..."
