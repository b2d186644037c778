"""What a record read back says is checked before any of it is believed: types, ranges, finiteness and
internal consistency (docs/architecture.md "What a record read back must satisfy").

Why: parsing a file as data (softcoevo.statedata, json) only proves that it holds dicts, lists, strings
and numbers. A checkpoint that claims simulations of 1e9 m, a best-ever record of 1e300 m, counters that
disagree with the rows, genes that are NaN or a population that is empty, a run.json whose sections are
of the wrong type: each was parsed, then believed, and ended as a wrong result or a traceback deep inside
neat-python. The checks here run on the parsed data before the run, the robustness test or the viewer
uses any of it.

Two error styles, the same as the files they check already had:

- JSON records (``run.json``, ``best.json``) are checked against schemas of the same JSON-schema dialect
  as the study config (``config.schema.yaml``), and a failure is a
  :class:`RecordError` worded as a config error: ``FILE: key 'FIELD': problem``.
- the run's state (``checkpoint.json``, genomes) is checked by code that raises
  :class:`softcoevo.statedata.StateError` naming the place (``rows[3].half_step``); the reader adds the
  file and what to do.

The physical bound on a displacement (:func:`max_displacement_m`) is what lets a cached or recorded
value be refused without simulating it.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from softcoevo.brief import brief
from softcoevo.canvas import DIMS
from softcoevo.errors import SoftcoevoError
from softcoevo.layout import BEST_SCHEMA, RUN_FILES, RUN_JSON
from softcoevo.statedata import StateError

if TYPE_CHECKING:
    from softcoevo.physics.params import PhysicsParams


class RecordError(SoftcoevoError):
    """A record read back that no softcoevo run writes: ``FILE: key 'FIELD': problem`` (the config's wording)."""

    def __init__(self, path: str | Path, key: str, problem: str) -> None:
        super().__init__(f"{path}: key '{key}': {problem}")
        self.path, self.key, self.problem = str(path), key, problem


# -- the physical bound ---------------------------------------------------------------------------
REACH_FACTOR = 4.0
"""How many body diagonals a free end may move (see :func:`max_displacement_m`)."""


def max_displacement_m(params: PhysicsParams | None = None, dims: Sequence[int] = DIMS) -> float:
    """The largest free-end displacement (metres) any simulation of a body on ``dims`` sites can report.

    The free end is a voxel of a body held at its fixed region: wherever it goes, it stays within one
    body diagonal of the clamp, so between two traced instants it moves at most two diagonals; the bound
    allows twice that again (4 diagonals) for voxels swollen by their actuation. A body under gravity
    may also drop a part that lost its hold, in free fall for the whole simulated time (g t^2 / 2). For
    the paper's 20x8x8 canvas of 0.05 m voxels this is 4.6 m (for 0.01 m voxels 0.92 m); the paper
    task's fitness values are below 0.02 m, the bend task's below 0.2 m. A value beyond it did not come
    from the engine.
    """
    from softcoevo.physics.params import PhysicsParams

    p = params if params is not None else PhysicsParams.paper()
    diagonal = p.lattice_dim * math.sqrt(sum(float(d) ** 2 for d in dims))
    fall = 0.5 * abs(p.gravity_acc) * p.stop_time**2 if p.gravity_enabled else 0.0
    return REACH_FACTOR * diagonal + fall


ANGLE_READINGS: frozenset[str] = frozenset({"tip_angle"})
"""Readings (``physics.reading``) that are angles in radians, within [-pi, pi]; every other is a displacement."""


def reading_bound(params: PhysicsParams | None = None, reading: str | None = None, dims: Sequence[int] = DIMS) -> float:
    """The largest magnitude the study's reading can take: pi for an angle, else :func:`max_displacement_m`."""
    return math.pi if reading in ANGLE_READINGS else max_displacement_m(params, dims)


def fitness_range(bound: float, diverged_fitness: float) -> tuple[float, float]:
    """Every fitness a run can record: a displacement within ``bound``, the fitness of a diverged
    simulation, or a mean of such values."""
    return min(-bound, diverged_fitness), max(bound, diverged_fitness)


def check_number(value: Any, where: str, *, low: float, high: float) -> float:
    """A finite number within [low, high]; StateError naming ``where`` otherwise."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise StateError(f"{where}: expected a number, got {brief(value)}")
    if not math.isfinite(value):
        raise StateError(f"{where}: {value!r} is not a finite number")
    if not low <= value <= high:
        raise StateError(f"{where}: {value!r} lies outside [{low:.6g}, {high:.6g}], what a simulation can give "
                         "(records.max_displacement_m)")
    return float(value)


# -- JSON schemas of the records (the config's dialect) -------------------------------------------
_INT = {"type": "integer"}
_COUNT = {"type": "integer", "minimum": 0}
_FINITE = {"type": "number", "finite": True}
_SHA256 = {"type": "string", "pattern": "^[0-9a-f]{64}$"}

RUN_JSON_SCHEMA: dict[str, Any] = {
    "type": "object",
    "required": ["schema", "method", "seed", "settings", "counts", "best_fitness", "execution"],
    "properties": {
        "schema": {"const": "softcoevo/run/v1"},
        "method": {"enum": ["coevolution", "afpo"]},
        "strategy": {"type": ["string", "null"]},
        "n": {"type": ["integer", "null"], "minimum": 1},
        "seed": _COUNT,
        "settings": {"type": "object", "properties": {"physics": {"type": "object"},
                                                      "diverged_fitness": _FINITE}},
        "study_config": {"type": ["object", "null"], "properties": {"physics": {"type": "object"}}},
        "identity": {"type": "object"},
        "versions": {"type": "object", "additionalProperties": {"type": "string"}},
        "counts": {"type": "object", "required": ["pairs", "n_simulations", "n_cache_hits", "n_diverged"],
                   "additionalProperties": _COUNT},
        "best_fitness": _FINITE,
        "execution": {
            "type": "object",
            "required": ["outputs_sha256"],
            "properties": {
                "threads": {"type": "integer", "minimum": 1},
                "wall_s": {"type": "number", "finite": True, "minimum": 0},
                "pairs_per_s": {"type": ["number", "null"]},
                "sessions": {"type": "array", "items": {"type": "object"}},
                "outputs_sha256": {"type": "object", "additionalProperties": _SHA256,
                                   "propertyNames": {"enum": [f for f in RUN_FILES if f != RUN_JSON]}},
            },
        },
    },
}
"""run.json (runio.write_run_json; rundriver._write_run_json)."""

BEST_JSON_SCHEMA: dict[str, Any] = {
    "type": "object",
    "required": ["schema", "method", "dims", "materials", "phase_offsets", "fitness"],
    "properties": {
        "schema": {"const": BEST_SCHEMA},
        "method": {"type": "string"},
        "strategy": {"type": ["string", "null"]},
        "n": {"type": ["integer", "null"]},
        "seed": {"type": ["integer", "null"]},
        "dims": {"type": "array", "items": {"type": "integer", "minimum": 1}, "minItems": 3, "maxItems": 3},
        "materials": {"type": "array"},  # checked element-wise by softcoevo.bodies (numpy)
        "phase_offsets": {"type": "array"},
        "fitness": _FINITE,
        "resimulated": {"type": "object", "required": ["displacement_z", "displacement_yz", "diverged"],
                        "properties": {"displacement_z": {"type": ["number", "null"], "finite": True},
                                       "displacement_yz": {"type": ["number", "null"], "finite": True, "minimum": 0},
                                       "diverged": {"type": "boolean"},
                                       "readings": {"type": "object",
                                                    "additionalProperties": {"type": ["number", "null"], "finite": True}}}},
        "sam_genome_key": _INT,
        "controller_genome_key": {"type": ["integer", "null"]},
        "generation": _COUNT,
    },
}
"""best.json (runio.best_record); ``resimulated`` is optional for files made by hand (a SAM to test)."""


def _finite_keyword(validator: Any, finite: bool, instance: Any, schema: Any) -> Iterator[Any]:
    from jsonschema import ValidationError

    if finite and isinstance(instance, float) and not math.isfinite(instance):
        yield ValidationError(f"{instance!r} is not a finite number")


@functools.lru_cache(maxsize=8)
def _validator(name: str) -> Any:
    """The config schema's validator class (softcoevo.studyconfig), with the keyword ``finite`` added (JSON
    as Python reads it holds NaN and Infinity, which ``type: number`` lets through)."""
    import jsonschema

    schema = {"run.json": RUN_JSON_SCHEMA, "best.json": BEST_JSON_SCHEMA}[name]
    base = jsonschema.validators.validator_for({"$schema": "https://json-schema.org/draft/2020-12/schema"})
    cls = jsonschema.validators.extend(base, {"finite": _finite_keyword})
    return cls(schema)


def check_schema(data: Any, name: str, *, path: str | Path) -> None:
    """Refuse ``data`` unless it satisfies the schema of the record ``name`` (``run.json``, ``best.json``):
    RecordError naming ``path`` and the first offending key, in the config's words."""
    errors = sorted(_validator(name).iter_errors(data), key=lambda e: [str(p) for p in e.absolute_path])
    if errors:
        err = errors[0]
        key = ".".join(str(p) for p in err.absolute_path) or "<top level>"
        message = err.message if len(err.message) <= 300 else err.message[:297] + "..."
        raise RecordError(path, key, message)


