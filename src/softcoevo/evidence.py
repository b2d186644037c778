"""Evidence behind docs/results.md: why our paper-scale numbers differ from the paper's, as tables.

Every number the results page quotes comes from here (``softcoevo evidence``), computed from published
folders (``reproduction/*``) and, where present, the authors' designs in ``../shared`` (read, never
copied):

- ``fitness.tsv``: best-ever fitness after the last generation per arm, method and n (max, median over
  seeds), beside the authors' published fittest designs re-simulated in our engine;
- ``bodies.tsv``: empty / passive / active counts of every run's best SAM (median per group, and the
  fittest SAM's) beside the authors' published SAMs;
- ``self_collision.tsv``: each group's fittest SAM re-simulated with self-collision off, and the share of
  its fitness lost without collisions (not a share the collisions "give": ``factorial.tsv`` shows that
  collisions and actuation need each other);
- ``controllers.tsv``: every run's best SAM under controllers other than its own (random ones, and every
  active voxel at one common phase), to see which bodies rise whatever their controller does;
- ``threshold_units.tsv``: which strategies' mean best curves reach the threshold under other readings of
  the paper's unit-less "0.1";
- ``encoding.tsv``: per n, the final best-ever fitness of two arms compared (Mann-Whitney U, exact where cheap);
- ``runs.tsv`` also counts each run's simulations (its search budget) and its wall time (run.json's and the
  generations' sum, ``run_wall_times``);
- ``factorial.tsv``, ``gap_tests.tsv``, ``generation_zero.tsv``, ``agreement.tsv``, ``strategy_sources.tsv``,
  ``free_end.tsv``, ``passive_prefix.tsv``, ``identical_bodies.tsv``:
  the explanations of docs/results.md tested (``softcoevo.explanations``);
- ``contact.tsv``: every run's best SAM in both contact laws and without actuation;
- ``time_scales.tsv``: the fitness window beside a strain wave's travel and the bar's first bending period;
- ``contact_impact.tsv``: where penalty contact stops holding: a voxel driven onto a fixed one at rising impact
  speeds, in both contact laws, and whether it passes through.

The tables of runs (runs, controllers and the explanations) take every arm in its own physics; fitness,
bodies, self_collision and encoding set side by side the arms in the first arm's physics.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from softcoevo import layout
from softcoevo.bodies import LoadedSam, fittest, load_best_json, load_published
from softcoevo.canvas import is_active, material_counts
from softcoevo.layout import afpo_run_dir, coevolution_run_dir, locate
from softcoevo.stored import read_text, read_tsv
from softcoevo.stats.groups import LATTICE_M, collect_runs, threshold_table
from softcoevo.studyconfig import StudyConfig

AUTHORS_DESIGNS: dict[str, float] = {"GA": 5.73e-3, "NEAT": 7.41e-3, "HyperNEAT": 7.39e-3}
"""Fitness (m) of the authors' fittest controllers in their earlier controller study, as they report it."""
AUTHORS_CASES: dict[str, str] = {"GA": "authors_ga_fittest", "NEAT": "authors_neat_fittest", "HyperNEAT": "authors_hyperneat_fittest"}
"""Reference cases (``../shared/voxelyze_ref/<name>.json``) holding those designs."""

THRESHOLD_READINGS: dict[str, float] = {
    "0.1 voxel lengths (ours)": 0.1 * LATTICE_M,
    "0.1 mm": 1e-4,
    "0.1 cm": 1e-3,
    "0.1 m": 0.1,
    "0.1 of the best final mean": float("nan"),  # filled per folder: a relative reading
}
"""Readings of the paper's unit-less threshold "0.1" (metres)."""


@dataclass(frozen=True)
class Arm:
    """A published folder and the study config it was made with."""

    name: str
    folder: Path
    config: StudyConfig


def _counts(materials: np.ndarray) -> dict[str, int]:
    counts = material_counts(materials)
    return {k: counts[k] for k in ("n_empty", "n_passive", "n_active")}  # the column order of bodies.tsv


