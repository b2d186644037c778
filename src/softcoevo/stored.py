"""Reading stored outputs back: ``NAME`` or ``NAME.gz``, decompressed within a bound, checked against the
digests the run recorded.

Why: the statistics, the robustness test, the figures, the evidence tables, publish and restore all read
run files that someone may have edited, cut or replaced since the run wrote them (a fitness raised in
``best.json``, rows cut off ``generations.tsv``), and published folders hold gzip files that can expand
without limit (4 MB holding 4 GiB). :func:`read_run_output` is the one way those consumers read a run's
output: a file that differs from the SHA-256 its run recorded in ``run.json`` (``execution.outputs_sha256``,
written by softcoevo.runio) is refused, naming the file. A run directory without ``run.json`` is a run
that has not finished; its files are read unchecked (the statistics report such a run as partial).
Standard library at import (pandas only inside read_tsv); the readers every consumer imports: read_bytes,
read_text, read_tsv.
"""

from __future__ import annotations

import gzip
import hashlib
import json
import zlib
from pathlib import Path
from typing import Any

from softcoevo.layout import RUN_FILES, RUN_JSON, locate

MAX_DECOMPRESSED_BYTES = 256 * 2**20
"""The most bytes a stored ``.gz`` file may expand to (256 MiB): far above any softcoevo output of a
paper-scale study (the largest, a genomes.json, is about 1 MB), far below what would exhaust memory."""

class AlteredFileError(ValueError):
    """A run's output differs from the digest its run recorded. Readers that report a missing or partial
    run as a gap let this one through: an altered result must stop the analysis, not vanish from it."""


def read_stored(path: str | Path, *, limit: int | None = None) -> bytes:
    """The content of ``path`` or of its ``.gz`` sibling, decompressed (at most ``limit`` bytes, by default
    :data:`MAX_DECOMPRESSED_BYTES`); FileNotFoundError / ValueError naming the file."""
    limit = MAX_DECOMPRESSED_BYTES if limit is None else limit
    found = locate(path)
    if found is None:
        raise FileNotFoundError(f"{path}: file is missing (nor is there {Path(path).name}.gz)")
    if found.suffix != ".gz" or Path(path).suffix == ".gz":
        return found.read_bytes()
    try:
        with gzip.open(found, "rb") as fh:
            data = fh.read(limit + 1)
    except (OSError, EOFError, zlib.error) as exc:
        raise ValueError(f"{found}: not a readable gzip file ({exc})") from None
    if len(data) > limit:
        raise ValueError(f"{found}: decompresses to more than {limit // 2**20} MiB, more than any softcoevo file "
                         "holds; refusing it (stored.MAX_DECOMPRESSED_BYTES)")
    return data


def recorded_digests(run_dir: str | Path) -> dict[str, str] | None:
    """The SHA-256 digests a finished run recorded for its outputs; None when it has no run.json yet."""
    record = Path(run_dir) / RUN_JSON
    if locate(record) is None:
        return None
    try:
        info = json.loads(read_stored(record).decode("utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError, RecursionError):
        raise ValueError(f"{locate(record)}: not valid JSON; restore the run's files or delete the run to "
                         "compute it again") from None
    digests = info.get("execution", {}).get("outputs_sha256") if isinstance(info, dict) else None
    if not isinstance(digests, dict) or not all(isinstance(v, str) for v in digests.values()):
        raise ValueError(f"{locate(record)}: records no output digests (execution.outputs_sha256)")
    return digests


def read_run_output(path: str | Path) -> bytes:
    """Read a file (as :func:`read_stored`); when it is an output of a finished run, check it against the
    digest its run.json records and refuse a mismatch (ValueError naming the file)."""
    path = Path(path)
    data = read_stored(path)
    if path.name in RUN_FILES and path.name != RUN_JSON:
        check_run_output(path, data)
    return data


def check_run_output(path: Path, data: bytes) -> None:
    """Refuse ``data`` read from the run output ``path`` unless it is what the run wrote (no run.json: unchecked)."""
    digests = recorded_digests(path.parent)
    if digests is None:
        return
    record = locate(path.parent / RUN_JSON)
    expected = digests.get(path.name)
    if expected is None:
        raise ValueError(f"{record}: records no digest of {path.name}")
    if hashlib.sha256(data).hexdigest() != expected:
        raise AlteredFileError(f"{locate(path)}: differs from the file its run wrote (the digest in {record}): edited, "
                         f"truncated or replaced; restore it, or delete the run directory {str(path.parent)!r} to "
                         "compute the run again")


def read_bytes(path: str | Path) -> bytes:
    """The content of ``path`` or of its ``.gz`` sibling, decompressed within MAX_DECOMPRESSED_BYTES and, for
    a run's output, checked against its run's digest (:func:`read_run_output`)."""
    return read_run_output(path)


def read_text(path: str | Path) -> str:
    """:func:`read_bytes` as UTF-8 text."""
    return read_bytes(path).decode("utf-8")


def read_tsv(path: str | Path, **read_csv_kwargs: Any):
    """``pd.read_csv(path, sep="\\t")`` of ``path`` or its ``.gz`` (a published folder), a run's output checked
    against its digest; FileNotFoundError / ValueError naming the file when it is missing or empty."""
    import io

    import pandas as pd

    path = Path(path)
    if locate(path) is None:
        raise FileNotFoundError(f"{path}: file is missing")
    data = read_run_output(path)
    if not data:
        raise ValueError(f"{path}: file is empty")
    try:
        return pd.read_csv(io.BytesIO(data), sep="\t", **read_csv_kwargs)
    except pd.errors.EmptyDataError:
        raise ValueError(f"{path}: file is empty") from None
