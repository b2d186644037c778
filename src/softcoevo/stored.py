"""Reading stored outputs back: ``NAME`` or ``NAME.gz``, decompressed within a bound, checked against the
digests the run recorded.

Why: the statistics, the robustness test, the figures, the evidence tables, publish and restore all read
run files that someone may have edited, cut or replaced since the run wrote them (a fitness raised in
``best.json``, rows cut off ``generations.tsv``), and published folders hold gzip files that can expand
without limit (4 MB holding 4 GiB). :func:`read_run_output` is the one way those consumers read a run's
output: a file that differs from the SHA-256 its run recorded in ``run.json`` (``execution.outputs_sha256``,
written by softcoevo.runio) is refused, naming the file. A run directory without ``run.json`` is a run
that has not finished; its files are read unchecked (the statistics report such a run as partial).
A run directory without ``run.json`` holding ``.gz`` outputs is a published run that lost its proof (a
published folder keeps only finished runs): it is refused.

Every file is checked for what it is before it is opened (:func:`open_regular`): a regular file (never a
FIFO or a device, which would block the reader or feed it without end), found by ``lstat`` and opened with
``O_NONBLOCK``; a file the project writes (:data:`OWN_NAMES`) is moreover no symbolic link and has one
name (no hard link planted to another file). Its size is bounded before it is read.
Standard library at import (pandas only inside read_tsv); the readers every consumer imports: read_bytes,
read_text, read_tsv.
"""

from __future__ import annotations

import gzip
import hashlib
import io
import json
import os
import stat
import zlib
from pathlib import Path
from typing import Any

from softcoevo import layout
from softcoevo.layout import RUN_FILES, RUN_JSON, locate

MAX_DECOMPRESSED_BYTES = 256 * 2**20
"""The most bytes a stored ``.gz`` file may expand to (256 MiB): far above any softcoevo output of a
paper-scale study (the largest, a genomes.json, is about 1 MB), far below what would exhaust memory."""

class AlteredFileError(ValueError):
    """A run's output differs from the digest its run recorded. Readers that report a missing or partial
    run as a gap let this one through: an altered result must stop the analysis, not vanish from it."""


class UnvouchedFileError(AlteredFileError):
    """A run's output that no run.json vouches for, read where only a finished run's files belong; it stops
    the analysis as an altered file does."""


OWN_NAMES: frozenset[str] = frozenset({
    *RUN_FILES, layout.CHECKPOINT_JSON, *layout.ROBUSTNESS_FILES, layout.METHODS_BODIES_TSV,
    *layout.ENVIRONMENT_FILES, "published.json",
})
"""Names of the files softcoevo writes into a results directory or a published folder (and their ``.gz``):
read back only as regular files of one name, never through a link."""


def is_own_name(path: str | Path) -> bool:
    name = Path(path).name
    return name in OWN_NAMES or (name.endswith(".gz") and name[:-3] in OWN_NAMES)


