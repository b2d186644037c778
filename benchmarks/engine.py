"""Engine speed: ms per simulation and voxel-steps/s, single thread and simulate_many with 2 threads;
both contact models.

Usage: python benchmarks/engine.py [--repeats N] [--batch B] [--module SO]
       python benchmarks/engine.py --task-only [--module SO]   (the bending task's cost alone)
       python benchmarks/engine.py --calls N [--task]   (instruction counting, see below)
Cases: random_p50_s2 and authors_neat_fittest from ../shared/voxelyze_ref (20x8x8, 22 steps).
Two single-thread figures per case, Python wrapper included: "set-up" runs the case right after the
other case (other materials: the engine sets the body up from scratch), "rewound" runs it right after
itself with other phase offsets (same materials: the engine rewinds its last run instead, as for a SAM
evaluated with several controllers). Wall times are the best of the repeats; `cpu` is the process
CPU time of the best set-up call (less sensitive to other load on a shared machine than wall time,
not immune to it). simulate_many gets B bodies, half of each case.

Instruction counts (repeatable where wall time is not): `--calls N` runs one warm-up simulate() per
case, then N more per case (alternating: every call sets up), and prints nothing else; under valgrind,
    VOXSIM_SIMD=4 valgrind --tool=callgrind python benchmarks/engine.py --calls 0
    VOXSIM_SIMD=4 valgrind --tool=callgrind python benchmarks/engine.py --calls 20
the difference of the two totals divided by 2 N is the count per simulate() call, Python wrapper
included (valgrind has no AVX-512, hence the AVX2 kernels). With `--task` the calls are evaluations of the
bending task (config/bend.yaml's physics, offsets mod 1) of the two reference cases and of a porous body
(POROUS below); benchmarks/instruction_mix.py --task divides them up.

`--module SO` loads another build of the engine module as softcoevo._voxsim (a copy of the installed one
kept before a rebuild, or a scratch build): run before/after figures alternately in the same machine state.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

REF_DIR = Path(__file__).resolve().parents[1].parent / "shared" / "voxelyze_ref"
CASES = ("random_p50_s2", "authors_neat_fittest")
POROUS_SEED = 7
"""A porous body for the bending task: half of the 20x8x8 sites empty (the clamped slab x = 0 whole), the
rest passive soft or active, from this numpy seed: many contact candidates, few in contact."""


def load_module(so: Path | None) -> None:
    """Make `so` (if given) the engine module softcoevo._voxsim, before softcoevo.physics imports it."""
    if so is None:
        return
    import importlib.util

    import softcoevo

    spec = importlib.util.spec_from_file_location("softcoevo._voxsim", so)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    sys.modules["softcoevo._voxsim"] = module
    softcoevo._voxsim = module


def porous_body() -> tuple[np.ndarray, np.ndarray]:
    """(materials, held offsets in [0, 1)) of the porous body (POROUS_SEED)."""
    from softcoevo.canvas import ACTIVE_PLUS, DIMS, PASSIVE_SOFT

    rng = np.random.default_rng(POROUS_SEED)
    m = np.where(rng.random(DIMS) < 0.5, PASSIVE_SOFT, ACTIVE_PLUS).astype(np.uint8)
    m[rng.random(DIMS) < 0.5] = 0
    m[0] = np.where(m[0] == 0, PASSIVE_SOFT, m[0])
    return m, rng.random(DIMS)


def _best_of(fn, repeats: int) -> float:
    """Minimum wall time of `fn()` over `repeats` calls (the least disturbed by other load)."""
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=20, help="timed repetitions (best is reported)")
    parser.add_argument("--batch", type=int, default=16, help="simulations per simulate_many call")
    parser.add_argument("--calls", type=int, default=None,
                        help="only run 1 + CALLS simulate() per case, untimed (for valgrind --tool=callgrind)")
    parser.add_argument("--task-only", action="store_true",
                        help="only the bending task's cost (config/bend.yaml's physics) beside the paper's run")
    parser.add_argument("--task", action="store_true", help="with --calls: bending-task evaluations")
    parser.add_argument("--module", type=Path, default=None, help="another build of the engine module to load")
    args = parser.parse_args(argv)
    load_module(args.module)
    from softcoevo import _voxsim
    from softcoevo.physics import simulate, simulate_many
    from softcoevo.physics.refcase import load_refcase

    if not REF_DIR.is_dir():
        print(f"reference cases not found in {REF_DIR}", file=sys.stderr)
        return 1
    if args.task_only:
        bending_task(load_refcase(REF_DIR / f"{CASES[0]}.json"), load_refcase(REF_DIR / f"{CASES[1]}.json"),
                     repeats=max(1, args.repeats // 10))
        return 0
    if args.calls is not None and args.task:
        from softcoevo.physics.presets import physics_params_from_config
        from softcoevo.taskevidence import TASK_PHYSICS

        task = physics_params_from_config(TASK_PHYSICS)
        bodies = [(c.materials, np.mod(c.phase_offsets, 1.0)) for c in
                  (load_refcase(REF_DIR / f"{name}.json") for name in CASES)] + [porous_body()]
        for _ in range(1 + args.calls):
            for m, o in bodies:
                simulate(m, o, task)
        return 0
    if args.calls is not None:
        cases = [load_refcase(REF_DIR / f"{name}.json") for name in CASES]
        for c in cases:
            simulate(c.materials, c.phase_offsets, c.params)
        for _ in range(args.calls):
            for c in cases:
                simulate(c.materials, c.phase_offsets, c.params)
        return 0
    print(f"cpus={os.cpu_count()} simd_width={_voxsim.simd_width()} repeats={args.repeats} batch={args.batch} "
          f"(best of repeats; shared machine)")
    cases = {name: load_refcase(REF_DIR / f"{name}.json") for name in CASES}
    for name, case in cases.items():
        m, o, p = case.materials, case.phase_offsets, case.params
        other = next(c for n, c in cases.items() if n != name)
        o2 = np.roll(o, 1)  # other offsets on the same body
        r = simulate(m, o, p)
        voxel_steps = r.num_voxels * r.num_steps

        def fresh():  # the other case first: this call sets the body up from scratch
            simulate(other.materials, other.phase_offsets, other.params)
            c0, t0 = time.process_time(), time.perf_counter()
            simulate(m, o, p)
            return time.perf_counter() - t0, time.process_time() - c0

        def rewound():  # the same materials first: this call rewinds
            simulate(m, o2, p)
            t0 = time.perf_counter()
            simulate(m, o, p)
            return time.perf_counter() - t0

        t1, c1 = min(fresh() for _ in range(args.repeats))
        tr = min(rewound() for _ in range(args.repeats))
        ms_list = [m if k % 2 == 0 else other.materials for k in range(args.batch)]
        os_list = [o if k % 2 == 0 else other.phase_offsets for k in range(args.batch)]
        tb1 = _best_of(lambda: simulate_many(ms_list, os_list, p, threads=1), max(3, args.repeats // 4))
        tb2 = _best_of(lambda: simulate_many(ms_list, os_list, p, threads=2), max(3, args.repeats // 4))
        per_b1, per_b2 = tb1 / args.batch, tb2 / args.batch
        print(f"{name}: {r.num_voxels} voxels x {r.num_steps} steps; "
              f"simulate 1 thread {t1 * 1e3:.3f} ms/sim with set-up (cpu {c1 * 1e3:.3f} ms; "
              f"{voxel_steps / t1:.3g} voxel-steps/s), {tr * 1e3:.3f} ms rewound ({t1 / tr:.2f}x); "
              f"simulate_many (both cases) 1 thread {per_b1 * 1e3:.3f} ms/sim, 2 threads {per_b2 * 1e3:.3f} ms/sim; "
              f"2-thread throughput ratio {per_b1 / per_b2:.2f}x")
    # same-body batches (a SAM with its collaborators, the robustness test): one body, B offset sets, one
    # thread; the engine sets the body up once and rewinds for the others
    case = cases[CASES[0]]
    r0 = simulate(case.materials, case.phase_offsets, case.params)
    voxel_steps = r0.num_voxels * r0.num_steps
    rng = np.random.default_rng(0)
    batch_ms = []
    for size in (2, 10, 25, 1000):
        offsets = [rng.uniform(-1.0, 1.0, size=case.phase_offsets.shape) for _ in range(size)]
        bodies = [case.materials] * size
        repeats = 1 if size >= 1000 else max(3, args.repeats // 4)
        t = _best_of(lambda: simulate_many(bodies, offsets, case.params, threads=1), repeats)
        batch_ms.append(f"{size}: {t / size * 1e3:.3f} ms/sim ({voxel_steps / (t / size):.3g} voxel-steps/s)")
    print(f"{CASES[0]} same-body batches, 1 thread: " + "; ".join(batch_ms))
    # the environment features (docs/environment.md): the same body with a fluid, with a floor, and without,
    # interleaved; the floor switches the voxel update to the scalar path (its friction branches)
    case = cases[CASES[0]]
    m, o, p = case.materials, case.phase_offsets, case.params
    variants = {"no fluid": p, "fluid (blood-like, linear + quadratic)": p.replace(
        fluid_viscosity=3.5e-3, fluid_density=1060.0, fluid_drag_coefficient=1.05),
        "floor + gravity": p.replace(floor_enabled=True, gravity_enabled=True, gravity_acc=-9.81)}
    best = {k: float("inf") for k in variants}
    for _ in range(args.repeats):
        for k, pk in variants.items():
            simulate(m, np.roll(o, 1), pk)  # the same materials first: each timed call rewinds
            t0 = time.perf_counter()
            simulate(m, o, pk)
            best[k] = min(best[k], time.perf_counter() - t0)
    base = best["no fluid"]
    print(f"{CASES[0]} environment: " + "; ".join(f"{k} {v * 1e3:.3f} ms/sim ({v / base:.2f}x)" for k, v in best.items()))
    # the contact models (docs/contact.md) on both cases, interleaved: a first run (set-up, including the
    # later model's 5-hop nearby lists) and a rewound run with other offsets
    first = {}
    again = {}
    for name, case in cases.items():
        other = next(c for n, c in cases.items() if n != name)
        m, o = case.materials, case.phase_offsets
        for model in ("original", "voxelyze2"):
            first[(name, model)] = again[(name, model)] = float("inf")
        for _ in range(args.repeats):
            for model in ("original", "voxelyze2"):
                pk = case.params.replace(contact_model=model)
                simulate(other.materials, other.phase_offsets, other.params)  # the next run sets up afresh
                t0 = time.perf_counter()
                simulate(m, o, pk)
                first[(name, model)] = min(first[(name, model)], time.perf_counter() - t0)
                t0 = time.perf_counter()
                simulate(m, np.roll(o, 1), pk)
                again[(name, model)] = min(again[(name, model)], time.perf_counter() - t0)
        print(f"{name} contact models: " + "; ".join(
            f"{model} first run {first[(name, model)] * 1e3:.3f} ms, next controller {again[(name, model)] * 1e3:.3f} ms"
            for model in ("original", "voxelyze2")) +
            f"; voxelyze2/original {first[(name, 'voxelyze2')] / first[(name, 'original')]:.2f}x first, "
            f"{again[(name, 'voxelyze2')] / again[(name, 'original')]:.2f}x next")
    # the presets (softcoevo.physics.presets) on the same body, interleaved: a body's first run (set-up and,
    # on the bench, 0.5 s of settling) and a later run with other offsets (rewound; on the bench from the
    # settled state the engine kept)
    from softcoevo.physics.presets import physics_params_from_config

    presets = {name: physics_params_from_config({"preset": name}) for name in ("paper", "bench", "vessel")}
    first = {k: float("inf") for k in presets}
    again = dict(first)
    for _ in range(args.repeats):
        for k, pk in presets.items():
            simulate(other.materials, other.phase_offsets, pk)  # another body: the next run starts afresh
            t0 = time.perf_counter()
            simulate(m, o, pk)
            first[k] = min(first[k], time.perf_counter() - t0)
            t0 = time.perf_counter()
            simulate(m, np.roll(o, 1), pk)
            again[k] = min(again[k], time.perf_counter() - t0)
    base = again["paper"]
    print(f"{CASES[0]} presets: " + "; ".join(
        f"{k} first run {first[k] * 1e3:.3f} ms, next controller {again[k] * 1e3:.3f} ms ({again[k] / base:.2f}x paper)"
        for k in presets))
    bending_task(cases[CASES[0]], cases[CASES[1]], repeats=max(1, args.repeats // 10))
    return 0


def bending_task(case, other, *, repeats: int) -> None:
    """One evaluation of the bending task (config/bend.yaml: held actuation, read at rest after 12 s) beside the
    paper's 22-step run, with and without the stop at rest, interleaved; the cost per step of the first
    second against the rest of the run; the two reference bodies and a porous one (many contact candidates).
    Best of the repeats, wall time and the process's CPU time (the steadier on a loaded machine)."""
    from softcoevo.physics import simulate
    from softcoevo.physics.presets import physics_params_from_config
    from softcoevo.taskevidence import TASK_PHYSICS

    task = physics_params_from_config(TASK_PHYSICS)
    variants = {"paper (0.07 s)": case.params, "bend task (12 s)": task,
                "bend task, stop at rest": task.replace(rest_speed=TASK_PHYSICS["rest_speed_m_s"],
                                                        rest_window=TASK_PHYSICS["rest_window_s"]),
                "bend task, first 1 s": task.replace(stop_time=1.0)}
    porous = porous_body()
    for body_name, (m, o) in (("random_p50_s2", (case.materials, np.mod(case.phase_offsets, 1.0))),
                              ("authors_neat_fittest", (other.materials, np.mod(other.phase_offsets, 1.0))),
                              (f"porous (seed {POROUS_SEED})", porous)):
        best = {k: float("inf") for k in variants}
        cpu = dict(best)
        steps = {}
        for _ in range(repeats):
            for k, pk in variants.items():
                simulate(m, np.roll(o, 1), pk)  # the same materials first: each timed call rewinds
                c0, t0 = time.process_time(), time.perf_counter()
                r = simulate(m, o, pk)
                best[k] = min(best[k], time.perf_counter() - t0)
                cpu[k] = min(cpu[k], time.process_time() - c0)
                steps[k] = r.num_steps
                if k == "bend task (12 s)":
                    pairs = r.collisions_per_step
        paper = best["paper (0.07 s)"]
        first, whole = cpu["bend task, first 1 s"], cpu["bend task (12 s)"]
        later_per_step = (whole - first) / (steps["bend task (12 s)"] - steps["bend task, first 1 s"])
        print(f"{body_name} bending task: " + "; ".join(
            f"{k} {steps[k]} steps {best[k] * 1e3:.1f} ms ({best[k] / steps[k] * 1e3:.3f} ms/step, {best[k] / paper:.0f}x paper; "
            f"cpu {cpu[k] * 1e3:.1f} ms)"
            for k in variants) + f"; CPU ms/step after the first second {later_per_step * 1e3:.3f} "
            f"({later_per_step / (first / steps['bend task, first 1 s']):.2f}x the first second's); contact candidates "
            f"{pairs[0]} at step 1, {pairs[-1]} at the end, its size changed {int(np.count_nonzero(np.diff(pairs)))} times")


if __name__ == "__main__":
    sys.exit(main())
