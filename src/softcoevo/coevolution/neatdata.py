"""neat-python 2.0.0 objects as data and back: genomes, species sets and innovation trackers.

``checkpoint.json`` and ``genomes.json`` hold these as JSON values (softcoevo.statedata says why no
pickle). With neatpop.py this is the one module that knows neat-python's internal attributes: the
writers check that an object holds exactly the attributes written (so that a newer neat-python with more
state fails loudly instead of resuming a different run), the readers check every value's type.

Order is kept everywhere (genes, population, species, members): neat iterates these dicts when it
mutates and speciates, so a resumed run must see them in the order the live run had. Object sharing is
kept where neat relies on it: a species' members and representative *are* population genomes (their
fitness is assigned through the population), so they are written as genome keys and rebuilt as
references to the restored population (a representative that is not in the population is written in
full).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from neat.attributes import BoolAttribute, FloatAttribute, StringAttribute
from neat.genes import DefaultConnectionGene, DefaultNodeGene
from neat.genome import DefaultGenome
from neat.innovation import InnovationTracker
from neat.species import Species

from softcoevo import statedata
from softcoevo.statedata import (StateError, as_bool, as_dict, as_finite_float, as_float, as_int, as_list, as_opt_float,
                                 as_str)

GENOME_ATTRIBUTES = frozenset({"key", "nodes", "connections", "fitness"})
SPECIES_ATTRIBUTES = frozenset({"key", "created", "last_improved", "representative", "members", "fitness",
                                "adjusted_fitness", "fitness_history"})
TRACKER_ATTRIBUTES = frozenset({"global_counter", "generation_innovations"})


def _check_attributes(obj: Any, expected: frozenset[str]) -> None:
    found = set(vars(obj))
    if found != expected:
        raise TypeError(f"{type(obj).__name__} holds attributes {sorted(found ^ expected)} that softcoevo's "
                        "state files do not know (another neat-python version?)")


def _opt_float(value: Any) -> float | None:
    return None if value is None else float(value)


# -- genes and genomes ----------------------------------------------------------------------------
def _gene_to_data(gene: Any, connection: bool) -> dict[str, Any]:
    attrs = type(gene)._gene_attributes
    _check_attributes(gene, frozenset({"key", *(a.name for a in attrs), *(("innovation",) if connection else ())}))
    out: dict[str, Any] = {"key": [int(k) for k in gene.key] if connection else int(gene.key)}
    if connection:
        out["innovation"] = int(gene.innovation)
    for a in attrs:
        value = getattr(gene, a.name)
        out[a.name] = float(value) if isinstance(a, FloatAttribute) else value
    return out


def _gene_from_data(value: Any, where: str, connection: bool) -> Any:
    cls = DefaultConnectionGene if connection else DefaultNodeGene
    attrs = cls._gene_attributes
    d = as_dict(value, where, keys=("key", *(("innovation",) if connection else ()), *(a.name for a in attrs)))
    if connection:
        key = tuple(as_int(k, f"{where}.key[{i}]") for i, k in enumerate(as_list(d["key"], f"{where}.key", length=2)))
        gene = cls(key, innovation=as_int(d["innovation"], f"{where}.innovation"))
    else:
        gene = cls(as_int(d["key"], f"{where}.key"))
    for a in attrs:
        w = f"{where}.{a.name}"
        if isinstance(a, FloatAttribute):
            setattr(gene, a.name, as_finite_float(d[a.name], w))
        elif isinstance(a, BoolAttribute):
            setattr(gene, a.name, as_bool(d[a.name], w))
        elif isinstance(a, StringAttribute):
            setattr(gene, a.name, as_str(d[a.name], w))
        else:  # pragma: no cover - neat-python 2.0.0 has only these three
            raise TypeError(f"unknown neat attribute type {type(a).__name__}")
    return gene


def genome_to_data(genome: Any) -> dict[str, Any]:
    """``{"key", "fitness", "nodes": [...], "connections": [...]}``, genes in the genome's order."""
    if type(genome) is not DefaultGenome:
        raise TypeError(f"softcoevo's state files hold neat's DefaultGenome only, not {type(genome).__name__}")
    _check_attributes(genome, GENOME_ATTRIBUTES)
    return {"key": int(genome.key), "fitness": _opt_float(genome.fitness),
            "nodes": [_gene_to_data(g, False) for g in genome.nodes.values()],
            "connections": [_gene_to_data(g, True) for g in genome.connections.values()]}