_KINDS = ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO (named pipe)"), (stat.S_ISCHR, "a character device"),
          (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"))


def _kind(mode: int) -> str:
    return next((name for test, name in _KINDS if test(mode)), "not a regular file")


def open_regular(path: str | Path, *, own: bool | None = None) -> int:
    """A file descriptor of ``path`` for reading, once it is known to be a regular file; ValueError naming it
    otherwise (FileNotFoundError when it is absent). Checked by ``lstat`` before opening, opened with
    ``O_NONBLOCK`` (a FIFO put there after the check does not block) and checked again on the descriptor.

    ``own`` (default: the name is one of :data:`OWN_NAMES`): a file softcoevo writes, so a symbolic link
    or a second name (a hard link) means someone put it there: refused. Other files (a case, a SAM file
    the user names) may be links, to a regular file.
    """
    own = is_own_name(path) if own is None else own
    try:
        st = os.lstat(path) if own else os.stat(path)
    except FileNotFoundError:
        raise FileNotFoundError(f"{path}: file is missing") from None
    except OSError as exc:
        raise ValueError(f"{path}: cannot be examined ({exc.strerror})") from None
    if stat.S_ISLNK(st.st_mode):
        raise ValueError(f"{path}: a symbolic link, where softcoevo wrote a file; it reads its own files only as "
                         "regular files inside their folder (replace the link by the file)")
    if not stat.S_ISREG(st.st_mode):
        raise ValueError(f"{path}: {_kind(st.st_mode)}, not a regular file; refused without opening it")
    if own and st.st_nlink > 1:
        raise ValueError(f"{path}: a hard link ({st.st_nlink} names for one file); softcoevo writes its files under "
                         "one name, so this one was put there (replace it by a copy)")
    flags = os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0) | (os.O_NOFOLLOW if own else 0)
    try:
        fd = os.open(path, flags)
    except OSError as exc:
        raise ValueError(f"{path}: cannot open ({exc.strerror})") from None
    now = os.fstat(fd)
    if (now.st_dev, now.st_ino) != (st.st_dev, st.st_ino) or not stat.S_ISREG(now.st_mode):
        os.close(fd)
        raise ValueError(f"{path}: replaced while it was being opened; refused")
    return fd


def read_regular(path: str | Path, *, limit: int | None = None, own: bool | None = None) -> bytes:
    """The bytes of the regular file ``path`` (:func:`open_regular`), its size checked before reading:
    at most ``limit`` bytes (default :data:`MAX_DECOMPRESSED_BYTES`), ValueError naming it otherwise."""
    limit = MAX_DECOMPRESSED_BYTES if limit is None else limit
    fd = open_regular(path, own=own)
    with os.fdopen(fd, "rb") as fh:
        size = os.fstat(fh.fileno()).st_size
        if size > limit:
            raise ValueError(f"{path}: {size / 2**20:.1f} MiB, more than the {limit / 2**20:.0f} MiB any softcoevo "
                             "file of its kind holds; refused before reading it")
        data = fh.read(limit + 1)
    if len(data) > limit:
        raise ValueError(f"{path}: grew beyond {limit / 2**20:.0f} MiB while it was read; refused")
    return data


def _found(path: str | Path) -> Path | None:
    """``path`` if anything is there (a link or a FIFO included, for :func:`open_regular` to name), else
    its ``.gz`` if anything is there, else None."""
    path = Path(path)
    if os.path.lexists(path):
        return path
    packed = path.with_name(path.name + ".gz")
    return packed if os.path.lexists(packed) else None


def read_stored(path: str | Path, *, limit: int | None = None) -> bytes:
    """The content of ``path`` or of its ``.gz`` sibling, decompressed (at most ``limit`` bytes, by default
    :data:`MAX_DECOMPRESSED_BYTES`), each checked to be a regular file first (:func:`open_regular`);
    FileNotFoundError / ValueError naming the file."""
    limit = MAX_DECOMPRESSED_BYTES if limit is None else limit
    found = _found(path)
    if found is None:
        raise FileNotFoundError(f"{path}: file is missing (nor is there {Path(path).name}.gz)")
    if found.suffix != ".gz" or Path(path).suffix == ".gz":
        return read_regular(found, limit=limit)
    packed = read_regular(found, limit=limit)
    try:
        with gzip.open(io.BytesIO(packed), "rb") as fh:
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
    execution = info.get("execution") if isinstance(info, dict) else None
    digests = execution.get("outputs_sha256") if isinstance(execution, dict) else None
    if not isinstance(digests, dict) or not all(isinstance(v, str) for v in digests.values()):
        raise ValueError(f"{locate(record)}: key 'execution.outputs_sha256': the run's output digests are missing "
                         f"or not an object of strings (execution is {type(execution).__name__})")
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
        found = locate(path)
        if found is not None and found.suffix == ".gz" and path.suffix != ".gz":
            raise UnvouchedFileError(
                f"{found}: no {RUN_JSON}(.gz) beside it records its digest; a published folder keeps finished runs "
                f"only, so this run lost the record that vouches for its files: restore {RUN_JSON}.gz, or publish "
                "the run again")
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
