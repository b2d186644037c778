# Configuration, validation, input functions and wildcard constraints shared by every rule file.
#
# Config sources, in order: config/config.yaml, unless --configfile names other files (then only
# those, so that each config file is complete on its own together with the schema's defaults),
# then --config KEY=VALUE overrides. The merged config is validated by softcoevo.studyconfig.from_mapping,
# the function the commands validate theirs with (the schema softcoevo/config.schema.yaml with its
# defaults, then the rules a schema cannot express: collaborators that fit the population, physics the
# engine accepts, NEAT files that exist and parse). A bad config stops here, before any job, with a
# message naming the key. Snakemake's `config` keeps the validated dict (the settings params below are
# JSON of its sections); the softcoevo functions the rules call get the typed STUDY.
#
# The validated config is written once to {results_dir}/configs/config-<sha256 prefix>.yaml (named by
# its content, never overwritten) and that file is what every `softcoevo` command receives: the CLI
# sees exactly the configuration Snakemake planned with, including --config overrides, and a dry run
# or a concurrent invocation with another config can never change the file a running job reads. A dry
# run writes nothing (it only names the file in the commands it prints).
# The file is not an input of any rule and not part of the params rerun trigger (its name changes with
# any key; see used_config); instead each rule's `params`
# carry a canonical JSON of only the config sections that affect that rule's results, so that with
# the `params` rerun trigger changing e.g. stats.alpha reruns the statistics and figures, not the
# evolution runs.

import hashlib
import json
import os
from pathlib import Path

import yaml
from snakemake.exceptions import WorkflowError

from softcoevo import environments as sc_environments
from softcoevo import estimate as sc_estimate
from softcoevo import layout, runio, studyconfig
from softcoevo.studyconfig import StudyConfigError, load_schema

DEFAULT_CONFIGFILE = "config/config.yaml"

if not workflow.overwrite_configfiles:

    configfile: DEFAULT_CONFIGFILE


def _config_source():
    """Human-readable origin of the config, for error messages."""
    files = [str(f) for f in workflow.overwrite_configfiles] or [DEFAULT_CONFIGFILE]
    extra = " + --config overrides" if workflow.config_settings.config else ""
    return ", ".join(files) + extra


_SCALAR_TYPES = {"integer": int, "number": (int, float), "boolean": bool}


def _coerce_override_scalars(value, schema):
    """Snakemake parses nested `--config` values with YAML's BaseLoader, which keeps every scalar
    a string (`--config coevolution='{generations: 4}'` gives '4'). Where the schema expects a
    number or boolean and the value is a string, read it as YAML; anything else is left for the
    validator to report."""
    kind = schema.get("type")
    if isinstance(value, dict) and kind == "object":
        for key, sub in schema.get("properties", {}).items():
            if key in value:
                value[key] = _coerce_override_scalars(value[key], sub)
    elif isinstance(value, list) and kind == "array" and isinstance(schema.get("items"), dict):
        return [_coerce_override_scalars(v, schema["items"]) for v in value]
    elif isinstance(value, str) and kind in _SCALAR_TYPES:
        try:
            parsed = yaml.safe_load(value)
        except yaml.YAMLError:
            return value
        wanted = _SCALAR_TYPES[kind]
        if isinstance(parsed, wanted) and (kind == "boolean" or not isinstance(parsed, bool)):
            return parsed
    return value


def _validate_config(cfg):
    """The commands' own validation (softcoevo.studyconfig.from_mapping: schema, defaults, cross-key
    rules, NEAT files); Snakemake's config becomes the validated dict in place. Returns the StudyConfig."""
    _coerce_override_scalars(cfg, load_schema())
    try:
        study = studyconfig.from_mapping(cfg, source=_config_source())
    except StudyConfigError as exc:
        raise WorkflowError(f"invalid config: {exc}") from None
    cfg.clear()
    cfg.update(study.as_dict())
    return study


DRY_RUN = bool(getattr(workflow.output_settings, "dryrun", False))
"""`snakemake -n`: known while the workflow is parsed (workflow.dryrun is set only later, with the executor)."""


