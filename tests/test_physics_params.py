"""softcoevo.physics.params and refcase: the authors' settings and README defaults for absent keys."""

from __future__ import annotations

import json

import numpy as np
import pytest

from softcoevo.physics import Material, PhysicsParams, Region, simulate
from softcoevo.physics.refcase import load_refcase, params_from_physics


def test_paper_settings():
    p = PhysicsParams.paper()
    assert (p.lattice_dim, p.dt_frac, p.bond_damping_z, p.col_damping_z, p.slow_damping_z) == (0.05, 0.9, 1.0, 0.8, 0.01)
    assert p.self_collisions and p.col_system == 3 and p.collision_horizon == 2.0
    assert p.stop_time == 0.07 and p.temp_period == 0.25 and p.time_between_traces == 0.01
    assert p.temp_amplitude == 14.4714242553  # TempAmp 39.4714242553 - TempBase 25
    assert p.fixed_regions[0] == Region((0.0, 0.0, 0.0), (0.01, 1.0, 1.0), 63)
    assert [m.elastic_modulus for m in p.materials] == [5e6, 5e8, 5e6, 5e6]
    assert [m.cte for m in p.materials] == [0.0, 0.0, 0.01, -0.01]
    assert p == PhysicsParams() and hash(p) == hash(PhysicsParams())
    assert p.replace(stop_time=1.0).stop_time == 1.0 and p.stop_time == 0.07


def test_validation_names_the_field():
    with pytest.raises(ValueError, match="elastic_modulus"):
        Material(1, elastic_modulus=0.0)
    with pytest.raises(ValueError, match="duplicate"):
        PhysicsParams(materials=(Material(1), Material(1)))
    with pytest.raises(ValueError, match="dof_fixed"):
        Region(dof_fixed=64)
    with pytest.raises(KeyError, match="9"):
        PhysicsParams.paper().material(9)


def test_refcase_defaults_for_absent_keys(tmp_path):
    """README: absent keys take their documented defaults; fixed_region null means every voxel free."""
    physics = {"stop_time_s": 0.02, "fixed_region": None, "self_collisions_enabled": False,
               "gravity_enabled": True, "gravity_acc_m_s2": -9.81, "floor_enabled": True,
               "temp_amp_xml_TempAmp": 30.0, "temp_base": 25.0}
    p = params_from_physics(physics)
    assert p.fixed_regions == () and p.temp_amplitude == 5.0 and p.dt_frac == 0.9
    assert p.collision_horizon == 2.0 and p.col_system == 3 and p.min_temp_fact == 0.1
    assert p.time_between_traces == 0.01 and p.init_cm_time == 0.0 and p.floor_slope_deg == 0.0
    doc = {"schema": "voxelyze_ref/v1", "case": "c",
           "input": {"dims": [2, 1, 1], "materials": [1, 2], "phase_offsets": [0, 0], "physics": physics}}
    path = tmp_path / "c.json"
    path.write_text(json.dumps(doc))
    case = load_refcase(path)
    assert case.materials.dtype == np.uint8 and case.materials[:, 0, 0].tolist() == [1, 2]
    r = simulate(case.materials, case.phase_offsets, case.params)
    assert r.final_positions[0, 0, 0, 2] < 0.025  # nothing fixed: the body falls onto the floor


def test_refcase_errors(tmp_path):
    path = tmp_path / "x.json"
    path.write_text(json.dumps({"schema": "voxelyze_ref/v1", "input": {"dims": [2, 1, 1], "materials": [1]}}))
    with pytest.raises(ValueError, match="nx\\*ny\\*nz"):
        load_refcase(path)
    path.write_text("{not json")
    with pytest.raises(ValueError, match="not valid JSON"):
        load_refcase(path)
    with pytest.raises(ValueError, match="volume_effects_enabled"):
        params_from_physics({"volume_effects_enabled": True})
