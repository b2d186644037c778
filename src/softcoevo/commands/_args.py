"""Arguments and steps shared by the run subcommands (`coevolve`, `afpo`) and the analysis ones (`stats`, `figures`)."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from softcoevo.studyconfig import StudyConfig


def add_config_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument("--config", required=True, help="study config YAML (e.g. config/paper.yaml)")


def add_run_arguments(p: argparse.ArgumentParser, *, seed_help: str, out_example: str) -> None:
    """--seed, --out (a run directory), --threads and --attempt."""
    p.add_argument("--seed", required=True, type=int, help=seed_help)
    p.add_argument("--out", required=True, help=f"run directory (e.g. {out_example})")
    p.add_argument("--threads", type=int, default=None, help="simulation threads (default: the config's threads)")
    p.add_argument("--attempt", default=None, metavar="DIGEST",
                   help="(used by the workflow) the job's digest of its settings and inputs: wait for another "
                   "writer of --out instead of failing, and resume a checkpoint only when it is this job's "
                   "interrupted attempt or a run with the same settings that finished while this job waited")


def add_results_arguments(p: argparse.ArgumentParser, *, out_example: str) -> None:
    """--config, --results (a results directory) and --out (an output directory) of the analysis subcommands."""
    p.add_argument("--config", required=True, help="study config YAML")
    p.add_argument("--results", required=True, help="results directory (coevolution/, afpo/, robustness/)")
    p.add_argument("--out", required=True, help=f"output directory, e.g. {out_example}")


def load_config_and_threads(args: argparse.Namespace) -> tuple[StudyConfig, int]:
    """The study config of --config and the thread count (--threads, else the config's)."""
    from softcoevo import studyconfig

    study = studyconfig.load(args.config)
    return study, threads_option(args, study)


MAX_THREADS = 1024
"""The most simulation threads an option may ask for (each is an engine thread; far above any machine's cores)."""


def check_int_option(name: str, value: int, *, minimum: int, maximum: int | None = None) -> int:
    """A numeric option checked at the command line, before it reaches a library or the engine (whose
    binding takes 64-bit integers): ValueError naming the option otherwise."""
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum or (maximum is not None and value > maximum):
        bound = f">= {minimum}" if maximum is None else f"in [{minimum}, {maximum}]"
        raise ValueError(f"{name}: expected an integer {bound}, got {str(value)[:40]}")
    return value


def threads_option(args: argparse.Namespace, study: StudyConfig) -> int:
    """--threads (checked here: it is no config value), else the config's ``threads``."""
    if args.threads is None:
        return study.threads
    return check_int_option("--threads", args.threads, minimum=1, maximum=MAX_THREADS)


def print_run_summary(info: dict[str, Any], out: str) -> None:
    print(f"best fitness {info['best_fitness']:.6g} m; outputs in {out}")


def add_published_arguments(p: argparse.ArgumentParser, *, what: str) -> None:
    """--published (a published folder) and --config (default: the one its published.json names)."""
    p.add_argument("--published", required=True, help=f"published folder {what}, e.g. reproduction/paper")
    p.add_argument("--config", default=None, help="study config YAML (default: the one named in the folder's published.json)")


def published_config(args: argparse.Namespace) -> StudyConfig:
    """The study config of --config, else of the one the published folder's manifest names."""
    from softcoevo import studyconfig
    from softcoevo.published import read_manifest

    return studyconfig.load(args.config or read_manifest(args.published)["config"])
