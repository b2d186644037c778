"""The results layout: where each output of a study lives under its results directory, what each file is
called, and which function reads and writes each format.

The Snakemake rules (workflow/rules/common.smk), the commands, the statistics, the figures, the
robustness test, the environment study and the published folders all take their paths from here, so
that a directory or file name is spelled once. A published folder (``reproduction/*``) has the same
layout, with most files stored as ``NAME.gz`` (:func:`locate` finds either).

One reader and one writer per format (docs/architecture.md has the formats):

- run directory: ``generations.tsv`` (written by ``runio.format_generations_tsv``, read by
  ``stats.groups.read_generations``), ``best.json`` (``runio.best_record`` / ``runio.write_best_json``;
  ``bodies.load_best_json``), ``best.vxa`` (``physics.write_vxa``; ``physics.read_vxa``), ``genomes.json``
  (``runio.write_genomes_json``; ``coevolution.neatdata.genomes_from_data``), ``run.json`` (``runio.write_run_json``);
- robustness: ``offset_sets.npy`` and ``robustness.tsv`` (``robustness.write_outputs``;
  ``stats.robust.read_robustness``), ``sams.json`` (``robustness.write_sams_json``, :func:`read_sams_json`);
- robustness of the methods: ``methods_robustness/bodies.tsv`` (``method_robustness.write_bodies``,
  ``stats.methods.read_bodies``);
- stats: the tables :func:`stats_tables` names and ``summary.md`` (``stats.report.run_stats``; any
  table is read back with :func:`read_tsv`);
- figures: :data:`FIGURE_NAMES` (``figures.build.build_figures``);
- viewer pages: :func:`viewer_page` (``viewer.page.write_viewer``; its data block ``viewer.payload.read_payload``);
- environment study: :data:`ENVIRONMENT_FILES` (``environments.write_environment_study``).

Only the standard library is imported at module level: the workflow imports this module while it
parses, and the lowest layers (``runio``) import its names.
"""

from __future__ import annotations

import gzip
import json
import math
from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from softcoevo.studyconfig import StudyConfig

# -- run directories ----------------------------------------------------------------------------
COEVOLUTION_RUN = "coevolution/{strategy}/n{n}/seed{seed}"
"""A coevolution run directory, relative to the results directory (a Snakemake pattern as it stands)."""
AFPO_RUN = "afpo/seed{seed}"
"""An AFPO run directory, relative to the results directory."""

GENERATIONS_TSV = "generations.tsv"
BEST_JSON = "best.json"
BEST_VXA = "best.vxa"
GENOMES_JSON = "genomes.json"
RUN_JSON = "run.json"
RUN_FILES: tuple[str, ...] = (GENERATIONS_TSV, BEST_JSON, BEST_VXA, GENOMES_JSON, RUN_JSON)
"""The outputs of a run (declared by its rule, digested in run.json, kept by a published folder)."""
CHECKPOINT_JSON = "checkpoint.json"
"""The run's resumable state; deliberately not a declared output (Snakemake would delete it before a rerun)."""
LEGACY_CHECKPOINT_PKL = "checkpoint.pkl"
"""The pickled checkpoint of softcoevo before its data-only formats: refused, never loaded."""
LEGACY_GENOMES_PKL = "genomes.pkl"
"""The pickled genomes file of softcoevo before its data-only formats: never read."""
LOCK = ".lock"
"""The writer's lock of a run directory (``runio.RunDirLock``)."""
ATTEMPT_MARKER = ".snakemake-attempt"
"""Written by a run command given ``--attempt`` (a workflow job) while that attempt is in progress."""

BEST_SCHEMA = "softcoevo/best/v1"
"""``schema`` of ``best.json``."""
GENOMES_SCHEMA = "softcoevo/genomes/v2"
"""``schema`` of ``genomes.json`` (v1 was the pickled genomes.pkl)."""
PUBLISHED_SAMS_SCHEMA = "published_sams/v1"
"""``schema`` of a file of the authors' published layouts (``catheters.json``)."""

# -- the robustness test --------------------------------------------------------------------------
ROBUSTNESS = "robustness"
OFFSET_SETS_NPY = "offset_sets.npy"
ROBUSTNESS_TSV = "robustness.tsv"
SAMS_JSON = "sams.json"
ROBUSTNESS_FILES: tuple[str, ...] = (OFFSET_SETS_NPY, ROBUSTNESS_TSV, SAMS_JSON)
"""What ``softcoevo robustness`` writes into its directory."""

