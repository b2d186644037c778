"""Run-directory outputs shared by coevolution and AFPO (docs/architecture.md "Run directory").

Every file is written atomically (a temporary file in the same directory, flushed and fsynced, then
``os.replace``), so a run killed at any instant leaves either the old or the new version of each file,
never a torn one. ``checkpoint.json`` holds the whole state of a run after its latest half-step or
generation; a run started on a directory holding one resumes from it.

``checkpoint.json`` and ``genomes.json`` are data only (softcoevo.statedata: JSON, floats exact); a
pickled checkpoint of an older version is refused, never loaded (unpickling can run code).

Reproducibility: ``generations.tsv`` (except its ``wall_s`` column), ``best.json``, ``best.vxa`` and
``genomes.json`` are bit-identical between repeats, thread counts and kill-and-resume; in ``run.json``
only the ``execution`` section (threads, wall times, sessions) differs. ``checkpoint.json`` holds wall
times too, so it is not compared.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import platform
import tempfile
from collections.abc import Callable, Mapping, Sequence
from importlib import metadata
from pathlib import Path
from typing import TYPE_CHECKING, Any

from softcoevo import statedata
from softcoevo.brief import brief
from softcoevo.canvas import FLAT_ORDER, xyz_to_flat
from softcoevo.layout import (BEST_JSON, BEST_SCHEMA, CHECKPOINT_JSON, GENERATIONS_TSV, GENOMES_JSON, GENOMES_SCHEMA,
                              LEGACY_CHECKPOINT_PKL, LOCK, RUN_FILES, RUN_JSON)

if TYPE_CHECKING:
    from softcoevo.studyconfig import StudyConfig

GENERATION_COLUMNS: tuple[str, ...] = (
    "half_step",
    "population",
    "generation",
    "best_fitness",
    "mean_fitness",
    "median_fitness",
    "best_ever_fitness",
    "n_species",
    "n_simulations",
    "n_cache_hits",
    "n_diverged",
    "wall_s",
)
CHECKPOINT_SCHEMA = "softcoevo/checkpoint/v2"
"""``schema`` of checkpoint.json (v1 was the pickled checkpoint.pkl, which is refused)."""


def _current_umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


_FILE_MODE = 0o666 & ~_current_umask()  # what open() would give; mkstemp alone gives 0600


# -- atomic writes -------------------------------------------------------------------------------
def atomic_write_bytes(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` via a temporary file in the same directory and ``os.replace``."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        os.chmod(tmp, _FILE_MODE)
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def atomic_write_text(path: str | Path, text: str) -> None:
    atomic_write_bytes(path, text.encode("utf-8"))


def output_dir(path: str | Path, *, option: str = "--out", within: str | Path | None = None) -> Path:
    """Create an output directory (and parents); ValueError naming ``option`` when that is impossible.

    Outputs are then written with :func:`atomic_write_bytes` (a new file renamed over the final name),
    so a symlink planted under an output's name is replaced, never followed. The directory itself must
    not be a symlink (one planted there would send every write, and every removal of a stale output,
    elsewhere); when it lies under ``within`` (the tree it belongs to, e.g. the results directory), every
    directory from ``within`` down to it must be a real one (:func:`check_real_tree`).
    """
    path = Path(path)
    if within is not None and is_under(path, within):
        check_real_tree(path, inside=within, option=option)
    if path.is_symlink():
        raise ValueError(f"{option}: {str(path)!r} is a symbolic link; give the real directory (or remove the link)")
    if path.exists() and not path.is_dir():
        raise ValueError(f"{option}: {str(path)!r} exists and is not a directory")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ValueError(f"{option}: cannot create the directory {str(path)!r} ({exc.strerror})") from None
    if not os.access(path, os.W_OK | os.X_OK):
        raise ValueError(f"{option}: the directory {str(path)!r} is not writable")
    return path


def check_real_tree(path: str | Path, *, inside: str | Path, option: str) -> None:
    """Refuse ``path`` unless it lies under ``inside`` and no directory between them is a symlink or a file.

    ``inside`` itself may be a link (a results directory moved to another disk); below it, the project
    creates every directory, so a link there was planted and would redirect writes out of the tree.
    Missing directories are fine (the caller creates them).
    """
    if not is_under(path, inside):
        raise ValueError(f"{option}: {str(path)!r} is not inside {str(inside)!r}")
    root = Path(os.path.abspath(inside))
    current = root
    parts = Path(os.path.abspath(path)).relative_to(root).parts
    for part in parts:
        current = current / part
        if current.is_symlink():
            raise ValueError(f"{option}: {str(current)!r} is a symbolic link; the directories under "
                             f"{str(root)!r} must be real ones (remove the link)")
        if current.exists() and not current.is_dir():
            raise ValueError(f"{option}: {str(current)!r} exists and is not a directory")


def is_under(path: str | Path, root: str | Path) -> bool:
    """Whether ``path`` is ``root`` or lies below it, by their absolute, normalised spelling (no link resolved)."""
    path, root = os.path.abspath(path), os.path.abspath(root)
    return os.path.commonpath([path, root]) == root


def open_no_follow(path: str | Path, flags: int, mode: int = 0o644) -> int:
    """``os.open`` that never follows a symlink at ``path`` (O_NOFOLLOW): a planted link, dangling or not,
    is refused with a ValueError naming it, and its target is neither created nor changed."""
    try:
        return os.open(path, flags | os.O_NOFOLLOW | getattr(os, "O_CLOEXEC", 0), mode)
    except OSError as exc:
        if os.path.islink(path):
            raise ValueError(f"{path}: is a symbolic link; the project never writes through one (remove it)") from None
        raise ValueError(f"{path}: cannot open ({exc.strerror})") from None


def is_plain_file(path: str | Path) -> bool:
    """A regular file that is not a symlink (what the project reads back of its own bookkeeping files)."""
    return Path(path).is_file() and not Path(path).is_symlink()


def check_own_lock(path: Path, st: os.stat_result) -> None:
    """Refuse a lock file that is not one the project made: a regular file of one name (a hard link planted
    under ``.lock`` would have the lock write its holder line into another file), owned by this user."""
    import stat

    if not stat.S_ISREG(st.st_mode):
        raise ValueError(f"{path}: not a regular file; the run's lock is one (remove it)")
    if st.st_nlink != 1:
        raise ValueError(f"{path}: a hard link ({st.st_nlink} names for one file); the run's lock would write into "
                         "a file that is not its own (remove it)")
    if hasattr(os, "geteuid") and st.st_uid != os.geteuid():
        raise ValueError(f"{path}: belongs to another user; the run's lock writes only into its own file (remove it)")


class RunDirLock:
    """An exclusive lock on a run directory, so that one process at a time writes it.

    ``fcntl.flock`` on ``DIR/.lock``: the kernel releases it when the holder exits or is killed, so a
    lock left by a killed run never blocks its restart. The file holds the holder's pid, host and start
    time, for the message the next process prints. It is opened without following links (a planted
    ``.lock`` symlink is refused, its target untouched). With ``wait``, a lock held by another process is
    waited for instead of refused (``waited`` then says so): two Snakemake invocations on one results
    directory run a shared job once, the second one finding it done.
    """

    def __init__(self, run_dir: Path, *, wait: bool = False, log: Callable[[str], None] | None = None) -> None:
        import fcntl
        import socket
        import time

        self.path = run_dir / LOCK
        self.waited = False
        self._fd: int | None = open_no_follow(self.path, os.O_RDWR | os.O_CREAT | os.O_NONBLOCK)
        try:
            check_own_lock(self.path, os.fstat(self._fd))
        except ValueError:
            self.release()
            raise
        try:
            fcntl.flock(self._fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            holder = os.pread(self._fd, 512, 0).decode("utf-8", "replace").strip() or "another process"
            if not wait:
                self.release()
                raise ValueError(
                    f"--out: run directory {str(run_dir)!r} is in use by {holder}; wait for it to finish "
                    "or give this run another --out") from None
            if log is not None:
                log(f"run directory {str(run_dir)!r} is in use by {holder}: waiting for it to finish")
            try:
                fcntl.flock(self._fd, fcntl.LOCK_EX)
            except BaseException:
                self.release()
                raise
            self.waited = True
        stamp = time.strftime("%Y-%m-%dT%H:%M:%S", time.localtime())
        os.ftruncate(self._fd, 0)
        os.pwrite(self._fd, f"process {os.getpid()} on {socket.gethostname()} since {stamp}\n".encode(), 0)

    def release(self) -> None:
        """Give the lock up (also done by the kernel when the process ends)."""
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None


def prepare_run_dir(path: str | Path, *, wait: bool = False, log: Callable[[str], None] | None = None) -> RunDirLock:
    """Create the run directory (and parents), lock it against other writers (waiting for them with
    ``wait``), and remove the temporary files a killed run left behind (only once locked: they may be
    another live writer's)."""
    path = output_dir(path)
    lock = RunDirLock(path, wait=wait, log=log)
    for stale in path.glob(".*.tmp"):
        stale.unlink()
    return lock


# -- checkpoint ----------------------------------------------------------------------------------
MAX_CHECKPOINT_BYTES = 1 * 2**30
"""The largest checkpoint.json read back (1 GiB; a paper-scale run's is a few MB, most of it its cache):
checked before a byte is parsed."""


def save_checkpoint(run_dir: str | Path, state: Mapping[str, Any]) -> None:
    """Write the run state (JSON data) atomically into ``run_dir/checkpoint.json``."""
    payload = {"schema": CHECKPOINT_SCHEMA, **state}
    atomic_write_bytes(Path(run_dir) / CHECKPOINT_JSON, statedata.dumps(payload))


def load_checkpoint(run_dir: str | Path) -> dict[str, Any] | None:
    """The state saved by :func:`save_checkpoint` (JSON data), or None when the directory holds none.

    A ``checkpoint.pkl`` of an older softcoevo is refused without being read (unpickling can run code),
    with what to do; a file that is not a checkpoint is a ValueError naming it and saying to delete it.
    """
    run_dir = Path(run_dir)
    legacy = run_dir / LEGACY_CHECKPOINT_PKL
    if legacy.exists() or legacy.is_symlink():
        raise ValueError(
            f"{legacy}: a pickled checkpoint of an older softcoevo; this version does not load pickles (loading one "
            f"can run code). To restart the run from scratch, delete the run directory {str(run_dir)!r}; to finish "
            "it as it was, run it with the softcoevo version that wrote it")
    path = run_dir / CHECKPOINT_JSON
    if not os.path.lexists(path):
        return None
    from softcoevo.stored import read_regular

    try:
        state = statedata.loads(read_regular(path, limit=MAX_CHECKPOINT_BYTES, own=True), path)
    except statedata.StateError as exc:
        raise ValueError(f"{exc}; delete it to restart the run from scratch") from None
    if statedata.schema_of(state) != CHECKPOINT_SCHEMA:
        raise ValueError(f"{path}: not a softcoevo checkpoint (expected schema {CHECKPOINT_SCHEMA!r}); "
                         "delete it to restart the run from scratch")
    return state


def _as_data(value: Any) -> Any:
    """``value`` as it reads back from a JSON file (tuples become lists), for comparisons with file data."""
    return json.loads(json.dumps(value, allow_nan=True))


def check_resume_identity(saved: Any, current: Mapping[str, Any], *, path: str | Path) -> None:
    """Refuse to resume a checkpoint made with different settings; name the first differing key (values
    shown bounded, whatever the file holds)."""
    if not isinstance(saved, dict):
        raise ValueError(f"{path}: identity: expected an object, got {brief(saved)}; delete it to restart the run")
    current = _as_data(current)
    for key in sorted(set(saved) | set(current), key=str):
        if saved.get(key) != current.get(key):
            name = str(key)[:80]  # JSON keys are strings; a crafted one may be long
            raise ValueError(
                f"{path}: the checkpoint was made with {name}={brief(saved.get(key))} but this run has "
                f"{name}={brief(current.get(key))}; use another --out directory or the same settings"
            )


# -- generations.tsv -----------------------------------------------------------------------------
def _fmt(value: Any) -> str:
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, float):
        return "nan" if math.isnan(value) else repr(value)
    return str(value)


