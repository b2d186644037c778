"""The robustness of the methods: every run's best SAM under the robustness test's random controllers.

The robustness test (``softcoevo.robustness``) drives one fittest SAM per method with K offset sets, so
its p-values describe two particular bodies (the K sets are technical replicates of one body each). The
paper's claim is about what the methods *discover*; here every run's best SAM (each planned strategy x
n and every AFPO seed) meets the same first M offset sets of the same draw, and is summarised by its
per-body mean displacements, one value per run, which ``softcoevo.stats.methods`` compares.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from softcoevo import layout
from softcoevo.robustness import Arm, draw_offset_sets, simulate_arms

BODY_COLUMNS = layout.METHODS_BODY_COLUMNS


@dataclass(frozen=True)
class PlannedBody:
    """One run whose best SAM is tested: its method, strategy, n, seed and best.json path."""

    method: str
    strategy: str
    n: int
    seed: int
    path: Path


def planned_bodies(config, results: str | Path) -> list[PlannedBody]:
    """Every planned run of the study (coevolution strategy x n x seed, then AFPO seeds), present or not."""
    runs = [PlannedBody("coevolution", s, int(n), int(k), layout.coevolution_run_dir(results, s, n, k) / layout.BEST_JSON)
            for s, n, k in layout.planned_coevolution_runs(config)]
    return runs + [PlannedBody("afpo", "AFPO", 0, int(k), layout.afpo_run_dir(results, k) / layout.BEST_JSON)
                   for k in config.afpo.seeds]


def controller_count(config) -> int:
    """M: the offset sets each body meets (``methods_robustness.n_controllers``, else all K of robustness)."""
    m = config.methods_robustness.n_controllers
    return int(config.robustness.n_controllers if m is None else m)


def summarise(per_set: pd.DataFrame) -> dict[str, float | int]:
    """Per-body summary of one body's rows of ``simulate_arms``: sets, diverged, mean/median/sd of yz and z.

    Diverged sets are counted and left out of the summaries (NaN when every set diverged)."""
    ok = per_set[~per_set["diverged"].astype(bool)]
    out: dict[str, float | int] = {"n_sets": int(len(per_set)), "n_diverged": int(len(per_set) - len(ok))}
    for metric, col in (("yz", "displacement_yz"), ("z", "displacement_z")):
        x = ok[col].to_numpy(np.float64)
        out[f"mean_{metric}"] = float(x.mean()) if x.size else float("nan")
        out[f"median_{metric}"] = float(np.median(x)) if x.size else float("nan")
        out[f"sd_{metric}"] = float(x.std(ddof=1)) if x.size > 1 else float("nan")
    return out


def body_table(config, results: str | Path, *, threads: int | None = None) -> tuple[pd.DataFrame, list[str]]:
    """Simulate every present run's best SAM with the first M offset sets; (bodies table, notes on missing runs)."""
    from softcoevo.bodies import load_best_json

    sets = draw_offset_sets(config.robustness.n_controllers, seed=config.robustness.seed)[: controller_count(config)]
    params = config.physics.params()
    rows, notes = [], []
    for body in planned_bodies(config, results):
        if layout.locate(body.path) is None:
            notes.append(f"{body.path}: missing; that run is left out")
            continue
        sam = load_best_json(body.path, label=f"{body.strategy}/n{body.n}/seed{body.seed}")
        per_set = simulate_arms([Arm(sam, body.method)], sets, params=params, threads=threads)
        rows.append({"method": body.method, "strategy": body.strategy, "n": body.n, "seed": body.seed,
                     "fitness": sam.fitness, **_counts(sam.materials), **summarise(per_set)})
    return pd.DataFrame(rows, columns=list(BODY_COLUMNS)), notes


def _counts(materials: np.ndarray) -> dict[str, int]:
    from softcoevo.canvas import material_counts

    counts = material_counts(materials)
    return {k: int(counts[k]) for k in ("n_empty", "n_passive", "n_active")}


def write_bodies(out_dir: str | Path, table: pd.DataFrame) -> Path:
    """Write ``bodies.tsv`` atomically into ``out_dir``; return its path."""
    from softcoevo.runio import atomic_write_text, output_dir

    path = output_dir(out_dir) / layout.METHODS_BODIES_TSV
    atomic_write_text(path, table[list(BODY_COLUMNS)].to_csv(sep="\t", index=False, float_format="%.12g", na_rep="nan"))
    return path
