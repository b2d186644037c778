"""`softcoevo simulate CASE [--out FILE]`: run one body (a voxelyze_ref/v1 JSON case or a .vxa file)."""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from softcoevo.physics import SimResult


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the `simulate` subcommand."""
    p = subparsers.add_parser(
        "simulate",
        help="simulate one body from a voxelyze_ref/v1 JSON case or a VXA file",
        description="Simulate one body with the in-process engine. CASE is a voxelyze_ref/v1 JSON case "
        "(its `input` section is used) or a .vxa file. With --out, the result is written as JSON "
        "(dt_s, num_steps, trace rows [t, x, y, z], displacement_z_m, displacement_yz_m, diverged, "
        "free_end_ijk); without it a one-line summary is printed.",
    )
    p.add_argument("case", metavar="CASE", help="voxelyze_ref/v1 JSON case or .vxa file")
    p.add_argument("--out", metavar="FILE", default=None, help="write the result as JSON here ('-' = stdout)")
    add_max_steps_argument(p)
    p.set_defaults(func=run)


MAX_CASE_BYTES = 64 * 2**20
"""The largest case file read (64 MiB; a study body's case is about 100 KB): checked before it is parsed."""


def add_max_steps_argument(p: argparse.ArgumentParser) -> None:
    """--max-steps: the bound on one simulation's engine steps (softcoevo.simbudget)."""
    from softcoevo.simbudget import DEFAULT_MAX_STEPS

    p.add_argument("--max-steps", type=int, default=DEFAULT_MAX_STEPS, metavar="N",
                   help=f"refuse a simulation of more engine steps than N (default {DEFAULT_MAX_STEPS:,}; the "
                   "estimate is printed before it starts, and progress while a long one runs)")


def engine_call(source: str, work):
    """``work()``, an error of the engine (a case it refuses) named by the case file ``source``."""
    try:
        return work()
    except (ValueError, TypeError) as exc:
        if str(exc).startswith(source):
            raise
        raise ValueError(f"{source}: {exc}") from None


def budgeted_simulate(source: str, materials, offsets, params, *, max_steps: int, record_every: int = 0,
                      label: str = "softcoevo simulate"):
    """One simulation of a case, bounded before it starts (softcoevo.simbudget): its steps estimated,
    refused beyond ``max_steps`` with the estimate, a progress line while a long one runs; every error of
    the engine names ``source``."""
    from softcoevo import simbudget
    from softcoevo.physics import simulate

    est = engine_call(source, lambda: simbudget.estimate(materials, offsets, params))
    simbudget.check_steps(est, max_steps=max_steps, source=source, engine_max_steps=params.max_steps)
    return engine_call(source, lambda: simbudget.with_progress(
        lambda: simulate(materials, offsets, params, record_every=record_every), est, label=f"{label}: {source}"))


def _finite_or_none(value: float) -> float | None:
    return float(value) if math.isfinite(value) else None


def result_json(result: SimResult) -> dict:
    """The CLI's JSON document for a result (floats at full double precision; NaN -> null)."""
    return {
        "schema": "softcoevo/simulate/v1",
        "dt_s": result.dt,
        "num_steps": result.num_steps,
        "final_time_s": result.final_time,
        "trace": [[float(v) for v in row] for row in result.trace],
        "displacement_z_m": _finite_or_none(result.displacement_z),
        "displacement_yz_m": _finite_or_none(result.displacement_yz),
        "diverged": bool(result.diverged),
        "free_end_ijk": [int(v) for v in result.free_end_ijk],
    }


def load_case(path: Path):
    """(materials, phase_offsets, params) of a JSON case or a VXA file, its physics checked by the config
    schema's rules (a case may set only what a config may)."""
    from softcoevo.physics import read_vxa
    from softcoevo.physics.refcase import load_refcase
    from softcoevo.studyconfig import check_case_physics

    from softcoevo.stored import open_regular

    if not path.exists() and not path.is_symlink():
        raise FileNotFoundError(f"CASE {path}: no such file")
    fd = open_regular(path, own=False)  # a regular file (a FIFO would block the parser), of a bounded size
    try:
        size = os.fstat(fd).st_size
    finally:
        os.close(fd)
    if size > MAX_CASE_BYTES:
        raise ValueError(f"{path}: {size / 2**20:.1f} MiB, more than the {MAX_CASE_BYTES // 2**20} MiB of any case "
                         "file; refused before parsing it")
    if path.suffix.lower() == ".vxa":
        body = read_vxa(path)
        materials, offsets, params = body.materials, body.phase_offsets, body.params
    else:
        case = load_refcase(path)
        materials, offsets, params = case.materials, case.phase_offsets, case.params
    check_case_physics(params, source=str(path))
    return materials, offsets, params


def run(args: argparse.Namespace) -> int:
    """Simulate args.case; write JSON to args.out or print a summary."""
    from softcoevo.commands._args import check_int_option

    check_int_option("--max-steps", args.max_steps, minimum=1)
    materials, offsets, params = load_case(Path(args.case))
    result = budgeted_simulate(str(args.case), materials, offsets, params, max_steps=args.max_steps)
    doc = result_json(result)
    if args.out is None:
        dz = "nan" if result.diverged else f"{result.displacement_z:.9g}"
        dyz = "nan" if result.diverged else f"{result.displacement_yz:.9g}"
        print(f"{args.case}: {materials.shape[0]}x{materials.shape[1]}x{materials.shape[2]}, "
              f"{result.num_voxels} voxels, dt={result.dt:.9g} s, {result.num_steps} steps, "
              f"displacement_z={dz} m, displacement_yz={dyz} m, diverged={result.diverged}, "
              f"free end {tuple(result.free_end_ijk)}")
    elif args.out == "-":
        json.dump(doc, sys.stdout)
        sys.stdout.write("\n")
    else:
        from softcoevo.runio import atomic_write_text, output_dir

        out = Path(args.out)
        if out.is_dir():
            raise ValueError(f"--out: {str(out)!r} is a directory; name the JSON file to write")
        output_dir(out.parent if str(out.parent) else ".", option="--out's directory")
        atomic_write_text(out, json.dumps(doc) + "\n")
    return 0
