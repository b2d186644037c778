"""The checkpointed driver shared by the coevolution and AFPO loops.

A run advances one *step* at a time (a coevolution half-step, an AFPO generation), appends one
generations.tsv row per step, checkpoints after every step and finally writes best.json, best.vxa,
genomes.json and run.json (softcoevo.runio describes the files and what is reproducible).

The driver keeps the last completed step in ``step`` (-1 before the first). A subclass sets ``method``,
``step_field`` (the step counter's name in the checkpoint and the stem of run.json's session keys
``start_<step_field>`` / ``end_<step_field>``), ``step_label`` (how log lines name a step), ``prefix`` and
``total`` (the last step), and supplies ``_fresh_state``, ``_state`` / ``_restore_state`` (its part of the
checkpoint, as JSON data: softcoevo.statedata), ``_advance`` (one step, returning a ``StepResult``), ``_remaining_pairs`` (for the ETA) and
``_finalize``.
"""

from __future__ import annotations

import hashlib
import os
import random
import sys
import time
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from softcoevo import layout, records, runio, statedata
from softcoevo.brief import brief
from softcoevo.statedata import as_bool, as_dict, as_int, as_list, as_str
from softcoevo.coevolution.neatpop import load_population_config
from softcoevo.evaluation import BatchStats, Evaluator, PairOutcome
from softcoevo.physics.presets import physics_params_from_config, reading_from_config
from softcoevo.physics.readings import read_all

if TYPE_CHECKING:
    from softcoevo.studyconfig import StudyConfig


def check_seed(seed: Any) -> None:
    """A seed is a command-line argument, not a config value: it is checked here, before the run starts."""
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ValueError(f"seed: expected an integer >= 0, got {seed!r}")


def study_settings(study: StudyConfig) -> dict[str, Any]:
    """The settings fields both methods take from a validated study config: ``mode``, ``diverged_fitness``,
    ``sam_neat_config``, ``controller_neat_config``, ``physics`` (the section as written) and ``hyperneat``
    (the section of a HyperNEAT controller, else None)."""
    enc = study.encoding
    return {"diverged_fitness": float(study.coevolution.diverged_fitness), "mode": enc.mode,
            "physics": study.section("physics"), "hyperneat": study.section("hyperneat") if enc.hyperneat else None,
            "sam_neat_config": enc.sam_neat_config, "controller_neat_config": enc.controller_neat_config}


def _row_from_data(value: Any, where: str, *, required: tuple[str, ...] = runio.GENERATION_COLUMNS) -> dict[str, Any]:
    """A generations row or a session record of a checkpoint: an object of numbers and strings."""
    d = as_dict(value, where, keys=required)
    for key, cell in d.items():
        if cell is not None and not isinstance(cell, (int, float, str)):
            raise statedata.StateError(f"{where}.{key}: expected a number or a string, got {brief(cell)}")
    return d


class RunSettings:
    """Mixin of the settings dataclasses (fields ``sam_neat_config`` and ``controller_neat_config`` included)."""

    def record(self) -> dict[str, Any]:
        """The settings as run.json records them; an optional field that is not in use (``hyperneat`` of a
        CPPN controller) is left out, so that a run records only the settings its method has."""
        out = asdict(self)
        if out.get("hyperneat") is None:
            out.pop("hyperneat", None)
        return out

    def identity(self) -> dict[str, Any]:
        """What a checkpoint must match to be resumed: the settings plus the NEAT config contents."""
        ident = self.record()
        for key in ("sam_neat_config", "controller_neat_config"):
            ident[key + "_sha256"] = hashlib.sha256(Path(ident[key]).read_bytes()).hexdigest()
            del ident[key]
        return ident


@dataclass(frozen=True)
class StepResult:
    """One completed step: its evaluation counts and its generations.tsv row, all but ``wall_s`` (the
    driver times the whole step and appends it)."""

    stats: BatchStats
    row: Mapping[str, Any]


