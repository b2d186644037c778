"""Model parameters of the Voxelyze-model engine (MODEL.md sections 1-3, 5-9).

One frozen dataclass holds every parameter that changes a simulation, so that a result is fully
determined by (materials, phase_offsets, PhysicsParams) and parameters can be hashed and cached.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

from softcoevo import canvas


@dataclass(frozen=True)
class Material:
    """One palette entry (linear material, MatModel 0). `id` is the digit used in the body."""

    id: int
    name: str = ""
    elastic_modulus: float = 5e6  # Pa; the engine stores it as float32
    density: float = 1e6  # kg/m^3
    poisson: float = 0.35
    cte: float = 0.0  # 1/K
    mu_static: float = 1.0
    mu_dynamic: float = 0.5

    def __post_init__(self) -> None:
        if not isinstance(self.id, int) or isinstance(self.id, bool) or not 1 <= self.id <= 255:
            raise ValueError(f"Material.id must be an int in 1..255, got {self.id!r}")
        for name in ("elastic_modulus", "density"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"Material {self.id}: {name} must be a positive finite number, got {value!r}")
        for name in ("poisson", "cte", "mu_static", "mu_dynamic"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value)):
                raise ValueError(f"Material {self.id}: {name} must be a finite number, got {value!r}")
        if self.poisson < 0:
            raise ValueError(f"Material {self.id}: poisson must be >= 0, got {self.poisson!r}")


@dataclass(frozen=True)
class Region:
    """A boundary region: box corner and size in fractions of the workspace, and its fixed DOF bits.

    Bits of `dof_fixed`: 1 x, 2 y, 4 z, 8 rx, 16 ry, 32 rz (63 = fully fixed). Prescribed
    displacements, forces and torques are zero (the only case MODEL.md covers).
    """

    corner: tuple[float, float, float] = (0.0, 0.0, 0.0)
    size: tuple[float, float, float] = (0.01, 1.0, 1.0)
    dof_fixed: int = 63

    def __post_init__(self) -> None:
        for name in ("corner", "size"):
            value = getattr(self, name)
            if len(value) != 3 or not all(isinstance(v, (int, float)) and math.isfinite(v) for v in value):
                raise ValueError(f"Region.{name} must be three finite numbers, got {value!r}")
            object.__setattr__(self, name, tuple(float(v) for v in value))
        if not isinstance(self.dof_fixed, int) or not 0 <= self.dof_fixed <= 63:
            raise ValueError(f"Region.dof_fixed must be an int bit mask in 0..63, got {self.dof_fixed!r}")


def _paper_materials() -> tuple[Material, ...]:
    return (
        Material(canvas.PASSIVE_SOFT, "Passive_Soft", 5e6, 1e6, 0.35, 0.0, 1.0, 0.5),
        Material(canvas.PASSIVE_HARD, "Passive_Hard", 5e8, 1e6, 0.35, 0.0, 1.0, 0.5),
        Material(canvas.ACTIVE_PLUS, "Active_+", 5e6, 1e6, 0.35, 0.01, 1.0, 0.5),
        Material(canvas.ACTIVE_MINUS, "Active_-", 5e6, 1e6, 0.35, -0.01, 1.0, 0.5),
    )


def _paper_regions() -> tuple[Region, ...]:
    return (
        Region((0.0, 0.0, 0.0), (0.01, 1.0, 1.0), 63),  # clamps the x = 0 layer
        Region((0.99, 0.0, 0.0), (0.01, 1.0, 1.0), 0),  # the authors' second region: no effect
    )


CONTACT_MODELS = ("original", "voxelyze2")
"""Self-collision contact laws, in the engine's numbering: the original program's (MODEL.md 8) and the
later Voxelyze engines' (Voxelyze 2, voxcraft-sim: docs/contact.md)."""


