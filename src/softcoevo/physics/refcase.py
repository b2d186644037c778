"""Loading `voxelyze_ref/v1` reference cases (../shared/voxelyze_ref/README.md) into engine inputs.

Every `input.physics` key is read with the README's default when absent, so that cases other than
the visible ones (gravity, floor, other materials, no fixed region) run through the same path.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from softcoevo.canvas import flat_to_xyz
from softcoevo.errors import naming_file
from softcoevo.physics.params import Material, PhysicsParams, Region

__all__ = ["RefCase", "load_refcase", "params_from_physics", "body_from_input"]

SCHEMA = "voxelyze_ref/v1"


@dataclass(frozen=True)
class RefCase:
    """A reference case: engine inputs plus the raw JSON (its `output` is the reference)."""

    name: str
    materials: np.ndarray  # uint8 (nx, ny, nz)
    phase_offsets: np.ndarray  # float64 (nx, ny, nz), cycles
    params: PhysicsParams
    data: dict


def _num(physics: dict, key: str, default: float | None, where: str) -> float:
    value = physics.get(key, default)
    if value is None:
        raise ValueError(f"{where}: input.physics.{key} is missing and has no default")
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"{where}: input.physics.{key} must be a finite number, got {value!r}")
    return float(value)


def _flag(physics: dict, key: str, default: bool, where: str) -> bool:
    value = physics.get(key, default)
    if isinstance(value, (bool, int)) and value in (0, 1):
        return bool(value)
    raise ValueError(f"{where}: input.physics.{key} must be a bool, got {value!r}")


def _text(physics: dict, key: str, default: str, where: str) -> str:
    value = physics.get(key, default)
    if not isinstance(value, str):
        raise ValueError(f"{where}: input.physics.{key} must be a string, got {value!r}")
    return value


def _region(obj: dict, where: str) -> Region:
    box = obj["box_fraction_of_workspace"]
    lo = tuple(float(box[a][0]) for a in "xyz")
    hi = tuple(float(box[a][1]) for a in "xyz")
    return Region(lo, tuple(h - l for l, h in zip(lo, hi)), int(obj.get("dof_fixed", 0)))


def params_from_physics(physics: dict, *, where: str = "case") -> PhysicsParams:
    """PhysicsParams for an `input.physics` object (README defaults for absent keys)."""
    base = PhysicsParams.paper()
    if not isinstance(physics, dict):
        raise ValueError(f"{where}: input.physics must be an object, got {type(physics).__name__}")
    for key in ("volume_effects_enabled", "max_velocity_limit_enabled", "blending_enabled", "fluid_environment"):
        if physics.get(key, False):
            raise ValueError(f"{where}: input.physics.{key} is true; that feature is outside the model (MODEL.md 12)")
    temp_base = _num(physics, "temp_base", base.temp_base, where)
    if "temp_amplitude_used" in physics:
        amplitude = _num(physics, "temp_amplitude_used", None, where)
    elif "temp_amp_xml_TempAmp" in physics:
        amplitude = _num(physics, "temp_amp_xml_TempAmp", None, where) - temp_base
    else:
        amplitude = 0.0
    stop = physics.get("stop_condition", "")
    if stop and "time" not in str(stop):
        raise ValueError(f"{where}: input.physics.stop_condition {stop!r}: only a simulated-time stop is supported")
    mats_raw = physics.get("materials")
    if mats_raw is None:
        materials = base.materials
    else:
        materials = tuple(
            Material(
                int(k), str(m.get("name", "")), float(m["E_Pa"]), float(m["density_kg_m3"]),
                float(m.get("poisson", 0.35)), float(m.get("CTE", 0.0)), float(m.get("u_static", 1.0)),
                float(m.get("u_dynamic", 0.5)),
            )
            for k, m in sorted(mats_raw.items(), key=lambda kv: int(kv[0]))
        )
        for k, m in mats_raw.items():
            if str(m.get("model", "linear")) != "linear":
                raise ValueError(f"{where}: material {k} model {m.get('model')!r}: only 'linear' is supported")
    regions = []
    if "fixed_region" in physics:
        if physics["fixed_region"] is not None:
            regions.append(_region(physics["fixed_region"], where))
    else:
        regions.append(base.fixed_regions[0])
    if physics.get("free_end_region") is not None:
        regions.append(_region(physics["free_end_region"], where))
    return PhysicsParams(
        lattice_dim=_num(physics, "lattice_dim_m", 0.05, where),
        dt_frac=_num(physics, "dt_frac", 0.9, where),
        bond_damping_z=_num(physics, "bond_damping_z", base.bond_damping_z, where),
        col_damping_z=_num(physics, "col_damping_z", base.col_damping_z, where),
        slow_damping_z=_num(physics, "slow_damping_z", base.slow_damping_z, where),
        self_collisions=_flag(physics, "self_collisions_enabled", base.self_collisions, where),
        col_system=int(_num(physics, "col_system", 3, where)),
        collision_horizon=_num(physics, "collision_horizon", 2.0, where),
        contact_model=_text(physics, "contact_model", "original", where),
        stop_time=_num(physics, "stop_time_s", base.stop_time, where),
        init_cm_time=_num(physics, "init_cm_time_s", 0.0, where),
        actuation_start_time=_num(physics, "actuation_start_time_s", 0.0, where),
        temp_enabled=_flag(physics, "temp_enabled", True, where),
        temp_base=temp_base,
        temp_amplitude=amplitude,
        temp_period=_num(physics, "temp_period_s", base.temp_period, where),
        min_temp_fact=_num(physics, "min_temp_fact", 0.1, where),
        time_between_traces=_num(physics, "time_between_traces_s", 0.01, where),
        gravity_enabled=_flag(physics, "gravity_enabled", False, where),
        gravity_acc=_num(physics, "gravity_acc_m_s2", 0.0, where),
        floor_enabled=_flag(physics, "floor_enabled", False, where),
        floor_slope_deg=_num(physics, "floor_slope_deg", 0.0, where),
        fluid_viscosity=_num(physics, "fluid_viscosity_Pa_s", 0.0, where),
        fluid_density=_num(physics, "fluid_density_kg_m3", 0.0, where),
        fluid_drag_coefficient=_num(physics, "fluid_drag_coefficient", 0.0, where),
        expand_only=_flag(physics, "expand_only", False, where),
        contract_only=_flag(physics, "contract_only", False, where),
        fixed_regions=tuple(regions),
        materials=materials,
    )


def body_from_input(inp: dict, *, where: str = "case") -> tuple[np.ndarray, np.ndarray]:
    """(materials, phase_offsets) arrays indexed [x, y, z] from an `input` object."""
    dims = inp.get("dims")
    whole = (isinstance(dims, list) and len(dims) == 3
             and all(not isinstance(d, bool) and isinstance(d, (int, float)) and math.isfinite(d) and d == int(d) for d in dims))
    if not whole:
        raise ValueError(f"{where}: input.dims must be three whole numbers [nx, ny, nz], got {dims!r}")
    nx, ny, nz = (int(d) for d in dims)
    if min(nx, ny, nz) <= 0:
        raise ValueError(f"{where}: input.dims must be positive, got {[nx, ny, nz]}")
    n = nx * ny * nz
    if "materials" not in inp:
        raise ValueError(f"{where}: input.materials is missing (a flat list of nx*ny*nz material ids)")
    mats = np.asarray(inp["materials"])
    if mats.shape != (n,):  # before building default offsets: the dims may be absurd
        raise ValueError(f"{where}: input.materials must hold nx*ny*nz = {n} values, got {mats.shape}")
    offs = np.asarray(inp.get("phase_offsets", np.zeros(n)), dtype=np.float64)
    if mats.shape != (n,) or offs.shape != (n,):
        raise ValueError(f"{where}: input.materials and input.phase_offsets must hold nx*ny*nz = {n} values, "
                         f"got {mats.shape} and {offs.shape}")
    if mats.size and (mats.min() < 0 or mats.max() > 255 or not np.all(mats == np.round(mats))):
        raise ValueError(f"{where}: input.materials must be integer ids in 0..255")
    materials = flat_to_xyz(mats.astype(np.uint8), (nx, ny, nz)).copy()
    offsets = flat_to_xyz(offs, (nx, ny, nz)).copy()
    return materials, offsets


def load_refcase(path: str | Path) -> RefCase:
    """Read a `voxelyze_ref/v1` JSON case (errors name the file and the bad key; any malformed content is an
    InputFileError naming the file)."""
    path = Path(path)
    with naming_file(path, what="case file"):
        return _load_refcase(path)


def _load_refcase(path: Path) -> RefCase:
    try:
        data = json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not valid JSON ({exc})") from exc
    if not isinstance(data, dict) or data.get("schema") != SCHEMA:
        raise ValueError(f"{path}: expected schema {SCHEMA!r}, got {data.get('schema') if isinstance(data, dict) else data!r}")
    if "input" not in data:
        raise ValueError(f"{path}: missing key 'input'")
    inp = data["input"]
    materials, offsets = body_from_input(inp, where=str(path))
    params = params_from_physics(inp.get("physics", {}), where=str(path))
    return RefCase(str(data.get("case", path.stem)), materials, offsets, params, data)
