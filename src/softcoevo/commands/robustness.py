"""`softcoevo robustness`: the chosen SAMs under the same K random phase-offset sets."""

from __future__ import annotations

import argparse
import time


def _main(args: argparse.Namespace) -> int:
    from softcoevo.commands._args import load_config_and_threads
    from softcoevo.robustness import choose_arms, draw_offset_sets, simulate_arms, write_outputs

    study, threads = load_config_and_threads(args)
    rob = study.robustness
    arms, notes = choose_arms(args.coevolution, args.afpo, user_sams=args.sam or [], published=rob.published_sams,
                              unverified=args.unverified)
    for note in notes:
        print(f"softcoevo robustness: note: {note}")
    sets = draw_offset_sets(rob.n_controllers, seed=rob.seed)
    t0 = time.perf_counter()
    from softcoevo.physics.presets import reading_from_config
    from softcoevo.physics.readings import UNITS

    reading = reading_from_config(study.section("physics"))
    table = simulate_arms(arms, sets, params=study.physics.params(), threads=threads, reading=reading)
    wall = time.perf_counter() - t0
    paths = write_outputs(args.out, offset_sets=sets, table=table, arms=arms)
    for a in arms:
        sub = table[table["sam"] == a.sam.label]
        if reading.is_paper:
            summary = f"mean displacement_yz {sub['displacement_yz'].mean():.5g} m"
        else:  # the study's reading, and how many sets left the body moving when read
            summary = (f"mean {reading.name} {sub[reading.name].mean():.5g} {UNITS[reading.name]}, "
                       f"{int((~sub['at_rest'] & ~sub['diverged']).sum())} not at rest")
        print(f"softcoevo robustness: {a.sam.label} ({a.role}, {a.sam.source}): {summary}, "
              f"{int(sub['diverged'].sum())} diverged")
    print(f"softcoevo robustness: {len(table)} simulations in {wall:.1f} s on {threads} thread(s); wrote {', '.join(map(str, paths))}")
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("robustness", help="fittest SAMs under the same K random phase-offset sets")
    p.add_argument("--config", required=True, help="study config YAML")
    p.add_argument("--coevolution", nargs="+", default=[], metavar="BEST.json", help="coevolution best.json files; the fittest is tested")
    p.add_argument("--afpo", nargs="+", default=[], metavar="BEST.json", help="AFPO best.json files; the fittest is tested")
    p.add_argument("--sam", action="append", metavar="LABEL=PATH", help="extra SAM (best.json, .vxa or FILE.json#entry); repeatable")
    p.add_argument("--out", required=True, help="output directory, e.g. RESULTS/robustness")
    p.add_argument("--unverified", action="store_true",
                   help="also take best.json files that no run.json vouches for (sams.json and the log say so)")
    p.add_argument("--threads", type=int, default=None, help="simulation threads (default: the config's threads)")
    p.set_defaults(func=_main)
