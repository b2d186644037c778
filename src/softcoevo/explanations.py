"""The computations behind the explanations of docs/results.md (tables of ``softcoevo evidence``).

``softcoevo.evidence`` tabulates what the published folders hold; this module tests the explanations
given for it:

- ``factorial.tsv``: every run's best SAM with its own offsets under self-collision on/off x thermal
  actuation on/off, and the interaction of the two (what a gap body loses without collisions is not a
  share of its fitness that collisions "give": the factorial says whether the two causes add or need
  each other);
- ``gap_tests.tsv``: whether the strategies differ in how often their runs end with a gap body, with the
  (n, seed) blocks (Cochran's Q, then exact two-sided McNemar tests of every pair, Holm);
- ``generation_zero.tsv``: per group, how many runs' best SAM is one of the generation-0 SAMs (scored by
  the initial full evaluation, every SAM with every controller, not by the strategy's own rule);
- ``agreement.tsv``: the fittest gap body of each arm against each of the authors' published SAMs, the
  share of the 1280 sites with the same material;
- ``free_end.tsv``: where a best SAM's fitness comes from at its free end. The fitness is the rise of the
  top corner voxel (19, 7, 7) between the first and last trace rows (docs/deviations.md P4); the bottom
  corner below it, (19, 7, 0), tells swelling (the top rises and the bottom sinks: the end grows thicker);
  bending is read from the whole end slab (its centroid's rise and its rotation), not from the two corners'
  mean, which a bar that bends down while its top swells raises; with designed bodies beside them
  (``REFERENCE_BODIES`` under their best common phase; ``seed`` holds that phase's index);
- ``passive_prefix.tsv``: which slabs along x the fitness depends on: every best SAM re-simulated with the
  active voxels of slabs x = 1..k made passive (k = 1..18), the share of its fitness kept;
- ``identical_bodies.tsv``: how many runs of a group end with one and the same body (the shell filled with
  active tissue counted apart);
- ``strategy_sources.tsv``: where the strategies' difference lies. A run's recorded fitness is its best SAM
  scored under the strategy's own collaborators (the mean over n of them, worst ones for NW, random ones for
  NR), so the strategies are measured by different rules; the same SAM with its best collaborator, and the
  body under the best common phase for every active voxel, are read by one rule for all. Per measure: the
  strategies with the (n, seed) blocks (Friedman, Conover, letters), with the seed as the unit beside them, and
  AFPO against NF (Mann-Whitney U). ``gap_tests.tsv`` likewise gives the seed-level tests beside the blocks'.
"""

from __future__ import annotations

from collections.abc import Iterable
from itertools import combinations
from pathlib import Path

import numpy as np
import pandas as pd

from softcoevo.stats.threshold import cochran_q, mcnemar_exact

GAP_SHARE = 0.5
"""A run's best SAM is a gap body when more than half its fitness goes without self-collision (docs/results.md 2:
no run of the paper study lies between 9 % and 78 %)."""


def factorial_rows(sam, params) -> dict[str, float]:
    """z displacement (m) of one SAM with its offsets under collisions on/off x actuation on/off, and the
    interaction (on,on) - (on,off) - (off,on) + (off,off); NaN where a simulation diverged."""
    from softcoevo.physics import simulate

    cases = {"z_coll_act": (True, True), "z_coll_noact": (True, False), "z_nocoll_act": (False, True), "z_nocoll_noact": (False, False)}
    out = {}
    for name, (coll, act) in cases.items():
        r = simulate(sam.materials, sam.offsets, params.replace(self_collisions=coll, temp_enabled=act))
        out[name] = float("nan") if r.diverged else float(r.displacement_z)
    out["interaction"] = out["z_coll_act"] - out["z_coll_noact"] - out["z_nocoll_act"] + out["z_nocoll_noact"]
    return out


RunSam = tuple[str, str, int, int, object]  # (arm name, group, n, seed, LoadedSam): one run's best SAM, as softcoevo.evidence lists them


def factorial_table(runs: Iterable[RunSam], *, params) -> pd.DataFrame:
    """Every run's best SAM: the 2 x 2 factorial and whether it is a gap body."""
    rows = []
    for arm, group, n, seed, sam in runs:
        f = factorial_rows(sam, params)
        share = (f["z_coll_act"] - f["z_nocoll_act"]) / f["z_coll_act"] if f["z_coll_act"] else float("nan")
        rows.append({"arm": arm, "group": group, "n": n, "seed": seed, **f, "gap_body": bool(share > GAP_SHARE)})
    return pd.DataFrame(rows)