def format_generations_tsv(rows: Sequence[Mapping[str, Any]]) -> str:
    """Header plus one line per row; floats in full precision (repr), ``wall_s`` with 3 decimals."""
    lines = ["\t".join(GENERATION_COLUMNS)]
    for row in rows:
        missing = [c for c in GENERATION_COLUMNS if c not in row]
        if missing:
            raise ValueError(f"generations row {dict(row)!r} lacks columns {missing}")
        cells = [_fmt(row[c]) if c != "wall_s" else f"{float(row[c]):.3f}" for c in GENERATION_COLUMNS]
        lines.append("\t".join(cells))
    return "\n".join(lines) + "\n"


def write_generations_tsv(run_dir: str | Path, rows: Sequence[Mapping[str, Any]]) -> None:
    atomic_write_text(Path(run_dir) / GENERATIONS_TSV, format_generations_tsv(rows))


# -- best.json / best.vxa / genomes.json / run.json -----------------------------------------------
def _json_text(obj: Any) -> str:
    return json.dumps(obj, indent=1, allow_nan=False) + "\n"


def write_best_json(run_dir: str | Path, best: Mapping[str, Any]) -> None:
    required = (
        "schema", "method", "strategy", "n", "seed", "dims", "flat_order", "materials",
        "phase_offsets", "fitness", "resimulated", "sam_genome_key", "controller_genome_key", "generation",
    )
    missing = [k for k in required if k not in best]
    if missing:
        raise ValueError(f"best.json record lacks keys {missing}")
    atomic_write_text(Path(run_dir) / BEST_JSON, _json_text(dict(best)))