def genome_from_data(value: Any, where: str) -> DefaultGenome:
    d = as_dict(value, where, keys=tuple(sorted(GENOME_ATTRIBUTES)))
    genome = DefaultGenome(as_int(d["key"], f"{where}.key"))
    genome.fitness = as_opt_float(d["fitness"], f"{where}.fitness")
    for attr, connection in (("nodes", False), ("connections", True)):
        genes = getattr(genome, attr)
        for i, item in enumerate(as_list(d[attr], f"{where}.{attr}")):
            gene = _gene_from_data(item, f"{where}.{attr}[{i}]", connection)
            if gene.key in genes:
                raise StateError(f"{where}.{attr}[{i}]: gene key {gene.key} appears twice")
            genes[gene.key] = gene
    return genome


def population_to_data(population: Mapping[int, Any]) -> list[dict[str, Any]]:
    """A population dict (key -> genome) as the list of its genomes, in the dict's order."""
    for key, genome in population.items():
        if key != genome.key:
            raise TypeError(f"population key {key} holds genome {genome.key}")
    return [genome_to_data(g) for g in population.values()]


def population_from_data(value: Any, where: str) -> dict[int, DefaultGenome]:
    out: dict[int, DefaultGenome] = {}
    for i, item in enumerate(as_list(value, where)):
        genome = genome_from_data(item, f"{where}[{i}]")
        if genome.key in out:
            raise StateError(f"{where}[{i}]: genome key {genome.key} appears twice")
        out[genome.key] = genome
    return out


# -- innovation tracker ---------------------------------------------------------------------------
def tracker_to_data(tracker: InnovationTracker) -> dict[str, Any]:
    _check_attributes(tracker, TRACKER_ATTRIBUTES)
    return {"global_counter": int(tracker.global_counter),
            "generation_innovations": [[int(i), int(o), str(kind), int(n)]
                                       for (i, o, kind), n in tracker.generation_innovations.items()]}


def tracker_from_data(value: Any, where: str) -> InnovationTracker:
    d = as_dict(value, where, keys=tuple(sorted(TRACKER_ATTRIBUTES)))
    tracker = InnovationTracker(as_int(d["global_counter"], f"{where}.global_counter"))
    w = f"{where}.generation_innovations"
    for k, item in enumerate(as_list(d["generation_innovations"], w)):
        i, o, kind, n = as_list(item, f"{w}[{k}]", length=4)
        key = (as_int(i, f"{w}[{k}][0]"), as_int(o, f"{w}[{k}][1]"), as_str(kind, f"{w}[{k}][2]"))
        tracker.generation_innovations[key] = as_int(n, f"{w}[{k}][3]")
    return tracker


# -- species --------------------------------------------------------------------------------------
def species_to_data(species: Mapping[int, Species], genome_to_species: Mapping[int, int],
                    population: Mapping[int, Any]) -> dict[str, Any]:
    """A species set's species and genome-to-species map; genomes of ``population`` as their keys."""

    def ref(genome: Any) -> int | dict[str, Any]:
        return int(genome.key) if population.get(genome.key) is genome else genome_to_data(genome)

    out = []
    for sid, s in species.items():
        _check_attributes(s, SPECIES_ATTRIBUTES)
        if sid != s.key or any(gid != g.key for gid, g in s.members.items()):
            raise TypeError(f"species {sid}: keys differ from the objects' keys")
        out.append({"key": int(s.key), "created": int(s.created), "last_improved": int(s.last_improved),
                    "representative": None if s.representative is None else ref(s.representative),
                    "members": [ref(g) for g in s.members.values()],
                    "fitness": _opt_float(s.fitness), "adjusted_fitness": _opt_float(s.adjusted_fitness),
                    "fitness_history": [float(f) for f in s.fitness_history]})
    return {"species": out, "genome_to_species": [[int(g), int(s)] for g, s in genome_to_species.items()]}


