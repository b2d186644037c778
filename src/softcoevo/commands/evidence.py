"""`softcoevo evidence`: the tables behind docs/results.md, from published folders (a few simulations)."""

from __future__ import annotations

import argparse
from pathlib import Path


def _main(args: argparse.Namespace) -> int:
    if args.task:
        from softcoevo.taskevidence import write_task_evidence

        for path in write_task_evidence(args.out):
            print(f"softcoevo evidence: wrote {path}")
    if args.task_folder:
        from softcoevo import studyconfig
        from softcoevo.published import MANIFEST, read_manifest
        from softcoevo.taskevidence import write_body_evidence

        for folder in args.task_folder:  # a published folder names its config: its robustness test is read too
            study = studyconfig.load(read_manifest(folder)["config"]) if (Path(folder) / MANIFEST).is_file() else None
            print(f"softcoevo evidence: wrote {write_body_evidence(folder, args.out, study)}")
    if not args.published:
        if not (args.task or args.task_folder):
            raise SystemExit("softcoevo evidence: name --published folders, --task or --task-folder")
        return 0
    from softcoevo import studyconfig
    from softcoevo.evidence import Arm, write_evidence
    from softcoevo.published import read_manifest

    arms = [Arm(Path(f).name, Path(f), studyconfig.load(read_manifest(f)["config"])) for f in args.published]
    reference = Path(args.reference) if args.reference else None
    sams = Path(args.published_sams) if args.published_sams else None
    for path in write_evidence(arms, args.out, reference_dir=reference, published_sams=sams):
        print(f"softcoevo evidence: wrote {path}")
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("evidence", help="tables that explain the published results (docs/results.md)")
    p.add_argument("--task", action="store_true",
                   help="also the bending task's measurements: damping, actuation, rest, beam theory (docs/bend.md)")
    p.add_argument("--task-folder", nargs="+", metavar="FOLDER",
                   help="bending-task folders (e.g. reproduction/bend): every best SAM's readings, anatomy and strain map")
    p.add_argument("--published", nargs="+", metavar="FOLDER",
                   help="published folders, e.g. reproduction/paper reproduction/paper-authors (the first two are compared)")
    p.add_argument("--out", required=True, help="output directory, e.g. reproduction/evidence")
    p.add_argument("--reference", default="../shared/voxelyze_ref",
                   help="the authors' reference cases (their fittest designs); skipped when absent")
    p.add_argument("--published-sams", default="../shared/published_sams/catheters.json",
                   help="the authors' published SAMs; skipped when absent")
    p.set_defaults(func=_main)