def write_genomes_json(run_dir: str | Path, content: Mapping[str, Any]) -> None:
    """genomes.json: the genomes as JSON data (softcoevo.coevolution.neatdata), ``schema`` first."""
    if content.get("schema") != GENOMES_SCHEMA:
        raise ValueError(f"genomes record needs schema {GENOMES_SCHEMA!r}")
    atomic_write_bytes(Path(run_dir) / GENOMES_JSON, statedata.dumps(dict(content), indent=1))


def package_versions() -> dict[str, str]:
    """Versions of Python and the packages that decide a run's numbers."""
    out = {"python": platform.python_version()}
    for dist in ("softcoevo", "neat-python", "numpy", "scipy"):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[dist] = "not installed"
    return out


def write_run_json(run_dir: str | Path, info: Mapping[str, Any]) -> None:
    """run.json: reproducible fields first; everything run-history-specific sits under ``execution``."""
    if "execution" not in info:
        raise ValueError("run.json record needs an 'execution' section (threads, wall times)")
    atomic_write_text(Path(run_dir) / RUN_JSON, _json_text(dict(info)))


def outputs_complete(run_dir: str | Path) -> bool:
    return all((Path(run_dir) / name).is_file() for name in RUN_FILES)


def file_digests(run_dir: str | Path, names: Sequence[str]) -> dict[str, str]:
    """SHA-256 (hex) of each named file of a run directory."""
    return {name: hashlib.sha256((Path(run_dir) / name).read_bytes()).hexdigest() for name in names}


