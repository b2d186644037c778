"""Coevolution throughput: evaluations/s of full half-steps (decode, simulate, bookkeeping, checkpoint).

Usage: python benchmarks/coevolution.py [--generations G] [--strategy NF] [--n 2] [--threads 1 2]

Runs the real loop (paper physics, 25 + 25 individuals, the project's NEAT configs) into a temporary
directory once per thread count and reports, separately for the initial 25 x 25 full evaluation and
for the later half-steps: evaluations/s (pairs, cache hits included, as the paper's budget counts
them), simulations/s (cache misses only) and where the time went. Ends with the projected wall time
of the paper-scale experiment (4 strategies x n in {1,2,3,5,10} x 10 seeds, ~10.7 million evaluations).
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

from softcoevo.coevolution.loop import CoevolutionRun, CoevolutionSettings, expected_simulations
from softcoevo.studyconfig import validate_study_config

ROOT = Path(__file__).resolve().parents[1]


def paper_evaluations() -> int:
    """Pair evaluations of the paper's experiment: 4 strategies x n in {1,2,3,5,10} x 10 seeds."""
    return 10 * sum(expected_simulations(s, n, 25, 200) for s in ("NF", "NW", "NFW", "NR") for n in (1, 2, 3, 5, 10))


def measure(threads: int, *, strategy: str, n: int, generations: int) -> dict[str, float]:
    cfg = validate_study_config({
        "encoding": {"sam_neat_config": str(ROOT / "config/neat/morphology.cfg"),
                     "controller_neat_config": str(ROOT / "config/neat/controller.cfg")},
        "coevolution": {"generations": generations, "n_values": [n], "strategies": [strategy]},
        "robustness": {"strategy": strategy},
    })
    settings = CoevolutionSettings.from_study_config(cfg, strategy=strategy, n=n, seed=0)
    with tempfile.TemporaryDirectory() as tmp:
        run = CoevolutionRun(settings, Path(tmp) / "run", threads=threads, log=lambda s: None)
        t0 = time.perf_counter()
        run.run()
        total = time.perf_counter() - t0
        rows, ev = run.rows, run.evaluator.totals
    first, rest = rows[0], rows[1:]
    rest_pairs = sum(r["n_simulations"] + r["n_cache_hits"] for r in rest)
    rest_sims = sum(r["n_simulations"] for r in rest)
    rest_wall = sum(r["wall_s"] for r in rest)
    return {
        "initial_evals_per_s": (first["n_simulations"] + first["n_cache_hits"]) / first["wall_s"],
        "half_step_evals_per_s": rest_pairs / rest_wall if rest_wall > 0 else float("nan"),
        "half_step_sims_per_s": rest_sims / rest_wall if rest_wall > 0 else float("nan"),
        "cache_hit_fraction": 1 - rest_sims / rest_pairs if rest_pairs else float("nan"),
        "overall_evals_per_s": ev.n_pairs / total,
        "decode_fraction": ev.decode_s / total,
        "simulate_fraction": ev.simulate_s / total,
        "wall_s": total,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--generations", type=int, default=4, help="generations per population (2G+1 half-steps)")
    parser.add_argument("--strategy", default="NF")
    parser.add_argument("--n", type=int, default=2)
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    args = parser.parse_args(argv)
    print(f"cpus={os.cpu_count()} strategy={args.strategy} n={args.n} generations={args.generations} "
          f"(paper physics, populations 25 + 25; shared machine: numbers vary with load)")
    results = {}
    for t in args.threads:
        r = measure(t, strategy=args.strategy, n=args.n, generations=args.generations)
        results[t] = r
        print(f"threads={t}: initial 25x25 {r['initial_evals_per_s']:.0f} evals/s | half-steps "
              f"{r['half_step_evals_per_s']:.0f} evals/s ({r['half_step_sims_per_s']:.0f} sims/s, "
              f"{100 * r['cache_hit_fraction']:.0f}% cache hits) | overall {r['overall_evals_per_s']:.0f} evals/s | "
              f"decode {100 * r['decode_fraction']:.0f}%, simulate {100 * r['simulate_fraction']:.0f}% of "
              f"{r['wall_s']:.1f} s", flush=True)
    total = paper_evaluations()
    best_t = max(results, key=lambda t: results[t]["overall_evals_per_s"])
    rate = results[best_t]["overall_evals_per_s"]
    print(f"paper-scale experiment: {total:,} evaluations -> {total / rate / 3600:.1f} h at {rate:.0f} evals/s "
          f"(threads={best_t}; target 800 evals/s = {total / 800 / 3600:.1f} h)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
