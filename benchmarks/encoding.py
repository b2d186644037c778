"""Microseconds per body: softcoevo.encoding decoders vs neat-python's per-point evaluation.

For each mode (feedforward with config/neat/*.cfg, authors with config/neat/authors/*.cfg) the
same evolved genomes (20 generations of random-fitness NEAT) are decoded by
  * neat: network create + one activate() per site in scan order + the thresholds/clamp in Python
    (what the authors' client does), and
  * ours: decode_morphology / decode_controller, one genome per call.
Each genome is timed best-of-R, neat and ours back to back. Prints a table with the ratio. Usage: python benchmarks/encoding.py [--genomes N] [--repeat R]
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import neat
import numpy as np

from softcoevo.encoding.decode import decode_controller, decode_morphology
from softcoevo.encoding.sample import evolved_genomes

CFG = Path(__file__).parents[1] / "config" / "neat"


def neat_morphology(g, config, mode):
    net = (neat.nn.RecurrentNetwork if mode == "authors" else neat.nn.FeedForwardNetwork).create(g, config)
    m = np.ones((20, 8, 8), dtype=np.uint8)
    for z in range(1, 7):
        for y in range(1, 7):
            for x in range(1, 19):
                o0, o1 = net.activate([float(x), float(y), float(z)])
                m[x, y, z] = 0 if abs(o0) < 0.5 else (1 if abs(o1) < 0.5 else 3)
    return m


def neat_controller(g, config, mats, mode):
    net = (neat.nn.RecurrentNetwork if mode == "authors" else neat.nn.FeedForwardNetwork).create(g, config)
    off = np.zeros((20, 8, 8))
    lim = 2 * math.pi
    for z in range(8):
        for y in range(8):
            for x in range(20):
                (v,) = net.activate([float(x), float(y), float(z), float(mats[x, y, z])])
                off[x, y, z] = 0.0 if v != v else min(max(v, -lim), lim)
    return off


def per_body_times(ref_fn, our_fn, items, repeat):
    """Mean over genomes of each genome's best-of-``repeat`` time (us), neat and ours measured
    back to back per genome so that load on a shared machine hits both alike."""
    t_ref = t_ours = 0.0
    for it in items:
        best_ref = best_ours = math.inf
        for _ in range(repeat):
            t = time.perf_counter()
            ref_fn(*it)
            t1 = time.perf_counter()
            our_fn(*it)
            t2 = time.perf_counter()
            best_ref = min(best_ref, t1 - t)
            best_ours = min(best_ours, t2 - t1)
        t_ref += best_ref
        t_ours += best_ours
    return t_ref / len(items) * 1e6, t_ours / len(items) * 1e6


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--genomes", type=int, default=100)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    print(f"{'mode':12s} {'body':11s} {'neat us/body':>13s} {'ours us/body':>13s} {'ratio':>7s}  genomes")
    for mode in ("feedforward", "authors"):
        base = CFG / "authors" if mode == "authors" else CFG
        mcfg, mgen = evolved_genomes(base / "morphology.cfg", n=args.genomes, generations=20, seed=args.seed)
        ccfg, cgen = evolved_genomes(base / "controller.cfg", n=args.genomes, generations=20, seed=args.seed + 1)
        # the same genomes and warm caches for both; results must agree
        bodies = [decode_morphology(g, mcfg, mode) for g in mgen]
        for g, b in zip(mgen[:10], bodies):
            assert np.array_equal(neat_morphology(g, mcfg, mode), b)
        mats = [bodies[i % len(bodies)] for i in range(len(cgen))]
        rows = [
            ("morphology", [(g, mcfg, mode) for g in mgen], neat_morphology,
             lambda g, c, m: decode_morphology(g, c, m)),
            ("controller", [(g, ccfg, mt, mode) for g, mt in zip(cgen, mats)], neat_controller,
             lambda g, c, mt, m: decode_controller(g, c, mt, m)),
        ]
        for body, items, ref_fn, our_fn in rows:
            t_neat, t_ours = per_body_times(ref_fn, our_fn, items, args.repeat)
            print(f"{mode:12s} {body:11s} {t_neat:13.1f} {t_ours:13.1f} {t_neat / t_ours:6.1f}x  {len(items)}")


if __name__ == "__main__":
    main()