def check_output_digests(run_dir: str | Path, recorded: Mapping[str, str]) -> None:
    """Refuse a finished run whose outputs differ from what the run wrote (truncated, edited or replaced),
    naming the first such file and what to do."""
    from softcoevo.stored import read_regular

    for name, digest in sorted(recorded.items()):
        path = Path(run_dir) / name
        if not os.path.lexists(path):
            continue  # a missing output is written again by the caller
        if hashlib.sha256(read_regular(path, own=True)).hexdigest() != digest:
            raise ValueError(
                f"{path}: differs from the file this run wrote (truncated, edited or replaced); restore it, "
                f"or delete the run directory {str(Path(run_dir))!r} to compute the run again"
            )


STUDY_RECORD_SECTIONS: tuple[str, ...] = ("physics", "encoding", "coevolution", "afpo")
"""The study-config sections a run records in run.json: those that shape evolution. Scheduling
(threads, resources), where results go (results_dir) and the analysis (robustness, stats) never change a
run, so editing them must not change its files."""


def study_record(study: StudyConfig | None) -> dict[str, Any] | None:
    """The part of the study config that run.json records (:data:`STUDY_RECORD_SECTIONS`), as written."""
    if study is None:
        return None
    sections = list(STUDY_RECORD_SECTIONS)
    if study.encoding.hyperneat:
        sections.append("hyperneat")  # it shapes the run only then
    return {k: study.section(k) for k in sections}