@dataclass(frozen=True)
class PhysicsParams:
    """Every parameter of the model. The defaults are the authors' settings (`paper()`).

    Times are seconds, lengths metres. `temp_amplitude` is the amplitude the engine uses
    (for the authors' VXA files TempAmp - TempBase = 14.4714242553). `gravity_acc` is m/s^2,
    negative = down; it is 0.0 in the authors' files, so set it (e.g. -9.81) when enabling gravity.
    `contact_model` is the self-collision law (one of CONTACT_MODELS; the original's by default).
    `max_steps` is a safety bound of this engine (not of the model): a run needing more steps
    is refused with ValueError instead of running for ever.
    """

    lattice_dim: float = 0.05
    dt_frac: float = 0.9
    bond_damping_z: float = 1.0
    col_damping_z: float = 0.8
    slow_damping_z: float = 0.01
    self_collisions: bool = True
    col_system: int = 3
    collision_horizon: float = 2.0
    contact_model: str = "original"
    stop_time: float = 0.07
    init_cm_time: float = 0.0
    actuation_start_time: float = 0.0
    temp_enabled: bool = True
    temp_base: float = 25.0
    temp_amplitude: float = 14.4714242553
    temp_period: float = 0.25
    min_temp_fact: float = 0.1
    time_between_traces: float = 0.01
    gravity_enabled: bool = False
    gravity_acc: float = 0.0
    floor_enabled: bool = False
    floor_slope_deg: float = 0.0
    expand_only: bool = False
    contract_only: bool = False
    fixed_regions: tuple[Region, ...] = field(default_factory=_paper_regions)
    materials: tuple[Material, ...] = field(default_factory=_paper_materials)
    max_steps: int = 100_000_000
    fluid_viscosity: float = 0.0  # Pa s: linear (Stokes-like) drag of a fluid at rest (docs/environment.md)
    fluid_density: float = 0.0  # kg/m^3: with fluid_drag_coefficient, the quadratic drag
    fluid_drag_coefficient: float = 0.0  # Cd of the quadratic term (1.05 for a cube face-on)
    # Held actuation (our extensions, docs/bend.md; 0 = off, the model's bits unchanged): the actuation
    # rises as (1 - cos(pi t / actuation_ramp_time)) / 2 over actuation_ramp_time; with rest_speed > 0 the run
    # ends once every voxel has been slower than rest_speed (m/s) for rest_window seconds, past the ramp.
    actuation_ramp_time: float = 0.0
    rest_speed: float = 0.0
    rest_window: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "fixed_regions", tuple(self.fixed_regions))
        object.__setattr__(self, "materials", tuple(self.materials))
        positive = ("lattice_dim", "dt_frac", "stop_time", "temp_period", "collision_horizon")
        finite = ("actuation_ramp_time", "rest_speed", "rest_window", "fluid_viscosity", "fluid_density", "fluid_drag_coefficient", "bond_damping_z", "col_damping_z", "slow_damping_z", "init_cm_time",
                  "actuation_start_time", "temp_base", "temp_amplitude", "min_temp_fact",
                  "time_between_traces", "gravity_acc", "floor_slope_deg")
        for name in positive + finite:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise TypeError(f"PhysicsParams.{name} must be a number, got {type(value).__name__} {value!r}")
            if not math.isfinite(value):
                raise ValueError(f"PhysicsParams.{name} must be finite, got {value!r}")
            if name in positive and not value > 0:
                raise ValueError(f"PhysicsParams.{name} must be > 0, got {value!r}")
        for name in ("self_collisions", "temp_enabled", "gravity_enabled", "floor_enabled", "expand_only",
                     "contract_only"):
            if not isinstance(getattr(self, name), bool):
                raise TypeError(f"PhysicsParams.{name} must be a bool, got {getattr(self, name)!r}")
        if not isinstance(self.col_system, int) or isinstance(self.col_system, bool) or not 0 <= self.col_system <= 3:
            raise ValueError(f"PhysicsParams.col_system must be 0, 1, 2 or 3, got {self.col_system!r}")
        if self.contact_model not in CONTACT_MODELS:
            raise ValueError(f"PhysicsParams.contact_model must be one of {', '.join(CONTACT_MODELS)}, "
                             f"got {self.contact_model!r}")
        if not isinstance(self.max_steps, int) or self.max_steps < 1:
            raise ValueError(f"PhysicsParams.max_steps must be a positive int, got {self.max_steps!r}")
        if self.init_cm_time < 0 or self.actuation_start_time < 0:
            raise ValueError("PhysicsParams.init_cm_time and actuation_start_time must be >= 0")
        if self.time_between_traces < 0:
            raise ValueError(f"PhysicsParams.time_between_traces must be >= 0, got {self.time_between_traces!r}")
        for name in ("fluid_viscosity", "fluid_density", "fluid_drag_coefficient", "bond_damping_z", "col_damping_z",
                     "slow_damping_z", "actuation_ramp_time", "rest_speed", "rest_window"):
            if getattr(self, name) < 0:
                raise ValueError(f"PhysicsParams.{name} must be >= 0, got {getattr(self, name)!r}")
        if self.dt_frac > 1:
            raise ValueError(f"PhysicsParams.dt_frac must be <= 1 (a fraction of the largest stable time step), "
                             f"got {self.dt_frac!r}")
        for r in self.fixed_regions:
            if not isinstance(r, Region):
                raise TypeError(f"PhysicsParams.fixed_regions must hold Region objects, got {r!r}")
        ids = [m.id for m in self.materials]
        for m in self.materials:
            if not isinstance(m, Material):
                raise TypeError(f"PhysicsParams.materials must hold Material objects, got {m!r}")
        if len(set(ids)) != len(ids):
            raise ValueError(f"PhysicsParams.materials: duplicate material ids {sorted(ids)}")

    @classmethod
    def paper(cls) -> PhysicsParams:
        """The authors' simulation settings (their base VXA; study-setup.md section 3)."""
        return cls()

    def replace(self, **changes: object) -> PhysicsParams:
        """A copy with some fields changed (validated like a new instance)."""
        return dataclasses.replace(self, **changes)

    def material(self, material_id: int) -> Material:
        """The palette entry with this id (KeyError naming the id when absent)."""
        for m in self.materials:
            if m.id == material_id:
                return m
        raise KeyError(f"material id {material_id} is not in the palette (ids {[m.id for m in self.materials]})")

    @property
    def material_ids(self) -> frozenset[int]:
        """Ids defined by the palette (0, empty, is always allowed in a body)."""
        return frozenset(m.id for m in self.materials)
