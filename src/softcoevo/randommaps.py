"""The bending task's robustness test read against beam theory's first order (docs/results.md §9).

Under held actuation a random controller is a random strain map. strainmap.linear_end_rises predicts each
map's end rise to first order; it is odd in the strains, and the robustness offsets are symmetric about 0,
so every body's expected rise under random controllers is 0. These tables show how closely the engine
follows that first order (``random_map_rows``) and what the methods' robustness verdict, a comparison of
per-body means near 0, becomes over independent draws of the maps (``map_draw_rows``).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np


RANDOM_MAP_COLUMNS: tuple[str, ...] = (
    "sam", "role", "n_active", "evolved_end_rise_mm", "n_sets", "n_read", "mean_end_rise_mm", "se_end_rise_mm",
    "sd_end_rise_mm", "mean_abs_end_rise_mm", "share_rising", "mean_linear_rise_mm", "sd_linear_rise_mm",
    "corr_engine_linear", "slope_engine_on_linear")


def random_map_rows(folder: str | Path, study: Any) -> list[dict[str, Any]]:
    """The robustness test of a bending-task folder against the first order of beam theory: for each of its
    SAMs, the engine's end rise under the study's random controllers (robustness.tsv: random held strain maps;
    the sets read, at rest and not diverged) beside strainmap.linear_end_rises of the same maps (redrawn from
    the config's robustness seed), with their correlation and the least-squares slope of engine on linear.
    The linear prediction is odd in the strains and the offsets are symmetric about 0, so its mean is 0 for
    every body up to sampling; the table shows whether the engine's mean is too (its standard error beside it)."""
    from softcoevo.canvas import flat_to_xyz
    from softcoevo.layout import read_sams_json
    from softcoevo.robustness import draw_offset_sets
    from softcoevo.stats.robust import read_robustness
    from softcoevo.strainmap import linear_end_rises

    folder = Path(folder)
    table = read_robustness(folder / "robustness" / "robustness.tsv")
    sams = read_sams_json(folder / "robustness" / "sams.json")
    rob = study.robustness
    sets = draw_offset_sets(rob.n_controllers, seed=rob.seed)
    params = study.physics.params()
    rows = []
    for label, info in sams.items():
        sub = table[table["sam"] == label].sort_values("set_index")
        m = flat_to_xyz(np.asarray(info["materials"], dtype=np.uint8), tuple(info["dims"]))
        linear = linear_end_rises(m, sets[sub["set_index"].to_numpy()], params)
        read = (~sub["diverged"] & sub["at_rest"]).to_numpy()
        engine, lin = sub["end_rise"].to_numpy()[read], linear[read]
        slope = float(np.polyfit(lin, engine, 1)[0]) if read.sum() >= 2 and np.ptp(lin) > 0 else float("nan")
        rows.append({"sam": label, "role": info.get("role", ""), "n_active": int(info.get("n_active", -1)),
                     "evolved_end_rise_mm": 1e3 * float(info["fitness"]) if info.get("fitness") is not None else float("nan"),
                     "n_sets": len(sub), "n_read": int(read.sum()), "mean_end_rise_mm": 1e3 * float(engine.mean()),
                     "se_end_rise_mm": 1e3 * float(engine.std(ddof=1) / math.sqrt(len(engine))),
                     "sd_end_rise_mm": 1e3 * float(engine.std(ddof=1)), "mean_abs_end_rise_mm": 1e3 * float(np.abs(engine).mean()),
                     "share_rising": float((engine > 0).mean()), "mean_linear_rise_mm": 1e3 * float(lin.mean()),
                     "sd_linear_rise_mm": 1e3 * float(lin.std(ddof=1)), "corr_engine_linear": float(np.corrcoef(engine, lin)[0, 1]),
                     "slope_engine_on_linear": slope})
    return rows


DRAWS = 50
"""Independent draws of the random maps in ``map_draw_rows`` (each as many maps as the study's test; each
draw costs about a second per strategy, the exact permutation test with ties)."""
DRAW_SEED = 20261224
"""The root of those draws (numpy SeedSequence spawn), apart from the study's robustness seed."""
MAP_DRAW_COLUMNS: tuple[str, ...] = ("draw", "maps", "group", "p_greater", "shift_mm", "n_distinct_bodies")


def map_draw_rows(folder: str | Path, study: Any, *, draws: int = DRAWS) -> list[dict[str, Any]]:
    """The methods' robustness test (as stats.methods.compare: every strategy's run bodies against AFPO's, the
    one-sided exact Mann-Whitney of their per-body mean end rise, with the Hodges-Lehmann shift) on the first-order rises instead of the engine's: first
    on the study's own maps (``draw`` "study": does the first order give the engine's verdict?), then on
    ``draws`` independent draws of as many maps, under which every body's expected mean is exactly 0, so that
    the share of draws with p < 0.05 is how often the test finds a method "more robust" by the draw alone."""
    from softcoevo.bodies import load_best_json
    from softcoevo.layout import finished_best_files
    from softcoevo.robustness import draw_offset_sets
    from softcoevo.stats.methods import hodges_lehmann
    from softcoevo.stats.seeds import mann_whitney
    from softcoevo.strainmap import linear_end_rises

    rob = study.robustness
    params = study.physics.params()
    groups: dict[str, list[int]] = {}
    bodies: list[np.ndarray] = []
    index: dict[bytes, int] = {}
    for method, strategy, _seed, path in finished_best_files(folder):
        m = load_best_json(path.parent / "best.json").materials
        if m.tobytes() not in index:  # each distinct body's rises are computed once per draw
            index[m.tobytes()] = len(bodies)
            bodies.append(m)
        group = strategy.split(" ")[0] if method == "coevolution" and strategy else "AFPO"
        groups.setdefault(group, []).append(index[m.tobytes()])
    if "AFPO" not in groups:
        raise ValueError(f"{folder}: no AFPO runs to compare with")
    k = rob.n_controllers
    seeds = np.random.SeedSequence(DRAW_SEED).generate_state(draws)
    rows = []
    for draw, seed in [("study", rob.seed), *((str(i), int(s)) for i, s in enumerate(seeds))]:
        sets = draw_offset_sets(k, seed=seed)
        means = np.array([linear_end_rises(m, sets, params).mean() for m in bodies])
        for group, members in groups.items():
            if group == "AFPO":
                continue
            x, y = means[members], means[groups["AFPO"]]
            rows.append({"draw": draw, "maps": k, "group": group, "p_greater": mann_whitney(x, y, alternative="greater")[1],
                         "shift_mm": 1e3 * hodges_lehmann(x, y)[0], "n_distinct_bodies": len(bodies)})
    return rows
