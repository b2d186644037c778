"""Fidelity of the engine against the original program's reference traces (../shared/voxelyze_ref).

MODEL.md states that an implementation following it reproduces every case bit for bit; the
acceptance bar is 1e-8 m on positions, exact dt/step counts and equal collision pair sets.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from softcoevo.physics import simulate
from softcoevo.physics.refcase import load_refcase

REF_DIR = Path(__file__).parents[1].parent / "shared" / "voxelyze_ref"
CASES = sorted(REF_DIR.glob("*.json")) if REF_DIR.is_dir() else []
TOL = 1e-8

pytestmark = pytest.mark.skipif(not CASES, reason=f"reference cases not found in {REF_DIR}")


def _flat_rows(grid: np.ndarray, lattice_index: list[int]) -> np.ndarray:
    """Values of a (nx, ny, nz, ...) grid at the given flat lattice indices."""
    nx, ny, nz = grid.shape[:3]
    flat = grid.transpose(2, 1, 0, *range(3, grid.ndim)).reshape(nx * ny * nz, *grid.shape[3:])
    return flat[np.asarray(lattice_index)]


@pytest.fixture(scope="module", params=[c.stem for c in CASES] or ["none"])
def case_and_result(request):
    case = load_refcase(REF_DIR / f"{request.param}.json")
    return case, simulate(case.materials, case.phase_offsets, case.params)


def test_time_step_and_step_count_exact(case_and_result):
    case, r = case_and_result
    out = case.data["output"]
    assert r.dt == out["dt_s"]
    assert r.optimal_dt == out["optimal_dt_s"]
    assert r.num_steps == out["num_steps"]
    assert r.final_time == out["final_time_s"]
    assert r.num_voxels == out["num_voxels"]
    assert r.num_bonds == out["num_internal_bonds"]


def test_trace_within_tolerance(case_and_result):
    case, r = case_and_result
    ref = np.asarray(case.data["output"]["trace"]["rows"])
    assert r.trace.shape == ref.shape
    np.testing.assert_array_equal(r.trace[:, 0], ref[:, 0])  # row times are exact
    err = np.abs(r.trace - ref).max()
    assert err <= TOL, f"max trace error {err:.3g} m"


def test_fitness_and_free_end(case_and_result):
    case, r = case_and_result
    out = case.data["output"]
    assert abs(r.displacement_z - out["displacement_z_m"]["authors_definition_trace5_minus_trace0"]) <= TOL
    assert list(r.free_end_ijk) == out["free_end_voxel"]["ijk"]
    assert not r.diverged


def test_every_step_and_every_voxel(case_and_result):
    case, r = case_and_result
    out = case.data["output"]
    ps = np.asarray(out["per_step"]["free_end_xyz"])
    assert np.abs(r.free_end_per_step - ps).max() <= TOL
    assert r.collisions_per_step.tolist() == out["per_step"]["num_collision_bonds"]
    allv = out["all_voxels_final"]
    pos = _flat_rows(r.final_positions, allv["lattice_index"])
    assert np.abs(pos - np.asarray(allv["final_pos"])).max() <= TOL
    scales = _flat_rows(r.final_scales, allv["lattice_index"])
    assert np.abs(scales - np.asarray(allv["final_scale"])).max() <= 1e-12
    for sel in out["selected_voxels"]:
        q = _flat_rows(r.final_orientations, [sel["lattice_index"]])[0]
        assert np.abs(q - np.asarray(sel["final_quat_wxyz"])).max() <= 1e-10


def test_collision_pairs_equal(case_and_result):
    case, r = case_and_result
    out = case.data["output"]
    got1 = {tuple(p) for p in r.collision_pairs_step1.tolist()}
    got_end = {tuple(p) for p in r.collision_pairs_final.tolist()}
    assert got1 == {tuple(p) for p in out["collision_bonds_after_step1_lattice_pairs"]}
    assert got_end == {tuple(p) for p in out["collision_bonds_final_lattice_pairs"]}


def test_bit_exact(case_and_result):
    """MODEL.md's claim: the same evaluation order gives the reference numbers to the last bit."""
    case, r = case_and_result
    out = case.data["output"]
    np.testing.assert_array_equal(r.trace, np.asarray(out["trace"]["rows"]))
    allv = out["all_voxels_final"]
    np.testing.assert_array_equal(_flat_rows(r.final_positions, allv["lattice_index"]), np.asarray(allv["final_pos"]))
