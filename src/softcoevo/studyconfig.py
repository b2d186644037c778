"""The study configuration (config/*.yaml) as one typed, frozen :class:`StudyConfig`.

The JSON schema ``config.schema.yaml`` (package data of softcoevo, so that an installed package finds it)
is the single source of keys, defaults and descriptions. :func:`from_mapping` (and :func:`load` for a
file) is the one validation of a study config: the schema with its defaults, then every rule that
crosses keys. The command-line tools and the Snakemake workflow (common.smk) both call it, so a bad
config stops with one message naming the key before any simulation runs, and the code that receives a
:class:`StudyConfig` never checks a value again.

The validated plain mapping stays available (:meth:`StudyConfig.as_dict`, :meth:`StudyConfig.section`):
run.json and the workflow's rerun triggers record config sections as they were written, key order
included, so those bytes do not depend on this module.
"""

from __future__ import annotations

import copy
import dataclasses
import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import jsonschema
import yaml

from softcoevo.encoding.hyperneat import HyperNeatSettings
from softcoevo.errors import SoftcoevoError

if TYPE_CHECKING:
    from softcoevo.physics.params import PhysicsParams

SCHEMA_PATH = Path(__file__).resolve().with_name("config.schema.yaml")


class StudyConfigError(SoftcoevoError):
    """A study configuration that cannot be run; the message names the file and the key."""


# -- the sections ---------------------------------------------------------------------------------
# One frozen dataclass per schema section, a field per key. Fields have no defaults: the schema's are
# filled in before a section is built; an optional key the schema gives no default is None when absent.
# Lists become tuples. Numbers keep the type the file gave them (an integer stays one), so that text
# made from them reads as before.


@dataclass(frozen=True)
class PhysicsConfig:
    """``physics``: a preset and the overrides the config names (None: the preset's value)."""

    preset: str
    stop_time_s: float | None
    gravity_m_s2: float | None
    floor: bool | None
    floor_static_friction: float | None
    floor_kinetic_friction: float | None
    floor_slope_deg: float | None
    fluid_viscosity_pa_s: float | None
    fluid_density_kg_m3: float | None
    fluid_drag_coefficient: float | None
    contact_model: str | None
    actuation: str | None
    reading: str | None
    slow_damping_z: float | None
    rest_speed_m_s: float | None
    rest_window_s: float | None
    stop_at_rest: bool | None
    settle_time_s: float | None

    def params(self) -> "PhysicsParams":
        """The engine's parameters for this section (the physics presets' rule: preset, then overrides)."""
        from softcoevo.physics.presets import physics_params_from_config

        return physics_params_from_config(
            {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if getattr(self, f.name) is not None})


@dataclass(frozen=True)
class EncodingConfig:
    """``encoding``: how genomes become bodies and offsets; ``controller`` None means cppn."""

    mode: str
    sam_neat_config: str
    controller_neat_config: str
    controller: str | None

    @property
    def hyperneat(self) -> bool:
        """Whether controllers are HyperNEAT ones (then the ``hyperneat`` section shapes the runs)."""
        return self.controller == "hyperneat"


@dataclass(frozen=True)
class CoevolutionConfig:
    """``coevolution``: the cooperative coevolution runs."""

    strategies: tuple[str, ...]
    n_values: tuple[int, ...]
    seeds: tuple[int, ...]
    generations: int
    population_size: int
    aggregation: str
    diverged_fitness: float


@dataclass(frozen=True)
class AfpoConfig:
    """``afpo``: the AFPO baseline runs."""

    seeds: tuple[int, ...]
    generations: int
    population_size: int
    active_voxels_objective: bool


@dataclass(frozen=True)
class RobustnessConfig:
    """``robustness``: the fittest SAMs under random controllers."""

    n_controllers: int
    seed: int
    strategy: str
    published_sams: str


@dataclass(frozen=True)
class MethodsRobustnessConfig:
    """``methods_robustness``: every run's best SAM under the robustness test's controllers."""

    enabled: bool
    n_controllers: int | None
    equivalence_margin: float