def gap_tests(factorial: pd.DataFrame) -> pd.DataFrame:
    """Per arm: Cochran's Q over its coevolution strategies on the gap-body indicator, (n, seed) blocks, then the
    exact two-sided McNemar test of every pair of strategies, Holm across the pairs."""
    from statsmodels.stats.multitest import multipletests

    rows = []
    for arm, sub in factorial[factorial["group"] != "AFPO"].groupby("arm", sort=False):
        wide = sub.pivot_table(index=["n", "seed"], columns="group", values="gap_body", aggfunc="first").dropna().astype(int)
        if wide.shape[1] < 2:
            continue
        q, dof, p = cochran_q(wide.to_numpy())
        rows.append({"arm": arm, "test": "cochran_q", "a": "all", "b": "all", "blocks": len(wide), "gap_a": np.nan, "gap_b": np.nan,
                     "only_a": np.nan, "only_b": np.nan, "statistic": q, "p_raw": p, "p_holm": p})
        pairs = []
        for a, b in combinations(list(wide.columns), 2):
            n10, n01, pm = mcnemar_exact(wide[a].to_numpy(), wide[b].to_numpy(), alternative="two-sided")
            pairs.append({"arm": arm, "test": "mcnemar_exact", "a": a, "b": b, "blocks": len(wide), "gap_a": int(wide[a].sum()),
                          "gap_b": int(wide[b].sum()), "only_a": n10, "only_b": n01, "statistic": float(n10), "p_raw": pm})
        holm = multipletests([r["p_raw"] for r in pairs], method="holm")[1]
        rows += [{**r, "p_holm": float(h)} for r, h in zip(pairs, holm)]
        rows += _gap_seed_rows(arm, wide)
    return pd.DataFrame(rows, columns=["arm", "test", "a", "b", "blocks", "gap_a", "gap_b", "only_a", "only_b", "statistic",
                                       "p_raw", "p_holm"])


def _gap_seed_rows(arm: str, wide: pd.DataFrame) -> list[dict]:
    """The gap-body counts with the seed as the unit (softcoevo.stats.seeds): each seed's share of its runs (its n
    values) ending with a gap body, per strategy; Friedman over the seeds, then the exact two-sided sign-flip test
    of every pair (Holm). ``only_a`` / ``only_b``: seeds where a's / b's share is higher; ``statistic``: the mean
    difference of the shares (Friedman: chi-square)."""
    from softcoevo.stats.seeds import friedman_seeds, seed_matrix, seed_pairs

    long = wide.reset_index().melt(id_vars=["n", "seed"], var_name="group", value_name="value")
    matrix = seed_matrix(long, group_col="group").reindex(columns=list(wide.columns))
    if len(matrix) < 2:
        return []
    stat, p = friedman_seeds(matrix)
    rows = [{"arm": arm, "test": "friedman_seeds", "a": "all", "b": "all", "blocks": len(matrix), "gap_a": np.nan, "gap_b": np.nan,
             "only_a": np.nan, "only_b": np.nan, "statistic": stat, "p_raw": p, "p_holm": p}]
    pairs = seed_pairs(matrix, list(combinations(list(matrix.columns), 2)), alternative="two-sided", p_adjust="holm")
    return rows + [{"arm": arm, "test": "sign_flip_exact_seeds", "a": r.a, "b": r.b, "blocks": r.seeds, "gap_a": int(wide[r.a].sum()),
                    "gap_b": int(wide[r.b].sum()), "only_a": r.seeds_a_higher, "only_b": r.seeds_b_higher,
                    "statistic": r.mean_difference, "p_raw": r.p_raw, "p_holm": r.p_adjusted} for r in pairs.itertuples()]


def generation_zero_table(runs: pd.DataFrame, factorial: pd.DataFrame) -> pd.DataFrame:
    """Per arm and group: runs, runs whose best SAM was found at generation 0, and how many of those are gap bodies."""
    keys = ["arm", "group", "n", "seed"]
    df = runs[keys + ["generation_found"]].merge(factorial[keys + ["gap_body"]], on=keys)
    df["gen0"] = df["generation_found"] == 0
    out = df.groupby(["arm", "group"], sort=False).agg(runs=("seed", "size"), found_at_generation_0=("gen0", "sum"),
                                                       gap_bodies=("gap_body", "sum"))
    out["gap_bodies_found_at_generation_0"] = df[df["gen0"]].groupby(["arm", "group"], sort=False)["gap_body"].sum()
    return out.fillna(0).astype(int).reset_index()


