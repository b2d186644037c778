"""Loading neat-python 2.0.0 configuration files for the two CPPN populations."""

from __future__ import annotations

import configparser
import os
from pathlib import Path

import neat

from .activations import SCALAR, register_activations

__all__ = ["SUPPORTED_AGGREGATIONS", "load_neat_config"]

#: Aggregations the native evaluator and compile_genome accept (the study uses ``sum`` only).
SUPPORTED_AGGREGATIONS = ("sum",)

#: Largest NEAT config read: the study's are about 2 KB; a larger file is refused before it is parsed.
MAX_NEAT_CONFIG_BYTES = 256 * 2**10


def _check_options(path: Path) -> None:
    """Reject activation/aggregation names the encoding cannot evaluate, naming the file."""
    parser = configparser.ConfigParser()
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read(MAX_NEAT_CONFIG_BYTES + 1)
        if len(text) > MAX_NEAT_CONFIG_BYTES:
            raise ValueError(f"NEAT config {path}: larger than {MAX_NEAT_CONFIG_BYTES // 2**10} KiB, far more than a "
                             "NEAT config (about 2 KB); refused before parsing")
        parser.read_string(text, source=str(path))
    except UnicodeDecodeError:
        raise ValueError(f"NEAT config {path}: not UTF-8 text") from None
    except configparser.Error as exc:
        raise ValueError(f"NEAT config {path}: cannot parse: {exc}") from exc
    if not parser.has_section("DefaultGenome"):
        raise ValueError(f"NEAT config {path}: missing section [DefaultGenome]")
    sec = parser["DefaultGenome"]
    for key, known in (("activation", SCALAR), ("aggregation", SUPPORTED_AGGREGATIONS)):
        options = sec.get(f"{key}_options", "").split()
        if not options:
            raise ValueError(f"NEAT config {path}: [DefaultGenome] {key}_options is missing or empty")
        unknown = [name for name in options if name not in known]
        default = sec.get(f"{key}_default", "random").strip()
        if default.lower() not in ("random", "none") and default not in options:
            unknown.append(default)
        if unknown:
            raise ValueError(
                f"NEAT config {path}: unknown {key} function(s) {unknown} in [DefaultGenome] "
                f"{key}_options/{key}_default; expected names from {sorted(known)}"
            )
    if "single_structural_mutation" not in sec:
        raise ValueError(
            f"NEAT config {path}: [DefaultGenome] single_structural_mutation must be written "
            "explicitly (neat-python 2.0.0 changes behaviour when it is missing)"
        )


def load_neat_config(path: str | os.PathLike[str]) -> neat.Config:
    """Load a NEAT config (DefaultGenome/Reproduction/SpeciesSet/Stagnation) and register
    the authors' custom activations plus the overflow-guarded ``square``/``cube``.

    Raises ValueError naming the file for a missing file, an unknown activation or aggregation
    name, or a missing ``single_structural_mutation`` key.
    """
    p = Path(path)
    if not p.is_file():  # a FIFO or a device is no file either: it is never opened
        raise ValueError(f"NEAT config file not found (or not a regular file): {p}")
    _check_options(p)
    try:
        config = neat.Config(
            neat.DefaultGenome,
            neat.DefaultReproduction,
            neat.DefaultSpeciesSet,
            neat.DefaultStagnation,
            str(p),
        )
    except Exception as exc:  # neat raises bare Exception/RuntimeError without the file name
        raise ValueError(f"NEAT config {p}: {exc}") from exc
    register_activations(config.genome_config)
    return config