# -- run.json -------------------------------------------------------------------------------------
def check_run_json(info: Any, *, path: str | Path) -> dict[str, Any]:
    """A run.json record, checked: its schema, counts that add up, a finite best fitness within what a
    simulation gives in the run's physics (that physics checked by the config's rules). Returns it."""
    check_schema(info, "run.json", path=path)
    counts = info["counts"]
    if counts["pairs"] != counts["n_simulations"] + counts["n_cache_hits"]:
        raise RecordError(path, "counts.pairs", f"{counts['pairs']} pairs are not the {counts['n_simulations']} "
                          f"simulations plus the {counts['n_cache_hits']} cache hits")
    if counts["n_diverged"] > counts["pairs"]:
        raise RecordError(path, "counts.n_diverged", f"{counts['n_diverged']} diverged of {counts['pairs']} pairs")
    physics = run_physics(info, path=path)
    settings = info["settings"]
    reading = (settings.get("physics") or {}).get("reading")
    low, high = fitness_range(reading_bound(physics, reading), float(settings.get("diverged_fitness", 0.0)))
    try:
        check_number(info["best_fitness"], "best_fitness", low=low, high=high)
    except StateError as exc:
        raise RecordError(path, "best_fitness", str(exc).split(": ", 1)[1]) from None
    return info