@dataclass(frozen=True)
class CompareWith:
    """``stats.compare_with``: another study to compare with."""

    label: str
    results: str


@dataclass(frozen=True)
class StatsConfig:
    """``stats``: the statistics; ``compare_with`` and ``samples`` are None when absent (no schema default)."""

    threshold_voxel_lengths: float
    p_adjust: str
    alpha: float
    compare_with: CompareWith | None
    samples: tuple[str, ...] | None


@dataclass(frozen=True)
class EnvironmentsConfig:
    """``environments``: the environment study (the section itself is optional)."""

    presets: tuple[str, ...]
    strategy: str
    n: int


@dataclass(frozen=True)
class ResourcesConfig:
    """``resources``: scheduler hints of the workflow (they never change results)."""

    seconds_per_simulation: float
    runtime_safety_factor: float
    min_runtime_minutes: int


@dataclass(frozen=True)
class StudyConfig:
    """A validated study config; build it with :func:`load` or :func:`from_mapping`, never directly.

    ``hyperneat`` is the encoding's own :class:`~softcoevo.encoding.hyperneat.HyperNeatSettings`;
    ``environments`` is None when the config has no environment study.
    """

    results_dir: str
    threads: int
    physics: PhysicsConfig
    encoding: EncodingConfig
    hyperneat: HyperNeatSettings
    coevolution: CoevolutionConfig
    afpo: AfpoConfig
    robustness: RobustnessConfig
    methods_robustness: MethodsRobustnessConfig
    stats: StatsConfig
    environments: EnvironmentsConfig | None
    resources: ResourcesConfig
    source: str = field(default="<config>", compare=False)
    _mapping: Mapping[str, Any] = field(default_factory=dict, repr=False, compare=False)

    def as_dict(self) -> dict[str, Any]:
        """The validated mapping (every default filled, keys in the file's order), a fresh copy."""
        return copy.deepcopy(dict(self._mapping))

    def section(self, name: str) -> dict[str, Any] | None:
        """One section of :meth:`as_dict` (a fresh copy); None for an optional section that is absent."""
        value = self._mapping.get(name)
        return copy.deepcopy(value) if value is not None else None

    def with_physics(self, physics: Mapping[str, Any]) -> "StudyConfig":
        """This config with another physics section, validated as any config (NEAT files aside: unchanged)."""
        data = self.as_dict()
        data["physics"] = dict(physics)
        return from_mapping(data, source=self.source, check_files=False)


_SECTIONS = {"physics": PhysicsConfig, "encoding": EncodingConfig, "coevolution": CoevolutionConfig,
             "afpo": AfpoConfig, "robustness": RobustnessConfig,
             "methods_robustness": MethodsRobustnessConfig, "stats": StatsConfig,
             "environments": EnvironmentsConfig, "resources": ResourcesConfig}
"""Schema section -> dataclass (``hyperneat`` is built by the encoding's HyperNeatSettings)."""


def _frozen(value: Any) -> Any:
    return tuple(value) if isinstance(value, list) else value


def _section(cls: type, data: Mapping[str, Any]) -> Any:
    values = {f.name: _frozen(data.get(f.name)) for f in dataclasses.fields(cls)}
    if cls is StatsConfig and values["compare_with"] is not None:
        values["compare_with"] = CompareWith(**values["compare_with"])
    return cls(**values)


def _build(data: dict[str, Any], source: str) -> StudyConfig:
    """The typed view of a schema-valid mapping (HyperNeatSettings' own rules raise ValueError)."""
    env = data.get("environments")
    return StudyConfig(
        results_dir=data["results_dir"],
        threads=data["threads"],
        hyperneat=HyperNeatSettings.from_config(data["hyperneat"]),
        environments=_section(EnvironmentsConfig, env) if env is not None else None,
        **{name: _section(cls, data[name]) for name, cls in _SECTIONS.items() if name != "environments"},
        source=source,
        _mapping=data,
    )


