"""Coevolution throughput: evaluations/s of full half-steps (decode, simulate, bookkeeping, checkpoint).

Usage: python benchmarks/coevolution.py [--generations G] [--strategy NF] [--n 2] [--threads 1 2] [--concurrent K]
                                       [--controllers cppn hyperneat]

Runs the real loop (paper physics, 25 + 25 individuals, the project's NEAT configs) into a temporary
directory once per thread count (and per controller encoding) and reports, separately for the initial 25 x 25 full evaluation and
for the later half-steps: evaluations/s (pairs, cache hits included, as the paper's budget counts
them), simulations/s (cache misses only) and where the time went.

Then K copies of the same run (default K = 2) at once, one thread each, in separate processes: this is
how `snakemake --cores 2` runs the study (config `threads: 1`, one job per core), and the machine's
throughput is their sum (one run's Python work overlaps the other's simulations). The copies do the
work of the single-run lines exactly, so the figures compare. Ends with the
projected wall time of the paper-scale experiment (4 strategies x n in {1,2,3,5,10} x 10 seeds,
~10.7 million evaluations) at the best of these rates.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # as the CLI (softcoevo/cli.py): before numpy loads

from softcoevo.coevolution.loop import CoevolutionRun, CoevolutionSettings, expected_simulations  # noqa: E402
from softcoevo import studyconfig  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


PAPER_RUNS = [(s, n) for s in ("NF", "NW", "NFW", "NR") for n in (1, 2, 3, 5, 10) for _ in range(10)]
INITIAL_PAIRS = 25 * 25


def paper_evaluations() -> int:
    """Pair evaluations of the paper's experiment: 4 strategies x n in {1,2,3,5,10} x 10 seeds."""
    return sum(expected_simulations(s, n, 25, 200) for s, n in PAPER_RUNS)


def paper_hours(initial_rate: float, half_step_rate: float) -> float:
    """Projected paper wall time: every run's initial 25 x 25 evaluation at `initial_rate`, the rest
    of its evaluations at `half_step_rate` (both evaluations/s of the whole machine)."""
    initial = INITIAL_PAIRS * len(PAPER_RUNS)
    return (initial / initial_rate + (paper_evaluations() - initial) / half_step_rate) / 3600


CONTROLLER_CONFIGS = {"cppn": "config/neat/controller.cfg", "hyperneat": "config/neat/hyperneat_controller.cfg"}


def measure(threads: int, *, strategy: str, n: int, generations: int, seed: int = 0,
            controller: str = "cppn") -> dict[str, float]:
    encoding = {"sam_neat_config": str(ROOT / "config/neat/morphology.cfg"),
                "controller_neat_config": str(ROOT / CONTROLLER_CONFIGS[controller])}
    if controller != "cppn":
        encoding["controller"] = controller
    cfg = studyconfig.from_mapping({
        "encoding": encoding,
        "coevolution": {"generations": generations, "n_values": [n], "strategies": [strategy]},
        "robustness": {"strategy": strategy},
    })
    settings = CoevolutionSettings.from_study_config(cfg, strategy=strategy, n=n, seed=seed)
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
        "pairs": ev.n_pairs,
        "half_step_pairs": rest_pairs,
        "half_step_wall_s": rest_wall,
        "initial_evals_per_s": (first["n_simulations"] + first["n_cache_hits"]) / first["wall_s"],
        "half_step_evals_per_s": rest_pairs / rest_wall if rest_wall > 0 else float("nan"),
        "half_step_sims_per_s": rest_sims / rest_wall if rest_wall > 0 else float("nan"),
        "cache_hit_fraction": 1 - rest_sims / rest_pairs if rest_pairs else float("nan"),
        "overall_evals_per_s": ev.n_pairs / total,
        "decode_fraction": ev.decode_s / total,
        "decode_us_per_pair": 1e6 * ev.decode_s / ev.n_pairs,
        "simulate_fraction": ev.simulate_s / total,
        "wall_s": total,
    }


