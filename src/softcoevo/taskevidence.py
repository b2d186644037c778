"""The measurements that define the bending task (docs/bend.md): damping, actuation, rest, beam theory.

Each table is computed from designed bars (softcoevo.beam) in the engine, so that every sentence of
docs/bend.md about the task's window, its damping and its rest rule points to a row here
(`softcoevo evidence --task --out reproduction/evidence`):

- ``task_damping.tsv``: the bottom-half bar under held actuation for 40 s at global damping ratios from
  0.005 to 0.3, with the model's per-step factors on a voxel's momentum (1 - zeta c_slow dt / m) and
  spin (1 - 10 zeta c_rot dt / I, MODEL.md 6.5), the rise at 12 s and 40 s, how soon it stays within 1 %
  and 0.1 mm of its 40-s value, and the largest voxel speed at the end;
- ``task_actuation.tsv``: a step to the held strain against smooth ramps, at the task's damping;
- ``task_rest.tsv``: the stop at rest against the full window (steps saved, change of the reading);
- ``task_beam.tsv``: designed bars of three section heights against Euler-Bernoulli with an eigenstrain;
- ``task_energy.tsv``: whether the bond model keeps an undamped body's energy, and which damping bounds it.

From a bending-task folder (`softcoevo evidence --task-folder reproduction/bend`): ``task_bodies_bend.tsv``
(every best SAM against the designed bars), ``task_methods_bend.tsv`` (the methods by their runs) and
``task_random_maps_bend.tsv`` (the robustness test's random strain maps against beam theory's first order).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from softcoevo.beam import beam_prediction, designed_bar, section_strains
from softcoevo.physics import PhysicsParams, simulate
from softcoevo.physics.presets import physics_params_from_config, reading_from_config
from softcoevo.physics.readings import end_rise, read_all, tip_angle

TASK_PHYSICS: Mapping[str, Any] = {"preset": "paper", "contact_model": "voxelyze2", "actuation": "held",
                                   "reading": "end_rise", "stop_time_s": 12.0, "slow_damping_z": 0.015,
                                   "rest_speed_m_s": 1e-4, "rest_window_s": 1.0}
"""The physics section of config/bend.yaml (tests/test_taskevidence.py checks that they agree)."""

DAMPING_RATIOS: tuple[float, ...] = (0.005, 0.01, 0.015, 0.02, 0.03, 0.05, 0.1, 0.14, 0.2, 0.3)
RAMP_TIMES: tuple[float, ...] = (0.0, 1.0, 2.0, 4.0)
HORIZON_S = 40.0
RECORD_EVERY = 10


def task_params(**changes: Any) -> PhysicsParams:
    """The bending task's engine parameters (TASK_PHYSICS), with engine fields changed."""
    return physics_params_from_config(TASK_PHYSICS).replace(**changes)


def voxel_factors(params: PhysicsParams, dt: float) -> tuple[float, float]:
    """The model's per-step factors of global damping on a soft voxel's momentum and spin (MODEL.md 2, 6.2, 6.5)."""
    L = params.lattice_dim
    mat = params.material(1)
    m = mat.density * L ** 3
    inertia = m * L * L / 6.0
    c_slow = 2.0 * math.sqrt(m * mat.elastic_modulus * L)
    c_rot = 2.0 * math.sqrt(inertia * mat.elastic_modulus * L ** 3)
    z = params.slow_damping_z
    return 1.0 - z * c_slow * dt / m, 1.0 - 10.0 * z * c_rot * dt / inertia


def end_rise_history(result: Any, lattice_dim: float) -> np.ndarray:
    """The free-end slab centroid's rise at every recorded frame."""
    h = result.positions_history
    mask = ~np.isnan(h[0, -1, :, :, 2])
    start = (np.nonzero(mask)[1] + 0.5) * lattice_dim
    return np.array([np.mean(frame[-1, :, :, 2][mask]) for frame in h]) - np.mean(start)


