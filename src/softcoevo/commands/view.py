"""`softcoevo view SOURCE --out FILE.html`: an interactive, offline 3-D page of a SAM and its simulated motion."""

from __future__ import annotations

import argparse
import time

from softcoevo.layout import VIEWER_METHODS


def _main(args: argparse.Namespace) -> int:
    import dataclasses

    from softcoevo import simbudget
    from softcoevo.commands._args import check_int_option
    from softcoevo.commands.simulate import engine_call
    from softcoevo.viewer.motion import INT32_LIMIT, compare_params, simulate_motion
    from softcoevo.viewer.page import write_viewer
    from softcoevo.viewer.source import resolve

    if not str(args.out).lower().endswith((".html", ".htm")):
        raise ValueError(f"--out: {args.out!r} must name an .html file")
    check_int_option("--record-every", args.record_every, minimum=1, maximum=INT32_LIMIT - 1)
    check_int_option("--max-steps", args.max_steps, minimum=1)
    t0 = time.perf_counter()
    view = resolve(args.source, config=args.config, method=args.method, unverified=args.unverified)
    runs = [(view.params, args.label or "source physics")]
    for spec in args.compare or []:
        runs.append((compare_params(view.params, spec), spec))
    motions, notes = [], list(view.notes)
    for params, label in runs:  # each bounded before it starts (softcoevo.simbudget)
        est = engine_call(view.source, lambda: simbudget.estimate(view.materials, view.offsets, params))
        simbudget.check_steps(est, max_steps=args.max_steps, source=view.source, engine_max_steps=params.max_steps)
        every = simbudget.frames_every(est.steps, record_every=args.record_every, voxels=est.voxels, runs=len(runs))
        if every != args.record_every:
            notes.append(f"[{label}] {est.steps:,} steps: a frame every {every} steps (the page holds at most "
                         f"{simbudget.MAX_PAGE_FRAMES} frames a run)")
        motions.append(engine_call(view.source, lambda: simbudget.with_progress(
            lambda: simulate_motion(view.materials, view.offsets, params, label=label, record_every=every,
                                    reading=view.reading),
            est, label=f"softcoevo view: {view.label} [{label}]")))
    view = dataclasses.replace(view, notes=tuple(notes))
    facts = write_viewer(args.out, view, motions)
    total = time.perf_counter() - t0
    for m in motions:
        rise = "diverged" if m.diverged else _reading_words(m, view.reading)
        print(f"softcoevo view: {view.label} [{m.label}]: {len(m.times)} frames every {m.record_every} step(s) "
              f"of {m.dt:.4g} s, {rise}")
    print(f"softcoevo view: wrote {args.out} ({facts['bytes'] / 1e6:.2f} MB, page {facts['seconds']:.2f} s, "
          f"{total:.2f} s in all)")
    return 0


def _reading_words(motion, reading) -> str:
    """The one-line summary's reading: the paper's corner rise as before, else the study's reading and rest."""
    if reading.is_paper:
        return f"free-end rise {1000 * motion.displacement_z:.4f} mm"
    from softcoevo.physics.readings import UNITS
    from softcoevo.viewer.page import shown

    rest = "" if motion.at_rest is None else ("; at rest" if motion.at_rest else "; NOT at rest")
    return f"{reading.name} {shown(motion.readings[reading.name], UNITS[reading.name])}{rest}"


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "view", help="interactive 3-D page (HTML, offline) of a SAM and its motion",
        description="Write one self-contained HTML page (plotly.js embedded) that shows a SAM in 3-D, coloured "
        "by material or by phase offset, with the passive voxels opaque, translucent or hidden, the empty sites "
        "on demand and slices along x, y and z, and plays its simulated motion (every voxel's position from the "
        "engine, the free end and its rise marked). SOURCE is a best.json (plain or .gz), a run directory, a "
        "results directory or published folder (its fittest SAM of --method), a .vxa, a voxelyze_ref/v1 JSON "
        "case or FILE.json#entry of a published_sams/v1 file; several best.json files or run directories mean "
        "the fittest of them.",
    )
    p.add_argument("source", nargs="+", metavar="SOURCE", help="best.json, run/results directory, .vxa or JSON case")
    p.add_argument("--out", required=True, metavar="FILE.html", help="the page to write")
    p.add_argument("--config", default=None,
                   help="study config whose physics to simulate in (default: the source's own, else the paper's)")
    p.add_argument("--method", choices=VIEWER_METHODS, default="coevolution",
                   help="which method's fittest SAM a results directory shows (default: coevolution, of robustness.strategy)")
    p.add_argument("--compare", action="append", metavar="KEY=VALUE[,...]",
                   help="a second run side by side with these physics changes, e.g. self_collisions=off, or in an "
                   "environment preset, e.g. preset=bench (repeatable)")
    p.add_argument("--label", default=None, help="name of the first run on the page (default: 'source physics')")
    p.add_argument("--record-every", type=int, default=1, metavar="K",
                   help="a frame every K engine steps (default 1: every step; more where the page would hold more "
                   "than its bound of frames)")
    p.add_argument("--unverified", action="store_true",
                   help="also show a best.json that no run.json vouches for (the page says so)")
    from softcoevo.commands.simulate import add_max_steps_argument

    add_max_steps_argument(p)
    p.set_defaults(func=_main)