def run_groups(arm: Arm) -> dict[tuple[str, int], list[Path]]:
    """best.json paths per (method or strategy, n) of the runs present in the folder (n = 0 for AFPO)."""
    coev = arm.config.coevolution
    groups: dict[tuple[str, int], list[Path]] = {}
    for s in coev.strategies:
        for n in coev.n_values:
            paths = [coevolution_run_dir(arm.folder, s, n, k) / layout.BEST_JSON for k in coev.seeds]
            found = [p for p in paths if locate(p) is not None]
            if found:
                groups[(s, int(n))] = found
    afpo = [afpo_run_dir(arm.folder, k) / layout.BEST_JSON for k in arm.config.afpo.seeds]
    found = [p for p in afpo if locate(p) is not None]
    if found:
        groups[("AFPO", 0)] = found
    return groups


def fitness_table(arms: list[Arm], *, reference_dir: Path | None) -> pd.DataFrame:
    """Best-ever fitness per arm and group beside the authors' designs (theirs and re-simulated in our engine)."""
    from softcoevo.physics import simulate
    from softcoevo.physics.refcase import load_refcase

    rows = []
    for arm in arms:
        for (group, n), paths in run_groups(arm).items():
            fits = np.array([load_best_json(p).fitness for p in paths], dtype=np.float64)
            rows.append({"arm": arm.name, "group": group, "n": n, "runs": len(paths), "max_m": float(np.max(fits)),
                         "median_m": float(np.median(fits)), "authors_reported_m": np.nan, "our_engine_m": np.nan})
    for design, reported in AUTHORS_DESIGNS.items():
        ours = np.nan
        path = None if reference_dir is None else reference_dir / f"{AUTHORS_CASES[design]}.json"
        if path is not None and path.is_file():
            case = load_refcase(path)
            ours = float(simulate(case.materials, case.phase_offsets, case.params).displacement_z)
        rows.append({"arm": "authors", "group": f"{design} fittest (controller study)", "n": -1, "runs": 1,
                     "max_m": np.nan, "median_m": np.nan, "authors_reported_m": reported, "our_engine_m": ours})
    return pd.DataFrame(rows)


def _published_contacts(path: Path, name: str, params) -> int:
    """Contact pairs of a published SAM (no offsets of its own) at the first step: they depend on the body only."""
    from softcoevo.physics import simulate

    sam = load_published(path, name)
    return len(simulate(sam.materials, np.zeros(sam.materials.shape), params).collision_pairs_step1)


def bodies_table(arms: list[Arm], *, published_sams: Path | None, params=None) -> pd.DataFrame:
    """Material counts of every run's best SAM (median per group, and the group's fittest) and the authors' SAMs."""
    rows = []
    for arm in arms:
        for (group, n), paths in run_groups(arm).items():
            sams = [load_best_json(p) for p in paths]
            counts = pd.DataFrame([_counts(s.materials) for s in sams])
            best = max(sams, key=lambda s: s.fitness)
            rows.append({"arm": arm.name, "group": group, "n": n, "runs": len(sams),
                         **{f"median_{k}": float(counts[k].median()) for k in counts},
                         **{f"fittest_{k}": v for k, v in _counts(best.materials).items()}})
    if published_sams is not None and published_sams.is_file():
        import json

        for name in sorted(json.loads(published_sams.read_text())["sams"]):
            c = _counts(load_published(published_sams, name).materials)
            rows.append({"arm": "authors", "group": name, "n": -1, "runs": 1,
                         **{f"median_{k}": float(v) for k, v in c.items()}, **{f"fittest_{k}": v for k, v in c.items()},
                         **({"contact_pairs": _published_contacts(published_sams, name, params)} if params is not None else {})})
    return pd.DataFrame(rows)


def _collision_share(sam: LoadedSam, params) -> dict[str, float]:
    from softcoevo.physics import simulate

    on = simulate(sam.materials, sam.offsets, params)
    off = simulate(sam.materials, sam.offsets, params.replace(self_collisions=False))
    z_on = np.nan if on.diverged else float(on.displacement_z)
    z_off = np.nan if off.diverged else float(off.displacement_z)
    return {"fitness_m": z_on, "no_collision_m": z_off,
            "collision_share": (z_on - z_off) / z_on if np.isfinite(z_on) and z_on != 0 else np.nan,
            "contact_pairs": len(on.collision_pairs_step1)}  # pairs in contact from the first step (MODEL.md 8.3)


