"""Fitness of (SAM genome, controller genome) pairs: decode, simulate in one batch, cache.

A half-step evaluates every new individual with every collaborator. All pairs of a call go to
``softcoevo.physics.simulate_many`` in a single batch (the C++ threads share it), after the CPPNs are
decoded (a SAM genome once per call, a controller once per SAM it is paired with). Results are
cached under ``softcoevo.physics.key.result_key``: a digest of the materials and of the float32 offsets
of the active voxels, exactly what the engine reads. An elite re-evaluated with the same collaborators,
two genomes that decode to the same body, or two controllers that differ only on passive sites cost
one simulation. The engine is deterministic, so the cache changes costs, never results.

Fitness of a pair = the study's reading (``softcoevo.physics.readings``; the paper's is the free-end
corner's rise, metres, ``displacement_z``). A diverged simulation, and under a reading at rest a body not
at rest when read, gets ``diverged_fitness`` instead (the authors' random draw in [0.0025, 0.0045] is not
reproduced: it would make fitness depend on an extra random stream and reward numerically broken bodies);
the bodies not at rest are counted apart (``BatchStats.n_unsettled``), so that a window too short for the
task shows in every run's log and run.json.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from softcoevo.physics.key import KEY_BYTES, actuated_ids, result_key
from softcoevo.physics.params import PhysicsParams
from softcoevo.physics.readings import Reading
from softcoevo.statedata import (StateError, as_bool, as_dict, as_float, as_int, as_list, as_str, packed_from_data,
                                 packed_to_data)


@dataclass(frozen=True)
class PairOutcome:
    """What a simulation of one pair says (also what the cache stores): ``displacement_z`` holds the study's
    reading (for the paper's, the corner's rise); ``diverged`` is set for a failed reading (a diverged run, or
    a body not at rest under a reading at rest)."""

    displacement_z: float
    displacement_yz: float
    diverged: bool


@dataclass
class BatchStats:
    """Counts and timings of one ``Evaluator.evaluate`` call."""

    n_pairs: int = 0
    n_simulations: int = 0
    n_cache_hits: int = 0
    n_diverged: int = 0
    decode_s: float = 0.0
    simulate_s: float = 0.0
    n_unsettled: int = 0  # simulations of this call not at rest when read (their outcomes are failed too)

    def add(self, other: "BatchStats") -> None:
        for name in ("n_pairs", "n_simulations", "n_cache_hits", "n_diverged", "decode_s", "simulate_s", "n_unsettled"):
            setattr(self, name, getattr(self, name) + getattr(other, name))


@dataclass
class BatchResult:
    """Per-pair outcomes, fitness values and the decoded bodies, in the order of the input pairs.

    ``offsets`` give every site of each pair's body (what best.json records), even where the
    simulations were given only the actuated sites' (see :meth:`Evaluator.recorded_offsets_of`).
    """

    fitness: np.ndarray
    outcomes: list[PairOutcome]
    materials: list[np.ndarray]
    offsets: Sequence[np.ndarray]
    stats: BatchStats = field(default_factory=BatchStats)


class _RecordedOffsets(Sequence[np.ndarray]):
    """Every site's offsets of each pair, decoded on access: a record needs a handful of them."""

    def __init__(self, evaluator: "Evaluator", pairs: Sequence[tuple[Any, Any]]) -> None:
        self._evaluator, self._pairs = evaluator, list(pairs)

    def __len__(self) -> int:
        return len(self._pairs)

    def __getitem__(self, k):  # type: ignore[override]
        if isinstance(k, slice):
            return [self[i] for i in range(*k.indices(len(self)))]
        sam, ctrl = self._pairs[k]
        return self._evaluator.recorded_offsets_of(ctrl, sam)


def _cache_from_columns(value: Any, where: str) -> dict[bytes, tuple[float, float, bool]]:
    """The cache as :meth:`Evaluator.get_state` writes it: three packed columns."""
    c = as_dict(value, where, keys=("size", "keys", "displacements", "diverged"))
    n = as_int(c["size"], f"{where}.size")
    keys = packed_from_data(c["keys"], f"{where}.keys", dtype="u1", count=KEY_BYTES * n).tobytes()
    values = packed_from_data(c["displacements"], f"{where}.displacements", dtype="<f8", count=2 * n).tolist()
    flags = packed_from_data(c["diverged"], f"{where}.diverged", dtype="u1", count=n).tolist()
    if any(f > 1 for f in flags):
        raise StateError(f"{where}.diverged: flags must be 0 or 1")
    return {keys[KEY_BYTES * i:KEY_BYTES * (i + 1)]: (values[2 * i], values[2 * i + 1], bool(flags[i])) for i in range(n)}


