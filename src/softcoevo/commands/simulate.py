"""`softcoevo simulate CASE [--out FILE]`: run one body (a voxelyze_ref/v1 JSON case or a .vxa file)."""

from __future__ import annotations

import argparse
import json
import math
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
    p.set_defaults(func=run)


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

    if not path.is_file():
        raise FileNotFoundError(f"CASE {path}: no such file")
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
    from softcoevo.physics import simulate  # the engine: only when the command runs

    materials, offsets, params = load_case(Path(args.case))
    result = simulate(materials, offsets, params)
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