# -- the robustness of the methods ----------------------------------------------------------------
METHODS_ROBUSTNESS = "methods_robustness"
METHODS_BODIES_TSV = "bodies.tsv"
"""One row per run's best SAM under the robustness test's controllers (``method_robustness.write_bodies``;
``stats.methods.read_bodies``)."""
METHODS_BODY_COLUMNS: tuple[str, ...] = (
    "method", "strategy", "n", "seed", "fitness", "n_empty", "n_passive", "n_active", "n_sets", "n_diverged",
    "mean_yz", "median_yz", "sd_yz", "mean_z", "median_z", "sd_z",
)
"""The columns of ``bodies.tsv`` (metres; ``strategy`` AFPO and ``n`` 0 for AFPO runs)."""

# -- statistics and figures -----------------------------------------------------------------------
STATS = "stats"
SUMMARY_MD = "summary.md"
STATS_BASE_TABLES: tuple[str, ...] = (
    "final_fitness", "threshold", "threshold_tests", "shapiro_final", "kruskal", "dunn", "ranking",
    "friedman", "friedman_posthoc", "ranking_blocked", "strategies", "strategies_posthoc",
    "robustness_summary", "robustness_tests", "claims",
)
"""The tables of every study (``{name}.tsv``); the robustness ones need the robustness test's outputs."""
READING_TABLES: tuple[str, ...] = ("shapiro", "kruskal", "dunn", "ranking", "friedman", "friedman_posthoc", "ranking_blocked")
"""The n-group tables of a reading other than ``final`` (``{name}_{reading}.tsv``)."""

FIGURES = "figures"
FIG_CONVERGENCE = "fig1_convergence"
FIG_ROBUSTNESS = "fig2_robustness"
FIG_MORPHOLOGIES = "fig3_morphologies"
FIG_METHODS_ROBUSTNESS = "fig2_methods_robustness"
"""Per-body robustness of every run's best SAM, per method (only with ``methods_robustness.enabled``)."""
PHASE_MAP = "best_sam_phase_map"
"""The figures written as ``{stem}.png`` and ``{stem}.pdf`` (``figures.common.save_figure``)."""
ANIMATION_GIF = "best_sam_animation.gif"
FIGURE_NAMES: tuple[str, ...] = (
    f"{FIG_CONVERGENCE}.png", f"{FIG_CONVERGENCE}.pdf",
    f"{FIG_ROBUSTNESS}.png", f"{FIG_ROBUSTNESS}.pdf",
    f"{FIG_MORPHOLOGIES}.png", f"{FIG_MORPHOLOGIES}.pdf",
    ANIMATION_GIF,
    f"{PHASE_MAP}.png", f"{PHASE_MAP}.pdf",
)
"""Every file ``softcoevo figures`` writes for any study (:func:`figure_names` adds the optional ones)."""


def figure_names(study: StudyConfig) -> list[str]:
    """Every file ``softcoevo figures`` writes for this study: :data:`FIGURE_NAMES`, and the robustness of the
    methods' figure when ``methods_robustness.enabled``."""
    extra = [f"{FIG_METHODS_ROBUSTNESS}.png", f"{FIG_METHODS_ROBUSTNESS}.pdf"] if study.methods_robustness.enabled else []
    return list(FIGURE_NAMES) + extra


VIEWER_PAGE = "viewer_{method}.html"
"""The interactive page (``softcoevo view``) of the fittest SAM of a method of the robustness test, beside the figures."""
VIEWER_METHODS: tuple[str, ...] = ("coevolution", "afpo")
"""The methods whose fittest SAM the workflow writes a viewer page for."""

# -- the environment study --------------------------------------------------------------------------
ENVIRONMENTS = "environments"
ENVIRONMENT_RESULTS = "environments/{preset}"
"""The results directory (relative) of the runs evolved in a preset other than the config's own."""
ENVIRONMENT_TESTS = "tests"
"""The home-advantage tests (``tests.tsv``), which the claims table reads."""
ENVIRONMENT_TABLES: tuple[str, ...] = ("cross_runs", "cross_robustness", ENVIRONMENT_TESTS)
ENVIRONMENT_FIGURE = "fig_environments"
ENVIRONMENT_FILES: tuple[str, ...] = (
    *(f"{t}.tsv" for t in ENVIRONMENT_TABLES), SUMMARY_MD, f"{ENVIRONMENT_FIGURE}.png", f"{ENVIRONMENT_FIGURE}.pdf",
)
"""Every file ``softcoevo environments`` writes into its directory."""