def self_collision_table(arms: list[Arm], *, reference_dir: Path | None, params) -> pd.DataFrame:
    """The fittest SAM of each group (with its evolved offsets) and the authors' designs, collisions on and off."""
    from softcoevo.physics.refcase import load_refcase

    rows = []
    for arm in arms:
        for (group, n), paths in run_groups(arm).items():
            sam = fittest(paths)
            rows.append({"arm": arm.name, "group": group, "n": n, "sam": sam.label, **_counts(sam.materials),
                         **_collision_share(sam, params)})
    for design, case_name in AUTHORS_CASES.items():
        path = None if reference_dir is None else reference_dir / f"{case_name}.json"
        if path is not None and path.is_file():
            case = load_refcase(path)
            sam = LoadedSam(case.materials, case.phase_offsets, case_name, str(path))
            rows.append({"arm": "authors", "group": f"{design} fittest", "n": -1, "sam": case_name,
                         **_counts(case.materials), **_collision_share(sam, case.params)})
    return pd.DataFrame(rows)


def every_run(arm: Arm):
    """(group, n, the run's ``best.json`` record, its best SAM) for every run present in the arm's folder."""
    import json

    for (group, n), paths in run_groups(arm).items():
        for path in paths:
            yield group, n, json.loads(read_text(path)), load_best_json(path)


def run_simulations(best_json: str | Path) -> int:
    """Simulations a run made (its ``generations.tsv``, the column ``n_simulations`` summed): the search's budget,
    which differs between the methods and strategies (cache hits not counted)."""
    gens = read_tsv(Path(best_json).with_name(layout.GENERATIONS_TSV))
    return int(gens["n_simulations"].sum())


def run_wall_times(best_json: str | Path) -> dict[str, float]:
    """A run's wall time (s) two ways: ``run_wall_s``, run.json's ``execution.wall_s`` (the whole run, every
    session, as the run measured it), and ``generations_wall_s``, the column ``wall_s`` of its generations.tsv
    summed (the generation steps only; the rest of the run, its setup and writing, is left out)."""
    import json

    path = Path(best_json)
    run = json.loads(read_text(path.with_name(layout.RUN_JSON)))
    wall = run.get("execution", {}).get("wall_s") if isinstance(run, dict) else None
    if not isinstance(wall, (int, float)):
        raise ValueError(f"{path.with_name(layout.RUN_JSON)}: no number at execution.wall_s")
    return {"run_wall_s": float(wall), "generations_wall_s": float(read_tsv(path.with_name(layout.GENERATIONS_TSV))["wall_s"].sum())}


def runs_table(arms: list[Arm], *, params) -> pd.DataFrame:
    """Every run's best SAM: its fitness, when it was found, its material counts, and its fitness with
    self-collision off (the same offsets re-simulated), to see where each run's fitness comes from."""
    rows = []
    for arm in arms:
        for group, n, info, sam in every_run(arm):
            active = is_active(sam.materials)
            phase = np.mod(sam.offsets[active], 1.0)  # only the fraction of an offset in cycles matters
            rows.append({"arm": arm.name, "group": group, "n": n, "seed": info["seed"], "fitness_m": sam.fitness,
                         "generation_found": info.get("generation"), "simulations": run_simulations(sam.source),
                         **run_wall_times(sam.source), **_counts(sam.materials),
                         "distinct_offsets": int(np.unique(sam.offsets[active]).size),
                         "phase_median": float(np.median(phase)) if phase.size else float("nan"),
                         "phase_sd": float(np.std(phase)) if phase.size else float("nan"),
                         **{k: v for k, v in _collision_share(sam, params).items() if k != "fitness_m"}})
    return pd.DataFrame(rows)


CONTROLLER_SETS = 20
"""Random controllers per SAM in ``controllers.tsv``: the first sets of the arm's robustness draw."""
COMMON_PHASES = 12
"""Common phases (k / 12 cycle) at which every active voxel actuates, in ``controllers.tsv``."""


