"""Synthetic run directories with known answers, shared by the stats and figures tests (not a test module)."""

from __future__ import annotations

import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from softcoevo.runio import GENERATION_COLUMNS, best_record


def curve(final: float, generations: int) -> np.ndarray:
    """A monotone best-ever curve rising from final/4 at generation 0 to ``final`` at the end."""
    g = np.arange(generations + 1, dtype=np.float64)
    return final * (0.25 + 0.75 * (1 - np.exp(-4.0 * g / max(generations, 1))) / (1 - np.exp(-4.0)))


def write_generations(path: Path, best_ever: np.ndarray, *, population: str = "sam", with_controller: bool = True) -> None:
    """A generations.tsv in the documented format; coevolution files alternate sam/controller rows."""
    path.parent.mkdir(parents=True, exist_ok=True)
    rows = ["\t".join(GENERATION_COLUMNS)]
    half = 0
    for gen, v in enumerate(best_ever):
        rows.append("\t".join(map(str, [half, population, gen, v, v / 2, v / 2, v, 3, 25, 0, 0, 0.1])))
        half += 1
        if population == "sam" and with_controller and gen < len(best_ever) - 1:
            # controller rows carry other values: they must be ignored by Fig. 1 and the stats
            rows.append("\t".join(map(str, [half, "controller", gen + 1, 99.0, 1, 1, 99.0, 3, 25, 0, 0, 0.1])))
            half += 1
    path.write_text("\n".join(rows) + "\n", encoding="utf-8")


def body(*, active_fraction: float = 0.3, seed: int = 0) -> np.ndarray:
    """A 20x8x8 body with the passive enclosure and a random active/empty interior."""
    rng = np.random.default_rng(seed)
    m = np.ones((20, 8, 8), dtype=np.uint8)
    inner = rng.random((18, 6, 6))
    m[1:-1, 1:-1, 1:-1] = np.where(inner < active_fraction, 3, np.where(inner < active_fraction + 0.2, 0, 1))
    return m


def write_best(path: Path, *, method: str, fitness: float, strategy: str | None = "NF", n: int | None = 2, seed: int = 0,
               materials: np.ndarray | None = None) -> np.ndarray:
    """A best.json in the documented format; returns the materials written."""
    path.parent.mkdir(parents=True, exist_ok=True)
    m = body(seed=seed) if materials is None else materials
    rng = np.random.default_rng(seed + 100)
    offsets = rng.uniform(-1, 1, size=m.shape)
    data = best_record(method=method, strategy=strategy, n=n, seed=seed, materials=m, offsets=offsets,
                       fitness=fitness,
                       resimulated=SimpleNamespace(displacement_z=fitness, displacement_yz=fitness, diverged=False),
                       sam_genome_key=1, controller_genome_key=2 if method == "coevolution" else None,
                       generation=10)
    path.write_text(json.dumps(data), encoding="utf-8")
    return m


# Final values per (strategy, n): NF clearly separated in the paper's order, the others below the threshold.
NF_FINALS = {2: 0.0100, 3: 0.0080, 5: 0.0080, 1: 0.0060, 10: 0.0040}
OTHER_FINAL = 0.003