def settled_since(values: np.ndarray, times: np.ndarray, *, rel: float = 0.0, abs_m: float = 0.0) -> float:
    """The earliest recorded time after which ``values`` stay within tolerance of their last value (NaN if never)."""
    tol = max(rel * abs(values[-1]), abs_m)
    out = np.nonzero(np.abs(values - values[-1]) > tol)[0]
    if len(out) == 0:
        return float(times[0])
    return float(times[out[-1] + 1]) if out[-1] + 1 < len(times) - 1 else float("nan")


def _history(m: np.ndarray, o: np.ndarray, params: PhysicsParams) -> tuple[Any, np.ndarray, np.ndarray]:
    r = simulate(m, o, params, record_every=RECORD_EVERY)
    if r.diverged:
        return r, np.array([np.nan]), np.array([np.nan])
    rise = end_rise_history(r, params.lattice_dim)
    return r, rise, np.arange(len(rise)) * RECORD_EVERY * r.dt


def damping_rows(ratios: Sequence[float] = DAMPING_RATIOS) -> list[dict[str, Any]]:
    m, o = designed_bar("bottom half active")
    rows = []
    for zeta in ratios:
        p = task_params(slow_damping_z=zeta, stop_time=HORIZON_S)
        r, rise, t = _history(m, o, p)
        k_lin, k_spin = voxel_factors(p, r.dt)
        at12 = float(rise[np.searchsorted(t, 12.0)]) if len(t) > 1 else float("nan")
        rows.append({"slow_damping_z": zeta, "momentum_factor": k_lin, "spin_factor": k_spin,
                     "diverged": bool(r.diverged), "rise_12s_mm": 1e3 * at12,
                     "rise_40s_mm": 1e3 * float(rise[-1]),
                     "within_1pct_from_s": settled_since(rise, t, rel=0.01) if len(t) > 1 else float("nan"),
                     "within_0.1mm_from_s": settled_since(rise, t, abs_m=1e-4) if len(t) > 1 else float("nan"),
                     "max_speed_40s_m_s": float(r.max_speed_per_step[-1])})
    return rows


def actuation_rows(ramps: Sequence[float] = RAMP_TIMES) -> list[dict[str, Any]]:
    rows = []
    for design in ("bottom half active", "bilayer"):
        m, o = designed_bar(design)
        for ramp in ramps:
            p = task_params(actuation_ramp_time=ramp, stop_time=HORIZON_S)
            r, rise, t = _history(m, o, p)
            rows.append({"design": design, "ramp_s": ramp, "rise_40s_mm": 1e3 * float(rise[-1]),
                         "within_1pct_from_s": settled_since(rise, t, rel=0.01),
                         "within_0.1mm_from_s": settled_since(rise, t, abs_m=1e-4)})
    return rows


def rest_rows() -> list[dict[str, Any]]:
    """The stop at rest (TASK_PHYSICS's rule) against the full 12-s window and a 30-s reference."""
    rows = []
    rule = {"rest_speed": TASK_PHYSICS["rest_speed_m_s"], "rest_window": TASK_PHYSICS["rest_window_s"]}
    for design in ("bottom half active", "top half active", "bilayer", "filled one phase"):
        m, o = designed_bar(design)
        ref, full, short = (simulate(m, o, p) for p in (task_params(stop_time=30.0), task_params(),
                                                         task_params(**rule)))
        r_ref = end_rise(ref, ref_dim := task_params().lattice_dim)
        rows.append({"design": design, "rise_30s_mm": 1e3 * r_ref,
                     "rise_12s_minus_30s_mm": 1e3 * (end_rise(full, ref_dim) - r_ref),
                     "stopped_at_s": short.final_time, "stopped_at_rest": short.stopped_at_rest,
                     "steps_saved": 1.0 - short.num_steps / full.num_steps,
                     "rise_stop_minus_12s_mm": 1e3 * (end_rise(short, ref_dim) - end_rise(full, ref_dim))})
    return rows


