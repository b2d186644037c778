"""softcoevo.physics: the in-process Voxelyze-model engine (see docs/architecture.md)."""

from softcoevo.physics.engine import SimResult, simulate, simulate_many
from softcoevo.physics.params import Material, PhysicsParams, Region
from softcoevo.physics.vxa import VxaBody, read_vxa, write_vxa

__all__ = ["Material", "PhysicsParams", "Region", "SimResult", "VxaBody", "read_vxa", "simulate", "simulate_many",
           "write_vxa"]
