"""Named environments of the study config (``physics.preset``): the paper's vacuum, a bench top, a vessel.

The paper's materials weigh 1e6 kg/m^3, about 870 times a medical silicone (1150 kg/m^3): the authors
slowed the dynamics so that their 22-step runs stay stable. Under real gravity such a body weighs 1.2 kN
per voxel and collapses (docs/environment.md). The presets therefore put the real environment into the
authors' slowed time by dynamic similarity: with the density k times the real one and the same sizes and
stiffness, every motion takes sqrt(k) times longer, and the forces stay those of the real body when

- gravity is divided by k (weight m g unchanged),
- a fluid's viscosity is multiplied by sqrt(k) (Stokes drag mu s v, with v divided by sqrt(k)),
- a fluid's density is multiplied by k (quadratic drag rho s^2 v^2),
- friction coefficients and damping ratios are dimensionless and stay.

Numbers and where they come from (docs/environment.md has the derivation and the measurements):

- silicone density 1150 kg/m^3: medical-grade silicone elastomers are 1.1-1.2 g/cm^3 (manufacturers'
  datasheets of liquid silicone rubber);
- blood: viscosity 3.5e-3 Pa s, density 1060 kg/m^3 (textbook whole-blood values at 37 C); a cube's
  drag coefficient 1.05 (Hoerner, Fluid-Dynamic Drag, 1965);
- friction: dry silicone on a smooth plastic bench static 1.0 (silicone is tacky; NuSil's application
  notes put it near 1) and kinetic 0.5 (the original program's defaults, half the static value); wet
  silicone on a vessel wall static 0.3 and kinetic 0.2 (lubricated contact; hydrophilic catheter
  coatings go down to about 0.05);
- in blood the body's weight is mostly carried by buoyancy, which the drag model does not produce (it
  has no pressure field): the vessel's gravity is the net one, g (1 - 1060 / 1150);
- settle_time_s: how long the environment moves an unactuated body by more than 1 % of the paper's 5 mm
  threshold per 0.07 s fitness window (`python benchmarks/settle_time.py`): 0.51 s for a solid body on
  the bench, so 0.5 s there; none in the vessel, whose net gravity is 8 % of the bench's (the solid body
  moves 14 um in all). Bodies with empty sites move on their own in every environment, the paper's
  vacuum included (their collision springs push), and never come to rest within seconds.
"""

from __future__ import annotations

import dataclasses
import math
from types import MappingProxyType
from typing import Any, Mapping

from softcoevo.physics.params import PhysicsParams
from softcoevo.physics.readings import Reading

EARTH_GRAVITY_M_S2 = 9.81
SILICONE_DENSITY_KG_M3 = 1150.0
AUTHORS_DENSITY_KG_M3 = 1e6  # PhysicsParams.paper()'s materials
BLOOD_VISCOSITY_PA_S = 3.5e-3
BLOOD_DENSITY_KG_M3 = 1060.0
CUBE_DRAG_COEFFICIENT = 1.05

SLOWDOWN = AUTHORS_DENSITY_KG_M3 / SILICONE_DENSITY_KG_M3
"""k: how many times denser than the real body the authors' materials are (motions sqrt(k) times slower)."""

PRESETS: Mapping[str, Mapping[str, Any]] = MappingProxyType({
    "paper": MappingProxyType({}),
    "bench": MappingProxyType({
        "gravity_m_s2": EARTH_GRAVITY_M_S2 / SLOWDOWN,
        "floor": True,
        "floor_static_friction": 1.0,
        "floor_kinetic_friction": 0.5,
        "settle_time_s": 0.5,
    }),
    "vessel": MappingProxyType({
        "gravity_m_s2": EARTH_GRAVITY_M_S2 * (1.0 - BLOOD_DENSITY_KG_M3 / SILICONE_DENSITY_KG_M3) / SLOWDOWN,
        "floor": True,
        "floor_static_friction": 0.3,
        "floor_kinetic_friction": 0.2,
        "fluid_viscosity_pa_s": BLOOD_VISCOSITY_PA_S * math.sqrt(SLOWDOWN),
        "fluid_density_kg_m3": BLOOD_DENSITY_KG_M3 * SLOWDOWN,
        "fluid_drag_coefficient": CUBE_DRAG_COEFFICIENT,
        "settle_time_s": 0.0,
    }),
})
"""The ``physics`` keys each preset sets; keys given in the config override them."""