def _write_used_config(cfg):
    """Write the validated config under results_dir, named by its content; return its path. A dry run
    (`snakemake -n`) only names the file: it writes nothing into results_dir."""
    text = yaml.safe_dump(cfg, sort_keys=True, default_flow_style=False)
    digest = hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]
    path = Path(cfg["results_dir"]) / layout.CONFIGS / f"config-{digest}.yaml"
    if not DRY_RUN and not path.is_file():
        # atomic (parallel parses on a cluster never see a half file) and through no planted link
        try:
            runio.output_dir(path.parent, option="results_dir", within=cfg["results_dir"])
            runio.atomic_write_text(path, text)
        except ValueError as exc:
            raise WorkflowError(f"cannot write the used config: {exc}") from None
    return str(path)


STUDY = _validate_config(config)
RESULTS = os.path.normpath(config["results_dir"])
USED_CONFIG = _write_used_config(config)
COEV = config["coevolution"]
AFPO = config["afpo"]
ROB = config["robustness"]
RES = config["resources"]


wildcard_constraints:
    strategy="NF|NW|NFW|NR",
    n=r"[1-9][0-9]*",
    seed=r"0|[1-9][0-9]*",
    method="|".join(layout.VIEWER_METHODS),


# ---------------------------------------------------------------------------------------------
# Paths: every directory and file name comes from softcoevo.layout (docs/architecture.md)

COEVOLUTION_RUN = f"{RESULTS}/{layout.COEVOLUTION_RUN}"
"""A coevolution run directory as a pattern over the wildcards strategy, n and seed."""
AFPO_RUN = f"{RESULTS}/{layout.AFPO_RUN}"
ENVIRONMENT_RUN = f"{RESULTS}/{layout.ENVIRONMENT_RESULTS}/{layout.COEVOLUTION_RUN}"
"""A run of the environment study evolved in another preset (as softcoevo.environments.run_dir)."""


def run_outputs(run_dir):
    """The outputs of a coevolution or AFPO run directory (a pattern or a path), by name; best.json first
    (output_dir takes the directory of the first output)."""
    names = {"best": layout.BEST_JSON, "generations": layout.GENERATIONS_TSV, "vxa": layout.BEST_VXA,
             "genomes": layout.GENOMES_JSON, "run": layout.RUN_JSON}
    assert sorted(names.values()) == sorted(layout.RUN_FILES)
    return {key: f"{run_dir}/{name}" for key, name in names.items()}


def coevolution_dir(strategy, n, seed):
    return COEVOLUTION_RUN.format(strategy=strategy, n=n, seed=seed)


def afpo_dir(seed):
    return AFPO_RUN.format(seed=seed)


COEVOLUTION_RUNS = layout.planned_coevolution_runs(STUDY)
COEVOLUTION_BEST = [f"{coevolution_dir(s, n, k)}/{layout.BEST_JSON}" for s, n, k in COEVOLUTION_RUNS]
COEVOLUTION_GENERATIONS = [f"{coevolution_dir(s, n, k)}/{layout.GENERATIONS_TSV}" for s, n, k in COEVOLUTION_RUNS]
AFPO_BEST = [f"{afpo_dir(k)}/{layout.BEST_JSON}" for k in AFPO["seeds"]]
AFPO_GENERATIONS = [f"{afpo_dir(k)}/{layout.GENERATIONS_TSV}" for k in AFPO["seeds"]]
ROBUSTNESS_DIR = f"{RESULTS}/{layout.ROBUSTNESS}"
ROBUSTNESS_OUTPUTS = [f"{ROBUSTNESS_DIR}/{f}" for f in layout.ROBUSTNESS_FILES]
METHODS = config["methods_robustness"]
METHODS_BODIES = [f"{RESULTS}/{layout.METHODS_ROBUSTNESS}/{layout.METHODS_BODIES_TSV}"] if METHODS["enabled"] else []
"""bodies.tsv of the robustness of the methods (none when methods_robustness.enabled is false)."""
STATS_DIR = f"{RESULTS}/{layout.STATS}"
STATS_OUTPUTS = [f"{STATS_DIR}/{f}" for f in layout.stats_files(STUDY)]
"""summary.md, then every table `softcoevo stats` writes for this config (layout.stats_tables)."""
FIGURES_DIR = f"{RESULTS}/{layout.FIGURES}"
FIGURE_OUTPUTS = [f"{FIGURES_DIR}/{f}" for f in layout.figure_names(STUDY)]
VIEWER_PAGE = f"{FIGURES_DIR}/{layout.VIEWER_PAGE}"
"""A viewer page as a pattern over the wildcard method."""
VIEWER_OUTPUTS = [VIEWER_PAGE.format(method=m) for m in layout.VIEWER_METHODS]
LOGS = f"{RESULTS}/{layout.LOGS}"
BENCHMARKS = f"{RESULTS}/{layout.BENCHMARKS}"