def read_run_json(path: str | Path) -> dict[str, Any]:
    """A run.json (plain or ``.gz``, softcoevo.stored's checks of what the file is) parsed and checked
    (:func:`check_run_json`); RecordError / ValueError naming the file."""
    import json

    from softcoevo.stored import read_stored

    path = Path(path)
    if path.name.endswith(".json.gz"):  # read_stored finds the .gz of the plain name, and decompresses it
        path = path.with_suffix("")
    try:
        info = json.loads(read_stored(path).decode("utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError, RecursionError):
        raise ValueError(f"{path}: not valid JSON; restore the run's files or delete the run to compute it again") from None
    from softcoevo.layout import locate

    return check_run_json(info, path=locate(path) or path)


def run_physics(info: Mapping[str, Any], *, path: str | Path) -> PhysicsParams:
    """The engine parameters of the physics a run evolved in (``settings.physics``, else
    ``study_config.physics``), refused by the config's own rules where a config could not set them: a
    StudyConfigError naming ``path`` and the key, as for a config file."""
    from softcoevo import studyconfig

    settings = info.get("settings") or {}
    where, physics = "settings", settings.get("physics")
    if physics is None and isinstance(info.get("study_config"), Mapping):
        where, physics = "study_config", info["study_config"].get("physics")
    if physics is None:
        raise RecordError(path, "settings.physics", "the run records no physics")
    study = studyconfig.from_mapping({"physics": physics}, source=f"{path}: {where}", check_files=False)
    return study.physics.params()


# -- best.json ------------------------------------------------------------------------------------
def check_best_json(data: Any, *, path: str | Path, bound: float | None = None) -> None:
    """best.json's schema, and displacements within ``bound`` (default: the paper's physics)."""
    check_schema(data, "best.json", path=path)
    bound = max_displacement_m() if bound is None else bound
    resim = data.get("resimulated")
    if resim is not None:
        for key in ("displacement_z", "displacement_yz"):
            value = resim[key]
            # a diverged simulation has no displacement, any other one has; under a reading at rest
            # (``readings`` beside them) a body not at rest is failed with its displacements kept
            if (value is None and not resim["diverged"]) or (value is not None and resim["diverged"] and "readings" not in resim):
                raise RecordError(path, f"resimulated.{key}", f"{brief(value)} with diverged={resim['diverged']}: "
                                  "a diverged simulation has no displacement, any other one has")
            if value is not None and abs(value) > bound:
                raise RecordError(path, f"resimulated.{key}", f"{value!r} m is beyond what a simulation can give "
                                  f"(|value| <= {bound:.3g} m, records.max_displacement_m)")


# -- checkpoint.json ------------------------------------------------------------------------------
COUNT_COLUMNS: tuple[str, ...] = ("n_species", "n_simulations", "n_cache_hits", "n_diverged")
FITNESS_COLUMNS: tuple[str, ...] = ("best_fitness", "mean_fitness", "median_fitness", "best_ever_fitness")
_NOT_GENOMES = frozenset({"identity", "random_state", "rows", "evaluator", "sessions", "outputs_sha256",
                          "numpy_state", "trackers", "node_indexers", "next_id"})
"""Checkpoint entries that hold no genome (skipped by the walk that finds genomes)."""
GENOME_KEYS = frozenset({"key", "nodes", "connections", "fitness"})


def check_checkpoint(state: Mapping[str, Any], *, step_field: str, total: int, params: PhysicsParams | None,
                     diverged_fitness: float, genome_configs: Mapping[str, Any], reading: str | None = None) -> None:
    """What a checkpoint says, checked before a run resumes from it (StateError naming the place).

    - the step counter lies in [-1, total] (``total`` when finished) and the rows are exactly the steps
      done, numbered 0, 1, ... (a counter that disagrees with the rows would cut generations.tsv);
    - every fitness is finite and within :func:`fitness_range`; each population's best-ever record is
      the one its latest row reports;
    - the evaluator's counters are the rows' sums and its cache holds one entry per simulation;
    - every genome's genes are finite and within the ranges of its NEAT config, its connections join
      nodes it has; no population and no species set is empty.

    ``genome_configs`` maps ``sam`` and ``controller`` to the NEAT genome configs (``config.genome_config``);
    ``reading`` is the study's ``physics.reading`` (the bound of an angle is not that of a displacement).
    """
    step = state[step_field]
    if isinstance(step, bool) or not isinstance(step, int) or not -1 <= step <= total:
        raise StateError(f"{step_field}: expected an integer in [-1, {total}], got {brief(step)}")
    if state.get("finished") is True and step != total:
        raise StateError(f"finished: the run is marked finished after {step_field} {step}, not {total}")
    rows = state["rows"]
    if not isinstance(rows, list) or len(rows) != step + 1:
        got = len(rows) if isinstance(rows, list) else brief(rows)
        raise StateError(f"rows: {got} rows for {step + 1} completed steps ({step_field} {step})")
    low, high = fitness_range(reading_bound(params, reading), diverged_fitness)
    sums = dict.fromkeys(COUNT_COLUMNS, 0)
    latest: dict[str, float] = {}
    for i, row in enumerate(rows):
        where = f"rows[{i}]"
        if not isinstance(row, Mapping):
            raise StateError(f"{where}: expected an object, got {brief(row)}")
        if row.get("half_step") != i:
            raise StateError(f"{where}.half_step: expected {i} (the rows are the steps in order), got {brief(row.get('half_step'))}")
        for col in COUNT_COLUMNS:
            value = row.get(col)
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise StateError(f"{where}.{col}: expected an integer >= 0, got {brief(value)}")
            sums[col] += value
        for col in FITNESS_COLUMNS:
            check_number(row.get(col), f"{where}.{col}", low=low, high=high)
        if not isinstance(row.get("population"), str):
            raise StateError(f"{where}.population: expected a string, got {brief(row.get('population'))}")
        latest[row["population"]] = row["best_ever_fitness"]
    _check_counts(state.get("evaluator"), sums)
    _check_best(state.get("best"), latest, low=low, high=high)
    for where, genome in _genomes(state):
        kind = "controller" if "controller" in where.replace("[", ".").split(".") else "sam"
        check_genome_data(genome, where, genome_configs.get(kind), low=low, high=high)
    for where, population in _populations(state):
        if not population:
            raise StateError(f"{where}: empty; no run leaves an empty population or species set")
    for name in ("sam", "controller"):
        _check_species(state.get(name), name, low=low, high=high)
    for i, ind in enumerate(state.get("population") or []):  # AFPO's individuals
        if isinstance(ind, Mapping) and ind.get("fitness") is not None:
            check_number(ind["fitness"], f"population[{i}].fitness", low=low, high=high)


def _check_species(part: Any, where: str, *, low: float, high: float) -> None:
    """A NEAT population's species set: every genome of the population in exactly the species
    ``genome_to_species`` names, no species without members, finite fitness values (neat's stagnation
    compares them)."""
    if not isinstance(part, Mapping) or not isinstance(part.get("species"), Mapping):
        return
    population = part.get("population")
    species = part["species"].get("species")
    mapping = part["species"].get("genome_to_species")
    if not (isinstance(population, list) and isinstance(species, list) and isinstance(mapping, list)):
        return  # the readers name a wrong type
    keys = [g.get("key") for g in population if isinstance(g, Mapping)]
    members: dict[Any, Any] = {}
    for k, s in enumerate(species):
        w = f"{where}.species.species[{k}]"
        if not isinstance(s, Mapping):
            continue
        listed = s.get("members")
        if isinstance(listed, list) and not listed:
            raise StateError(f"{w}.members: empty; neat removes a species that has none")
        for m in listed if isinstance(listed, list) else []:
            members[m.get("key") if isinstance(m, Mapping) else m] = s.get("key")
        for name in ("fitness", "adjusted_fitness"):
            if s.get(name) is not None:
                check_number(s[name], f"{w}.{name}", low=-math.inf, high=math.inf)
        for i, f in enumerate(s.get("fitness_history") or []):
            check_number(f, f"{w}.fitness_history[{i}]", low=low, high=high)
    if sorted(members, key=str) != sorted(keys, key=str):
        raise StateError(f"{where}.species.species: the species' members are not the population's genomes")
    for i, item in enumerate(mapping):
        if isinstance(item, list) and len(item) == 2 and members.get(item[0]) != item[1]:
            raise StateError(f"{where}.species.genome_to_species[{i}]: genome {brief(item[0])} is in species "
                             f"{brief(members.get(item[0]))}, not {brief(item[1])}")


def _check_counts(evaluator: Any, sums: Mapping[str, int]) -> None:
    if not isinstance(evaluator, Mapping) or not isinstance(evaluator.get("counts"), list) or len(evaluator["counts"]) < 4:
        return  # the evaluator's own reader names what is wrong with it
    pairs, sims, hits, diverged = evaluator["counts"][:4]
    for name, value, expected in (("counts[1]", sims, sums["n_simulations"]), ("counts[2]", hits, sums["n_cache_hits"]),
                                  ("counts[3]", diverged, sums["n_diverged"])):
        if value != expected:
            raise StateError(f"evaluator.{name}: {brief(value)}, but the rows add up to {expected}")
    if pairs != sims + hits:
        raise StateError(f"evaluator.counts[0]: {brief(pairs)} pairs are not the {sims} simulations plus {hits} cache hits")
    cache = evaluator.get("cache")
    size = cache.get("size") if isinstance(cache, Mapping) else len(cache) if isinstance(cache, list) else None
    if size is not None and size != sims:
        raise StateError(f"evaluator.cache: {brief(size)} entries for {sims} simulations (one entry each)")


def _check_best(best: Any, latest: Mapping[str, float], *, low: float, high: float) -> None:
    """The best-ever records: coevolution's ``{sam, controller}`` or AFPO's one record."""
    if best is None:
        if latest:
            raise StateError("best: no best-ever record after completed steps")
        return
    if not isinstance(best, Mapping):
        raise StateError(f"best: expected an object, got {brief(best)}")
    records = {"afpo": best} if "fitness" in best else dict(best)
    for population, record in records.items():
        where = "best" if population == "afpo" else f"best.{population}"
        if record is None:
            if population in latest:
                raise StateError(f"{where}: no best-ever record after steps of this population")
            continue
        if not isinstance(record, Mapping):
            raise StateError(f"{where}: expected an object, got {brief(record)}")
        fitness = check_number(record.get("fitness"), f"{where}.fitness", low=low, high=high)
        if "pair_fitness" in record:
            check_number(record["pair_fitness"], f"{where}.pair_fitness", low=low, high=high)
        if population in latest and latest[population] != fitness:
            raise StateError(f"{where}.fitness: {fitness!r}, but the latest {population} row's best-ever fitness is "
                             f"{latest[population]!r}")


def _genomes(value: Any, where: str = "") -> Iterator[tuple[str, Mapping[str, Any]]]:
    """(place, data) of every genome a checkpoint holds (populations, species, best-ever records)."""
    if isinstance(value, Mapping):
        if GENOME_KEYS <= value.keys():
            yield where, value
            return
        for key, item in value.items():
            if not where and key in _NOT_GENOMES:
                continue
            yield from _genomes(item, f"{where}.{key}" if where else str(key))
    elif isinstance(value, list):
        for i, item in enumerate(value):
            yield from _genomes(item, f"{where}[{i}]")


def _populations(state: Mapping[str, Any]) -> Iterator[tuple[str, Any]]:
    """(place, list) of each population: coevolution's ``sam.population`` and ``controller.population``,
    AFPO's ``population``; and each NEAT species set (``<population>.species.species``)."""
    if isinstance(state.get("population"), list):
        yield "population", state["population"]
    for name in ("sam", "controller"):
        part = state.get(name)
        if isinstance(part, Mapping):
            if isinstance(part.get("population"), list):
                yield f"{name}.population", part["population"]
            species = part.get("species")
            if isinstance(species, Mapping) and isinstance(species.get("species"), list):
                yield f"{name}.species.species", species["species"]


def check_genome_data(genome: Mapping[str, Any], where: str, genome_config: Any = None, *,
                      low: float = -math.inf, high: float = math.inf) -> None:
    """One genome as data: finite genes, within the NEAT config's ranges when ``genome_config`` is given
    (neat keeps every value it draws or mutates within them), its activation and aggregation among the
    config's options, every connection between nodes it has (or inputs), and a fitness within [low, high]."""
    fitness = genome.get("fitness")
    if fitness is not None:
        check_number(fitness, f"{where}.fitness", low=low, high=high)
    nodes = genome.get("nodes")
    connections = genome.get("connections")
    if not isinstance(nodes, list) or not isinstance(connections, list):
        return  # the genome reader names a wrong type
    node_keys = set()
    for i, node in enumerate(nodes):
        if isinstance(node, Mapping):
            _check_genes(node, f"{where}.nodes[{i}]", genome_config)
            node_keys.add(node.get("key"))
    inputs = set(getattr(genome_config, "input_keys", ()) or ())
    for i, conn in enumerate(connections):
        if not isinstance(conn, Mapping):
            continue
        w = f"{where}.connections[{i}]"
        _check_genes(conn, w, genome_config)
        key = conn.get("key")
        if genome_config is not None and isinstance(key, list) and len(key) == 2:
            src, dst = key
            if src not in node_keys and src not in inputs:
                raise StateError(f"{w}.key: connection from {brief(src)}, which is neither a node nor an input of the genome")
            if dst not in node_keys:
                raise StateError(f"{w}.key: connection to {brief(dst)}, which is not a node of the genome")
    if genome_config is not None:
        missing = [k for k in getattr(genome_config, "output_keys", ()) if k not in node_keys]
        if missing:
            raise StateError(f"{where}.nodes: lacks the output node(s) {missing}")


def _check_genes(gene: Mapping[str, Any], where: str, genome_config: Any) -> None:
    for name, value in gene.items():
        if name in ("key", "innovation", "enabled"):
            continue
        if isinstance(value, float) and not math.isfinite(value):
            raise StateError(f"{where}.{name}: {value!r} is not a finite number; neat never draws one")
        if genome_config is None:
            continue
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            lo, hi = getattr(genome_config, f"{name}_min_value", None), getattr(genome_config, f"{name}_max_value", None)
            if lo is not None and hi is not None and not lo <= value <= hi:
                raise StateError(f"{where}.{name}: {value!r} lies outside the NEAT config's range [{lo}, {hi}]")
        elif isinstance(value, str):
            options = getattr(genome_config, f"{name}_options", None)
            if options is not None and value not in options:
                raise StateError(f"{where}.{name}: {brief(value)} is not one of the NEAT config's options {list(options)}")


def check_cache_values(cache: Mapping[bytes, Sequence[Any]], where: str, *, params: PhysicsParams | None,
                       reading: str | None = None) -> None:
    """The evaluator's cached outcomes (``(reading, displacement_yz, failed, ...)``, softcoevo.evaluation): an
    outcome that did not fail has a finite reading within :func:`reading_bound` and a finite yz distance
    within :func:`max_displacement_m`; StateError naming the entry (in the cache's order)."""
    bounds = (reading_bound(params, reading), max_displacement_m(params))
    for i, value in enumerate(cache.values()):
        if value[2]:
            continue
        for name, x, bound in (("reading", value[0], bounds[0]), ("displacement_yz", value[1], bounds[1])):
            if not (math.isfinite(x) and abs(x) <= bound):
                raise StateError(f"{where}[{i}].{name}: a simulation that did not fail reports {x!r}, beyond what one "
                                 f"can give (|value| <= {bound:.3g}, records.reading_bound)")