# -- the schema -----------------------------------------------------------------------------------
@functools.lru_cache(maxsize=1)
def _schema_and_validator() -> tuple[dict[str, Any], Any]:
    if not SCHEMA_PATH.is_file():
        raise StudyConfigError(f"config schema {str(SCHEMA_PATH)!r} is missing: the softcoevo installation is incomplete")
    with open(SCHEMA_PATH, encoding="utf-8") as fh:
        schema = yaml.safe_load(fh)
    return schema, jsonschema.validators.validator_for(schema)(schema)  # the draft the schema declares


def load_schema() -> dict[str, Any]:
    """The config schema (``softcoevo/config.schema.yaml``), a fresh copy."""
    return copy.deepcopy(_schema_and_validator()[0])


def hyperneat_settings(**changes: Any) -> HyperNeatSettings:
    """The settings a study config gets when its ``hyperneat`` section names only ``changes``."""
    props = load_schema()["properties"]["hyperneat"]["properties"]
    return HyperNeatSettings(**({key: spec["default"] for key, spec in props.items()} | changes))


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


# -- validation -----------------------------------------------------------------------------------
def from_mapping(config: Mapping[str, Any], *, source: str = "<config>", check_files: bool = True) -> StudyConfig:
    """Validate ``config`` (the schema with its defaults, then every cross-key rule) and return it typed.

    ``check_files=False`` leaves out the NEAT files (for a config read on another machine than the one
    that runs it). Raises :class:`StudyConfigError` naming ``source`` and the offending key.
    """
    if not isinstance(config, Mapping):
        raise StudyConfigError(f"{source}: the config must be a mapping of keys, got {type(config).__name__}")
    _check_bounded(config, source)
    schema, validator = _schema_and_validator()
    filled = _fill_defaults(copy.deepcopy(dict(config)), schema)
    errors = sorted(validator.iter_errors(filled), key=lambda e: list(e.absolute_path))
    if errors:
        err = errors[0]
        raise StudyConfigError(f"{source}: key '{_key_path(err)}': {_bounded(err.message)}")
    try:
        study = _build(filled, source)
    except ValueError as exc:  # HyperNeatSettings' rules beyond the schema (finite maxima); its message names the key
        raise StudyConfigError(f"{source}: key 'hyperneat': {exc}") from None
    _check(study, check_files=check_files)
    return study


MAX_CONFIG_VALUES = 100_000
"""The most values (keys, scalars, containers) a config may hold, counted with YAML aliases expanded: a
study config holds a few hundred, and a 389-byte file of nested aliases expands to billions, which every
later step (validation, its messages) would walk."""
MAX_CONFIG_DEPTH = 32
"""The deepest nesting a config may have (the schema's is 4)."""


def _check_bounded(config: Mapping[str, Any], source: str) -> None:
    """Refuse a config that is larger or deeper than any study config, in time bounded by the limits
    (shared structures are counted at every place they appear, and the walk stops at the limit)."""
    stack: list[tuple[Any, int]] = [(config, 1)]
    seen = 0
    while stack:
        value, depth = stack.pop()
        seen += 1
        if seen > MAX_CONFIG_VALUES:
            raise StudyConfigError(f"{source}: holds more than {MAX_CONFIG_VALUES} values once YAML aliases are "
                                   "expanded, far more than any study config (nested aliases?)")
        if depth > MAX_CONFIG_DEPTH:
            raise StudyConfigError(f"{source}: nested more than {MAX_CONFIG_DEPTH} levels deep; a study config has 4")
        if isinstance(value, Mapping):
            seen += len(value)  # the keys
            stack.extend((v, depth + 1) for v in value.values())
        elif isinstance(value, (list, tuple)):
            stack.extend((v, depth + 1) for v in value)


def _bounded(message: str, limit: int = 400) -> str:
    """A validation message cut to ``limit`` characters (it may show a large offending value)."""
    return message if len(message) <= limit else message[: limit - 3] + "..."