# The environment study (config `environments`, softcoevo.environments): runs evolved in the other
# presets under ENVIRONMENTS_DIR, each with its config written out; the config's own preset's runs
# are the main study's.
ENV = sc_environments.EnvironmentStudy.from_config(STUDY)
ENVIRONMENTS_DIR = f"{RESULTS}/{layout.ENVIRONMENTS}"
ENV_STUDIES = {p: sc_environments.environment_config(STUDY, p) for p in ENV.presets} if ENV else {}
ENV_CONFIGS = {p: _write_used_config(s.as_dict()) for p, s in ENV_STUDIES.items()}
ENV_AWAY = [p for p in ENV.presets if p != ENV.home] if ENV else []
ENV_BEST = (
    [str(sc_environments.run_dir(RESULTS, ENV, p, k) / layout.BEST_JSON) for p in ENV.presets for k in ENV.seeds]
    if ENV
    else []
)
ENV_OUTPUTS = [f"{ENVIRONMENTS_DIR}/{f}" for f in layout.ENVIRONMENT_FILES] if ENV else []


# ---------------------------------------------------------------------------------------------
# Input and params functions


def used_config(wildcards, input):
    """Path of the validated config file the command reads.

    A params function that takes `input` counts for Snakemake as derived from the inputs and is
    left out of the params rerun trigger: the file name changes with any key, while the settings
    param of each rule tracks only the keys that matter to it.
    """
    return USED_CONFIG


def attempt_digest(settings):
    """Params function: digest of a job's settings and the contents of its input files, which the run
    command (--attempt) compares with the one its previous attempt left, to tell an interrupted attempt
    of the same job from a rerun (softcoevo.rundriver)."""

    def digest(wildcards, input):
        h = hashlib.sha256(settings.encode("utf-8"))
        for path in input:
            with open(path, "rb") as fh:
                h.update(hashlib.sha256(fh.read()).digest())
        return h.hexdigest()[:16]

    return digest


def output_dir(wildcards, output):
    """The directory of a job's first output (the run or result directory the command writes)."""
    return os.path.dirname(output[0])


def results_dir(wildcards, input):
    """results_dir itself (a params function, so that moving the results does not rerun anything)."""
    return RESULTS


def report_figure(name, label):
    """A figure output that `snakemake --report` includes, under the category Figures."""
    return report(f"{FIGURES_DIR}/{name}", category="Figures", labels={"figure": label, "file": name})


def neat_config_files(wildcards):
    return [config["encoding"]["sam_neat_config"], config["encoding"]["controller_neat_config"]]


def robustness_coevolution_best(wildcards):
    """best.json of every run of the strategy whose fittest SAM the robustness test uses."""
    return [f"{coevolution_dir(ROB['strategy'], n, k)}/{layout.BEST_JSON}" for n in COEV["n_values"] for k in COEV["seeds"]]


def viewer_best(wildcards):
    """The best.json files the robustness test picks the method's fittest SAM from (its own inputs)."""
    return robustness_coevolution_best(wildcards) if wildcards.method == "coevolution" else AFPO_BEST


def published_sams_file(wildcards):
    """The optional published SAMs file: an input (for rerun tracking) only when it exists."""
    path = STUDY.robustness.published_sams
    return [path] if path and os.path.isfile(path) else []


# ---------------------------------------------------------------------------------------------
# Rerun tracking: canonical JSON of the config sections that affect each rule's results


def _settings(**sections):
    return json.dumps(sections, sort_keys=True, separators=(",", ":"))


def _without(section, *keys):
    return {k: v for k, v in section.items() if k not in keys}