def controllers_table(arms: list[Arm], *, params) -> pd.DataFrame:
    """Every run's best SAM with its own offsets, under random controllers and under one common phase.

    The random controllers are the first ``CONTROLLER_SETS`` offset sets of the arm's robustness test
    (``draw_offset_sets`` with its seed); a common-phase controller gives every active voxel the offset
    k / ``COMMON_PHASES`` (the evolved controllers are close to one such phase, docs/results.md 4). A body
    that bends up only under the right controller reaches its minimum below zero; one that rises under
    every controller does not.
    """
    from softcoevo.physics import simulate_many
    from softcoevo.robustness import draw_offset_sets

    rows = []
    for arm in arms:
        random_sets = draw_offset_sets(CONTROLLER_SETS, seed=arm.config.robustness.seed)
        for group, n, info, sam in every_run(arm):
            active = is_active(sam.materials)
            common = [np.where(active, k / COMMON_PHASES, 0.0) for k in range(COMMON_PHASES)]
            offsets = [sam.offsets, *random_sets, *common]
            z = np.array([r.displacement_z for r in simulate_many([sam.materials] * len(offsets), offsets, params)])
            rand, phase = z[1 : 1 + CONTROLLER_SETS], z[1 + CONTROLLER_SETS :]
            rows.append({"arm": arm.name, "group": group, "n": n, "seed": info["seed"], "own_m": z[0],
                         "random_mean_m": rand.mean(), "random_min_m": rand.min(), "random_max_m": rand.max(),
                         "phase_min_m": phase.min(), "phase_max_m": phase.max(), "phase_mean_m": phase.mean()})
    return pd.DataFrame(rows)


def threshold_units_table(arm: Arm) -> pd.DataFrame:
    """Per reading of the threshold's unit: the strategies whose mean best curve reaches it, and the verdict
    of "NF is the only strategy reaching the threshold"."""
    coev = arm.config.coevolution
    collected = collect_runs(arm.folder, strategies=coev.strategies, n_values=coev.n_values, seeds=coev.seeds)
    base = threshold_table(collected.curves, threshold_m=0.0)
    best_final_mean = float(base["peak_mean_best_m"].max()) if len(base) else np.nan
    rows = []
    for reading, metres in THRESHOLD_READINGS.items():
        if not np.isfinite(metres):
            metres = 0.1 * best_final_mean
        t = threshold_table(collected.curves, threshold_m=metres)
        reaching = sorted(t.loc[t["reaches"], "strategy"].unique().tolist()) if len(t) else []
        missing = sorted({"NF", "NW", "NFW", "NR"} - set(t["strategy"]))  # strategies without runs
        if "NF" not in reaching or len(set(reaching) - {"NF"}) > 0:  # NF misses it, or another reaches it too
            verdict = "not supported"
        elif missing:
            verdict = f"not testable (no runs of {', '.join(missing)})"
        else:
            verdict = "supported" if reaching == ["NF"] else "not supported"
        rows.append({"arm": arm.name, "reading": reading, "threshold_m": metres,
                     "strategies_reaching": ",".join(reaching) or "none", "nf_only_verdict": verdict})
    return pd.DataFrame(rows)


def encoding_table(a: Arm, b: Arm, *, strategy: str = "NF") -> pd.DataFrame:
    """Per n: final best-ever fitness of arm ``a`` against arm ``b`` (medians, two-sided Mann-Whitney U)."""
    from softcoevo.stats.seeds import mann_whitney

    def finals(arm: Arm) -> pd.DataFrame:
        coev = arm.config.coevolution
        return collect_runs(arm.folder, strategies=[strategy], n_values=coev.n_values, seeds=coev.seeds,
                            afpo_seeds=arm.config.afpo.seeds).finals

    fa, fb = finals(a), finals(b)
    rows = []
    for key in sorted(set(zip(fa["strategy"], fa["n"])) & set(zip(fb["strategy"], fb["n"]))):
        x = fa[(fa["strategy"] == key[0]) & (fa["n"] == key[1])]["final_best_fitness"].to_numpy()
        y = fb[(fb["strategy"] == key[0]) & (fb["n"] == key[1])]["final_best_fitness"].to_numpy()
        p = mann_whitney(x, y, alternative="two-sided")[1] if len(x) and len(y) else np.nan  # exact where cheap
        rows.append({"group": key[0], "n": int(key[1]), f"runs_{a.name}": len(x), f"runs_{b.name}": len(y),
                     f"median_{a.name}_m": float(np.median(x)), f"median_{b.name}_m": float(np.median(y)),
                     "mann_whitney_p": p})
    return pd.DataFrame(rows)


PAPER_STATEMENTS: dict[str, str] = {
    "threshold": "NF is the only strategy over the threshold (0.1)",
    "normality_final": "the data are not normal (Shapiro-Wilk), so Dunn's test",
    "ranking": "NF: n=2 > n=3 = n=5 > n=1 > n=10 (Dunn)",
    "normality_robustness": "robustness samples are not normal",
    "robustness_afpo": "the coevolution SAM is more robust than AFPO's",
    "robustness_published": "(the AFPO SAM of the paper is the authors' catheter_1)",
    "threshold_interval": "(the same claim: the mean curve's 95 % interval)",
    "threshold_median": "(the same claim: the median curve)",
    "threshold_runs": "(the same claim: counted per run, tested on seed blocks)",
    "ranking_blocked": "(the same ranking, with the seed as the block)",
    "robustness_methods": "coevolution discovers more robust SAMs than AFPO",
}
"""What the paper states, per claim key of the claims table (stats/claims.py)."""


