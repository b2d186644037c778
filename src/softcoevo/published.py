"""Published results folders (``reproduction/<study>/``): what a study keeps in the repository.

A published folder has the layout of a results directory (docs/architecture.md) but holds only what the
statistics, the figures and the determinism check need, so that it stays small enough to track:

- per run: its five outputs gzip-compressed (``generations.tsv.gz``, ``best.json.gz``, ``best.vxa.gz``,
  ``genomes.json.gz``, ``run.json.gz``; byte for byte the run's files once decompressed), no checkpoint;
- ``robustness/robustness.tsv.gz`` and ``robustness/sams.json`` (the offset sets are left out: they are
  drawn again from ``robustness.seed`` by ``softcoevo robustness``);
- ``stats/`` and ``figures/`` (PNG and the GIF), rebuilt from the files above by :func:`regenerate`;
- with an environment study (config ``environments``): its runs under ``environments/{preset}/`` as above,
  and its tables, summary.md and ``fig_environments.png`` as the study wrote them (they re-simulate every
  SAM in every environment, so regenerating them is a rerun of ``softcoevo environments``, not a rebuild).

Every reader of run files resolves a name through :func:`softcoevo.layout.locate`, which falls back to ``NAME.gz``, so
``softcoevo stats`` and ``softcoevo figures`` read a published folder as they read a results directory;
:func:`restore_runs` unpacks the runs into a results directory, where Snakemake counts them as done (a
study that did not finish in one session continues from its published runs).
Gzip streams are written with ``mtime=0``: publishing the same results twice gives the same bytes.
"""

from __future__ import annotations

import gzip
import json
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from softcoevo import layout
from softcoevo.layout import locate, read_bytes
from softcoevo.runio import atomic_write_bytes, check_real_tree, output_dir, outputs_complete

if TYPE_CHECKING:
    from softcoevo.studyconfig import StudyConfig

MANIFEST = "published.json"
"""The folder's manifest: which config made it and the matplotlib version its PNG files come from."""
MANIFEST_SCHEMA = "softcoevo/published/v1"

RUN_FILES: tuple[str, ...] = layout.RUN_FILES
"""The files of a run that a published folder keeps (compressed): all of its outputs."""

FIGURE_SUFFIXES: tuple[str, ...] = (".png",)
"""Figure formats kept in a published folder (PDFs and the animation are rebuilt on demand by `softcoevo figures`)."""


def write_gzip(path: str | Path, data: bytes) -> None:
    """Write ``data`` gzip-compressed to ``path`` atomically, with no timestamp in the stream."""
    atomic_write_bytes(path, gzip.compress(data, compresslevel=9, mtime=0))


def write_manifest(out: str | Path, *, config_path: str) -> None:
    """Record the study config (a path relative to the checkout) and the plotting library's version."""
    import matplotlib

    data = {"schema": MANIFEST_SCHEMA, "config": str(config_path), "matplotlib": matplotlib.__version__}
    atomic_write_bytes(Path(out) / MANIFEST, (json.dumps(data, indent=1) + "\n").encode("utf-8"))


def read_manifest(folder: str | Path) -> dict[str, str]:
    """The manifest of a published folder; ValueError naming the file when it is missing or malformed."""
    path = Path(folder) / MANIFEST
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ValueError(f"{path}: missing; {folder} is not a published folder (see `softcoevo publish`)") from None
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not valid JSON ({exc})") from None
    if not isinstance(data, dict) or data.get("schema") != MANIFEST_SCHEMA or not isinstance(data.get("config"), str):
        raise ValueError(f"{path}: expected a {MANIFEST_SCHEMA} object with a 'config' path")
    return data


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
        for name in RUN_FILES:
            write_gzip(target / f"{name}.gz", (run_dir / name).read_bytes())
        copied += 1
    rob, rob_out = layout.robustness_dir(results), layout.robustness_dir(out)
    has_rob = (rob / layout.ROBUSTNESS_TSV).is_file() and (rob / layout.SAMS_JSON).is_file()
    if has_rob:
        output_dir(rob_out, option="--out", within=out)
        write_gzip(rob_out / f"{layout.ROBUSTNESS_TSV}.gz", (rob / layout.ROBUSTNESS_TSV).read_bytes())
        atomic_write_bytes(rob_out / layout.SAMS_JSON, (rob / layout.SAMS_JSON).read_bytes())
    env, env_out = layout.environments_dir(results), layout.environments_dir(out)
    if config.environments is not None and all((env / f).is_file() for f in ENVIRONMENT_KEPT):
        output_dir(env_out, option="--out", within=out)
        for f in ENVIRONMENT_KEPT:
            atomic_write_bytes(env_out / f, (env / f).read_bytes())
    return PublishReport(runs=copied, incomplete=incomplete, robustness=has_rob)


def restore_runs(config: StudyConfig, *, published: str | Path, results: str | Path) -> int:
    """Unpack the published runs (and the robustness test) of ``published`` into the results directory.

    Files already in ``results`` are left as they are. The robustness files are written after the runs,
    so that Snakemake sees them newer than their inputs. Returns the number of runs restored.
    """
    published, results = Path(published), Path(results)
    restored = 0
    for run_dir in run_dirs(config, published):
        if not all(locate(run_dir / name) for name in RUN_FILES):
            continue
        target = output_dir(results / run_dir.relative_to(published), option="results_dir", within=results)
        wrote = False
        for name in RUN_FILES:
            if not (target / name).exists():
                atomic_write_bytes(target / name, read_bytes(run_dir / name))
                wrote = True
        restored += wrote
    rob, rob_out = layout.robustness_dir(published), layout.robustness_dir(results)
    if locate(rob / layout.ROBUSTNESS_TSV) and (rob / layout.SAMS_JSON).is_file():
        output_dir(rob_out, option="results_dir", within=results)
        for name in (layout.ROBUSTNESS_TSV, layout.SAMS_JSON):
            if not (rob_out / name).exists():
                atomic_write_bytes(rob_out / name, read_bytes(rob / name))
        sets = rob_out / layout.OFFSET_SETS_NPY
        if not sets.exists():  # not published: drawn again, exactly, from the seed
            import io

            import numpy as np

            from softcoevo.robustness import draw_offset_sets

            buf = io.BytesIO()
            r = config.robustness
            np.save(buf, draw_offset_sets(r.n_controllers, seed=r.seed))
            atomic_write_bytes(sets, buf.getvalue())
    return restored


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