# -- bookkeeping of the workflow ----------------------------------------------------------------------
LOGS = "logs"
BENCHMARKS = "benchmarks"
CONFIGS = "configs"
"""The validated configs the workflow hands to the commands (``config-<digest>.yaml``)."""


def coevolution_run_dir(results: str | Path, strategy: str, n: int, seed: int) -> Path:
    """``{results}/coevolution/{strategy}/n{n}/seed{seed}``."""
    return Path(results) / COEVOLUTION_RUN.format(strategy=str(strategy), n=int(n), seed=int(seed))


def afpo_run_dir(results: str | Path, seed: int) -> Path:
    """``{results}/afpo/seed{seed}``."""
    return Path(results) / AFPO_RUN.format(seed=int(seed))


def environment_results(results: str | Path, preset: str) -> Path:
    """``{results}/environments/{preset}``: the results directory of the runs evolved in another preset."""
    return Path(results) / ENVIRONMENT_RESULTS.format(preset=str(preset))


def robustness_dir(results: str | Path) -> Path:
    return Path(results) / ROBUSTNESS


def methods_robustness_dir(results: str | Path) -> Path:
    return Path(results) / METHODS_ROBUSTNESS


def stats_dir(results: str | Path) -> Path:
    return Path(results) / STATS


def figures_dir(results: str | Path) -> Path:
    return Path(results) / FIGURES


def viewer_page(results: str | Path, method: str) -> Path:
    """``{results}/figures/viewer_{method}.html``."""
    return figures_dir(results) / VIEWER_PAGE.format(method=str(method))


def environments_dir(results: str | Path) -> Path:
    return Path(results) / ENVIRONMENTS


def planned_coevolution_runs(study: StudyConfig) -> list[tuple[str, int, int]]:
    """(strategy, n, seed) of every coevolution run the study config plans, in the study's order."""
    coev = study.coevolution
    return [(s, n, k) for s in coev.strategies for n in coev.n_values for k in coev.seeds]


def planned_run_dirs(study: StudyConfig, results: str | Path) -> list[Path]:
    """Every run directory the study config plans: coevolution (strategy, n, seed), then AFPO seeds."""
    dirs = [coevolution_run_dir(results, s, n, k) for s, n, k in planned_coevolution_runs(study)]
    return dirs + [afpo_run_dir(results, k) for k in study.afpo.seeds]


def stats_readings(samples: Iterable[str] | None) -> list[str]:
    """The readings of ``stats.samples`` in the order the analysis keeps them: ``final`` first when it is
    asked for, then the others in the config's order; ``[final]`` when the key is absent (not a schema
    default: a filled-in key would change the study config every run records in run.json)."""
    wanted = list(samples) if samples is not None else ["final"]
    return (["final"] if "final" in wanted else []) + [r for r in wanted if r != "final"]


def claims_table(reading: str, samples: Iterable[str] | None) -> str:
    """The claims table of one reading: ``claims`` for the first of :func:`stats_readings`, else ``claims_{reading}``."""
    return "claims" if reading == stats_readings(samples)[0] else f"claims_{reading}"


def stats_tables(samples: Iterable[str] | None = None, *, compare_with: bool = False, methods: bool = False) -> list[str]:
    """Every table ``softcoevo stats`` writes (``{name}.tsv``) for ``stats.samples`` and ``stats.compare_with``.

    The first reading's claims are ``claims``; each other reading adds ``claims_{reading}``, and each
    reading but ``final`` its n-group tables. ``robustness_tests`` and ``versus`` are left out by the
    command when it cannot compute them (one SAM; no directory to compare with).
    """
    readings = stats_readings(samples)
    return (
        list(STATS_BASE_TABLES)
        + [f"{t}_{r}" for r in readings if r != "final" for t in READING_TABLES]
        + [claims_table(r, readings) for r in readings[1:]]
        + (["versus"] if compare_with else [])
        + (["methods_robustness"] if methods else [])
    )


def stats_files(study: StudyConfig) -> list[str]:
    """``summary.md`` and the tables of :func:`stats_tables` for a study config."""
    tables = stats_tables(study.stats.samples, compare_with=study.stats.compare_with is not None,
                          methods=study.methods_robustness.enabled)
    return [SUMMARY_MD] + [f"{t}.tsv" for t in tables]