def _short(numbers: str, parts: int = 2) -> str:
    return "; ".join(str(numbers).split("; ")[:parts]).replace("|", "\\|")


def _claim_base(key: str, reading: str) -> str:
    """A claim's key without its reading (``ranking_pooled`` -> ``ranking``; ``normality_final`` -> ``normality``)."""
    key = key[: -len(reading) - 1] if key.endswith(f"_{reading}") else key
    return "normality" if key == "normality_final" else key


def claims_side_by_side(arms: list[Arm]) -> str:
    """A markdown table: each claim, what the paper states, and per arm its verdicts under every reading of
    stats.samples (final / pooled / auc) with its main numbers (from each folder's stats/claims*.tsv)."""
    per_arm = {}
    for arm in arms:
        stats = layout.stats_dir(arm.folder)
        samples = arm.config.stats.samples
        tables = {}
        for r in layout.stats_readings(samples):
            path = stats / f"{layout.claims_table(r, samples)}.tsv"
            if locate(path) is not None:
                tables[r] = pd.read_csv(path, sep="\t").fillna("")
        per_arm[arm.name] = tables
    first = next(iter(per_arm.values()))
    primary, base = next(iter(first.items()))
    head = ["claim", "the paper"] + [f"{a}: verdict ({' / '.join(t)})" for a, t in per_arm.items()] + [f"{a}: our numbers" for a in per_arm]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for i, row in base.iterrows():
        key = row["key"]
        cells = [str(row["claim"]).replace("|", "\\|"), PAPER_STATEMENTS.get(key, "")]
        nums = []
        for tables in per_arm.values():
            verdicts = []
            for r, t in tables.items():  # matched by claim, not by row: the arms' tables hold different claims
                match = t[[_claim_base(k, r) == _claim_base(key, primary) for k in t["key"]]]
                verdicts.append(str(match["verdict"].iloc[0]) if len(match) else "n/a")
            cells.append(" / ".join(verdicts))
            t0 = next(iter(tables.values()))
            match = t0[t0["key"] == key]
            nums.append(_short(match["numbers"].iloc[0]) if len(match) else "n/a")
        lines.append("| " + " | ".join(cells + nums) + " |")
    return "\n".join(lines) + "\n"


def contact_table(arms: list[Arm]) -> pd.DataFrame:
    """Every run's best SAM under its own arm's physics and under the other contact law (docs/contact.md):
    its fitness re-simulated in both, the largest free-end motion without actuation (a body that moves
    at rest is lifted by its contact springs, not by actuation), its material counts and where its
    active tissue sits (softcoevo.anatomy)."""
    from softcoevo.anatomy import active_profile
    from softcoevo.physics import simulate

    rows = []
    for arm in arms:
        own = arm.config.physics.params()
        other = own.replace(contact_model="voxelyze2" if own.contact_model == "original" else "original")
        for group, n, info, sam in every_run(arm):
            at_rest = simulate(sam.materials, sam.offsets, own.replace(temp_enabled=False))
            rest_motion = float(np.abs(at_rest.trace[:, 1:] - at_rest.trace[0, 1:]).max()) if len(at_rest.trace) else 0.0
            rows.append({"arm": arm.name, "contact_model": own.contact_model, "group": group, "n": n,
                         "seed": info["seed"], "fitness_m": sam.fitness,
                         "fitness_own_m": simulate(sam.materials, sam.offsets, own).displacement_z,
                         "fitness_other_law_m": simulate(sam.materials, sam.offsets, other).displacement_z,
                         "unactuated_free_end_m": max(rest_motion, abs(at_rest.displacement_z)),
                         **_counts(sam.materials), **active_profile(sam.materials)})
    return pd.DataFrame(rows)


EULER_BERNOULLI_ROOT = 1.8751040687
"""The first root of 1 + cos(x) cosh(x) = 0: a clamped-free beam's first bending mode."""