def agreement_table(runs: Iterable[RunSam], factorial: pd.DataFrame, *, published_sams: Path | None) -> pd.DataFrame:
    """Per arm, its fittest gap body (coevolution or AFPO) against every published SAM: sites with the same material."""
    import json

    from softcoevo.bodies import load_published

    if published_sams is None or not published_sams.is_file():
        return pd.DataFrame(columns=["arm", "group", "n", "seed", "fitness_m", "published", "same_sites", "sites", "agreement"])
    names = sorted(json.loads(published_sams.read_text())["sams"])
    theirs = {name: load_published(published_sams, name).materials for name in names}
    gap = factorial[factorial["gap_body"]]
    gap_runs = set(zip(gap["arm"], gap["group"], gap["n"], gap["seed"]))
    best: dict[str, tuple] = {}  # arm -> (sam, group, n, seed) of its fittest gap body, arms in their order
    for arm, group, n, seed, sam in runs:
        if (arm, group, n, seed) in gap_runs and (arm not in best or sam.fitness > best[arm][0].fitness):
            best[arm] = (sam, group, n, seed)
    rows = []
    for arm, (sam, group, n, seed) in best.items():
        for name, m in theirs.items():
            same = int((sam.materials == m).sum())
            rows.append({"arm": arm, "group": group, "n": n, "seed": seed, "fitness_m": sam.fitness, "published": name,
                         "same_sites": same, "sites": int(m.size), "agreement": same / m.size})
    return pd.DataFrame(rows)


MAX_FRAMES = 10_000
"""Most frames ``free_end_rows`` records (about 30 kB each for a 20 x 8 x 8 body): beyond it, a clear error."""


FREE_END_COLUMNS: tuple[str, ...] = ("top_rise_m", "bottom_rise_m", "thickening_m", "corner_mean_rise_m", "end_rise_m",
                                      "tip_angle_rad")
"""The readings of ``free_end_rows`` besides the fitness."""