# -- helpers shared by the coevolution and AFPO loops --------------------------------------------
def _finite_or_none(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def best_record(
    *,
    method: str,
    strategy: str | None,
    n: int | None,
    seed: int,
    materials: Any,
    offsets: Any,
    fitness: float,
    resimulated: Any,
    sam_genome_key: int,
    controller_genome_key: int | None,
    generation: int,
    readings: Mapping[str, float] | None = None,
) -> dict[str, Any]:
    """The best.json record (docs/architecture.md), flat lists in x-fastest order; ``readings`` (every reading
    of the re-simulated best SAM, a study that reads other than the paper's corner) goes in ``resimulated``."""
    import numpy as np

    m = np.asarray(materials)
    o = np.asarray(offsets, dtype=np.float64)
    return {
        "schema": BEST_SCHEMA,
        "method": method,
        "strategy": strategy,
        "n": n,
        "seed": seed,
        "dims": list(m.shape),
        "flat_order": FLAT_ORDER,
        "materials": [int(v) for v in xyz_to_flat(m)],
        "phase_offsets": [float(v) for v in xyz_to_flat(o)],
        "fitness": float(fitness),
        "resimulated": {
            "displacement_z": _finite_or_none(float(resimulated.displacement_z)),
            "displacement_yz": _finite_or_none(float(resimulated.displacement_yz)),
            "diverged": bool(resimulated.diverged),
            **({} if readings is None else {"readings": {k: _finite_or_none(float(v)) for k, v in readings.items()}}),
        },
        "sam_genome_key": int(sam_genome_key),
        "controller_genome_key": None if controller_genome_key is None else int(controller_genome_key),
        "generation": int(generation),
    }


def format_duration(seconds: float) -> str:
    if not math.isfinite(seconds) or seconds < 0:
        return "?"
    s = int(round(seconds))
    h, rem = divmod(s, 3600)
    m, s = divmod(rem, 60)
    return f"{h}h{m:02d}m{s:02d}s" if h else (f"{m}m{s:02d}s" if m else f"{s}s")


def progress_line(
    prefix: str, row: Mapping[str, Any], *, pairs_per_s: float, sims_per_s: float, eta_s: float, total_steps: int
) -> str:
    """One log line per half-step or generation: best, mean, simulations per second, ETA."""
    return (
        f"[{prefix}] {row['half_step']}/{total_steps} {row['population']} gen {row['generation']}: "
        f"best {row['best_fitness']:.6g} mean {row['mean_fitness']:.6g} best-ever {row['best_ever_fitness']:.6g} | "
        f"{row['n_simulations']} sims, {row['n_cache_hits']} cached, {row['n_diverged']} diverged | "
        f"{sims_per_s:.0f} sims/s ({pairs_per_s:.0f} evals/s) | ETA {format_duration(eta_s)}"
    )


def load_json(path: str | Path) -> dict[str, Any]:
    with open(path, encoding="utf-8") as fh:
        return json.load(fh)