def time_scales_table(arms: list[Arm]) -> pd.DataFrame:
    """Per arm, the fitness window beside the body's own time scales, for a bar of the soft material of the
    lattice of its first best SAM (estimates of the order of magnitude, not of an evolved body): the distance a
    longitudinal strain wave travels in the window (c = sqrt(E / rho)), in voxel lengths, and the first bending
    period of the clamped bar (Euler-Bernoulli, free length (nx - 1) L from the clamped voxel's centre, height
    nz L: T1 = 2 pi / (1.8751^2 sqrt(E I / (rho A l^4))), I / A = h^2 / 12) and the window's share of it."""
    from softcoevo.physics import simulate

    rows = []
    for arm in arms:
        params = arm.config.physics.params()
        (group, n, info, sam) = next(every_run(arm))
        r = simulate(sam.materials, sam.offsets, params)
        window = float(r.trace[-1, 0] - r.trace[0, 0])
        mat = params.materials[0]
        nx, _, nz = sam.materials.shape
        L = params.lattice_dim
        c = float(np.sqrt(mat.elastic_modulus / mat.density))
        length, height = (nx - 1) * L, nz * L
        omega = EULER_BERNOULLI_ROOT**2 * np.sqrt(mat.elastic_modulus * height**2 / 12 / (mat.density * length**4))
        period = float(2 * np.pi / omega)
        rows.append({"arm": arm.name, "window_s": window, "wave_speed_m_s": c, "wave_travel_voxels": c * window / L,
                     "first_bending_period_s": period, "window_share_of_period": window / period})
    return pd.DataFrame(rows)


IMPACT_SPEEDS_M_S: tuple[float, ...] = (0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0)
"""Impact speeds of ``contact_impact_table`` (m/s): the study's bodies move their free end about 5 mm in 0.07 s."""
IMPACT_FALL_SITES = 40
"""Empty sites between the falling voxel and the fixed one: a long fall needs little gravity, so the weight's sag
(m g / k) stays far below the contact distance and the impact speed alone decides."""


def contact_impact_rows(params, speed_m_s: float) -> dict[str, float]:
    """A free voxel falls onto a fixed one from ``IMPACT_FALL_SITES`` empty sites above it, under the gravity that
    gives it ``speed_m_s`` at first touch; the deepest centre distance reached (voxel lengths) and whether it passes
    through (its centre ends below the fixed voxel's). ``energy_bound_speed_m_s`` is the speed at which the
    contact spring's energy at zero distance, k c^2 / 2 (c the contact distance), equals the voxel's kinetic
    energy: the speed above which no penalty spring of stiffness k can stop it (weight and damping aside)."""
    from softcoevo.physics import Region, simulate

    L, sites = params.lattice_dim, IMPACT_FALL_SITES
    m = np.zeros((1, 1, sites + 2), np.uint8)
    m[0, 0, 0] = m[0, 0, -1] = 1
    later = params.contact_model == "voxelyze2"
    reach = (1.25 if later else 1.5) * L  # both voxels of base size L: 0.625 or 0.75 times (s_i + s_j)
    e = params.materials[0].elastic_modulus
    k = 2 * e * L if later else e * L  # docs/contact.md: harmonic mean of 2 E L, or E_b L, for equal voxels
    mass = params.materials[0].density * L**3
    fall = (sites + 1) * L - reach
    g = speed_m_s**2 / (2 * fall)
    run = params.replace(temp_enabled=False, gravity_enabled=True, gravity_acc=-g, slow_damping_z=0.0, fixed_regions=(
        Region((0.0, 0.0, 0.0), (1.0, 1.0, 0.5 / (sites + 2)), 63),), stop_time=2 * fall / speed_m_s + 40 * L / speed_m_s)
    r = simulate(m, np.zeros(m.shape), run, record_every=1)
    gap = r.positions_history[:, 0, 0, -1, 2] - r.positions_history[:, 0, 0, 0, 2]
    touch = int(np.argmax(gap < reach)) if np.any(gap < reach) else len(gap) - 1
    measured = float((gap[touch - 1] - gap[touch]) / r.dt) if touch > 0 else float("nan")
    return {"contact_model": params.contact_model, "col_damping_z": params.col_damping_z if later else 0.0,
            "impact_speed_m_s": speed_m_s, "measured_speed_m_s": measured, "gravity_m_s2": g, "weight_sag_L": mass * g / k / L,
            "contact_distance_L": reach / L, "deepest_gap_L": float(gap.min() / L), "final_gap_L": float(gap[-1] / L),
            "passes_through": bool(gap.min() < 0), "energy_bound_speed_m_s": reach * np.sqrt(k / mass)}


