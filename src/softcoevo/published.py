"""Published results folders (``reproduction/<study>/``): what a study keeps in the repository.

A published folder has the layout of a results directory (docs/architecture.md) but holds only what the
statistics, the figures and the determinism check need, so that it stays small enough to track:

- per run: its five outputs gzip-compressed (``generations.tsv.gz``, ``best.json.gz``, ``best.vxa.gz``,
  ``genomes.json.gz``, ``run.json.gz``; byte for byte the run's files once decompressed), no checkpoint;
- ``robustness/robustness.tsv.gz`` and ``robustness/sams.json`` (the offset sets are left out: they are
  drawn again from ``robustness.seed`` by ``softcoevo robustness``);
- ``methods_robustness/bodies.tsv`` (one row per run; ``softcoevo methods-robustness``);
- ``stats/`` and ``figures/`` (PNG and the GIF), rebuilt from the files above by :func:`regenerate`;
- with an environment study (config ``environments``): its runs under ``environments/{preset}/`` as above,
  and its tables, summary.md and ``fig_environments.png`` as the study wrote them (they re-simulate every
  SAM in every environment, so regenerating them is a rerun of ``softcoevo environments``, not a rebuild).

Every reader of run files resolves a name through :func:`softcoevo.layout.locate`, which falls back to ``NAME.gz``, so
``softcoevo stats`` and ``softcoevo figures`` read a published folder as they read a results directory
(through softcoevo.stored: bounded decompression, each run output checked against its run's digest);
:func:`restore_runs` unpacks the runs into a results directory, where Snakemake counts them as done (a
study that did not finish in one session continues from its published runs).
Gzip streams are written with ``mtime=0``: publishing the same results twice gives the same bytes.
What a manifest may name, and where restore may write, is confined (:func:`confined_config_path`,
:func:`confined_results_dir`; docs/architecture.md "Published folders").
"""

from __future__ import annotations

import gzip
import json
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from softcoevo import layout
from softcoevo.layout import locate
from softcoevo.runio import atomic_write_bytes, check_real_tree, output_dir, outputs_complete
from softcoevo.stored import read_bytes, read_regular, read_run_output

if TYPE_CHECKING:
    from softcoevo.studyconfig import StudyConfig

MANIFEST = "published.json"
"""The folder's manifest: which config made it and the matplotlib version its PNG files come from."""
MANIFEST_SCHEMA = "softcoevo/published/v1"
MAX_MANIFEST_BYTES = 64 * 2**10
"""The largest manifest read (64 KiB; softcoevo writes about 100 bytes)."""

RUN_FILES: tuple[str, ...] = layout.RUN_FILES
"""The files of a run that a published folder keeps (compressed): all of its outputs."""

FIGURE_SUFFIXES: tuple[str, ...] = (".png",)
"""Figure formats kept in a published folder (PDFs and the animation are rebuilt on demand by `softcoevo figures`)."""


def write_gzip(path: str | Path, data: bytes) -> None:
    """Write ``data`` gzip-compressed to ``path`` atomically, with no timestamp in the stream."""
    atomic_write_bytes(path, gzip.compress(data, compresslevel=9, mtime=0))


def write_manifest(out: str | Path, *, config_path: str | Path) -> None:
    """Record the study config (by :func:`confined_config_path`'s rule) and the plotting library's version."""
    import matplotlib

    config = confined_config_path(config_path, folder=out, what="--config")
    data = {"schema": MANIFEST_SCHEMA, "config": config, "matplotlib": matplotlib.__version__}
    atomic_write_bytes(Path(out) / MANIFEST, (json.dumps(data, indent=1) + "\n").encode("utf-8"))


def read_manifest(folder: str | Path) -> dict[str, str]:
    """The manifest of a published folder, its ``config`` checked by :func:`confined_config_path`'s rule;
    ValueError naming the file when it is missing, malformed or names a config outside its bounds."""
    path = Path(folder) / MANIFEST
    try:  # a regular file of its own (no FIFO to hang on, no link), small: checked before it is read
        data = json.loads(read_regular(path, limit=MAX_MANIFEST_BYTES, own=True).decode("utf-8"))
    except FileNotFoundError:
        raise ValueError(f"{path}: missing; {folder} is not a published folder (see `softcoevo publish`)") from None
    except (json.JSONDecodeError, UnicodeDecodeError, RecursionError) as exc:
        raise ValueError(f"{path}: not valid JSON ({type(exc).__name__})") from None
    if not isinstance(data, dict) or data.get("schema") != MANIFEST_SCHEMA or not isinstance(data.get("config"), str):
        raise ValueError(f"{path}: expected a {MANIFEST_SCHEMA} object with a 'config' path")
    if not isinstance(data.get("matplotlib", ""), str):
        raise ValueError(f"{path}: key 'matplotlib': expected a version string, got {type(data['matplotlib']).__name__}")
    confined_config_path(data["config"], folder=folder, what=f"{path}: config")
    return data


