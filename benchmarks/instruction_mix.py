"""Where an engine call's instructions go: per function and per kind of instruction, counted by callgrind.

Usage: python benchmarks/instruction_mix.py [--calls N] [--width 4] [--task] [--module SO]

Runs `benchmarks/engine.py --calls N` under `valgrind --tool=callgrind --dump-instr=yes` (2 N + 2
simulate() calls of the two reference cases), disassembles the engine module with `objdump` and
prints, per simulation: the instructions of the engine's busiest functions and of libm, and for the
bond and voxel kernels the share of each kind of instruction (floating-point arithmetic, mask and
blend work, shuffles, gathers, vector loads/stores of the stack (spills) and of the data, integer and
control). Wall time varies on a shared machine; these counts do not.

If `llvm-mca` is installed, it also models the bond kernel's hot path (the instructions executed once
per group of bonds, in address order) on this CPU (`-mcpu=native`): its resource bound and its cycles
per group with perfect caches and branch prediction, an upper limit on what reordering the same
instructions could gain.

With `--task` the calls are bending-task evaluations (config/bend.yaml's physics, 12 s; `engine.py --calls N
--task`: the two reference cases with offsets mod 1 and engine.py's porous body, 3 N + 3 calls), and the counts
are also printed per step (3,747 steps per evaluation). `--module SO` counts another build (engine.py
--module) instead of the installed one.

The function names need the symbols, which nanobind strips from Release builds: install with
    pip install -e . --no-deps --config-settings=cmake.build-type=RelWithDebInfo
(the engine's own -O3 makes the same code; reinstall without the option afterwards). Needs valgrind and objdump; valgrind has no AVX-512, hence --width 4 (AVX2).
"""

from __future__ import annotations

import argparse
import collections
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TASK_STEPS = 3747
"""Steps of one bending-task evaluation (12 s at the study's time step, soft and active voxels)."""
KINDS = ("fp arithmetic", "masks, blends", "shuffles", "gathers", "stack loads/stores", "data loads/stores",
         "register moves", "integer, control")


def kind_of(mnemonic: str, operands: str) -> str:
    """The kind of one x86 instruction (AT&T syntax, as objdump prints it)."""
    m = mnemonic
    if re.match(r"v?(p?gather|gather)", m):
        return "gathers"
    if re.match(r"v?(add|sub|mul|div|sqrt|min|max|fmadd|fmsub)(p|s)[sd]$", m):
        return "fp arithmetic"
    if re.match(r"v?(cmp\w*p[sd]|cmp\w*s[sd]|blend\w*|and\w*p[sd]|or\w*p[sd]|xor\w*p[sd]|p(and|or|xor|andn|cmp\w*|"
                r"test|sll\w*|srl\w*|sra\w*|movmskb)|movmskp[sd]|ptest|testp[sd]|ucomis[sd]|comis[sd])$", m):
        return "masks, blends"
    if re.match(r"v?(perm\w*|shuf\w*|unpck\w*|insert\w*|extract\w*|broadcast\w*|movddup|pmovzx\w*|pmovsx\w*|"
                r"pshuf\w*|punpck\w*|palignr)$", m):
        return "shuffles"
    if re.match(r"v?(mov\w*)$", m) and re.search(r"[xyz]mm", operands):
        if "(" not in operands:
            return "register moves"
        return "stack loads/stores" if re.search(r"\((%rsp|%rbp)", operands) else "data loads/stores"
    return "integer, control"


def disassemble(so: Path) -> dict[int, tuple[str, str, str]]:
    """address -> (function, mnemonic, operands) for every instruction of `so`."""
    out = subprocess.run(["objdump", "-d", "-C", "--no-show-raw-insn", str(so)], check=True, capture_output=True,
                         text=True).stdout
    table, func = {}, "?"
    for line in out.splitlines():
        head = re.match(r"^([0-9a-f]+) <(.*)>:", line)
        if head:
            func = head.group(2)
            continue
        ins = re.match(r"^\s+([0-9a-f]+):\s+(\S+)\s*(.*)", line)
        if ins:
            table[int(ins.group(1), 16)] = (func, ins.group(2), re.sub(r"\s*#.*$", "", ins.group(3)))
    return table


def instruction_costs(callgrind_out: Path, objects: tuple[str, ...]) -> dict[str, collections.Counter]:
    """Per object (matched by substring) the instructions executed at each address (--dump-instr=yes)."""
    names: dict[str, str] = {}
    costs = {o: collections.Counter() for o in objects}
    current, addr, skip = None, 0, False
    for line in callgrind_out.open():
        c = line[0]
        if c.isdigit() or c in "+-*":
            fields = line.split()
            tok = fields[0]
            addr = addr if tok == "*" else (addr + int(tok, 0) if tok[0] in "+-" else int(tok, 0))
            if skip:  # the inclusive cost of a call, counted in the callee
                skip = False
            elif current is not None and len(fields) >= 3:
                costs[current][addr] += int(fields[2])
            continue
        if line.startswith(("ob=", "cob=")):
            m = re.match(r"c?ob=\((\d+)\)\s*(.*)", line.strip())
            if m.group(2):
                names[m.group(1)] = m.group(2)
            if line.startswith("ob="):
                name = names.get(m.group(1), "")
                current = next((o for o in objects if o in name), None)
        elif line.startswith("calls="):
            skip = True
    return costs


