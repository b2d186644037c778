"""Loading and validating the study configuration (config/*.yaml).

The JSON schema ``config.schema.yaml`` (package data of softcoevo, so that an installed package finds it)
is the single source of keys, defaults and descriptions. :func:`validate_study_config` is the one
validation of a study config: the command-line tools and the Snakemake workflow (common.smk) both call
it, so a bad config stops with one message naming the key before any simulation runs.
"""

from __future__ import annotations

import copy
import math
from pathlib import Path
from typing import Any

import jsonschema
import yaml

SCHEMA_PATH = Path(__file__).resolve().with_name("config.schema.yaml")


class StudyConfigError(ValueError):
    """A study configuration that cannot be run; the message names the file and the key."""


def load_schema() -> dict[str, Any]:
    """The config schema (``softcoevo/config.schema.yaml``)."""
    if not SCHEMA_PATH.is_file():
        raise StudyConfigError(f"config schema {str(SCHEMA_PATH)!r} is missing: the softcoevo installation is incomplete")
    with open(SCHEMA_PATH, encoding="utf-8") as fh:
        return yaml.safe_load(fh)


def _fill_defaults(instance: Any, schema: dict[str, Any]) -> Any:
    """Recursively add the schema's defaults for absent keys (defaults are deep-copied)."""
    if schema.get("type") != "object" or not isinstance(instance, dict):
        return instance
    for key, sub in schema.get("properties", {}).items():
        if key not in instance and "default" in sub:
            instance[key] = copy.deepcopy(sub["default"])
        if key in instance:
            instance[key] = _fill_defaults(instance[key], sub)
    return instance


def _key_path(error: jsonschema.ValidationError) -> str:
    return ".".join(str(p) for p in error.absolute_path) or "<top level>"


def validate_study_config(config: dict[str, Any], *, source: str = "<config>") -> dict[str, Any]:
    """Validate ``config`` against the schema, fill defaults, and check cross-key rules.

    Returns a new dict; raises :class:`StudyConfigError` naming ``source`` and the offending key.
    """
    if not isinstance(config, dict):
        raise StudyConfigError(f"{source}: the config must be a mapping of keys, got {type(config).__name__}")
    schema = load_schema()
    filled = _fill_defaults(copy.deepcopy(config), schema)
    validator = jsonschema.validators.validator_for(schema)(schema)  # the draft the schema declares
    errors = sorted(validator.iter_errors(filled), key=lambda e: list(e.absolute_path))
    if errors:
        err = errors[0]
        raise StudyConfigError(f"{source}: key '{_key_path(err)}': {err.message}")
    check_study_config(filled, source=source)
    return filled


def check_study_config(config: dict[str, Any], *, source: str = "<config>", check_files: bool = True) -> None:
    """Rules the schema cannot express: collaborator counts that fit the population, files that exist."""
    coev = config["coevolution"]
    pop = coev["population_size"]
    for strategy in coev["strategies"]:
        factor = 2 if strategy == "NFW" else 1
        for n in coev["n_values"]:
            if factor * n > pop:
                need = "2n" if factor == 2 else "n"
                raise StudyConfigError(
                    f"{source}: key 'coevolution.n_values': n={n} with strategy {strategy} needs {need}="
                    f"{factor * n} collaborators but coevolution.population_size is {pop}; "
                    f"use n <= {pop // factor}"
                )
    if config["robustness"]["strategy"] not in coev["strategies"]:
        raise StudyConfigError(
            f"{source}: key 'robustness.strategy': {config['robustness']['strategy']!r} is not one of "
            f"coevolution.strategies {coev['strategies']}"
        )
    env = config.get("environments")
    if env is not None:
        for key, listed in (("strategy", "strategies"), ("n", "n_values")):
            if env[key] not in coev[listed]:
                raise StudyConfigError(f"{source}: key 'environments.{key}': {env[key]!r} is not one of "
                                       f"coevolution.{listed} {coev[listed]}")
    diverged = config["coevolution"]["diverged_fitness"]
    if not math.isfinite(diverged):
        raise StudyConfigError(f"{source}: key 'coevolution.diverged_fitness': expected a finite number, got {diverged!r}")
    if check_files:
        from softcoevo.encoding import load_neat_config

        for key in ("sam_neat_config", "controller_neat_config"):
            path = Path(config["encoding"][key])
            if not path.is_file():
                raise StudyConfigError(
                    f"{source}: key 'encoding.{key}': file {str(path)!r} does not exist "
                    f"(paths are relative to the working directory {str(Path.cwd())!r})"
                )
            try:  # what every job would do first: fail here, before any job is planned
                load_neat_config(path)
            except Exception as exc:  # neat-python raises several types (configparser, RuntimeError, ...)
                raise StudyConfigError(
                    f"{source}: key 'encoding.{key}': {str(path)!r} is not a valid NEAT config "
                    f"({type(exc).__name__}: {exc})"
                ) from None


def load_study_config(path: str | Path) -> dict[str, Any]:
    """Read a study YAML file, validate it and return it with every default filled in."""
    path = Path(path)
    if not path.is_file():
        raise StudyConfigError(f"study config file {str(path)!r} does not exist")
    try:
        with open(path, encoding="utf-8") as fh:
            raw = yaml.safe_load(fh)
    except yaml.YAMLError as exc:
        raise StudyConfigError(f"{path}: not valid YAML: {exc}") from None
    if raw is None:
        raise StudyConfigError(f"{path}: the file is empty; a study config names at least what differs from the "
                               "defaults (see config/README.md), e.g. config/config.yaml")
    return validate_study_config(raw, source=str(path))