def _inside(path: Path, root: Path) -> bool:
    """Whether ``path``, links resolved, lies in ``root`` (links resolved)."""
    return path.resolve().is_relative_to(root.resolve())


def confined_config_path(config: str | Path, *, folder: str | Path, what: str) -> str:
    """The rule for the config a published folder names (docs/architecture.md "Published folders"): a
    relative path without ``..``, taken from the checkout (the current directory, where softcoevo runs),
    that resolves, links followed, inside the checkout or inside the published folder. An absolute path
    inside the checkout is recorded relative to it. Returns the path as recorded; ValueError otherwise."""
    checkout = Path.cwd()
    p = Path(config)
    if p.is_absolute() and _inside(p, checkout) and ".." not in p.parts:
        p = p.resolve().relative_to(checkout.resolve())
    if p.is_absolute() or ".." in p.parts:
        raise ValueError(f"{what}: {str(config)[:200]!r} must be a path relative to the checkout ({checkout}) "
                         "without '..' (a published folder names no file outside the checkout)")
    if not (_inside(checkout / p, checkout) or _inside(checkout / p, Path(folder))):
        raise ValueError(f"{what}: {str(config)[:200]!r} leads outside the checkout and the published folder "
                         "(through a link)")
    return p.as_posix()


def confined_results_dir(config: StudyConfig) -> Path:
    """A published config's ``results_dir`` as a place ``restore`` may unpack into: relative, without
    ``..``, inside the checkout (links followed); ValueError naming it otherwise (give --results instead)."""
    checkout = Path.cwd()
    p = Path(config.results_dir)
    if p.is_absolute() or ".." in p.parts or not _inside(checkout / p, checkout):
        raise ValueError(f"results_dir: {str(config.results_dir)[:200]!r} of the published config lies outside the "
                         f"checkout ({checkout}); give --results to say where to unpack the runs")
    return p


@dataclass(frozen=True)
class PublishReport:
    """What :func:`publish_runs` copied and what it found incomplete."""

    runs: int
    incomplete: list[str]
    robustness: bool


def run_dirs(config: StudyConfig, results: str | Path) -> list[Path]:
    """Every run directory a published folder of the study holds: the planned runs (softcoevo.layout),
    then the environment study's runs in the presets other than the config's own."""
    from softcoevo.environments import EnvironmentStudy, run_dir

    dirs = layout.planned_run_dirs(config, results)
    env = EnvironmentStudy.from_config(config)
    if env is not None:
        dirs += [run_dir(results, env, p, k) for p in env.presets if p != env.home for k in env.seeds]
    return dirs


ENVIRONMENT_KEPT: tuple[str, ...] = tuple(f for f in layout.ENVIRONMENT_FILES if not f.endswith(".pdf"))
"""The environment study's files a published folder keeps, as written (see the module docstring)."""


def publish_runs(config: StudyConfig, *, results: str | Path, out: str | Path) -> PublishReport:
    """Copy the finished runs and the robustness test of ``results`` into the published folder ``out``.

    A run is copied only once all its outputs exist (a run still in progress is listed as incomplete
    and left out); runs already in ``out`` are rewritten from ``results`` when present there.
    """
    results, out = Path(results), Path(out)
    copied, incomplete = 0, []
    for run_dir in run_dirs(config, results):
        if not outputs_complete(run_dir):
            incomplete.append(str(run_dir.relative_to(results)))
            continue
        target = output_dir(out / run_dir.relative_to(results), option="--out", within=out)
        for name in RUN_FILES:  # each checked against its run's digest first
            write_gzip(target / f"{name}.gz", _own_file(run_dir / name, results, reader=read_run_output))
        copied += 1
    rob, rob_out = layout.robustness_dir(results), layout.robustness_dir(out)
    has_rob = (rob / layout.ROBUSTNESS_TSV).is_file() and (rob / layout.SAMS_JSON).is_file()
    if has_rob:
        output_dir(rob_out, option="--out", within=out)
        write_gzip(rob_out / f"{layout.ROBUSTNESS_TSV}.gz", _own_file(rob / layout.ROBUSTNESS_TSV, results))
        atomic_write_bytes(rob_out / layout.SAMS_JSON, _own_file(rob / layout.SAMS_JSON, results))
    bodies = layout.methods_robustness_dir(results) / layout.METHODS_BODIES_TSV
    if bodies.is_file():  # small (one row per run): kept as written
        target = output_dir(layout.methods_robustness_dir(out), option="--out", within=out) / layout.METHODS_BODIES_TSV
        atomic_write_bytes(target, _own_file(bodies, results))
    env, env_out = layout.environments_dir(results), layout.environments_dir(out)
    if config.environments is not None and all((env / f).is_file() for f in ENVIRONMENT_KEPT):
        output_dir(env_out, option="--out", within=out)
        for f in ENVIRONMENT_KEPT:
            atomic_write_bytes(env_out / f, _own_file(env / f, results))
    return PublishReport(runs=copied, incomplete=incomplete, robustness=has_rob)


