"""Tests of softcoevo.bodies: loading best.json, published SAMs and .vxa files, and rejecting bad ones."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from softcoevo.bodies import fittest, load_best_json, load_published, load_sam, validate_materials
from softcoevo.canvas import flat_to_xyz, xyz_to_flat
from synthetic_results import body, write_best

SHARED = Path(__file__).parents[1].parent / "shared"
PUBLISHED = SHARED / "published_sams" / "catheters.json"


def test_flat_order_is_x_fastest():
    # hand-made: site (x, y, z) holds x + 20*(y + 8*z); flat index must equal that value
    idx = np.arange(20 * 8 * 8)
    arr = flat_to_xyz(idx, (20, 8, 8))
    assert arr[3, 0, 0] == 3
    assert arr[0, 1, 0] == 20
    assert arr[0, 0, 1] == 160
    assert arr[19, 7, 7] == 1279
    assert np.array_equal(xyz_to_flat(arr), idx)


def test_best_json_round_trip(tmp_path):
    m = write_best(tmp_path / "best.json", method="coevolution", fitness=0.0123, strategy="NF", n=2, seed=4)
    sam = load_best_json(tmp_path / "best.json")
    assert sam.materials.dtype == np.uint8
    assert np.array_equal(sam.materials, m)
    assert sam.offsets.shape == (20, 8, 8)
    assert sam.fitness == 0.0123
    assert sam.label == "coevolution_NF_n2_seed4"
    # the flat list of the file, read back at a hand-picked site
    data = json.loads((tmp_path / "best.json").read_text())
    assert sam.materials[5, 3, 2] == data["materials"][5 + 20 * (3 + 8 * 2)]
    assert sam.offsets[5, 3, 2] == data["phase_offsets"][5 + 20 * (3 + 8 * 2)]
    assert load_sam(tmp_path / "best.json", label="x").label == "x"


def _edit_best(tmp_path: Path, **changes) -> Path:
    write_best(tmp_path / "best.json", method="afpo", fitness=0.004, strategy=None, n=None)
    data = json.loads((tmp_path / "best.json").read_text())
    data.update(changes)
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(data))
    return p


def test_wrong_shape_rejected_naming_file(tmp_path):
    p = _edit_best(tmp_path, dims=[10, 8, 8], materials=[1] * 640, phase_offsets=[0.0] * 640)
    with pytest.raises(ValueError, match=r"bad\.json.*dims \[10, 8, 8\].*expected \[20, 8, 8\]"):
        load_sam(p)
    p = _edit_best(tmp_path, materials=[1] * 1000)
    with pytest.raises(ValueError, match=r"bad\.json.*'materials' has 1000 values, expected 1280"):
        load_sam(p)


def test_unknown_material_rejected_naming_file(tmp_path):
    mats = [1] * 1280
    mats[700] = 7
    p = _edit_best(tmp_path, materials=mats)
    with pytest.raises(ValueError, match=r"bad\.json: unknown material ids \[7\]"):
        load_sam(p)
    mats[700] = 1.5
    p = _edit_best(tmp_path, materials=mats)
    with pytest.raises(ValueError, match=r"bad\.json: material ids must be integers"):
        load_sam(p)


def test_other_bad_files(tmp_path):
    with pytest.raises(FileNotFoundError, match="absent.json"):
        load_sam(tmp_path / "absent.json")
    (tmp_path / "x.json").write_text("{not json")
    with pytest.raises(ValueError, match=r"x\.json: not valid JSON"):
        load_sam(tmp_path / "x.json")
    (tmp_path / "y.json").write_text(json.dumps({"schema": "other"}))
    with pytest.raises(ValueError, match=r"y\.json: key 'schema' is 'other'"):
        load_sam(tmp_path / "y.json")
    with pytest.raises(ValueError, match="unsupported SAM file type"):
        load_sam(tmp_path / "z.txt")
    p = _edit_best(tmp_path, phase_offsets=[float("nan")] * 1280)
    with pytest.raises(ValueError, match="NaN"):
        load_sam(p)


def test_validate_materials_direct():
    with pytest.raises(ValueError, match=r"arg: SAM has shape \(20, 8, 7\)"):
        validate_materials(np.ones((20, 8, 7), dtype=np.uint8), source="arg")
    with pytest.raises(ValueError, match="no voxels"):
        validate_materials(np.zeros((20, 8, 8), dtype=np.uint8), source="arg")
    assert validate_materials(np.full((20, 8, 8), 4), source="arg").dtype == np.uint8


def _published(tmp_path: Path, materials: list) -> Path:
    p = tmp_path / "pub.json"
    p.write_text(json.dumps({"schema": "published_sams/v1", "dims": [20, 8, 8], "sams": {"a": {"label": "A", "materials": materials}}}))
    return p


def test_published_synthetic(tmp_path):
    m = body(seed=3)
    p = _published(tmp_path, xyz_to_flat(m).tolist())
    sam = load_sam(f"{p}#a")
    assert np.array_equal(sam.materials, m) and sam.offsets is None and sam.label == "a"
    assert np.array_equal(load_sam(p).materials, m)  # one entry: no '#entry' needed
    with pytest.raises(ValueError, match=r"no SAM named 'b'; available: \['a'\]"):
        load_published(p, "b")
    bad = xyz_to_flat(m).tolist()
    bad[0] = 9
    with pytest.raises(ValueError, match=r"pub\.json#a: unknown material ids \[9\]"):
        load_sam(f"{_published(tmp_path, bad)}#a")


def test_published_catheter_1():
    if not PUBLISHED.is_file():
        pytest.skip(f"authors' published SAMs not available at {PUBLISHED}")
    sam = load_sam(f"{PUBLISHED}#catheter_1")
    counts = {int(k): int(v) for k, v in zip(*np.unique(sam.materials, return_counts=True))}
    # study-setup.md section 1: 900 voxels, 632 passive, 268 active
    assert counts == {0: 380, 1: 632, 3: 268}
    # the enclosure: the whole outer shell is passive
    shell = np.ones((20, 8, 8), bool)
    shell[1:-1, 1:-1, 1:-1] = False
    assert np.all(sam.materials[shell] == 1)


def test_fittest_picks_highest_fitness(tmp_path):
    paths = []
    for i, f in enumerate([0.003, 0.009, 0.009, 0.001]):
        p = tmp_path / f"r{i}" / "best.json"
        write_best(p, method="coevolution", fitness=f, seed=i)
        paths.append(p)
    best = fittest(paths)
    assert best.fitness == 0.009 and best.source == str(paths[1])  # tie: the first given wins
    with pytest.raises(ValueError, match="no best.json"):
        fittest([])


def test_vxa_round_trip(tmp_path):
    physics = pytest.importorskip("softcoevo.physics")
    if not hasattr(physics, "write_vxa"):
        pytest.skip("softcoevo.physics.write_vxa not available yet")
    m = body(seed=5)
    o = np.random.default_rng(0).uniform(-1, 1, m.shape)
    physics.write_vxa(tmp_path / "b.vxa", m, o)
    sam = load_sam(tmp_path / "b.vxa")
    assert np.array_equal(sam.materials, m)
    assert np.allclose(sam.offsets, o)
    assert sam.label == "b"
