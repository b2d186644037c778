"""How long bodies take to come to rest in each environment preset (not a speed benchmark).

Usage: python benchmarks/settle_time.py [--published reproduction/paper] [--bodies 12] [--tolerance-um 50]

Under gravity the fitness is the free end's rise from its rest position (physics.settle_time_s). This
simulates each body without actuation for --horizon seconds in every preset and in the paper's vacuum,
and follows the environment's own part of the free end's motion, z_preset(t) - z_paper(t): bodies with
empty sites also move without actuation in the paper's physics (their collision springs push), which the
paper counts as fitness and which is not the environment's doing. Reported per body: the earliest time T
after which that part moves less than --tolerance-um micrometres in every fitness window [T, T + 0.07],
and how far it went. Bodies: a solid one (every interior site active) and fittest SAMs of a published
study folder (the bodies evolution actually makes).
"""

from __future__ import annotations

import argparse
import glob
import os
from pathlib import Path

import numpy as np

from softcoevo.bodies import load_best_json
from softcoevo.canvas import DIMS
from softcoevo.physics import simulate
from softcoevo.physics.presets import PRESETS, physics_params_from_config

ROOT = Path(__file__).resolve().parents[1]
WINDOW_S = 0.07


def bodies(published: Path, limit: int) -> list[tuple[str, np.ndarray]]:
    solid = np.ones(DIMS, np.uint8)
    solid[1:-1, 1:-1, 1:-1] = 3
    out = [("solid", solid)]
    paths = sorted(glob.glob(str(published / "coevolution" / "*" / "*" / "*" / "best.json.gz")))
    step = max(1, len(paths) // max(limit, 1))
    for p in paths[::step][:limit]:
        rel = Path(p).relative_to(published).parent
        out.append((str(rel), load_best_json(p[:-3]).materials))
    return out


def settle_time(z: np.ndarray, dt: float, tol: float) -> float:
    """Earliest T (a step boundary) such that every later window of WINDOW_S moves the free end by < tol."""
    w = max(1, int(round(WINDOW_S / dt)))
    if len(z) <= w:
        return float("nan")
    moves = np.array([np.ptp(z[i:i + w + 1]) for i in range(len(z) - w)])
    bad = np.nonzero(moves >= tol)[0]
    return 0.0 if len(bad) == 0 else (bad[-1] + 1) * dt if bad[-1] + 1 < len(moves) else float("inf")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--published", type=Path, default=ROOT / "reproduction" / "paper")
    ap.add_argument("--bodies", type=int, default=12, help="fittest SAMs taken from the published folder")
    ap.add_argument("--horizon", type=float, default=3.0, help="seconds simulated without actuation")
    ap.add_argument("--tolerance-um", type=float, default=50.0,
                    help="default 50 um: 1 %% of the paper's 5 mm threshold per fitness window")
    args = ap.parse_args()
    tol = args.tolerance_um * 1e-6
    body_list = bodies(args.published, args.bodies)
    print(f"cpus={os.cpu_count()} horizon {args.horizon} s, tolerance {args.tolerance_um} um per {WINDOW_S} s window; "
          f"{len(body_list)} bodies")
    for preset in PRESETS:
        if preset == "paper":
            continue
        params = physics_params_from_config({"preset": preset, "settle_time_s": 0.0, "stop_time_s": args.horizon})
        params = params.replace(temp_enabled=False)
        vacuum = physics_params_from_config({"preset": "paper", "stop_time_s": args.horizon}).replace(temp_enabled=False)
        times, sags = [], []
        for label, m in body_list:
            r, r0 = (simulate(m, np.zeros(m.shape), p) for p in (params, vacuum))
            if r.dt != r0.dt:
                raise RuntimeError(f"{label}: the time step differs between {preset} and paper")
            n = min(len(r.free_end_per_step), len(r0.free_end_per_step))
            z = r.free_end_per_step[:n, 2] - r0.free_end_per_step[:n, 2]
            times.append(settle_time(z, r.dt, tol))
            sags.append((z[-1] - z[0]) * 1e3)
            print(f"  {preset:7s} {label:26s} settles after {times[-1]:6.3f} s; the environment moved the free end {sags[-1]:+.4f} mm")
        t = np.array(times)
        print(f"{preset}: settle time median {np.median(t):.3f} s, max {np.max(t):.3f} s "
              f"(preset settle_time_s {PRESETS[preset]['settle_time_s']} s)")


if __name__ == "__main__":
    main()