def _check(study: StudyConfig, *, check_files: bool) -> None:
    """The rules the schema cannot express, all of them: collaborators that fit the population and the
    aggregation, names that refer to the study's lists, a finite diverged fitness, physics the engine
    accepts, NEAT files that exist and parse."""
    from softcoevo.coevolution.aggregation import weighted_k_values

    source, coev = study.source, study.coevolution
    pop = coev.population_size
    for strategy in coev.strategies:
        factor = 2 if strategy == "NFW" else 1
        for n in coev.n_values:
            if factor * n > pop:
                need = "2n" if factor == 2 else "n"
                raise StudyConfigError(
                    f"{source}: key 'coevolution.n_values': n={n} with strategy {strategy} needs {need}="
                    f"{factor * n} collaborators but coevolution.population_size is {pop}; "
                    f"use n <= {pop // factor}"
                )
            if coev.aggregation == "weighted" and factor * n not in weighted_k_values():
                raise StudyConfigError(
                    f"{source}: key 'coevolution.aggregation': 'weighted' has no weight vector for the k={factor * n} "
                    f"collaborator results of strategy {strategy} with n={n}; allowed k: "
                    f"{', '.join(map(str, weighted_k_values()))}"
                )
    if study.robustness.strategy not in coev.strategies:
        raise StudyConfigError(
            f"{source}: key 'robustness.strategy': {study.robustness.strategy!r} is not one of "
            f"coevolution.strategies {list(coev.strategies)}"
        )
    mr = study.methods_robustness
    if mr.n_controllers is not None and mr.n_controllers > study.robustness.n_controllers:
        raise StudyConfigError(
            f"{source}: key 'methods_robustness.n_controllers': {mr.n_controllers} is more than the "
            f"robustness.n_controllers ({study.robustness.n_controllers}) offset sets it takes its controllers from"
        )
    env = study.environments
    if env is not None:
        for key, listed in (("strategy", "strategies"), ("n", "n_values")):
            if getattr(env, key) not in getattr(coev, listed):
                raise StudyConfigError(f"{source}: key 'environments.{key}': {getattr(env, key)!r} is not one of "
                                       f"coevolution.{listed} {list(getattr(coev, listed))}")
    if not math.isfinite(coev.diverged_fitness):
        raise StudyConfigError(f"{source}: key 'coevolution.diverged_fitness': expected a finite number, "
                               f"got {coev.diverged_fitness!r}")
    _check_physics(study)
    if check_files:
        _check_neat_files(study)


def environment_physics(study: StudyConfig, preset: str) -> dict[str, Any]:
    """The physics section of ``preset``: its keys written out, then the config's own keys besides the preset."""
    from softcoevo.physics.presets import environment_settings

    own = {k: v for k, v in study.section("physics").items() if k != "preset"}
    return {"preset": preset, **environment_settings({"preset": preset, **own})}


def _check_physics(study: StudyConfig) -> None:
    """The physics section, and that of every environment the study evolves in, give engine parameters."""
    from softcoevo.physics.presets import physics_params_from_config

    try:
        params = study.physics.params()
    except ValueError as exc:
        raise StudyConfigError(f"{study.source}: key 'physics': {exc}") from None
    ph = study.physics
    if ph.stop_at_rest and ph.rest_speed_m_s is None:
        raise StudyConfigError(f"{study.source}: key 'physics.stop_at_rest': needs physics.rest_speed_m_s "
                               "(the speed below which the body counts as at rest)")
    if ph.rest_window_s is not None and ph.rest_window_s >= params.stop_time - params.init_cm_time:
        raise StudyConfigError(f"{study.source}: key 'physics.rest_window_s': {ph.rest_window_s!r} s is not shorter "
                               f"than the run's actuated time ({params.stop_time - params.init_cm_time:g} s)")
    if study.environments is None:
        return
    for preset in study.environments.presets:
        try:
            physics_params_from_config(environment_physics(study, preset))
        except ValueError as exc:
            raise StudyConfigError(f"{study.source}: key 'environments.presets': in preset {preset!r} "
                                   f"with this config's physics overrides: {exc}") from None