class CheckpointedRun:
    """Run / resume / leave-alone driver; see the module docstring for what a subclass supplies."""

    method: str
    step_field: str
    step_label: str
    prefix: str
    total: int
    step: int

    def __init__(self, settings: Any, out_dir: str | Path, *, threads: int = 1,
                 log: Callable[[str], None] | None = None, study_config: StudyConfig | None = None,
                 attempt: str | None = None) -> None:
        self.s = settings
        self.study_config = runio.study_record(study_config)
        self.log = log or (lambda line: print(line, file=sys.stderr, flush=True))
        self.attempt = attempt
        # held until run() returns; a workflow job (attempt given) waits for another writer instead of failing
        self.lock = runio.prepare_run_dir(out_dir, wait=attempt is not None, log=self._log_line)
        self.out = Path(out_dir)
        try:
            self.threads = int(threads)
            self.sam_cfg = load_population_config(settings.sam_neat_config, settings.population_size)
            self.ctrl_cfg = load_population_config(settings.controller_neat_config, settings.population_size)
            self.params = physics_params_from_config(settings.physics)
            self.reading = reading_from_config(settings.physics)
            decode_controller = None
            if settings.hyperneat is not None:
                from softcoevo.encoding.hyperneat import HyperNeatDecoder, HyperNeatSettings

                decode_controller = HyperNeatDecoder(HyperNeatSettings.from_config(settings.hyperneat))
            self.evaluator = Evaluator(self.sam_cfg, self.ctrl_cfg, params=self.params, mode=settings.mode,
                                       threads=self.threads, diverged_fitness=settings.diverged_fitness,
                                       decode_controller=decode_controller, reading=self.reading)
        except BaseException:
            self.lock.release()
            raise

    # -- hooks -------------------------------------------------------------------------------------
    def _fresh(self) -> None:
        """A new run: Python's random seeded, the subclass's initial state, nothing evaluated yet."""
        random.seed(self.s.seed)
        self._fresh_state()
        self.step = -1
        self.rows: list[dict[str, Any]] = []
        self.sessions: list[dict[str, Any]] = []
        self.finished = False
        self.outputs_sha256: dict[str, str] = {}

    def _fresh_state(self) -> None:
        """The subclass's own initial state (random already seeded), ``best`` included."""
        raise NotImplementedError

    def _state(self) -> dict[str, Any]:
        """The subclass's own checkpoint entries (``best`` included), as JSON data."""
        raise NotImplementedError

    def _restore_state(self, state: Mapping[str, Any]) -> None:
        """Restore the subclass's own entries (before the random state and the evaluator); StateError
        naming the entry that is not what ``_state`` writes."""
        raise NotImplementedError

    def _advance(self) -> StepResult:
        """Do step ``self.step + 1`` and set ``self.step`` to it."""
        raise NotImplementedError

    def _remaining_pairs(self, step: int) -> int:
        raise NotImplementedError

    def _finalize(self) -> dict[str, Any]:
        raise NotImplementedError

    # -- checkpoint --------------------------------------------------------------------------------
    def _save(self) -> None:
        state = {
            "identity": self.s.identity(),
            self.step_field: self.step,
            "finished": self.finished,
            **self._state(),
            "random_state": statedata.python_random_to_data(random.getstate()),
            "rows": self.rows,
            "evaluator": self.evaluator.get_state(),
            "sessions": self.sessions,
            "outputs_sha256": self.outputs_sha256,
        }
        runio.save_checkpoint(self.out, state)
        runio.write_generations_tsv(self.out, self.rows)

    def _restore(self, state: Mapping[str, Any]) -> None:
        path = self.out / layout.CHECKPOINT_JSON
        try:
            d = as_dict(state, "checkpoint", keys=("identity", self.step_field, "finished", "random_state", "rows",
                                                  "evaluator", "sessions", "outputs_sha256"))
            runio.check_resume_identity(d["identity"], self.s.identity(), path=path)
            records.check_checkpoint(d, step_field=self.step_field, total=self.total, params=self.params,
                                     diverged_fitness=self.s.diverged_fitness,
                                     genome_configs={"sam": self.sam_cfg.genome_config,
                                                     "controller": self.ctrl_cfg.genome_config},
                                     reading=self._reading_name())
            self._restore_state(d)
            random.setstate(statedata.python_random_from_data(d["random_state"], "random_state"))
            self.step = as_int(d[self.step_field], self.step_field)
            self.finished = as_bool(d["finished"], "finished")
            self.rows = [_row_from_data(r, f"rows[{i}]") for i, r in enumerate(as_list(d["rows"], "rows"))]
            self.evaluator.set_state(d["evaluator"], "evaluator")
            records.check_cache_values(self.evaluator.cache, "evaluator.cache", params=self.params,
                                       reading=self._reading_name())
            self.sessions = [_row_from_data(r, f"sessions[{i}]", required=())
                             for i, r in enumerate(as_list(d["sessions"], "sessions"))]
            digests = as_dict(d["outputs_sha256"], "outputs_sha256")
            self.outputs_sha256 = {as_str(k, "outputs_sha256"): as_str(v, f"outputs_sha256.{k}") for k, v in digests.items()}
        except statedata.StateError as exc:
            raise ValueError(f"{path}: {exc}; delete it to restart the run from scratch") from None

    def _reading_name(self) -> str | None:
        """The study's ``physics.reading`` (what a fitness is: a displacement or an angle), None for the paper's."""
        physics = getattr(self.s, "physics", None)
        return physics.get("reading") if isinstance(physics, Mapping) else None

    # -- driver ------------------------------------------------------------------------------------
    def _log_line(self, message: str) -> None:
        self.log(f"[{self.prefix}] {message}")

    def run(self) -> dict[str, Any]:
        """Run (or resume, or, when finished, leave alone) and return the run.json record."""
        try:
            info = self._run_locked()
            if self.attempt is not None:
                (self.out / layout.ATTEMPT_MARKER).unlink(missing_ok=True)  # this attempt is over
            return info
        finally:
            self.lock.release()

    def _settle_attempt(self) -> None:
        """Under the workflow (``attempt``, the lock held): keep the checkpoint when it is this job's
        interrupted attempt (the marker holds its digest), or when this job waited for another process that
        wrote the run with the same settings (another checkout of the study on the same results directory);
        otherwise Snakemake reruns the job on purpose (forced, changed settings or inputs): remove it, unread,
        and start afresh. Then mark this attempt as in progress."""
        checkpoint = self.out / layout.CHECKPOINT_JSON
        marker = self.out / layout.ATTEMPT_MARKER
        if os.path.lexists(checkpoint):
            previous = marker.read_text(encoding="utf-8", errors="replace").strip() if runio.is_plain_file(marker) else None
            if previous == self.attempt:
                self._log_line(f"resuming the interrupted attempt in {self.out}")
            elif self.lock.waited and self._checkpoint_has_these_settings():
                self._log_line(f"another process wrote {self.out} with the same settings while this job waited: "
                               "taking its run")
            else:
                self._log_line(f"not an interrupted attempt of this job: removing {checkpoint}")
                checkpoint.unlink()
        runio.atomic_write_text(marker, self.attempt + "\n")

    def _checkpoint_has_these_settings(self) -> bool:
        try:
            state = runio.load_checkpoint(self.out)
        except ValueError:  # unreadable or refused: not a run this job can take
            return False
        return state is not None and state.get("identity") == self.s.identity()

    def _run_locked(self) -> dict[str, Any]:
        if self.attempt is not None:
            self._settle_attempt()
        state = runio.load_checkpoint(self.out)
        if state is None:
            self._fresh()
        else:
            self._restore(state)
            if self.finished:
                runio.check_output_digests(self.out, self.outputs_sha256)
            if self.finished and runio.outputs_complete(self.out):
                self.log(f"[{self.prefix}] finished run in {self.out}; nothing to do")
                return records.read_run_json(self.out / layout.RUN_JSON)
            runio.write_generations_tsv(self.out, self.rows)  # the TSV may lag the checkpoint by one row
            if self.finished:
                self.log(f"[{self.prefix}] finished run with missing outputs: writing them again")
            else:
                self.log(f"[{self.prefix}] resuming after {self.step_label} {self.step}/{self.total}")
        session = {f"start_{self.step_field}": self.step + 1, "threads": self.threads,
                   "wall_s": 0.0, "pairs": 0, "simulations": 0}
        self.sessions.append(session)
        t_start = time.perf_counter()
        while self.step < self.total:
            t0 = time.perf_counter()
            result = self._advance()
            row = {**result.row, "wall_s": time.perf_counter() - t0}
            self.rows.append(row)
            session["wall_s"] = time.perf_counter() - t_start
            session["pairs"] += result.stats.n_pairs
            session["simulations"] += result.stats.n_simulations
            session[f"end_{self.step_field}"] = self.step
            self._save()
            rate = session["pairs"] / max(session["wall_s"], 1e-9)
            self.log(runio.progress_line(self.prefix, row, pairs_per_s=rate,
                                         sims_per_s=session["simulations"] / max(session["wall_s"], 1e-9),
                                         eta_s=self._remaining_pairs(self.step) / max(rate, 1e-9),
                                         total_steps=self.total))
            if result.stats.n_unsettled:
                self.log(f"[{self.prefix}] warning: {result.stats.n_unsettled} of {result.stats.n_simulations} "
                         f"simulations not at rest when read (rest: every voxel below {self.reading.rest_speed:g} m/s "
                         f"over the last {self.reading.rest_window:g} s); they got the failure fitness")
        info = self._finalize()
        self.finished = True
        self.outputs_sha256 = runio.file_digests(self.out, layout.RUN_FILES)
        self._save()
        return info

    # -- final outputs -----------------------------------------------------------------------------
    def _write_best(self, materials: Any, offsets: Any, *, recorded: float, what: str,
                    **record: Any) -> None:
        """Re-simulate the best body (warn when it differs from ``recorded``), write best.json and best.vxa.

        ``record`` holds the best_record arguments besides method, seed, materials, offsets, resimulated.
        """
        from softcoevo.physics import simulate, write_vxa

        res = simulate(materials, offsets, self.params)
        resim = self.evaluator.outcome_of(res)
        refit = self.evaluator.fitness_of(resim)
        if refit != recorded:
            self.log(f"[{self.prefix}] warning: {what} re-simulated to {refit!r}, evolution recorded {recorded!r}")
        if not self.reading.at_rest(res):
            self.log(f"[{self.prefix}] warning: {what}: {self.reading.describe_unrest(res)}")
        # beside the reading selected on, every reading of the best SAM (a study that reads the paper's
        # corner keeps its best.json as it was)
        readings = None if self.reading.is_paper else read_all(res, self.params.lattice_dim)
        if readings is not None:  # best.json's displacements stay the corner's; the readings sit beside them
            resim = PairOutcome(float(res.displacement_z), float(res.displacement_yz), resim.diverged)
        runio.write_best_json(self.out, runio.best_record(
            method=self.method, seed=self.s.seed, materials=materials, offsets=offsets, resimulated=resim,
            readings=readings, **record))
        write_vxa(self.out / layout.BEST_VXA, materials, offsets, self.params)

    def _write_run_json(self, *, strategy: str | None, n: int | None, counts: Mapping[str, Any],
                        best_fitness: float) -> dict[str, Any]:
        """run.json (``counts`` comes first, then the evaluator totals); returns the record."""
        t = self.evaluator.totals
        wall = sum(s["wall_s"] for s in self.sessions)
        info = {
            "schema": "softcoevo/run/v1",
            "method": self.method, "strategy": strategy, "n": n, "seed": self.s.seed,
            "settings": self.s.record(),
            "study_config": self.study_config,
            "identity": self.s.identity(),
            "versions": runio.package_versions(),
            "counts": {**counts, "pairs": t.n_pairs, "n_simulations": t.n_simulations,
                       "n_cache_hits": t.n_cache_hits, "n_diverged": t.n_diverged,
                       **({"n_unsettled": t.n_unsettled} if self.reading.rest_speed is not None else {})},
            "best_fitness": best_fitness,
            "execution": {"threads": self.threads, "wall_s": wall,
                          "pairs_per_s": t.n_pairs / wall if wall > 0 else None, "sessions": self.sessions,
                          # written before run.json; generations.tsv holds wall times, so this sits here
                          "outputs_sha256": runio.file_digests(self.out, [f for f in layout.RUN_FILES if f != layout.RUN_JSON])},
        }
        runio.write_run_json(self.out, info)
        return info