# Job lists (strategies, n values, seeds) and scheduling keys (threads, resources, results_dir) are
# left out on purpose: adding a seed must not rerun the other seeds, and thread counts never change
# results.
# the HyperNEAT substrate shapes the runs only when the controllers are HyperNEAT ones
HYPERNEAT = {"hyperneat": config["hyperneat"]} if STUDY.encoding.hyperneat else {}
COEVOLUTION_SETTINGS = _settings(
    physics=config["physics"],
    encoding=config["encoding"],
    coevolution=_without(COEV, "strategies", "n_values", "seeds"),
    **HYPERNEAT,
)
AFPO_SETTINGS = _settings(physics=config["physics"], encoding=config["encoding"], afpo=_without(AFPO, "seeds"),
                          diverged_fitness=COEV["diverged_fitness"], **HYPERNEAT)
ENV_COEVOLUTION_SETTINGS = {
    p: _settings(
        physics=studyconfig.environment_physics(STUDY, p),
        encoding=config["encoding"],
        coevolution=_without(COEV, "strategies", "n_values", "seeds"),
        **HYPERNEAT,
    )
    for p in ENV_AWAY
}
ENVIRONMENTS_SETTINGS = _settings(
    physics=config["physics"], environments=config.get("environments"), robustness=_without(ROB, "strategy", "published_sams"),
    stats={k: config["stats"][k] for k in ("p_adjust", "alpha")}, diverged_fitness=COEV["diverged_fitness"],
)
ROBUSTNESS_SETTINGS = _settings(physics=config["physics"], robustness=ROB)
METHODS_SETTINGS = _settings(physics=config["physics"], robustness=_without(ROB, "strategy", "published_sams"),
                             n_controllers=METHODS["n_controllers"])
STATS_SETTINGS = _settings(stats=config["stats"], robustness_strategy=ROB["strategy"], methods=METHODS)
FIGURES_SETTINGS = _settings(stats=config["stats"], robustness_strategy=ROB["strategy"], methods=METHODS["enabled"])
VIEWER_SETTINGS = _settings(physics=config["physics"], robustness_strategy=ROB["strategy"])


# ---------------------------------------------------------------------------------------------
# Resources: runtime (minutes) from the number of simulations a job runs (softcoevo.estimate)


DURATION_FACTOR = sc_estimate.duration_factor(STUDY)  # physics.stop_time_s over the paper preset's
ENV_DURATION_FACTORS = {p: sc_estimate.duration_factor(s) for p, s in ENV_STUDIES.items()}


def _runtime(simulations, threads):
    return sc_estimate.runtime_minutes(
        simulations,
        seconds_per_simulation=RES["seconds_per_simulation"] * DURATION_FACTOR,
        threads=threads,
        safety_factor=RES["runtime_safety_factor"],
        minimum_minutes=RES["min_runtime_minutes"],
    )


def coevolution_runtime(wildcards, threads):
    sims = sc_estimate.coevolution_simulations(
        strategy=wildcards.strategy,
        n=int(wildcards.n),
        population_size=COEV["population_size"],
        generations=COEV["generations"],
    )
    return _runtime(sims, threads)


def afpo_runtime(wildcards, threads):
    sims = sc_estimate.afpo_simulations(population_size=AFPO["population_size"], generations=AFPO["generations"])
    return _runtime(sims, threads)


def environment_coevolution_runtime(wildcards, threads):
    factor = ENV_DURATION_FACTORS[wildcards.preset]
    return max(1, round(coevolution_runtime(wildcards, threads) * factor / DURATION_FACTOR))


def environment_config_file(wildcards, input):
    """The validated config of the preset's runs (physics written out), as USED_CONFIG for the main ones."""
    return ENV_CONFIGS[wildcards.preset]


def environment_settings(wildcards):
    return ENV_COEVOLUTION_SETTINGS[wildcards.preset]


def environment_attempt(wildcards, input):
    return attempt_digest(ENV_COEVOLUTION_SETTINGS[wildcards.preset])(wildcards, input)


def environments_runtime(wildcards, threads):
    slowest = max(ENV_DURATION_FACTORS.values())
    sims = len(ENV.presets) * (len(ENV_BEST) + len(ENV.presets) * ROB["n_controllers"])
    return _runtime(int(sims * slowest / DURATION_FACTOR) + 1, threads)


def methods_robustness_runtime(wildcards, threads):
    return _runtime(sc_estimate.methods_robustness_simulations(STUDY), threads)


def robustness_runtime(wildcards, threads):
    sims = sc_estimate.robustness_simulations(
        n_controllers=ROB["n_controllers"], n_sams=sc_estimate.robustness_sam_count(STUDY)
    )
    return _runtime(sims, threads)
