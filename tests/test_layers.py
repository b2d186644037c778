"""The import layers of docs/architecture.md hold: import-linter runs the contract of pyproject.toml
(the doc's picture lists the same layers), a copy of the package with one injected import shows that
the contract catches it (function-level imports included), every module sits in a layer, and no chain
of imports (lazy or type-only ones included) leads back to where it started."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import grimp
import pytest

REPO = Path(__file__).resolve().parents[1]
PYPROJECT = REPO / "pyproject.toml"
ARCHITECTURE = REPO / "docs" / "architecture.md"
PACKAGE = REPO / "src" / "softcoevo"
PROBE = "layerprobe"
"""The copy's package name: the editable install's finder would resolve ``softcoevo`` to the checkout."""


def _linter_options() -> dict:
    return tomllib.loads(PYPROJECT.read_text(encoding="utf-8"))["tool"]["importlinter"]


def _contract() -> dict:
    (contract,) = [c for c in _linter_options()["contracts"] if c["id"] == "layers"]
    return contract


def _normalised(layer: str) -> str:
    return " | ".join(name.strip() for name in layer.split("|"))


def _documented_layers() -> list[str]:
    """The first column of the picture under "## The import layers" in docs/architecture.md, a layer
    continued on the next line when it ends with "|"."""
    section = ARCHITECTURE.read_text(encoding="utf-8").split("## The import layers", 1)[1]
    picture = section.split("```", 2)[1].splitlines()
    rule = next(i for i, line in enumerate(picture) if line.lstrip().startswith("---"))
    width = len(picture[rule].split()[0]) + 1  # the layer column's dashes
    layers: list[str] = []
    for line in picture[rule + 1:]:
        cell = line[:width].strip()
        if not cell:
            continue
        if layers and layers[-1].endswith("|"):
            layers[-1] += " " + cell
        else:
            layers.append(cell)
    return [_normalised(layer) for layer in layers]


def _lint(config: Path, cwd: Path) -> subprocess.CompletedProcess:
    """`lint-imports` on ``config`` in a fresh interpreter (it puts ``cwd`` on its path), no cache."""
    run = "import sys; from importlinter.cli import lint_imports_command; sys.exit(lint_imports_command())"
    env = os.environ | {"COLUMNS": "250"}  # its report is wrapped to the terminal's width
    return subprocess.run([sys.executable, "-c", run, "--no-cache", "--no-logo", str(config)],
                          cwd=cwd, env=env, capture_output=True, text=True, timeout=300)


def _probe_copy(tmp_path: Path, inject: dict[str, str] | None = None) -> Path:
    """The package's sources copied as ``layerprobe`` with ``inject`` (relative file -> code appended),
    and the contract retargeted to it; returns the config file."""
    shutil.copytree(PACKAGE, tmp_path / PROBE, ignore=shutil.ignore_patterns("__pycache__", "*.so", "*.pyd"))
    for path in (tmp_path / PROBE).rglob("*.py"):
        path.write_text(re.sub(r"\bsoftcoevo\b", PROBE, path.read_text(encoding="utf-8")), encoding="utf-8")
    for rel, code in (inject or {}).items():
        path = tmp_path / PROBE / rel
        path.write_text(path.read_text(encoding="utf-8") + code, encoding="utf-8")
    options = {k: v for k, v in _linter_options().items() if k != "contracts"} | {"root_package": PROBE}
    contract = _contract() | {"containers": [PROBE]}
    # JSON spells these strings, booleans and lists of strings as TOML does
    lines = ["[tool.importlinter]", *(f"{k} = {json.dumps(v)}" for k, v in options.items()),
             "[[tool.importlinter.contracts]]", *(f"{k} = {json.dumps(v)}" for k, v in contract.items())]
    config = tmp_path / "pyproject.toml"
    config.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return config


def test_the_layer_contract_is_kept():
    result = _lint(PYPROJECT, REPO)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "1 kept, 0 broken" in result.stdout


def test_the_documented_layers_are_the_contracts():
    documented = _documented_layers()
    assert len(documented) > 10 and "encoding | physics" in documented  # the picture was found and read
    assert documented == [_normalised(layer) for layer in _contract()["layers"]]


def test_the_copy_the_probes_inject_into_keeps_the_contract(tmp_path):
    # without this, a broken probe below could come from the copy rather than from its injected import
    result = _lint(_probe_copy(tmp_path), tmp_path)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "1 kept, 0 broken" in result.stdout


@pytest.mark.parametrize("rel, code, importer, imported", [
    # a lazy upward import: the encoding reaching the config layer again (what hyperneat used to do)
    ("encoding/hyperneat.py", f"\n\ndef _probe():\n    from {PROBE}.studyconfig import load_schema\n    return load_schema\n",
     "encoding.hyperneat", "studyconfig"),
    # the lowest layer importing the command line, at module level
    ("canvas.py", f"\nfrom {PROBE} import cli  # noqa: E402\n", "canvas", "cli"),
    # independent siblings import nothing of each other
    ("canvas.py", f"\n\ndef _probe():\n    from {PROBE} import brief\n    return brief\n", "canvas", "brief"),
])
def test_an_injected_import_breaks_the_contract(tmp_path, rel, code, importer, imported):
    result = _lint(_probe_copy(tmp_path, {rel: code}), tmp_path)
    assert result.returncode == 1, result.stdout + result.stderr
    assert "0 kept, 1 broken" in result.stdout
    assert f"- {PROBE}.{importer} -> {PROBE}.{imported} (l." in result.stdout  # the offending import, with its line


def test_every_module_is_in_a_layer():
    """A module outside every layer would escape the contract: only packages that merely hold modules
    of several layers (their ``__init__`` imports nothing) may stand outside."""
    graph = grimp.build_graph("softcoevo", cache_dir=None)
    layers = [f"softcoevo.{name.strip()}" for layer in _contract()["layers"] for name in re.split(r"[|:]", layer)]

    def covered(module: str) -> bool:
        return any(module == layer or module.startswith(layer + ".") for layer in layers)

    outside = sorted(m for m in graph.modules if not covered(m))
    assert "softcoevo.coevolution" in outside  # the check below is not vacuous
    for module in outside:
        descendants = graph.find_descendants(module)
        assert descendants, f"{module} is in no layer of the contract"
        assert all(covered(d) for d in descendants if d not in outside), f"a module under {module} is in no layer"
        assert graph.find_modules_directly_imported_by(module) <= {"softcoevo"}, f"{module} imports project modules"


def _cycles(graph: grimp.ImportGraph) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.find_modules_directly_imported_by(v):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for module in sorted(graph.modules):
        if module not in index:
            visit(module)
    return found


def test_cycle_finder_finds_a_crafted_cycle():
    graph = grimp.ImportGraph()
    for a, b in (("p.a", "p.b"), ("p.b", "p.c"), ("p.c", "p.a"), ("p.c", "p.d"), ("p.d", "p.e")):
        graph.add_import(importer=a, imported=b)
    assert _cycles(graph) == [["p.a", "p.b", "p.c"]]


def test_no_import_cycle_lazy_and_type_only_imports_included():
    graph = grimp.build_graph("softcoevo", exclude_type_checking_imports=False, cache_dir=None)
    # function-level imports are in the graph: rundriver imports the HyperNEAT decoder only when needed
    assert "softcoevo.encoding.hyperneat" in graph.find_modules_directly_imported_by("softcoevo.rundriver")
    assert _cycles(graph) == []
