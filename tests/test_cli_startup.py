"""`softcoevo --help` and every subcommand's `--help` load no heavy library: the commands register their
parsers without importing what their work needs (the speed itself is benchmarks/cli_startup.py's, not a
test's). Checked in a fresh interpreter, whose sys.modules says what the help loaded."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from softcoevo.cli import COMMANDS

HEAVY = ("numpy", "pandas", "scipy", "matplotlib", "plotly", "jsonschema", "yaml", "neat", "statsmodels",
         "scikit_posthocs", "softcoevo.physics", "softcoevo.stats")
"""Libraries (and the project's modules that load them) that no `--help` needs."""

_PROBE = """
import contextlib, io, json, sys
from softcoevo.cli import main
code = None
with contextlib.redirect_stdout(io.StringIO()) as out:
    try:
        main(sys.argv[1:])
    except SystemExit as exc:
        code = exc.code
print(json.dumps({"code": code, "help": out.getvalue(), "modules": sorted(sys.modules)}))
"""


def _help(*argv: str) -> dict:
    done = subprocess.run([sys.executable, "-c", _PROBE, *argv, "--help"], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


def _heavy(modules: list[str]) -> list[str]:
    return [m for m in modules if any(m == h or m.startswith(h + ".") for h in HEAVY)]


def test_the_top_level_help_lists_every_command_and_loads_no_heavy_library():
    result = _help()
    assert result["code"] == 0
    for name in COMMANDS:
        assert name in result["help"]
    assert _heavy(result["modules"]) == []


@pytest.mark.parametrize("name", list(COMMANDS))
def test_a_subcommands_help_loads_no_heavy_library(name):
    result = _help(name)
    assert result["code"] == 0
    assert f"usage: softcoevo {name}" in result["help"]
    assert _heavy(result["modules"]) == []


def test_the_probe_sees_a_heavy_import():
    """The check is not vacuous: running a command that needs numpy does load it in the same probe."""
    done = subprocess.run([sys.executable, "-c", _PROBE.replace("main(sys.argv[1:])", "import numpy")],
                          capture_output=True, text=True, timeout=120)
    assert "numpy" in _heavy(json.loads(done.stdout)["modules"])