def environment_settings(physics: Mapping[str, Any]) -> dict[str, Any]:
    """The ``physics`` section with its preset's keys filled in (explicit keys win)."""
    preset = physics.get("preset", "paper")
    if preset not in PRESETS:
        raise ValueError(f"physics.preset: unknown preset {preset!r}; allowed values: {', '.join(PRESETS)}")
    return {**PRESETS[preset], **{k: v for k, v in physics.items() if v is not None}}


HELD_PERIOD_S = 1e9
"""The actuation period of ``actuation: held``: so much longer than any run that each active voxel holds the
strain CTE A sin(2 pi phi) of its offset phi from t = 0 (its drift over a 12 s run is below 1e-7 of it).
It is an ordinary period, so a held body's best.vxa runs the same in any Voxelyze-model program."""

SLOW_DAMPING_LIMIT = 0.14
"""Largest ``physics.slow_damping_z`` accepted. The model applies the global damping to a voxel's spin as
the factor k = 1 - 10 zeta I^-1 c_rot dt per step (MODEL.md 6.5): with the study's voxels and time step k
reaches 0 at zeta = 0.142, flips the spin every step beyond it and amplifies it beyond 0.285, so heavier
damping drives the body by a numerical artefact instead of damping it (docs/bend.md)."""


def reading_from_config(physics: Mapping[str, Any]) -> Reading:
    """The reading a study selects on (``physics.reading``) and its rest rule (``rest_speed_m_s``,
    ``rest_window_s``): the one derivation, beside the physics it reads."""
    params = physics_params_from_config(physics)
    speed = physics.get("rest_speed_m_s")
    return Reading(name=str(physics.get("reading") or "corner_rise"), lattice_dim=params.lattice_dim,
                   rest_speed=None if speed is None else float(speed),
                   rest_window=float(physics.get("rest_window_s") or 0.0))


def physics_params_from_config(physics: Mapping[str, Any]) -> PhysicsParams:
    """PhysicsParams for the study config's ``physics`` section (its preset's keys, then the config's): the one
    derivation, shared by the config's validation and every simulation of a study."""
    physics = environment_settings(physics)
    params = PhysicsParams.paper()
    if physics.get("stop_time_s") is not None:
        params = params.replace(stop_time=float(physics["stop_time_s"]))
    changes: dict[str, Any] = {}
    if physics.get("gravity_m_s2"):
        changes.update(gravity_enabled=True, gravity_acc=-float(physics["gravity_m_s2"]))
    if physics.get("floor"):
        changes["floor_enabled"] = True
    for key, field in (("floor_slope_deg", "floor_slope_deg"), ("fluid_viscosity_pa_s", "fluid_viscosity"),
                       ("fluid_density_kg_m3", "fluid_density"), ("fluid_drag_coefficient", "fluid_drag_coefficient")):
        if physics.get(key) is not None:
            changes[field] = float(physics[key])
    if physics.get("contact_model") is not None:
        changes["contact_model"] = str(physics["contact_model"])
    if physics.get("actuation") == "held":
        changes["temp_period"] = HELD_PERIOD_S
    if physics.get("slow_damping_z") is not None:
        changes["slow_damping_z"] = float(physics["slow_damping_z"])
    if physics.get("stop_at_rest"):
        changes.update(rest_speed=float(physics["rest_speed_m_s"]), rest_window=float(physics.get("rest_window_s") or 0.0))
    mu_s, mu_k = physics.get("floor_static_friction"), physics.get("floor_kinetic_friction")
    if mu_s is not None or mu_k is not None:
        changes["materials"] = tuple(dataclasses.replace(
            m, mu_static=m.mu_static if mu_s is None else float(mu_s), mu_dynamic=m.mu_dynamic if mu_k is None else float(mu_k))
            for m in params.materials)
    settle = float(physics.get("settle_time_s") or 0.0)
    if settle > 0:  # rest first: actuation and the trace start at `settle` (MODEL.md 6.7, 9)
        changes.update(init_cm_time=settle, stop_time=settle + params.stop_time)
    return params.replace(**changes) if changes else params