def free_end_rows(sam, params) -> dict[str, float]:
    """The z rise (m) of the free end's top corner (the fitness voxel) and of the corner below it, between the
    steps of the first and last trace rows; thickening = top - bottom; the mean of the two corners' rises (not a
    bending measure: a bar that bends down while its top swells can raise it); and the bend read from the whole
    end slab at the end of the run (softcoevo.physics.readings: ``end_rise``, its centroid's rise from the rest
    lattice, and ``tip_angle``, its rotation about y, pitch-up positive). NaN if diverged."""
    import math

    from softcoevo.physics import simulate
    from softcoevo.physics.readings import end_rise, tip_angle

    first = simulate(sam.materials, sam.offsets, params)
    nan = dict.fromkeys(FREE_END_COLUMNS, float("nan"))
    if first.diverged or len(first.trace) < 2:
        return {"fitness_m": float(first.displacement_z), **nan}
    steps = [int(round(t / first.dt)) for t in first.trace[:, 0]]
    every = math.gcd(*steps)
    if steps[-1] // every > MAX_FRAMES:
        raise ValueError(f"{sam.source}: the trace rows lie {every} steps apart over {steps[-1]} steps; recording them "
                         f"would take more than {MAX_FRAMES} frames")
    history = simulate(sam.materials, sam.offsets, params, record_every=every).positions_history
    i, j, k = first.free_end_ijk
    z = history[[steps[0] // every, steps[-1] // every]][:, i, j, :, 2]  # (2 frames, nz) along the free end's edge
    top, bottom = float(z[1, k] - z[0, k]), float(z[1, 0] - z[0, 0])
    return {"fitness_m": float(first.displacement_z), "top_rise_m": top, "bottom_rise_m": bottom,
            "thickening_m": top - bottom, "corner_mean_rise_m": (top + bottom) / 2,
            "end_rise_m": end_rise(first, params.lattice_dim), "tip_angle_rad": tip_angle(first, params.lattice_dim)}


def free_end_table(runs: Iterable[RunSam], *, params) -> pd.DataFrame:
    """Every run's best SAM with its own offsets: ``free_end_rows``."""
    return pd.DataFrame([{"arm": arm, "group": group, "n": n, "seed": seed, **free_end_rows(sam, params)}
                         for arm, group, n, seed, sam in runs])


REFERENCE_BODIES: dict[str, slice] = {"filled": slice(1, 7), "active bottom half": slice(1, 4), "active top half": slice(4, 7)}
"""Designed bodies for ``free_end.tsv``: the forced shell, its inside solid, active in these layers of z."""


def reference_free_end(params, *, phases: int = 12) -> pd.DataFrame:
    """``free_end_rows`` of the ``REFERENCE_BODIES`` (20 x 8 x 8) under the best of ``phases`` common phases: what a
    body that swells (filled) and two bilayers (mirror images) reach, beside the evolved ones."""
    from softcoevo.bodies import LoadedSam
    from softcoevo.physics import simulate_many

    rows = []
    for name, layers in REFERENCE_BODIES.items():
        m = np.ones((20, 8, 8), dtype=np.uint8)
        m[1:-1, 1:-1, layers] = 3
        offsets = [np.where(m == 3, k / phases, 0.0) for k in range(phases)]
        z = [r.displacement_z for r in simulate_many([m] * phases, offsets, params, threads=1)]
        best = int(np.nanargmax(z))
        rows.append({"arm": f"reference ({params.contact_model})", "group": name, "n": -1, "seed": best,
                     **free_end_rows(LoadedSam(m, offsets[best], name, f"reference body, phase {best}/{phases}"), params)})
    return pd.DataFrame(rows)


SOURCE_MEASURES: dict[str, str] = {"recorded": "fitness_m", "best_pair": "own_m", "body_common_phase": "phase_max_m"}
"""The measures of ``strategy_sources`` (columns of ``runs.tsv`` and ``controllers.tsv``): the run's recorded best-ever fitness (its strategy's aggregation); its
best SAM with the offsets of its best single collaborator, re-simulated; that body under the best of the common
phases of ``controllers.tsv`` (a controller every strategy could find)."""


def strategy_sources(runs: pd.DataFrame, controllers: pd.DataFrame, *, p_adjust: str = "holm", alpha: float = 0.05
                     ) -> pd.DataFrame:
    """Per arm and measure (``SOURCE_MEASURES``): each strategy's median over its runs, its mean rank and
    letters within (n, seed) blocks (Friedman, Conover's post hoc); the same with the seed as the unit (each
    seed's mean over its n values; Friedman over the seeds, letters from exact sign-flip pairs:
    ``softcoevo.stats.analysis.seed_unit_tests``); and AFPO's median with a two-sided Mann-Whitney U test
    against NF's runs and against NF's seed means (AFPO's runs share no generation 0 with the strategies:
    unpaired; exact where cheap, ``softcoevo.stats.seeds.mann_whitney``)."""
    from softcoevo.stats.analysis import seed_unit_tests
    from softcoevo.stats.blocked import block_matrix, blocked_ranking, friedman
    from softcoevo.stats.seeds import mann_whitney, seed_matrix

    keys = ["arm", "group", "n", "seed"]
    both = runs[keys + ["fitness_m"]].merge(controllers[keys + ["own_m", "phase_max_m"]], on=keys)
    cols = ["arm", "measure", "group", "runs", "median_m", "mean_rank", "letters", "test", "statistic", "p"]
    rows = []
    for arm, sub in both.groupby("arm", sort=False):
        coev, afpo = sub[sub["group"] != "AFPO"], sub[sub["group"] == "AFPO"]
        for measure, column in SOURCE_MEASURES.items():
            values = coev.rename(columns={column: "value"})
            matrix = block_matrix(values, group_col="group", block_cols=["n", "seed"])
            if matrix.shape[1] >= 2 and len(matrix) >= 2:
                stat, p, _ = friedman(matrix)  # the paired Wilcoxon test with two strategies (softcoevo.stats.blocked)
                test = "friedman (n, seed) blocks" if matrix.shape[1] > 2 else "wilcoxon (n, seed) blocks"
                table, _, _ = blocked_ranking(matrix, p_adjust=p_adjust, alpha=alpha, name="")
                for r in table.itertuples():
                    rows.append({"arm": arm, "measure": measure, "group": r.group, "runs": r.n_blocks, "median_m": r.median,
                                 "mean_rank": r.mean_rank, "letters": r.letters, "test": test,
                                 "statistic": stat, "p": p})
            means = coev.groupby(["seed", "group"], sort=True)[column].mean().rename("value").reset_index()
            seeds = seed_matrix(means.rename(columns={"group": "strategy"}), group_col="strategy")
            if seeds.shape[1] >= 2 and len(seeds) >= 2:
                unit = seed_unit_tests(means.rename(columns={"group": "strategy"}), scope="seeds", alpha=alpha, p_adjust=p_adjust)
                om = unit.omnibus.iloc[0]
                for r in unit.ranking.itertuples():
                    rows.append({"arm": arm, "measure": measure, "group": r.group, "runs": r.n_blocks, "median_m": r.median,
                                 "mean_rank": r.mean_rank, "letters": r.letters,
                                 "test": f"{om['test']} (seed means; exact sign-flip pairs, {p_adjust})",
                                 "statistic": om["statistic"], "p": om["p"]})
            nf = coev.loc[coev["group"] == "NF", ["seed", column]]
            if len(afpo) and len(nf):
                x = afpo[column].to_numpy(np.float64)
                per_seed = nf.groupby("seed", sort=True)[column].mean().to_numpy(np.float64)
                for what, y in ((f"{len(nf)} runs", nf[column].to_numpy(np.float64)), (f"{len(per_seed)} seed means", per_seed)):
                    u, p, method = mann_whitney(x, y, alternative="two-sided")
                    rows.append({"arm": arm, "measure": measure, "group": "AFPO", "runs": len(afpo),
                                 "median_m": float(afpo[column].median()), "mean_rank": np.nan, "letters": "",
                                 "test": f"mann-whitney vs NF ({what}; {method})", "statistic": u, "p": p})
    return pd.DataFrame(rows, columns=cols)


PREFIX_SLABS = 18
"""``passive_prefix``: slabs x = 1..k made passive for k = 1..PREFIX_SLABS (x = 0 is clamped, x = 19 the free end)."""


def passive_prefix_rows(sam, params, *, slabs: int = PREFIX_SLABS) -> dict[str, float]:
    """How much of a SAM's fitness its slabs along x carry: the SAM with its own offsets, re-simulated with the
    active voxels of slabs x = 1..k turned passive (empty sites stay empty), for k = 1..``slabs``. ``kept_k{k}`` is
    that fitness over the unchanged one (1 = slabs 1..k add nothing the end does not do alone); NaN if diverged
    or the unchanged fitness is 0."""
    from softcoevo.canvas import PASSIVE_SOFT, is_active
    from softcoevo.physics import simulate_many

    if not 1 <= slabs < sam.materials.shape[0]:
        raise ValueError(f"passive_prefix_rows: slabs must lie in 1..{sam.materials.shape[0] - 1}, got {slabs}")
    bodies = [sam.materials]
    for k in range(1, slabs + 1):
        m = sam.materials.copy()
        prefix = m[1 : k + 1]
        prefix[is_active(prefix)] = PASSIVE_SOFT
        bodies.append(m)
    z = [float("nan") if r.diverged else float(r.displacement_z)
         for r in simulate_many(bodies, [sam.offsets] * len(bodies), params, threads=1)]
    base = z[0]
    return {"fitness_m": base, **{f"kept_k{k}": (z[k] / base if base else float("nan")) for k in range(1, slabs + 1)}}


def passive_prefix_table(runs: Iterable[RunSam], *, params) -> pd.DataFrame:
    """Every run's best SAM: ``passive_prefix_rows``."""
    return pd.DataFrame([{"arm": arm, "group": group, "n": n, "seed": seed, **passive_prefix_rows(sam, params)}
                         for arm, group, n, seed, sam in runs])


def filled_shell(shape: tuple[int, int, int]) -> np.ndarray:
    """The designed body ``REFERENCE_BODIES['filled']`` of a lattice: the passive shell, every inner site active."""
    m = np.ones(shape, dtype=np.uint8)
    m[1:-1, 1:-1, 1:-1] = 3
    return m


def identical_bodies_table(runs: Iterable[RunSam]) -> pd.DataFrame:
    """Per arm and group: how many runs' best SAMs are one and the same body (the same material at every site,
    whatever their offsets): the distinct bodies, the runs whose best SAM is the shell filled with active tissue
    (``filled_shell``), and the commonest body's count (the first run holding it named by n and seed)."""
    classes: dict[tuple[str, str], dict[tuple, list[tuple[int, int]]]] = {}
    filled: dict[tuple[str, str], int] = {}
    for arm, group, n, seed, sam in runs:
        m, key = np.asarray(sam.materials, dtype=np.uint8), (arm, group)
        classes.setdefault(key, {}).setdefault((m.shape, m.tobytes()), []).append((int(n), int(seed)))
        filled[key] = filled.get(key, 0) + int(np.array_equal(m, filled_shell(m.shape)))
    rows = []
    for (arm, group), bodies in classes.items():
        biggest = max(bodies.values(), key=len)
        rows.append({"arm": arm, "group": group, "runs": sum(len(v) for v in bodies.values()), "distinct_bodies": len(bodies),
                     "filled_shell": filled[(arm, group)], "commonest_body_runs": len(biggest),
                     "commonest_body_first_run": f"n{biggest[0][0]} seed{biggest[0][1]}"})
    return pd.DataFrame(rows, columns=["arm", "group", "runs", "distinct_bodies", "filled_shell", "commonest_body_runs",
                                       "commonest_body_first_run"])