def hot_path(cost: collections.Counter, table: dict, func_part: str) -> tuple[list[str], int]:
    """The instructions of `func_part` executed as often as its most frequent count (once per group of
    bonds), in address order, without jumps and calls: the block llvm-mca models."""
    counts = collections.Counter(c for a, c in cost.items() if func_part in table[a][0])
    per_group = counts.most_common(1)[0][0]
    lines = []
    for a in sorted(cost):
        func, mn, ops = table[a]
        if func_part in func and cost[a] == per_group and not re.match(r"(j\w+|call|ret|push|pop|nop\w*|endbr64)$", mn):
            target = re.sub(r"\s*<.*>$", "", ops)
            lines.append(f"{mn} {target}".strip())
    return lines, per_group


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=20, help="simulate() calls per reference case (plus one warm-up)")
    parser.add_argument("--width", default="4", help="VOXSIM_SIMD for the run (valgrind has no AVX-512)")
    parser.add_argument("--task", action="store_true", help="bending-task evaluations instead of the paper's runs")
    parser.add_argument("--module", type=Path, default=None, help="another build of the engine module to count")
    args = parser.parse_args(argv)
    for tool in ("valgrind", "objdump"):
        if shutil.which(tool) is None:
            print(f"{tool} not found", file=sys.stderr)
            return 1
    if args.module is None:
        from softcoevo import _voxsim  # the installed engine module, the one engine.py loads

        so = Path(_voxsim.__file__)
    else:
        so = args.module.resolve()
    table = disassemble(so)
    if not any("bond_kernel" in f for f, _, _ in table.values()):
        print(f"{so} has no symbols: pip install -e . --no-deps --config-settings=cmake.build-type=RelWithDebInfo",
              file=sys.stderr)
        return 1
    sims = (3 if args.task else 2) * (args.calls + 1)
    extra = (["--task"] if args.task else []) + (["--module", str(so)] if args.module is not None else [])
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "callgrind.out"
        env = dict(os.environ, VOXSIM_SIMD=args.width)
        python = os.path.realpath(sys.executable)  # not a launcher script: valgrind must see the interpreter
        subprocess.run(["valgrind", "--tool=callgrind", "--dump-instr=yes", f"--callgrind-out-file={out}", python,
                        str(ROOT / "benchmarks" / "engine.py"), "--calls", str(args.calls), *extra], check=True, env=env,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        costs = instruction_costs(out, (so.name, "libm.so"))
    engine, libm = costs[so.name], costs["libm.so"]
    total = sum(engine.values()) + sum(libm.values())
    what = "bending-task evaluations" if args.task else "reference-case calls"
    print(f"{so.name}, VOXSIM_SIMD={args.width}: {total / sims / 1e6:.2f} M instructions per simulation "
          f"(engine module and libm, the mean of {sims} {what})" +
          (f"; {total / sims / TASK_STEPS / 1e3:.0f} k per step" if args.task else ""))
    per_func = collections.Counter()
    for a, c in engine.items():
        per_func[table[a][0]] += c
    for func, c in per_func.most_common(8):
        name = re.sub(r"[(].*$", "", func.replace("(anonymous namespace)::", ""))
        print(f"  {c / sims / 1e6:6.2f} M  {c / total:6.1%}  {name}")
    print(f"  {sum(libm.values()) / sims / 1e6:6.2f} M  {sum(libm.values()) / total:6.1%}  libm (acos, sin, cos, ...)")
    for part in ("bond_kernel", "voxel_kernel"):
        kinds = collections.Counter()
        for a, c in engine.items():
            func, mn, ops = table[a]
            if part in func:
                kinds[kind_of(mn, ops)] += c
        n = sum(kinds.values())
        print(f"{part}: {n / sims / 1e6:.2f} M per simulation; " +
              ", ".join(f"{k} {kinds[k] / n:.0%}" for k in KINDS))
    if shutil.which("llvm-mca"):
        block, per_group = hot_path(engine, table, "bond_kernel")
        groups = per_group / sims
        mca = subprocess.run(["llvm-mca", "-mcpu=native", "-iterations=200"], input="\n".join(block) + "\n",
                             capture_output=True, text=True)
        fields = dict(re.findall(r"^(Total Cycles|Block RThroughput|IPC):\s+([\d.]+)", mca.stdout, re.M))
        if fields:
            per_kernel = sum(c for a, c in engine.items() if "bond_kernel" in table[a][0]) / per_group
            print(f"bond kernel hot path (llvm-mca -mcpu=native, perfect caches and prediction): {len(block)} of "
                  f"{per_kernel:.0f} instructions per group of bonds ({groups:.0f} groups per simulation); "
                  f"{float(fields['Total Cycles']) / 200:.0f} cycles per group (IPC {fields['IPC']}), resource "
                  f"bound {fields['Block RThroughput']} cycles")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
