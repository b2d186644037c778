"""Bad inputs that used to pass silently (NaN, a plan whose every job fails, paper-size defaults from an
empty file) or crash (KeyError, MemoryError): each now stops with an error naming the problem."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from softcoevo import cli
from softcoevo.physics import PhysicsParams, read_vxa, simulate
from softcoevo.physics.refcase import load_refcase

REPO = Path(__file__).resolve().parents[1]


def _body():
    m = np.ones((4, 2, 2), dtype=np.uint8)
    m[1:3, :, 1] = 3
    return m, np.zeros(m.shape)


@pytest.mark.parametrize(("change", "name"), [
    ({"time_between_traces": 0.0}, "time_between_traces"),
    ({"init_cm_time": 1.0}, "init_cm_time"),
])
def test_settings_that_record_no_trace_are_refused(change, name):
    m, o = _body()
    with pytest.raises(ValueError, match=name):
        simulate(m, o, PhysicsParams.paper().replace(**change))


def test_a_step_beyond_the_stability_limit_is_refused():
    with pytest.raises(ValueError, match="dt_frac must be <= 1"):
        PhysicsParams.paper().replace(dt_frac=40.0)


def test_offsets_beyond_float32_are_refused():
    m, o = _body()
    o[1, 0, 1] = 1e39
    with pytest.raises(ValueError, match=r"phase_offsets must lie within float32 range.*\(1, 0, 1\)"):
        simulate(m, o)


def test_a_body_larger_than_memory_is_refused_with_an_estimate():
    huge = np.broadcast_to(np.ones(1, dtype=np.uint8), (4000, 4000, 4000))  # a view: no memory of its own
    offsets = np.broadcast_to(np.zeros(1), huge.shape)
    with pytest.raises(ValueError, match=r"needs at least [\d.]+ GiB; this machine has [\d.]+ GiB available"):
        simulate(huge, offsets)


def test_a_json_case_without_materials_names_the_key(tmp_path):
    path = tmp_path / "case.json"
    path.write_text(json.dumps({"schema": "voxelyze_ref/v1", "input": {"dims": [2, 1, 1]}}))
    with pytest.raises(ValueError, match="input.materials is missing"):
        load_refcase(path)
    path.write_text(json.dumps({"schema": "voxelyze_ref/v1", "input": {"dims": [100000, 100000, 100000], "materials": [1]}}))
    with pytest.raises(ValueError, match="input.materials must hold"):
        load_refcase(path)


def test_a_vxa_with_absurd_dimensions_names_them(tmp_path):
    path = tmp_path / "big.vxa"
    path.write_text("""<VXA Version="1.0"><VXC><Lattice><Lattice_Dim>0.05</Lattice_Dim></Lattice><Palette><Material>
    <Mechanical><Elastic_Mod>5e6</Elastic_Mod><Density>1e6</Density></Mechanical></Material></Palette>
    <Structure Compression="ASCII_READABLE"><X_Voxels>1000000</X_Voxels><Y_Voxels>1000000</Y_Voxels><Z_Voxels>1</Z_Voxels>
    <Data><Layer><![CDATA[11]]></Layer></Data></Structure></VXC></VXA>""")
    with pytest.raises(ValueError, match="layer 0 has 2 digits, expected X_Voxels \\* Y_Voxels"):
        read_vxa(path)


def test_an_empty_config_file_is_refused(tmp_path, capsys):
    path = tmp_path / "empty.yaml"
    path.write_text("")
    assert cli.main(["coevolve", "--config", str(path), "--strategy", "NF", "--n", "1", "--seed", "0",
                     "--out", str(tmp_path / "run")]) == 2
    assert "the file is empty" in capsys.readouterr().err
    assert not (tmp_path / "run").exists()


def _plan(tmp_path: Path, data: dict) -> subprocess.CompletedProcess:
    for name in ("Snakefile", "workflow", "config", "profiles"):
        (tmp_path / name).symlink_to(REPO / name)
    (tmp_path / "t.yaml").write_text(yaml.safe_dump(data))
    return subprocess.run([sys.executable, "-m", "snakemake", "-n", "--configfile", "t.yaml"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=300, env={**os.environ})


def test_the_plan_refuses_a_nan_diverged_fitness(tmp_path):
    res = _plan(tmp_path, {"coevolution": {"diverged_fitness": float("nan")}})
    assert res.returncode != 0
    assert "coevolution.diverged_fitness': expected a finite number" in res.stdout + res.stderr


def test_the_plan_refuses_an_invalid_neat_file(tmp_path):
    (tmp_path / "bad.cfg").write_text("[NEAT]\npop_size = many\n")
    res = _plan(tmp_path, {"encoding": {"sam_neat_config": "bad.cfg"}})
    assert res.returncode != 0
    assert "encoding.sam_neat_config': 'bad.cfg' is not a valid NEAT config" in res.stdout + res.stderr