def concurrent(k: int, *, strategy: str, n: int, generations: int) -> dict[str, float]:
    """K copies of the single-thread run (seed 0) in K processes started together; their summed rates."""
    cmd = [sys.executable, __file__, "--worker", "--strategy", strategy, "--n", str(n),
           "--generations", str(generations)]
    t0 = time.perf_counter()
    procs = [subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True) for _ in range(k)]
    outs = [p.communicate()[0] for p in procs]
    span = time.perf_counter() - t0
    if any(p.returncode != 0 for p in procs):
        raise RuntimeError("a concurrent benchmark run failed")
    runs = [json.loads(o.strip().splitlines()[-1]) for o in outs]
    return {  # the runs have the same size and overlap for almost their whole length: rates add up
        "initial_evals_per_s": sum(r["initial_evals_per_s"] for r in runs),
        "half_step_evals_per_s": sum(r["half_step_evals_per_s"] for r in runs),
        "overall_evals_per_s": sum(r["overall_evals_per_s"] for r in runs),
        "cache_hit_fraction": sum(r["cache_hit_fraction"] for r in runs) / k,
        "wall_s": span,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--generations", type=int, default=4, help="generations per population (2G+1 half-steps)")
    parser.add_argument("--strategy", default="NF")
    parser.add_argument("--n", type=int, default=2)
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--concurrent", type=int, default=2,
                        help="single-thread runs at once in the last measurement (0: skip it)")
    parser.add_argument("--controllers", nargs="+", choices=sorted(CONTROLLER_CONFIGS), default=["cppn"],
                        help="controller encodings of the single-run lines (the concurrent line uses the first)")
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--seed", type=int, default=0, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.worker:  # one single-thread run of the concurrent measurement: its figures as JSON
        print(json.dumps(measure(1, strategy=args.strategy, n=args.n, generations=args.generations, seed=args.seed)))
        return 0
    print(f"cpus={os.cpu_count()} strategy={args.strategy} n={args.n} generations={args.generations} "
          f"(paper physics, populations 25 + 25; shared machine: numbers vary with load)")
    rates = {}  # mode -> (initial, half-step) evaluations/s of the machine
    for t in args.threads:
        for c in args.controllers:
            r = measure(t, strategy=args.strategy, n=args.n, generations=args.generations, controller=c)
            if c == args.controllers[0]:
                rates[f"1 run x {t} thread{'s' if t > 1 else ''}"] = (r["initial_evals_per_s"], r["half_step_evals_per_s"])
            print(f"{c} threads={t}: initial 25x25 {r['initial_evals_per_s']:.0f} evals/s | half-steps "
                  f"{r['half_step_evals_per_s']:.0f} evals/s ({r['half_step_sims_per_s']:.0f} sims/s, "
                  f"{100 * r['cache_hit_fraction']:.0f}% cache hits) | overall {r['overall_evals_per_s']:.0f} evals/s | "
                  f"decode {100 * r['decode_fraction']:.0f}% ({r['decode_us_per_pair']:.0f} us/pair), simulate "
                  f"{100 * r['simulate_fraction']:.0f}% of {r['wall_s']:.1f} s", flush=True)
    if args.concurrent > 0:
        r = concurrent(args.concurrent, strategy=args.strategy, n=args.n, generations=args.generations)
        rates[f"{args.concurrent} runs x 1 thread at once"] = (r["initial_evals_per_s"], r["half_step_evals_per_s"])
        print(f"{args.concurrent} concurrent copies x 1 thread, summed: initial 25x25 "
              f"{r['initial_evals_per_s']:.0f} evals/s | half-steps {r['half_step_evals_per_s']:.0f} evals/s "
              f"({100 * r['cache_hit_fraction']:.0f}% cache hits) | overall {r['overall_evals_per_s']:.0f} evals/s "
              f"({r['wall_s']:.1f} s)", flush=True)
    hours = {mode: paper_hours(*rate) for mode, rate in rates.items()}
    best = min(hours, key=hours.get)
    print(f"paper-scale experiment: {paper_evaluations():,} evaluations -> {hours[best]:.1f} h with {best} "
          f"(half-steps at {rates[best][1]:.0f} evals/s; target 800 evals/s = {paper_evaluations() / 800 / 3600:.1f} h)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
