"""Two builds of the engine module side by side: ms per simulation of each, interleaved in one run.

Usage: python benchmarks/compare_engines.py OLD.so NEW.so [--rounds 3] [--repeats 20]

Before/after figures for an engine change: keep a copy of the installed module before rebuilding,
    cp "$(python -c 'import softcoevo._voxsim as m; print(m.__file__)')" /tmp/old.so
then rebuild (`pip install -e . --no-deps`) and compare it with the new one. Each round runs one fresh
process per build, alternating (OLD, NEW, OLD, NEW, ...), so that both see the same load on a shared
machine; a process loads its build as softcoevo._voxsim and times the reference case random_p50_s2
(../shared/voxelyze_ref): a run with set-up (after the case authors_neat_fittest), a rewound run (same materials, other offsets) and same-body
batches of 2, 10, 25 and 1000 on one thread. Printed: the best of the rounds for each build and
OLD / NEW (above 1: NEW is faster). The two modules are run as given: pass only builds you trust.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
REF_DIR = ROOT.parent / "shared" / "voxelyze_ref"
REF_CASE, OTHER_CASE = REF_DIR / "random_p50_s2.json", REF_DIR / "authors_neat_fittest.json"
BATCHES = (2, 10, 25, 1000)


def measure(so: Path, repeats: int) -> dict[str, float]:
    """ms per simulation of the reference case with the engine module `so` (in this process)."""
    spec = importlib.util.spec_from_file_location("softcoevo._voxsim", so)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    sys.modules["softcoevo._voxsim"] = module  # before softcoevo.physics imports it
    import numpy as np

    from softcoevo.physics import simulate, simulate_many
    from softcoevo.physics.refcase import load_refcase

    case, other = load_refcase(REF_CASE), load_refcase(OTHER_CASE)
    m, o, p = case.materials, case.phase_offsets, case.params

    def best(fn, n: int) -> float:
        times = []
        for _ in range(n):
            t0 = time.perf_counter()
            fn()
            times.append(time.perf_counter() - t0)
        return min(times)

    def setup_run() -> float:  # after the other case (other materials): this call sets the body up
        simulate(other.materials, other.phase_offsets, other.params)
        return best(lambda: simulate(m, o, p), 1)

    out = {"set-up": min(setup_run() for _ in range(repeats)) * 1e3}
    simulate(m, np.roll(o, 1), p)
    out["rewound"] = best(lambda: simulate(m, o, p), repeats) * 1e3
    rng = np.random.default_rng(0)
    for size in BATCHES:
        offsets = [rng.uniform(-1.0, 1.0, size=o.shape) for _ in range(size)]
        t = best(lambda: simulate_many([m] * size, offsets, p, threads=1), 2 if size >= 1000 else max(3, repeats // 4))
        out[f"batch {size}"] = t / size * 1e3
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old", type=Path)
    parser.add_argument("new", type=Path)
    parser.add_argument("--rounds", type=int, default=3, help="processes per build, alternating")
    parser.add_argument("--repeats", type=int, default=20, help="timed calls per figure in each process")
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.worker:  # one process, one build: its figures as JSON (argument `old` is the build)
        print(json.dumps(measure(args.old, args.repeats)))
        return 0
    for so in (args.old, args.new):
        if not so.is_file():
            print(f"no engine module at {so}", file=sys.stderr)
            return 1
    if not (REF_CASE.is_file() and OTHER_CASE.is_file()):
        print(f"reference cases not found in {REF_DIR}", file=sys.stderr)
        return 1
    best: dict[Path, dict[str, float]] = {args.old: {}, args.new: {}}
    for _ in range(args.rounds):
        for so in (args.old, args.new):
            run = subprocess.run([sys.executable, __file__, str(so), str(so), "--worker", "--repeats", str(args.repeats)],
                                 check=True, capture_output=True, text=True)
            for k, v in json.loads(run.stdout).items():
                best[so][k] = min(v, best[so].get(k, float("inf")))
    print(f"random_p50_s2, ms per simulation, best of {args.rounds} alternating rounds (one thread):")
    for k in best[args.old]:
        a, b = best[args.old][k], best[args.new][k]
        print(f"  {k:>10}: {args.old.name} {a:.3f}  {args.new.name} {b:.3f}  ratio {a / b:.2f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