def beam_rows(sides: Sequence[int] = (8, 6, 4)) -> list[dict[str, Any]]:
    """The designed bars against the beam formula: three section heights at the paper's Poisson ratio, and the
    study's section with Poisson's ratio 0 (the model couples it through the bonds' shear modulus only)."""
    import dataclasses

    rows = []
    base = task_params(stop_time=30.0)
    cte = {mat.id: mat.cte for mat in base.materials}
    no_poisson = base.replace(materials=tuple(dataclasses.replace(mat, poisson=0.0) for mat in base.materials))
    cases = [(side, base) for side in sides] + [(sides[0], no_poisson)]
    for side, p in cases:
        for design in ("bottom half active", "bilayer"):
            m, o = designed_bar(design, (20, side, side))
            r = simulate(m, o, p)
            pred = beam_prediction(section_strains(m, o, cte=cte, amplitude=p.temp_amplitude),
                                   active_length=18, lattice_dim=p.lattice_dim)
            got = read_all(r, p.lattice_dim)
            rows.append({"section": f"{side}x{side}", "design": design, "poisson": p.materials[0].poisson,
                         "engine_rise_mm": 1e3 * got["end_rise"], "beam_rise_mm": 1e3 * pred.end_rise,
                         "rise_ratio": got["end_rise"] / pred.end_rise,
                         "engine_angle_deg": math.degrees(got["tip_angle"]),
                         "beam_angle_deg": math.degrees(pred.tip_angle),
                         "angle_ratio": got["tip_angle"] / pred.tip_angle,
                         "corner_rise_mm": 1e3 * got["corner_rise"],
                         "max_speed_end_m_s": float(r.max_speed_per_step[-1])})
    return rows


BODY_COLUMNS: tuple[str, ...] = (
    "method", "strategy", "seed", "fitness", "corner_rise_mm", "end_rise_mm", "tip_angle_deg", "unactuated_end_rise_mm",
    "n_empty", "n_passive", "n_active", "lower_strain", "upper_strain", "opposite_sides", "strain_curvature",
    "active_lower_share", "beam_end_rise_mm", "at_rest", "rest_stop_s", "rest_stop_change_mm", "run_wall_s",
    "n_simulations", "body_digest")


def body_rows(folder: str | Path) -> list[dict[str, Any]]:
    """Every finished run's best SAM of a bending-task folder, and the designed bars under the same task: its
    readings, the bend it gets without actuation (the same body and physics, actuation off), its anatomy and
    what its strain map asks for (softcoevo.strainmap; ``beam_end_rise_mm``: that curvature through the
    beam formula over the 18 interior slabs), whether it is at rest at 12 s, and when the stop at rest ends
    its run and how much that moves its reading; with a run's run.json, the wall time and simulations it took;
    and a digest of its materials (one digest: one body)."""
    from softcoevo.bodies import load_best_json
    from softcoevo.canvas import material_counts
    from softcoevo.layout import finished_best_files
    from softcoevo.strainmap import summarise_strains

    p = task_params()
    rule = reading_from_config(TASK_PHYSICS)
    stops = p.replace(rest_speed=rule.rest_speed, rest_window=rule.rest_window)
    entries: list[tuple[str, str | None, int | None, np.ndarray, np.ndarray, float | None, dict]] = []
    for design in ("bottom half active", "bilayer", "filled one phase"):
        m, o = designed_bar(design)
        entries.append(("designed", design, None, m, o, None, {}))
    for method, strategy, seed, path in finished_best_files(folder):
        sam = load_best_json(path.parent / "best.json")
        entries.append((method, strategy, seed, sam.materials, sam.offsets, sam.fitness, _run_cost(path.parent)))
    rows = []
    for method, strategy, seed, m, o, fitness, cost in entries:
        full = simulate(m, o, p)
        got = read_all(full, p.lattice_dim)
        short = simulate(m, o, stops)
        still = end_rise(simulate(m, o, p.replace(temp_enabled=False)), p.lattice_dim)
        counts = material_counts(m)
        strain = summarise_strains(m, o, p)
        k = strain.strain_curvature
        beam_rise = 0.0 if k == 0 else (1.0 - math.cos(18 * k)) / k * p.lattice_dim
        rows.append({"method": method, "strategy": strategy or "", "seed": "" if seed is None else seed,
                     "fitness": float("nan") if fitness is None else fitness,
                     "corner_rise_mm": 1e3 * got["corner_rise"], "end_rise_mm": 1e3 * got["end_rise"],
                     "tip_angle_deg": math.degrees(got["tip_angle"]), "unactuated_end_rise_mm": 1e3 * still,
                     "n_empty": int(counts["n_empty"]), "n_passive": int(counts["n_passive"]),
                     "n_active": int(counts["n_active"]), **{key: v for key, v in strain.as_row().items()},
                     "beam_end_rise_mm": 1e3 * beam_rise, "at_rest": rule.at_rest(full),
                     "rest_stop_s": short.final_time if short.stopped_at_rest else float("nan"),
                     "rest_stop_change_mm": 1e3 * (end_rise(short, p.lattice_dim) - got["end_rise"]),
                     "run_wall_s": cost.get("wall_s", float("nan")), "n_simulations": cost.get("n_simulations", float("nan")),
                     "body_digest": body_digest(m)})
    return rows