def restore_runs(config: StudyConfig, *, published: str | Path, results: str | Path) -> int:
    """Unpack the published runs (and the robustness test) of ``published`` into the results directory.

    Each run is unpacked whole or not at all: a run directory that already holds a finished run (all
    outputs, matching the digests its own run.json records) is left as it is, even when it differs from
    the published run; any other (a killed run's partial outputs and checkpoint, damaged files) gets the
    published run in its place, its checkpoint and attempt marker removed and run.json written last, so
    that no mix of local and published files is ever taken for a finished run. Every published file is read inside the folder (no link out of it), within the
    decompression bound and checked against the published run's digests. The robustness files are
    written after the runs, so that Snakemake sees them newer than their inputs. Returns the number of
    runs restored.
    """
    published, results = Path(published), Path(results)
    check_published_files(config, published)
    restored = 0
    for run_dir in run_dirs(config, published):
        if not all(locate(run_dir / name) for name in RUN_FILES):
            if locate(run_dir / layout.LEGACY_GENOMES_PKL) is not None:
                raise ValueError(f"{locate(run_dir / layout.LEGACY_GENOMES_PKL)}: a pickled genomes file of an older "
                                 "softcoevo, which this version does not read; publish the folder again")
            continue
        files = {name: _own_file(run_dir / name, published, reader=read_run_output)  # the four checked against run.json
                 for name in RUN_FILES}
        target = output_dir(results / run_dir.relative_to(published), option="results_dir", within=results)
        restored += _restore_run(target, files)
    rob, rob_out = layout.robustness_dir(published), layout.robustness_dir(results)
    if locate(rob / layout.ROBUSTNESS_TSV) and (rob / layout.SAMS_JSON).is_file():
        output_dir(rob_out, option="results_dir", within=results)
        pair = (layout.ROBUSTNESS_TSV, layout.SAMS_JSON)
        if not all((rob_out / name).exists() for name in pair):  # both local, or both published: never a mix
            for name in pair:
                atomic_write_bytes(rob_out / name, _own_file(rob / name, published, reader=read_bytes))
        sets = rob_out / layout.OFFSET_SETS_NPY
        if not sets.exists():  # not published: drawn again, exactly, from the seed
            import io

            import numpy as np

            from softcoevo.robustness import draw_offset_sets

            buf = io.BytesIO()
            r = config.robustness
            np.save(buf, draw_offset_sets(r.n_controllers, seed=r.seed))
            atomic_write_bytes(sets, buf.getvalue())
    bodies = layout.methods_robustness_dir(published) / layout.METHODS_BODIES_TSV
    target = layout.methods_robustness_dir(results) / layout.METHODS_BODIES_TSV
    if bodies.is_file() and not target.exists():  # after the runs and the robustness files, as they are its inputs
        output_dir(target.parent, option="results_dir", within=results)
        atomic_write_bytes(target, _own_file(bodies, published))
    return restored


def _own_file(path: Path, folder: Path, *, reader=None) -> bytes:
    """The bytes of a file softcoevo wrote into ``folder`` (a results directory or a published folder), as
    publish and restore copy it: found inside the folder, links of its directories resolved (none leads out),
    a regular file of one name (softcoevo.stored.open_regular: no link, FIFO or hard link), read by
    ``reader`` (default: bounded, unchecked by digest)."""
    found = locate(path) or path
    if not _inside(found.parent, folder) or (found.is_symlink() and not _inside(found, folder)):
        raise ValueError(f"{found}: a link out of the published folder {str(folder)!r}")
    return (reader or read_regular)(path)