def _cache_from_entries(value: list, where: str) -> dict[bytes, tuple[float, float, bool]]:
    """The cache of the first checkpoint.json version (one ``[key hex, dz, dyz, diverged]`` list per entry),
    still read so that runs started with it resume."""
    cache: dict[bytes, tuple[float, float, bool]] = {}
    for i, entry in enumerate(value):
        w = f"{where}[{i}]"
        key, dz, dyz, div = as_list(entry, w, length=4)
        try:
            digest = bytes.fromhex(as_str(key, f"{w}[0]"))
        except ValueError:
            raise StateError(f"{w}[0]: not a hexadecimal digest") from None
        cache[digest] = (as_float(dz, f"{w}[1]"), as_float(dyz, f"{w}[2]"), as_bool(div, f"{w}[3]"))
    return cache


class Evaluator:
    """Evaluates pairs of genomes; holds the simulation cache and the cumulative counters."""

    def __init__(
        self,
        sam_config: Any,
        controller_config: Any,
        *,
        params: Any = None,
        mode: str = "feedforward",
        threads: int = 1,
        diverged_fitness: float = 0.0,
        decode_morphology: Callable[..., np.ndarray] | None = None,
        decode_controller: Callable[..., np.ndarray] | None = None,
        simulate_many: Callable[..., list] | None = None,
        reading: Reading | None = None,
    ) -> None:
        # mode and diverged_fitness come from a validated study config (the decoders check mode too);
        # threads may come from a caller or --threads
        if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 1:
            raise ValueError(f"threads: expected an integer >= 1, got {threads!r}")
        if decode_morphology is None or decode_controller is None:
            from softcoevo import encoding

            decode_morphology = decode_morphology or encoding.decode_morphology
            decode_controller = decode_controller or encoding.decode_controller
        if simulate_many is None:
            from softcoevo.physics import simulate_many as _sm

            simulate_many = _sm
        self.sam_config = sam_config
        self.controller_config = controller_config
        self.params = params
        self.mode = mode
        self.threads = int(threads)
        self.diverged_fitness = float(diverged_fitness)
        self._decode_morphology = decode_morphology
        self._decode_controller = decode_controller
        # A decoder that can query the actuated sites alone (HyperNEAT) is asked for those only
        self._actuated_only = bool(getattr(decode_controller, "queries_actuated_sites", False))
        self._simulate_many = simulate_many
        self.reading = reading if reading is not None else Reading()
        self.cache: dict[bytes, tuple[float, float, bool]] = {}
        self._actuated = actuated_ids(params if params is not None else PhysicsParams.paper())
        self.totals = BatchStats()
        # Decoded bodies of the latest calls, keyed by genome key (genomes never change once made).
        self._materials: dict[int, np.ndarray] = {}
        self._offsets: dict[tuple[int, int], np.ndarray] = {}

    # -- decoding ----------------------------------------------------------------------------------
    def materials_of(self, sam_genome: Any) -> np.ndarray:
        """Material ids (20, 8, 8) of a SAM genome (decoded once per genome)."""
        m = self._materials.get(sam_genome.key)
        if m is None:
            m = np.asarray(self._decode_morphology(sam_genome, self.sam_config, mode=self.mode), dtype=np.uint8)
            self._materials[sam_genome.key] = m
        return m

    def offsets_of(self, controller_genome: Any, sam_genome: Any) -> np.ndarray:
        """Phase offsets (20, 8, 8, cycles) a controller gives a SAM's body, as simulated: a decoder
        that can query the actuated sites alone leaves the others 0.0 (the engine reads no other)."""
        key = (controller_genome.key, sam_genome.key)
        o = self._offsets.get(key)
        if o is None:
            extra = {"actuated": self._actuated} if self._actuated_only else {}
            o = np.asarray(
                self._decode_controller(controller_genome, self.controller_config, self.materials_of(sam_genome),
                                        mode=self.mode, **extra),
                dtype=np.float64,
            )
            self._offsets[key] = o
        return o

    def recorded_offsets_of(self, controller_genome: Any, sam_genome: Any) -> np.ndarray:
        """Phase offsets at every site of a SAM's body (what a run's best record keeps)."""
        if not self._actuated_only:
            return self.offsets_of(controller_genome, sam_genome)
        return np.asarray(self._decode_controller(controller_genome, self.controller_config,
                                                  self.materials_of(sam_genome), mode=self.mode), dtype=np.float64)

    def fitness_of(self, outcome: PairOutcome) -> float:
        return self.diverged_fitness if outcome.diverged else float(outcome.displacement_z)

    def outcome_of(self, result: Any) -> PairOutcome:
        """What the study reads of one simulation result (the one rule, for evolution and re-simulation)."""
        value = self.reading.value(result)
        dyz = float(result.displacement_yz)
        failed = bool(result.diverged) or not (math.isfinite(value) and math.isfinite(dyz))
        if not failed and not self.reading.at_rest(result):
            failed = True
        return PairOutcome(float(value), dyz, failed)

    # -- evaluation --------------------------------------------------------------------------------
    def evaluate(self, pairs: Sequence[tuple[Any, Any]]) -> BatchResult:
        """Simulate every (SAM genome, controller genome) pair not in the cache, in one batch."""
        stats = BatchStats(n_pairs=len(pairs))
        t0 = time.perf_counter()
        used_m: dict[int, np.ndarray] = {}
        used_o: dict[tuple[int, int], np.ndarray] = {}
        mats, offs, keys = [], [], []
        for sam, ctrl in pairs:
            m = self.materials_of(sam)
            o = self.offsets_of(ctrl, sam)
            used_m[sam.key] = m
            used_o[(ctrl.key, sam.key)] = o
            mats.append(m)
            offs.append(o)
            keys.append(result_key(materials=m, offsets=o, actuated=self._actuated))
        # Keep only the bodies of this call: the next call's elites are looked up here.
        self._materials, self._offsets = used_m, used_o
        t1 = time.perf_counter()
        todo: dict[bytes, int] = {}
        for i, key in enumerate(keys):
            if key not in self.cache and key not in todo:
                todo[key] = i
        if todo:
            idx = list(todo.values())
            results = self._simulate_many([mats[i] for i in idx], [offs[i] for i in idx], self.params,
                                          threads=self.threads)
            for key, res in zip(todo, results):
                out = self.outcome_of(res)
                if out.diverged and not res.diverged and math.isfinite(out.displacement_z):
                    stats.n_unsettled += 1
                self.cache[key] = (out.displacement_z, out.displacement_yz, out.diverged)
        t2 = time.perf_counter()
        outcomes = [PairOutcome(*self.cache[key]) for key in keys]
        stats.n_simulations = len(todo)
        stats.n_cache_hits = len(pairs) - len(todo)
        stats.n_diverged = sum(o.diverged for o in outcomes)
        stats.decode_s = t1 - t0
        stats.simulate_s = t2 - t1
        self.totals.add(stats)
        fitness = np.array([self.fitness_of(o) for o in outcomes], dtype=np.float64)
        recorded = _RecordedOffsets(self, pairs) if self._actuated_only else offs
        return BatchResult(fitness=fitness, outcomes=outcomes, materials=mats, offsets=recorded, stats=stats)

    # -- checkpoint --------------------------------------------------------------------------------
    def get_state(self) -> dict[str, Any]:
        """The cache and the reproducible counters (timings excluded), as JSON data: the cache as three
        packed columns in insertion order (keys, the two displacements, the diverged flags)."""
        t = self.totals
        n = len(self.cache)
        if any(len(key) != KEY_BYTES for key in self.cache):
            raise TypeError(f"cache keys must be {KEY_BYTES}-byte digests")
        outcomes = np.fromiter((x for v in self.cache.values() for x in v[:2]), dtype="<f8", count=2 * n)
        diverged = np.fromiter((v[2] for v in self.cache.values()), dtype=np.uint8, count=n)
        return {"cache": {"size": n, "keys": packed_to_data(np.frombuffer(b"".join(self.cache), dtype=np.uint8)),
                          "displacements": packed_to_data(outcomes), "diverged": packed_to_data(diverged)},
                "counts": [t.n_pairs, t.n_simulations, t.n_cache_hits, t.n_diverged]
                + ([t.n_unsettled] if self.reading.rest_speed is not None else [])}

    def set_state(self, state: Any, where: str) -> None:
        """Restore :meth:`get_state`'s data; StateError naming the entry (under ``where``) that is wrong."""
        d = as_dict(state, where, keys=("cache", "counts"))
        if isinstance(d["cache"], list):
            cache = _cache_from_entries(d["cache"], f"{where}.cache")
        else:
            cache = _cache_from_columns(d["cache"], f"{where}.cache")
        length = 5 if self.reading.rest_speed is not None else 4  # a reading at rest also counts the bodies not at rest
        counts = [as_int(c, f"{where}.counts[{i}]")
                  for i, c in enumerate(as_list(d["counts"], f"{where}.counts", length=length))]
        self.cache = cache
        n_pairs, n_sim, n_hit, n_div = counts[:4]
        self.totals = BatchStats(n_pairs=n_pairs, n_simulations=n_sim, n_cache_hits=n_hit, n_diverged=n_div,
                                 n_unsettled=counts[4] if length == 5 else 0)