def body_digest(materials: np.ndarray) -> str:
    """The first 12 hex digits of the sha256 of a body's materials (uint8, x-major): runs that end at one body
    share it, so the table counts them."""
    import hashlib

    return hashlib.sha256(np.ascontiguousarray(materials, dtype=np.uint8).tobytes()).hexdigest()[:12]


def _run_cost(run: Path) -> dict[str, float]:
    """The wall seconds (all sessions) and engine simulations of a finished run, from its run.json; {} without one."""
    from softcoevo.layout import locate
    from softcoevo.records import read_run_json

    if locate(run / "run.json") is None:
        return {}
    info = read_run_json(run / "run.json")
    return {"wall_s": float(info["execution"]["wall_s"]), "n_simulations": float(info["counts"]["n_simulations"])}


def method_rows(bodies: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """The methods compared by their runs' best SAMs (rows of body_rows): the final end_rise of each group and,
    against AFPO, a two-sided exact Mann-Whitney U over the runs (each run its own seed: AFPO's runs share no
    population with coevolution's), with the difference of the medians; how many of its best SAMs are
    one-sided bars (all their active tissue on one side of the mid-plane: ``active_lower_share`` 0 or 1), with
    a two-sided Fisher exact test of that count against AFPO's; and the runs' wall hours and simulations
    summed (nan where a run has no run.json)."""
    from scipy.stats import fisher_exact, mannwhitneyu

    by_method: dict[str, list[Mapping[str, Any]]] = {}
    for r in bodies:
        if r["method"] != "designed":
            by_method.setdefault(r["strategy"] or r["method"], []).append(r)
    groups = {name: [float(r["end_rise_mm"]) for r in rs] for name, rs in by_method.items()}
    one_sided = {name: [float(r.get("active_lower_share", 0.5)) in (0.0, 1.0) for r in rs] for name, rs in by_method.items()}
    afpo = groups.get("afpo", [])
    rows = []
    for name, values in groups.items():
        x = np.array(values)
        wall = np.array([float(r.get("run_wall_s", float("nan"))) for r in by_method[name]])
        sims = np.array([float(r.get("n_simulations", float("nan"))) for r in by_method[name]])
        row = {"method": name, "runs": len(x), "median_end_rise_mm": float(np.median(x)),
               "min_end_rise_mm": float(x.min()), "max_end_rise_mm": float(x.max()),
               "median_minus_afpo_mm": float("nan"), "mann_whitney_u": float("nan"), "p_exact_two_sided": float("nan"),
               "runs_one_sided": int(sum(one_sided[name])), "one_sided_fisher_p": float("nan"),
               "wall_h": float(wall.sum()) / 3600, "simulations": float(sims.sum())}
        if name != "afpo" and len(afpo) and len(x):
            test = mannwhitneyu(x, afpo, alternative="two-sided", method="exact")
            k, j = sum(one_sided[name]), sum(one_sided["afpo"])
            row.update(median_minus_afpo_mm=float(np.median(x) - np.median(afpo)), mann_whitney_u=float(test.statistic),
                       p_exact_two_sided=float(test.pvalue),
                       one_sided_fisher_p=float(fisher_exact([[k, len(x) - k], [j, len(afpo) - j]]).pvalue))
        rows.append(row)
    return rows


def write_rows(path: Path, rows: Sequence[Mapping[str, Any]]) -> Path:
    lines = ["\t".join(rows[0])] + ["\t".join(_cell(v) for v in row.values()) for row in rows]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


ENERGY_VARIANTS: Mapping[str, Mapping[str, float]] = {
    "undamped": {"bond_damping_z": 0.0, "slow_damping_z": 0.0, "col_damping_z": 0.0},
    "bond damping 1.0 only": {"slow_damping_z": 0.0, "col_damping_z": 0.0},
    "the task's (bond 1.0, global 0.015, collision 0.8)": {},
}


def energy_rows() -> list[dict[str, Any]]:
    """The bilayer under held actuation for 10 s in each contact law: once its strain is set (t = 0) nothing
    does work on it, so without damping its swing must keep its size; a growing swing is energy the model
    adds. The free-end corner's range of z and the largest voxel speed, over 1-3 s and over the last 2 s."""
    m, o = designed_bar("bilayer")
    rows = []
    for law in ("original", "voxelyze2"):
        for name, changes in ENERGY_VARIANTS.items():
            p = task_params(contact_model=law, stop_time=10.0, **changes)
            r = simulate(m, o, p)
            k = int(round(1.0 / r.dt))
            z, v = r.free_end_per_step[:, 2], r.max_speed_per_step
            rows.append({"contact_model": law, "damping": name, "diverged": bool(r.diverged),
                         "swing_1_3s_mm": 1e3 * float(np.ptp(z[k:3 * k])), "swing_8_10s_mm": 1e3 * float(np.ptp(z[-2 * k:])),
                         "max_speed_1_3s_m_s": float(v[k:3 * k].max()), "max_speed_8_10s_m_s": float(v[-2 * k:].max())})
    return rows


TABLES = {"task_damping.tsv": damping_rows, "task_actuation.tsv": actuation_rows, "task_rest.tsv": rest_rows,
          "task_beam.tsv": beam_rows, "task_energy.tsv": energy_rows}


def _cell(v: Any) -> str:
    if isinstance(v, bool):
        return str(v)
    if isinstance(v, float):
        return "nan" if math.isnan(v) else f"{v:.6g}"
    return str(v)


def write_task_evidence(out: str | Path) -> list[Path]:
    """Compute and write every table of TABLES into ``out`` (about a minute on one core)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for name, rows_of in TABLES.items():
        written.append(write_rows(out / name, rows_of()))
    return written


def write_body_evidence(folder: str | Path, out: str | Path, study: Any = None) -> Path:
    """``task_bodies_{folder name}.tsv`` of a bending-task folder (body_rows) and ``task_methods_{folder name}.tsv``
    (method_rows) into ``out``, and, given the folder's study and where it has a robustness test,
    ``task_random_maps_{folder name}.tsv`` and, with its methods' robustness, ``task_map_draws_{folder name}.tsv``
    (softcoevo.randommaps); returns the first."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    rows = body_rows(folder)
    assert all(tuple(r) == BODY_COLUMNS for r in rows)
    write_rows(out / f"task_methods_{Path(folder).name}.tsv", method_rows(rows))
    if study is not None and (Path(folder) / "robustness" / "sams.json").is_file():
        from softcoevo.randommaps import map_draw_rows, random_map_rows

        write_rows(out / f"task_random_maps_{Path(folder).name}.tsv", random_map_rows(folder, study))
        if (Path(folder) / "methods_robustness").is_dir():
            write_rows(out / f"task_map_draws_{Path(folder).name}.tsv", map_draw_rows(folder, study))
    return write_rows(out / f"task_bodies_{Path(folder).name}.tsv", rows)