# -- readers and writers -----------------------------------------------------------------------------
def locate(path: str | Path) -> Path | None:
    """``path`` if it is a file, else ``path.gz`` if that is a file (a published folder), else None."""
    path = Path(path)
    if path.is_file():
        return path
    packed = path.with_name(path.name + ".gz")
    return packed if packed.is_file() else None


def finished_best_files(folder: str | Path) -> list[tuple[str, str | None, int, Path]]:
    """(method, strategy label, seed, best.json path) of every finished run of a results or published folder."""
    folder = Path(folder)
    found = []
    for path in sorted(folder.glob("coevolution/*/n*/seed*/best.json*")):
        if path.name in ("best.json", "best.json.gz") and locate(path.parent / "best.json") == path:
            found.append(("coevolution", f"{path.parts[-4]} n{path.parts[-3][1:]}", int(path.parts[-2][4:]), path))
    for path in sorted(folder.glob("afpo/seed*/best.json*")):
        if path.name in ("best.json", "best.json.gz") and locate(path.parent / "best.json") == path:
            found.append(("afpo", None, int(path.parts[-2][4:]), path))
    return found


MAX_SAMS_JSON_BYTES = 64 * 2**20
"""The largest sams.json read (a few SAMs of 1280 sites: about 20 KB each)."""


def read_sams_json(path: str | Path) -> dict[str, dict]:
    """The robustness SAMs of ``sams.json`` (label -> role, source, fitness, dims, materials, counts); {} if absent.

    Every entry is checked here, once for all readers (stats, figures, evidence): an InputFileError names
    the file, the label and the bad field."""
    from softcoevo.errors import InputFileError, naming_file

    import os
    import stat

    path = Path(path)
    if not os.path.lexists(path):
        return {}
    st = os.lstat(path)  # what the file is, before it is opened: softcoevo.stored.open_regular's rule (stdlib here)
    if not stat.S_ISREG(st.st_mode) or st.st_nlink != 1:
        what = "a symbolic link" if stat.S_ISLNK(st.st_mode) else "a hard link" if stat.S_ISREG(st.st_mode) else "not a regular file"
        raise InputFileError(path, f"{what}, where softcoevo wrote sams.json; refused without reading it")
    if st.st_size > MAX_SAMS_JSON_BYTES:
        raise InputFileError(path, f"{st.st_size / 2**20:.1f} MiB, more than any sams.json; refused before parsing it")
    with naming_file(path, what="sams.json"):
        try:
            fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK)
            with os.fdopen(fd, encoding="utf-8") as fh:
                data = json.load(fh)
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise InputFileError(path, f"not valid JSON ({exc})") from None
        if not isinstance(data, dict):
            raise InputFileError(path, "expected a JSON object label -> SAM description")
        for label, entry in data.items():
            problem = _sams_entry_problem(entry)
            if problem:
                raise InputFileError(path, f"entry {label!r}: {problem}")
    return data


def _sams_entry_problem(entry: Any) -> str | None:
    """What is wrong with one sams.json entry (None when it is usable)."""
    def whole(v: Any) -> bool:
        return isinstance(v, int) and not isinstance(v, bool)

    if not isinstance(entry, dict):
        return f"expected an object, got {type(entry).__name__}"
    for key in ("role", "source"):
        if key in entry and not isinstance(entry[key], str):
            return f"{key} must be a string, got {type(entry[key]).__name__}"
    fitness = entry.get("fitness")
    if fitness is not None and not (isinstance(fitness, (int, float)) and not isinstance(fitness, bool)
                                    and math.isfinite(fitness)):
        return f"fitness must be a finite number or null, got {fitness!r:.80}"
    dims = entry.get("dims")
    if dims is not None and not (isinstance(dims, list) and len(dims) == 3 and all(whole(d) and d > 0 for d in dims)):
        return f"dims must be three positive integers, got {dims!r:.80}"
    materials = entry.get("materials")
    if materials is not None:
        if not (isinstance(materials, list) and all(whole(v) for v in materials)):
            return "materials must be a flat list of integer material ids"
        if dims is None:  # the canvas's, as the readers assume
            from softcoevo.canvas import DIMS

            dims = list(DIMS)
        if len(materials) != dims[0] * dims[1] * dims[2]:
            return f"materials holds {len(materials)} ids, dims {dims} need {dims[0] * dims[1] * dims[2]}"
    return None