def species_from_data(value: Any, where: str, population: Mapping[int, Any]) -> tuple[dict[int, Species], dict[int, int]]:
    """(species, genome_to_species) of :func:`species_to_data`, members referring to ``population``."""
    d = as_dict(value, where, keys=("species", "genome_to_species"))

    def deref(item: Any, w: str) -> Any:
        if isinstance(item, dict):
            return genome_from_data(item, w)
        key = as_int(item, w)
        if key not in population:
            raise StateError(f"{w}: genome {key} is not in the population")
        return population[key]

    species: dict[int, Species] = {}
    for k, item in enumerate(as_list(d["species"], f"{where}.species")):
        w = f"{where}.species[{k}]"
        s_d = as_dict(item, w, keys=tuple(sorted(SPECIES_ATTRIBUTES)))
        s = Species(as_int(s_d["key"], f"{w}.key"), as_int(s_d["created"], f"{w}.created"))
        if s.key in species:
            raise StateError(f"{w}: species key {s.key} appears twice")
        s.last_improved = as_int(s_d["last_improved"], f"{w}.last_improved")
        s.representative = None if s_d["representative"] is None else deref(s_d["representative"], f"{w}.representative")
        members = [deref(m, f"{w}.members[{i}]") for i, m in enumerate(as_list(s_d["members"], f"{w}.members"))]
        s.members = {g.key: g for g in members}
        s.fitness = as_opt_float(s_d["fitness"], f"{w}.fitness")
        s.adjusted_fitness = as_opt_float(s_d["adjusted_fitness"], f"{w}.adjusted_fitness")
        s.fitness_history = [as_float(f, f"{w}.fitness_history[{i}]")
                             for i, f in enumerate(as_list(s_d["fitness_history"], f"{w}.fitness_history"))]
        species[s.key] = s
    g2s: dict[int, int] = {}
    w = f"{where}.genome_to_species"
    for k, item in enumerate(as_list(d["genome_to_species"], w)):
        g, s = as_list(item, f"{w}[{k}]", length=2)
        g2s[as_int(g, f"{w}[{k}][0]")] = as_int(s, f"{w}[{k}][1]")
    return species, g2s


# -- AFPO individuals ----------------------------------------------------------------------------
INDIVIDUAL_FIELDS: tuple[str, ...] = ("id", "age", "fitness", "n_active", "sam", "controller")
"""An AFPO individual's record (softcoevo.afpo.loop.Individual's fields), in genomes.json and checkpoints."""


def individual_to_data(ind: Any) -> dict[str, Any]:
    """An AFPO individual (any object with :data:`INDIVIDUAL_FIELDS`) as data."""
    return {"id": ind.id, "age": ind.age, "fitness": _opt_float(ind.fitness), "n_active": ind.n_active,
            "sam": genome_to_data(ind.sam), "controller": genome_to_data(ind.controller)}


def individual_from_data(value: Any, where: str) -> dict[str, Any]:
    """The fields of an AFPO individual (genomes rebuilt), as keyword arguments of ``Individual``."""
    d = as_dict(value, where, keys=INDIVIDUAL_FIELDS)
    return {"id": as_int(d["id"], f"{where}.id"), "age": as_int(d["age"], f"{where}.age"),
            "fitness": as_opt_float(d["fitness"], f"{where}.fitness"),
            "n_active": None if d["n_active"] is None else as_int(d["n_active"], f"{where}.n_active"),
            "sam": genome_from_data(d["sam"], f"{where}.sam"),
            "controller": genome_from_data(d["controller"], f"{where}.controller")}


# -- genomes.json ---------------------------------------------------------------------------------
def genomes_from_data(value: Any, where: str) -> dict[str, Any]:
    """genomes.json's content with its genomes rebuilt: ``best_sam``, ``best_controller`` and either
    ``sam_population`` / ``controller_population`` (coevolution: key -> genome) or ``population`` (AFPO:
    records with ``id``, ``age``, ``fitness``, ``n_active``, ``sam``, ``controller``)."""
    from softcoevo.layout import GENOMES_SCHEMA

    d = as_dict(value, where, keys=("schema", "best_sam", "best_controller"))
    if d["schema"] != GENOMES_SCHEMA:
        raise StateError(f"{where}: expected schema {GENOMES_SCHEMA!r}")
    out: dict[str, Any] = {"schema": d["schema"], "best_sam": genome_from_data(d["best_sam"], f"{where}.best_sam"),
                           "best_controller": genome_from_data(d["best_controller"], f"{where}.best_controller")}
    if "population" in d:
        out["population"] = [individual_from_data(item, f"{where}.population[{i}]")
                             for i, item in enumerate(as_list(d["population"], f"{where}.population"))]
    else:
        as_dict(d, where, keys=("sam_population", "controller_population"))
        for name in ("sam_population", "controller_population"):
            out[name] = population_from_data(d[name], f"{where}.{name}")
    return out


def read_genomes(path: str | Path) -> dict[str, Any]:
    """Read a genomes.json file (:func:`genomes_from_data`); ValueError naming the file when it is not one."""
    path = Path(path)
    try:
        return genomes_from_data(statedata.loads(path.read_bytes(), path), "genomes")
    except StateError as exc:
        raise ValueError(f"{path}: {exc}") from None
