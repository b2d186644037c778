"""Microseconds per body: softcoevo.encoding decoders vs neat-python's per-point evaluation.

For each mode (feedforward with config/neat/*.cfg, authors with config/neat/authors/*.cfg) the
same evolved genomes (G generations of random-fitness NEAT, default 20) are decoded by
  * neat: network create + one activate() per site in scan order + the thresholds/clamp in Python
    (what the authors' client does), and
  * ours: decode_morphology / decode_controller, one genome per call (the native evaluator,
    softcoevo._cppn, whenever the program can run natively -- every genome here; the fallback for
    the others is neat's own network, i.e. the "neat" column).
"ours" decodes all genomes back to back (best of R loops); "ours cold" times each decode right
after neat's decode of the same genome (cold caches); "batch25" decodes them 25 at a time (one
half-step) with decode_morphologies / decode_controllers. Prints each with its ratio to neat.
The per-point neat decode and the genome sampler are the tests' own (tests/neat_reference.py,
tests/genome_samples.py), imported from the tests directory.
Usage: python benchmarks/encoding.py [--genomes N] [--repeat R] [--generations G]
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

from softcoevo.encoding.decode import (
    decode_controller,
    decode_controllers,
    decode_morphologies,
    decode_morphology,
)

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from genome_samples import evolved_genomes  # noqa: E402
from neat_reference import neat_decode_controller, neat_decode_morphology  # noqa: E402

CFG = Path(__file__).parents[1] / "config" / "neat"


def loop_time(fn, items, repeat):
    """Best-of-``repeat`` time (us per body) of decoding all genomes one after another, as a
    half-step does with its 25 genomes."""
    best = math.inf
    for _ in range(repeat):
        t = time.perf_counter()
        for it in items:
            fn(*it)
        best = min(best, time.perf_counter() - t)
    return best / len(items) * 1e6


def interleaved_time(ref_fn, our_fn, items, repeat):
    """Mean over genomes of the best-of-``repeat`` time (us) of one decode made right after
    neat's decode of the same genome: caches are cold, as between simulations in a run."""
    total = 0.0
    for it in items:
        best = math.inf
        for _ in range(repeat):
            ref_fn(*it)
            t = time.perf_counter()
            our_fn(*it)
            best = min(best, time.perf_counter() - t)
        total += best
    return total / len(items) * 1e6


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--genomes", type=int, default=100)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--generations", type=int, default=20, help="NEAT generations before sampling")
    args = ap.parse_args()
    print(f"{'mode':12s} {'body':11s} {'neat us/body':>13s} {'ours us/body':>13s} {'ratio':>7s}"
          f" {'ours cold us':>13s} {'ratio':>7s} {'batch25 us':>11s} {'ratio':>7s}  genomes")
    for mode in ("feedforward", "authors"):
        base = CFG / "authors" if mode == "authors" else CFG
        mcfg, mgen = evolved_genomes(base / "morphology.cfg", n=args.genomes, generations=args.generations, seed=args.seed)
        ccfg, cgen = evolved_genomes(base / "controller.cfg", n=args.genomes, generations=args.generations, seed=args.seed + 1)
        # the same genomes and warm caches for both; results must agree
        bodies = [decode_morphology(g, mcfg, mode) for g in mgen]
        for g, b in zip(mgen[:10], bodies):
            assert np.array_equal(neat_decode_morphology(g, mcfg, mode), b)
        mats = [bodies[i % len(bodies)] for i in range(len(cgen))]
        chunks = range(0, len(mgen), 25)
        rows = [
            ("morphology", [(g, mcfg, mode) for g in mgen], neat_decode_morphology,
             lambda g, c, m: decode_morphology(g, c, m),
             [(mgen[i:i + 25], mcfg, mode) for i in chunks], decode_morphologies),
            ("controller", [(g, ccfg, mt, mode) for g, mt in zip(cgen, mats)], neat_decode_controller,
             lambda g, c, mt, m: decode_controller(g, c, mt, m),
             [(cgen[i:i + 25], ccfg, mats[i:i + 25], mode) for i in chunks], decode_controllers),
        ]
        for body, items, ref_fn, our_fn, batches, batch_fn in rows:
            t_neat = loop_time(ref_fn, items, max(1, args.repeat // 2))
            t_ours = loop_time(our_fn, items, args.repeat)
            t_cold = interleaved_time(ref_fn, our_fn, items, max(1, args.repeat // 2))
            t_batch = loop_time(batch_fn, batches, args.repeat) * len(batches) / len(items)
            print(f"{mode:12s} {body:11s} {t_neat:13.1f} {t_ours:13.1f} {t_neat / t_ours:6.1f}x"
                  f" {t_cold:13.1f} {t_neat / t_cold:6.1f}x {t_batch:11.1f} {t_neat / t_batch:6.1f}x  {len(items)}")
    hyperneat_lines(args)


def hyperneat_lines(args: argparse.Namespace) -> None:
    """HyperNEAT controllers next to the CPPN ones: building a genome's substrate (about 140 CPPN
    queries, once per genome) and querying it on a body (1280 sites; in a study only the actuated
    ones), in microseconds."""
    import numpy as np

    from softcoevo.encoding.hyperneat import build_substrate, decode_hyperneat_controller
    from softcoevo.studyconfig import hyperneat_settings

    mcfg, mgen = evolved_genomes(CFG / "morphology.cfg", n=args.genomes, generations=args.generations, seed=args.seed)
    bodies = [decode_morphology(g, mcfg, "feedforward") for g in mgen]
    active = np.array([3], dtype=np.uint8)
    print(f"{'hyperneat':12s} {'substrate':11s} {'build us':>13s} {'query us/body':>13s} {'actuated us':>12s} "
          f"{'CPPN ctrl us/body':>18s}  genomes")
    for substrate, path in (("standard", CFG / "hyperneat_controller.cfg"), ("authors", CFG / "authors" / "hyperneat_controller.cfg")):
        cfg, gens = evolved_genomes(path, n=args.genomes, generations=args.generations, seed=args.seed + 2)
        s = hyperneat_settings(substrate=substrate)
        t_build = loop_time(lambda g: build_substrate(g, cfg, s), [(g,) for g in gens], args.repeat)
        subs = [build_substrate(g, cfg, s) for g in gens]
        items = [(g, sub, bodies[i % len(bodies)]) for i, (g, sub) in enumerate(zip(gens, subs))]
        t_query = loop_time(lambda g, sub, b: decode_hyperneat_controller(g, cfg, b, s, substrate=sub), items, args.repeat)
        t_active = loop_time(lambda g, sub, b: decode_hyperneat_controller(g, cfg, b, s, substrate=sub, actuated=active),
                             items, args.repeat)
        ccfg, cgen = evolved_genomes(CFG / "controller.cfg", n=args.genomes, generations=args.generations, seed=args.seed + 1)
        t_cppn = loop_time(lambda g, b: decode_controller(g, ccfg, b, "feedforward"),
                           [(g, bodies[i % len(bodies)]) for i, g in enumerate(cgen)], args.repeat)
        print(f"{'hyperneat':12s} {substrate:11s} {t_build:13.1f} {t_query:13.1f} {t_active:12.1f} {t_cppn:18.1f}  {len(gens)}")

if __name__ == "__main__":
    main()
