"""softcoevo.physics: the in-process Voxelyze-model engine (see docs/architecture.md)."""

from softcoevo.physics.engine import SimResult, simulate, simulate_many
from softcoevo.physics.params import Material, PhysicsParams, Region

__all__ = ["Material", "PhysicsParams", "Region", "SimResult", "simulate", "simulate_many"]