def contact_impact_table(params) -> pd.DataFrame:
    """``contact_impact_rows`` at every ``IMPACT_SPEEDS_M_S``: the original law (no contact damping), the later law
    with ``params``' collision damping and without it; ``params``' materials otherwise, no global damping (it
    would slow the fall)."""
    laws = [params.replace(contact_model="original"), params.replace(contact_model="voxelyze2"),
            params.replace(contact_model="voxelyze2", col_damping_z=0.0)]
    return pd.DataFrame([contact_impact_rows(p, v) for p in laws for v in IMPACT_SPEEDS_M_S])


def per_run_tables(arms: list[Arm], *, published_sams: Path | None) -> dict[str, pd.DataFrame]:
    """runs, controllers and the tested explanations (softcoevo.explanations), every arm's runs re-simulated
    in that arm's own physics, the arms in their order."""
    from softcoevo.explanations import (agreement_table, factorial_table, free_end_table, gap_tests, generation_zero_table,
                                        identical_bodies_table, passive_prefix_table, reference_free_end, strategy_sources)

    def runs(arm: Arm):  # every run's best SAM of the arm, as softcoevo.explanations takes them
        return ((arm.name, group, n, info["seed"], sam) for group, n, info, sam in every_run(arm))

    parts: dict[str, list[pd.DataFrame]] = {}
    for arm in arms:
        params = arm.config.physics.params()
        factorial = factorial_table(runs(arm), params=params)
        run_rows = runs_table([arm], params=params)
        controllers = controllers_table([arm], params=params)
        for name, df in {"runs": run_rows, "controllers": controllers, "factorial": factorial,
                         "gap_tests": gap_tests(factorial), "generation_zero": generation_zero_table(run_rows, factorial),
                         "agreement": agreement_table(runs(arm), factorial, published_sams=published_sams),
                         "strategy_sources": strategy_sources(run_rows, controllers),
                         "free_end": free_end_table(runs(arm), params=params),
                         "passive_prefix": passive_prefix_table(runs(arm), params=params),
                         "identical_bodies": identical_bodies_table(runs(arm))}.items():
            parts.setdefault(name, []).append(df)
    laws = {}  # one set of reference bodies per contact law, in the physics of its first arm
    for arm in arms:
        laws.setdefault(arm.config.physics.params().contact_model, arm.config.physics.params())
    parts["free_end"] += [reference_free_end(params) for params in laws.values()]
    return {name: pd.concat([d for d in dfs if len(d)] or dfs[:1], ignore_index=True) for name, dfs in parts.items()}


def write_evidence(arms: list[Arm], out: str | Path, *, reference_dir: Path | None, published_sams: Path | None) -> list[Path]:
    """Compute every evidence table for the arms and write them as TSV into ``out``; return the paths."""
    from softcoevo.runio import atomic_write_text, output_dir

    out = output_dir(out)
    every_arm, params = arms, arms[0].config.physics.params()
    # fitness, bodies, self_collision and encoding set arms side by side in one physics, the first arm's
    # (the authors' designs re-simulated there); the per-run tables take every arm in its own physics
    arms = [a for a in arms if a.config.physics.params() == params]
    tables = {
        "fitness": fitness_table(arms, reference_dir=reference_dir),
        "bodies": bodies_table(arms, published_sams=published_sams, params=params),
        "self_collision": self_collision_table(arms, reference_dir=reference_dir, params=params),
        "threshold_units": pd.concat([threshold_units_table(a) for a in every_arm], ignore_index=True),
    }
    if len(arms) >= 2:
        tables["encoding"] = encoding_table(arms[0], arms[1])
    tables |= per_run_tables(every_arm, published_sams=published_sams)
    tables["contact"] = contact_table(every_arm)
    tables["contact_impact"] = contact_impact_table(params)
    tables["time_scales"] = time_scales_table(every_arm)
    paths = []
    for name, df in tables.items():
        path = out / f"{name}.tsv"
        atomic_write_text(path, df.to_csv(sep="\t", index=False, float_format="%.6g"))
        paths.append(path)
    path = out / "claims_side_by_side.md"
    atomic_write_text(path, claims_side_by_side(every_arm))
    return [*paths, path]