def _case_physics_values(params: PhysicsParams) -> dict[str, list[tuple[str, float]]]:
    """The engine parameters of a case file that a key of the schema's physics section sets in a config:
    schema key -> (what the case calls it, value) pairs (friction: one per palette material)."""
    return {
        "stop_time_s": [("stop time (s)", params.stop_time)],
        "settle_time_s": [("settle time before actuation (s)", params.init_cm_time)],
        "floor_slope_deg": [("floor slope (degrees)", params.floor_slope_deg)],
        "floor_static_friction": [(f"material {m.id} static friction", m.mu_static) for m in params.materials],
        "floor_kinetic_friction": [(f"material {m.id} kinetic friction", m.mu_dynamic) for m in params.materials],
        "fluid_viscosity_pa_s": [("fluid viscosity (Pa s)", params.fluid_viscosity)],
        "fluid_density_kg_m3": [("fluid density (kg/m^3)", params.fluid_density)],
        "fluid_drag_coefficient": [("fluid drag coefficient", params.fluid_drag_coefficient)],
    }


def check_case_physics(params: PhysicsParams, *, source: str) -> None:
    """Refuse a case file's (JSON case, VXA) parameters that a config could not set: each value the schema's
    physics section constrains is checked against that key's rule (its subschema), so a case and a config
    obey one set of rules. StudyConfigError naming ``source``, the value and the schema key."""
    schema, validator = _schema_and_validator()
    properties = schema["properties"]["physics"]["properties"]
    for key, values in _case_physics_values(params).items():
        rule = type(validator)(properties[key])
        for what, value in values:
            error = next(iter(rule.iter_errors(value)), None)
            if error is not None:
                raise StudyConfigError(f"{source}: {what} {value!r} is refused by the rule of the config key "
                                       f"'physics.{key}' ({error.message})")


def _check_neat_files(study: StudyConfig) -> None:
    from softcoevo.encoding import load_neat_config

    for key in ("sam_neat_config", "controller_neat_config"):
        path = Path(getattr(study.encoding, key))
        if not path.is_file():
            raise StudyConfigError(
                f"{study.source}: key 'encoding.{key}': file {str(path)!r} does not exist "
                f"(paths are relative to the working directory {str(Path.cwd())!r})"
            )
        try:  # what every job would do first: fail here, before any job is planned
            load_neat_config(path)
        except Exception as exc:  # neat-python raises several types (configparser, RuntimeError, ...)
            raise StudyConfigError(
                f"{study.source}: key 'encoding.{key}': {str(path)!r} is not a valid NEAT config "
                f"({type(exc).__name__}: {exc})"
            ) from None


MAX_CONFIG_BYTES = 1 * 2**20
"""The largest study config file read (1 MiB; config/*.yaml are about 1 KB): checked before parsing, as a
YAML parser may take minutes over a 10 MB file."""


def load(path: str | Path) -> StudyConfig:
    """Read a study YAML file and validate it (:func:`from_mapping`, its path as the source); its size is
    bounded (:data:`MAX_CONFIG_BYTES`) before a byte of it is parsed."""
    path = Path(path)
    if not path.is_file():
        what = "is not a regular file (a FIFO or a device?)" if path.exists() else "does not exist"
        raise StudyConfigError(f"study config file {str(path)!r} {what}")
    try:
        with open(path, "rb") as fh:
            data = fh.read(MAX_CONFIG_BYTES + 1)
        if len(data) > MAX_CONFIG_BYTES:
            raise StudyConfigError(f"{path}: larger than {MAX_CONFIG_BYTES // 2**20} MiB, far more than any study "
                                   "config (about 1 KB); refused before parsing (studyconfig.MAX_CONFIG_BYTES)")
        raw = yaml.safe_load(data.decode("utf-8"))
    except UnicodeDecodeError:
        raise StudyConfigError(f"{path}: not UTF-8 text; a study config is a YAML file") from None
    except yaml.YAMLError as exc:
        raise StudyConfigError(f"{path}: not valid YAML: {_bounded(str(exc))}") from None
    except RecursionError:
        raise StudyConfigError(f"{path}: nested deeper than YAML can be read; a study config has 4 levels") from None
    if raw is None:
        raise StudyConfigError(f"{path}: the file is empty; a study config names at least what differs from the "
                               "defaults (see config/README.md), e.g. config/config.yaml")
    return from_mapping(raw, source=str(path))
