"""`softcoevo simulate`: JSON output of a reference case and of a VXA file, summary line, errors."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from softcoevo.cli import main
from softcoevo.physics import write_vxa

REF_DIR = Path(__file__).parents[1].parent / "shared" / "voxelyze_ref"


def _need(path: Path) -> Path:
    if not path.is_file():
        pytest.skip(f"reference file {path} not found (../shared/voxelyze_ref is absent)")
    return path


@pytest.mark.parametrize("name", ["tiny_4x2x2_bilayer", "authors_neat_fittest"])
def test_json_output_matches_the_reference(tmp_path, name):
    case = _need(REF_DIR / f"{name}.json")
    out = tmp_path / "r.json"
    assert main(["simulate", str(case), "--out", str(out)]) == 0
    doc = json.loads(out.read_text())
    ref = json.loads(case.read_text())["output"]
    assert doc["dt_s"] == ref["dt_s"] and doc["num_steps"] == ref["num_steps"]
    np.testing.assert_array_equal(np.asarray(doc["trace"]), np.asarray(ref["trace"]["rows"]))  # full precision
    assert doc["displacement_z_m"] == pytest.approx(ref["displacement_z_m"]["authors_definition_trace5_minus_trace0"], abs=1e-12)
    rows = np.asarray(doc["trace"])
    assert doc["displacement_yz_m"] == pytest.approx(np.hypot(*(rows[-1, 2:] - rows[0, 2:])), abs=1e-15)
    assert doc["diverged"] is False
    assert doc["free_end_ijk"] == ref["free_end_voxel"]["ijk"]


def test_vxa_input_and_summary_line(tmp_path, capsys):
    m = np.ones((3, 1, 1), np.uint8)
    m[1:] = 3
    path = tmp_path / "c.vxa"
    write_vxa(path, m, np.array([0.0, 0.0, 0.25]).reshape(3, 1, 1))
    assert main(["simulate", str(path)]) == 0
    line = capsys.readouterr().out.strip()
    assert line.count("\n") == 0
    assert "22 steps" in line and "diverged=False" in line and "free end (2, 0, 0)" in line


def test_errors_exit_2_with_a_message(tmp_path, capsys):
    assert main(["simulate", str(tmp_path / "missing.json")]) == 2
    assert "no such file" in capsys.readouterr().err
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"schema": "other"}))
    assert main(["simulate", str(bad)]) == 2
    assert "voxelyze_ref/v1" in capsys.readouterr().err


def test_console_script_runs():
    case = _need(REF_DIR / "tiny_3x1x1_chain.json")
    proc = subprocess.run([sys.executable, "-m", "softcoevo.cli", "simulate", str(case), "--out", "-"],
                          capture_output=True, text=True, check=True)
    doc = json.loads(proc.stdout)
    assert doc["num_steps"] == 22 and len(doc["trace"]) == 6
