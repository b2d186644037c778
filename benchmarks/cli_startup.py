"""How long `softcoevo --help` and every subcommand's `--help` take, against `python -c "import numpy"`.

Usage: python benchmarks/cli_startup.py [--rounds 15] [--target 1.5]

Why: the command line is what a user meets first, and the workflow starts it once per job. Its
subcommands register their parsers without importing what their work needs (pandas, scipy, the
engine, matplotlib, plotly load inside the handlers), so a `--help` should cost about as much as
starting Python with numpy. Each round runs every command once in a fresh process, in a rotated
order (interleaved, so that a change in the machine's load falls on every command alike); the
figure is each command's median wall time over the rounds and its ratio to numpy's median. Prints
one line per command and exits 0 (a benchmark, not a test: it reports, it does not fail).
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import time

from softcoevo.cli import COMMANDS


def _entry_point() -> list[str]:
    """The installed console script, as a user runs it; else the module through this interpreter."""
    script = shutil.which("softcoevo")
    return [script] if script else [sys.executable, "-m", "softcoevo.cli"]


def _wall(cmd: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
    return time.perf_counter() - t0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=15, help="fresh processes per command (default 15)")
    parser.add_argument("--target", type=float, default=1.5, help="the ratio to numpy's start to report against")
    args = parser.parse_args()
    entry = _entry_point()
    cases: dict[str, list[str]] = {
        'python -c "import numpy"': [sys.executable, "-c", "import numpy"],
        "softcoevo --help": [*entry, "--help"],
        **{f"softcoevo {name} --help": [*entry, name, "--help"] for name in COMMANDS},
    }
    names = list(cases)
    for cmd in cases.values():  # warm the page cache and the bytecode caches
        _wall(cmd)
    times: dict[str, list[float]] = {name: [] for name in names}
    for r in range(args.rounds):
        order = names[r % len(names):] + names[:r % len(names)]
        for name in order:
            times[name].append(_wall(cases[name]))
    base = statistics.median(times[names[0]])
    width = max(map(len, names))
    print(f"{args.rounds} interleaved rounds; median wall time, ratio to numpy's; target <= {args.target:g}x")
    worst = 0.0
    for name in names:
        med = statistics.median(times[name])
        ratio = med / base
        worst = max(worst, ratio) if name != names[0] else worst
        flag = "" if ratio <= args.target else "  over the target"
        print(f"{name:<{width}}  {med * 1e3:7.1f} ms  {ratio:5.2f}x{flag}")
    print(f"largest ratio of a softcoevo command: {worst:.2f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