def make_study(root: Path, *, seeds=(0, 1, 2), generations: int = 20, strategies=("NF", "NW", "NFW", "NR"),
               n_values=(1, 2, 3, 5, 10), afpo_seeds=(0, 1), spread: float = 1e-5) -> dict:
    """Write a full synthetic results tree and return the matching study config dict."""
    for s in strategies:
        for n in n_values:
            for seed in seeds:
                final = (NF_FINALS[n] if s == "NF" else OTHER_FINAL) + spread * (seed - (len(seeds) - 1) / 2)
                d = root / "coevolution" / s / f"n{n}" / f"seed{seed}"
                write_generations(d / "generations.tsv", curve(final, generations))
                write_best(d / "best.json", method="coevolution", fitness=final, strategy=s, n=n, seed=seed)
    for seed in afpo_seeds:
        d = root / "afpo" / f"seed{seed}"
        write_generations(d / "generations.tsv", curve(0.004 + 1e-4 * seed, generations), population="afpo")
        write_best(d / "best.json", method="afpo", fitness=0.004 + 1e-4 * seed, strategy=None, n=None, seed=seed)
    return {
        "results_dir": str(root),
        "threads": 1,
        "physics": {"preset": "paper"},
        "coevolution": {"strategies": list(strategies), "n_values": list(n_values), "seeds": list(seeds),
                        "generations": generations, "population_size": 25},
        # the schema asks for at least one AFPO seed: without AFPO runs, the config names one whose run is absent
        "afpo": {"seeds": list(afpo_seeds) or [0], "generations": generations, "population_size": 50},
        "robustness": {"n_controllers": 50, "seed": 2024, "strategy": "NF", "published_sams": str(root / "absent.json")},
        "stats": {"threshold_voxel_lengths": 0.1, "p_adjust": "holm", "alpha": 0.05},
    }


def study(config: dict):
    """The StudyConfig of a :func:`make_study` dict (edited or not), as the commands get it; the synthetic
    studies run nothing, so their NEAT files are not looked for."""
    from softcoevo import studyconfig

    return studyconfig.from_mapping(config, check_files=False)


def write_robustness(root: Path, *, k: int = 200, coev_shift: float = 0.001, seed: int = 0) -> None:
    """robustness.tsv + sams.json with a coevolution SAM better than AFPO by ``coev_shift`` on paired sets."""
    rng = np.random.default_rng(seed)
    d = root / "robustness"
    d.mkdir(parents=True, exist_ok=True)
    base = rng.gamma(4.0, 0.0006, size=k)
    rows = ["sam\tset_index\tdisplacement_z\tdisplacement_yz\tdiverged"]
    for label, shift in (("afpo", 0.0), ("coevolution", coev_shift)):
        noise = rng.normal(0, 0.0002, size=k)
        for i in range(k):
            yz = base[i] + shift + noise[i]
            rows.append(f"{label}\t{i}\t{yz * 0.9}\t{abs(yz)}\t{'true' if (label == 'afpo' and i == 3) else 'false'}")
    (d / "robustness.tsv").write_text("\n".join(rows) + "\n", encoding="utf-8")
    sams = {
        "afpo": {"role": "afpo", "source": str(root / "afpo/seed1/best.json"), "fitness": 0.0041,
                 "materials": body(seed=1).transpose(2, 1, 0).ravel().tolist()},
        "coevolution": {"role": "coevolution", "source": str(root / "coevolution/NF/n2/seed2/best.json"), "fitness": 0.01001,
                        "materials": body(seed=2).transpose(2, 1, 0).ravel().tolist()},
    }
    (d / "sams.json").write_text(json.dumps(sams), encoding="utf-8")


def write_method_bodies(root: Path, config: dict, *, seed: int = 0) -> None:
    """methods_robustness/bodies.tsv with one row per planned run of ``config`` (per-body means drawn at random)."""
    from softcoevo import layout
    from softcoevo.method_robustness import write_bodies
    import pandas as pd

    rng = np.random.default_rng(seed)
    coev = config["coevolution"]
    runs = [("coevolution", s, n, k) for s in coev["strategies"] for n in coev["n_values"] for k in coev["seeds"]]
    runs += [("afpo", "AFPO", 0, k) for k in config["afpo"]["seeds"]]
    rows = []
    for method, s, n, k in runs:
        yz = float(rng.gamma(4.0, 0.0006))
        rows.append({"method": method, "strategy": s, "n": n, "seed": k, "fitness": 0.005, "n_empty": 100, "n_passive": 632,
                     "n_active": 548, "n_sets": 50, "n_diverged": 0, "mean_yz": yz, "median_yz": yz, "sd_yz": 1e-4,
                     "mean_z": 0.7 * yz, "median_z": 0.7 * yz, "sd_z": 1e-4})
    write_bodies(layout.methods_robustness_dir(root), pd.DataFrame(rows))