def check_published_files(config: StudyConfig, published: str | Path) -> None:
    """Refuse a published folder whose run files are not what publish writes, before anything reads them:
    each one present is a regular file of one name inside the folder (softcoevo.stored.open_regular), and a
    run with any file has its run.json.gz, the record that vouches for the others (the readers would take
    a FIFO or a lost run.json for a run not yet published)."""
    import os

    from softcoevo.stored import open_regular

    published = Path(published)
    for run_dir in run_dirs(config, published):
        present = []
        for name in RUN_FILES:
            for candidate in (run_dir / name, run_dir / f"{name}.gz"):
                if os.path.lexists(candidate):
                    if candidate.is_symlink() and not _inside(candidate, published):
                        raise ValueError(f"{candidate}: a link out of the published folder {str(published)!r}")
                    os.close(open_regular(candidate, own=True))
                    present.append(name)
        if present and layout.RUN_JSON not in present:
            raise ValueError(f"{run_dir}: holds {', '.join(sorted(set(present)))} but no {layout.RUN_JSON}.gz, the "
                             "record that vouches for them; restore it, or publish the run again")
    others = [layout.robustness_dir(published) / name for name in (layout.ROBUSTNESS_TSV, layout.SAMS_JSON)]
    others.append(layout.methods_robustness_dir(published) / layout.METHODS_BODIES_TSV)
    others += [layout.environments_dir(published) / name for name in ENVIRONMENT_KEPT]
    for path in others:
        for candidate in (path, path.with_name(path.name + ".gz")):
            if os.path.lexists(candidate):
                _own_file(candidate, published, reader=lambda p: os.close(open_regular(p, own=True)))


def _restore_run(target: Path, files: dict[str, bytes]) -> bool:
    """Put one published run (``files``: name -> bytes) into ``target`` unless a finished run is there;
    True when it was written. The run's lock is held meanwhile (a run in progress there stops it)."""
    from softcoevo.runio import RunDirLock, output_dir

    if outputs_complete(target) and _finished_intact(target):
        return False
    lock = RunDirLock(output_dir(target, option="--results"))
    try:
        (target / layout.RUN_JSON).unlink(missing_ok=True)  # the directory reads as unfinished until the end
        for stale in (layout.CHECKPOINT_JSON, layout.ATTEMPT_MARKER):
            (target / stale).unlink(missing_ok=True)
        for name in RUN_FILES:
            if name != layout.RUN_JSON:
                atomic_write_bytes(target / name, files[name])
        atomic_write_bytes(target / layout.RUN_JSON, files[layout.RUN_JSON])
    finally:
        lock.release()
    return True


def _finished_intact(run_dir: Path) -> bool:
    """Whether every output of ``run_dir`` matches the digest its run.json records."""
    try:
        for name in RUN_FILES:
            read_run_output(run_dir / name)
    except ValueError:
        return False
    return True


def regenerate(config: StudyConfig, *, published: str | Path, out: str | Path | None = None) -> list[Path]:
    """Rebuild ``stats/`` and the PNG/GIF figures from a published folder, without evolving anything.

    ``out`` defaults to the folder itself. Only the animation simulates (its one SAM, for one
    actuation period); no evolution run and no robustness simulation is repeated. Returns the files
    written.
    """
    from softcoevo.stats.report import run_stats
    from softcoevo.figures.build import build_figures

    published = Path(published)
    out = published if out is None else Path(out)
    stats_dir = layout.stats_dir(out)
    figures_dir = layout.figures_dir(out)
    staging = out / ".figures-staging"
    for written_dir in (stats_dir, figures_dir, staging):  # written and deleted in: real directories of out
        check_real_tree(written_dir, inside=out, option="--out" if out != published else "--published")
    check_published_files(config, published)
    summary = run_stats(config, results=published, out=stats_dir)
    shutil.rmtree(staging, ignore_errors=True)
    written, gaps = build_figures(config, results=published, out=staging, animate=False)
    for gap in gaps:
        print(f"softcoevo regenerate: warning: {gap}")
    figures_dir.mkdir(parents=True, exist_ok=True)
    kept = []
    for path in written:
        if path.suffix in FIGURE_SUFFIXES:
            target = figures_dir / path.name
            atomic_write_bytes(target, path.read_bytes())
            kept.append(target)
    shutil.rmtree(staging, ignore_errors=True)
    return [summary, *sorted(stats_dir.glob("*.tsv")), *kept]
