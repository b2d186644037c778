"""Reading and writing the authors' VXA files (VoxCad / Voxelyze XML; MODEL.md sections 1-3).

Only the tags that matter for the covered model are interpreted; absent tags take the original
program's defaults (MODEL.md section 2), so a file written by VoxCad, by the authors' pipeline or by
`write_vxa` gives the same simulation as in the original program.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from softcoevo.canvas import flat_to_xyz, xyz_to_flat
from softcoevo.errors import naming_file
from softcoevo.physics.engine import _check_body, _check_params
from softcoevo.physics.params import Material, PhysicsParams, Region

__all__ = ["VxaBody", "read_vxa", "write_vxa"]

_FORCE_TAGS = ("ForceX", "ForceY", "ForceZ", "TorqueX", "TorqueY", "TorqueZ", "DisplaceX", "DisplaceY",
               "DisplaceZ", "AngDisplaceX", "AngDisplaceY", "AngDisplaceZ")


@dataclass(frozen=True)
class VxaBody:
    """A body and its simulation settings as read from a VXA file."""

    materials: np.ndarray  # uint8 (nx, ny, nz), palette positions (1 = first palette material)
    phase_offsets: np.ndarray  # float64 (nx, ny, nz), cycles (0 where the file has no <PhaseOffset>)
    params: PhysicsParams


class _Reader:
    def __init__(self, root: ET.Element, path: Path) -> None:
        self.root = root
        self.path = path

    def text(self, where: str) -> str | None:
        el = self.root.find(where)
        if el is None or el.text is None:
            return None
        return el.text.strip()

    def num(self, where: str, default: float) -> float:
        raw = self.text(where)
        if raw is None or raw == "":
            return default
        try:
            value = float(raw)
        except ValueError:
            raise ValueError(f"{self.path}: <{where}> must be a number, got {raw!r}") from None
        if not math.isfinite(value):
            raise ValueError(f"{self.path}: <{where}> must be finite, got {raw!r}")
        return value

    def flag(self, where: str, default: bool) -> bool:
        return self.num(where, 1.0 if default else 0.0) != 0.0


def _child_num(el: ET.Element, tag: str, default: float, path: Path, what: str) -> float:
    sub = el.find(tag)
    if sub is None or sub.text is None or sub.text.strip() == "":
        return default
    try:
        return float(sub.text.strip())
    except ValueError:
        raise ValueError(f"{path}: {what} <{tag}> must be a number, got {sub.text!r}") from None


def _read_palette(root: ET.Element, path: Path) -> tuple[Material, ...]:
    mats = []
    for k, el in enumerate(root.findall("VXC/Palette/Material"), start=1):
        mech = el.find("Mechanical")
        if mech is None:
            raise ValueError(f"{path}: palette material {k} has no <Mechanical> block")
        what = f"palette material {k}"
        mats.append((
            Material(
                k,
                (el.findtext("Name") or "").strip(),
                _child_num(mech, "Elastic_Mod", 0.0, path, what),
                _child_num(mech, "Density", 0.0, path, what),
                _child_num(mech, "Poissons_Ratio", 0.0, path, what),
                _child_num(mech, "CTE", 0.0, path, what),
                _child_num(mech, "uStatic", 0.0, path, what),
                _child_num(mech, "uDynamic", 0.0, path, what),
            ),
            int(_child_num(mech, "MatModel", 0, path, what)),
        ))
    return tuple(mats)


def read_vxa(path: str | Path) -> VxaBody:
    """Read a VXA file into (materials, phase_offsets, params); errors name the file and tag (any malformed
    content is an InputFileError naming the file)."""
    path = Path(path)
    with naming_file(path, what="VXA file"):
        return _read_vxa(path)


def _read_vxa(path: Path) -> VxaBody:
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise ValueError(f"{path}: not a readable XML file ({exc})") from exc
    if root.tag != "VXA":
        raise ValueError(f"{path}: root element must be <VXA>, got <{root.tag}>")
    rd = _Reader(root, path)

    structure = root.find("VXC/Structure")
    if structure is None:
        raise ValueError(f"{path}: missing <VXC><Structure>")
    compression = structure.get("Compression", "ASCII_READABLE")
    if compression != "ASCII_READABLE":
        raise ValueError(f"{path}: <Structure Compression={compression!r}>: only ASCII_READABLE is supported")
    raw = [(structure.findtext(t) or "").strip() for t in ("X_Voxels", "Y_Voxels", "Z_Voxels")]
    try:
        sizes = [float(v) for v in raw]
    except ValueError:
        sizes = []
    if len(sizes) != 3 or not all(math.isfinite(v) and v.is_integer() for v in sizes):  # VoxCad writes 20.0
        raise ValueError(f"{path}: <X_Voxels>, <Y_Voxels> and <Z_Voxels> must be whole numbers, got {raw}")
    nx, ny, nz = (int(v) for v in sizes)
    if min(nx, ny, nz) <= 0:
        raise ValueError(f"{path}: lattice size must be positive, got {(nx, ny, nz)}")
    layers = [(el.text or "").strip() for el in structure.findall("Data/Layer")]
    if len(layers) != nz:
        raise ValueError(f"{path}: <Data> has {len(layers)} layers, expected Z_Voxels = {nz}")
    for z, layer in enumerate(layers):  # before any allocation: the sizes may be absurd
        if len(layer) != nx * ny:
            raise ValueError(f"{path}: <Data> layer {z} has {len(layer)} digits, expected X_Voxels * Y_Voxels = {nx * ny}")
    flat = np.empty(nx * ny * nz, dtype=np.int64)
    for z, layer in enumerate(layers):
        flat[z * nx * ny:(z + 1) * nx * ny] = np.frombuffer(layer.encode("latin-1"), dtype=np.uint8) - ord("0")
    palette = _read_palette(root, path)
    if flat.min() < 0 or flat.max() > len(palette):
        bad = int(flat[(flat < 0) | (flat > len(palette))][0])
        raise ValueError(f"{path}: <Data> holds material {bad} but the palette has {len(palette)} materials")
    used = set(int(v) for v in np.unique(flat)) - {0}
    for mat, model in palette:
        if mat.id in used and model != 0:
            raise ValueError(f"{path}: material {mat.id} has MatModel {model}; only the linear model (0) is supported")
    offsets = np.zeros(nx * ny * nz)
    po = structure.find("PhaseOffset")
    if po is not None:
        po_layers = [(el.text or "").strip() for el in po.findall("Layer")]
        if len(po_layers) != nz:
            raise ValueError(f"{path}: <PhaseOffset> has {len(po_layers)} layers, expected {nz}")
        for z, layer in enumerate(po_layers):
            values = [v for v in (s.strip() for s in layer.split(",")) if v != ""]
            if len(values) != nx * ny:
                raise ValueError(f"{path}: <PhaseOffset> layer {z} has {len(values)} values, expected {nx * ny}")
            try:
                offsets[z * nx * ny:(z + 1) * nx * ny] = [float(v) for v in values]
            except ValueError as exc:
                raise ValueError(f"{path}: <PhaseOffset> layer {z}: {exc}") from None

    stop_type = rd.num("Simulator/StopCondition/StopConditionType", 0)
    if stop_type != 2:
        raise ValueError(f"{path}: <StopConditionType> {stop_type:g}: only 2 (simulated time) is supported")
    temp_base = rd.num("Environment/Thermal/TempBase", 25.0)
    if rd.text("Environment/Thermal/TempAmplitude") is not None:
        amplitude = rd.num("Environment/Thermal/TempAmplitude", 0.0)
    elif rd.text("Environment/Thermal/TempAmp") is not None:
        amplitude = rd.num("Environment/Thermal/TempAmp", 0.0) - temp_base
    else:
        amplitude = 0.0
    regions = []
    for k, el in enumerate(root.findall("Environment/Boundary_Conditions/FRegion")):
        what = f"boundary region {k}"
        if int(_child_num(el, "PrimType", 0, path, what)) != 0:
            raise ValueError(f"{path}: {what}: only box regions (PrimType 0) are supported")
        for tag in _FORCE_TAGS:
            if _child_num(el, tag, 0.0, path, what) != 0.0:
                raise ValueError(f"{path}: {what}: non-zero <{tag}> is not supported (MODEL.md 12)")
        regions.append(Region(
            tuple(_child_num(el, t, 0.0, path, what) for t in ("X", "Y", "Z")),
            tuple(_child_num(el, t, 0.0, path, what) for t in ("dX", "dY", "dZ")),
            int(_child_num(el, "DofFixed", 0, path, what)),
        ))
    params = PhysicsParams(
        lattice_dim=rd.num("VXC/Lattice/Lattice_Dim", 0.001),
        dt_frac=rd.num("Simulator/Integration/DtFrac", 0.9),
        bond_damping_z=rd.num("Simulator/Damping/BondDampingZ", 0.1),
        col_damping_z=rd.num("Simulator/Damping/ColDampingZ", 1.0),
        slow_damping_z=rd.num("Simulator/Damping/SlowDampingZ", 1.0),
        self_collisions=rd.flag("Simulator/Collisions/SelfColEnabled", False),
        col_system=int(rd.num("Simulator/Collisions/ColSystem", 3)),
        collision_horizon=rd.num("Simulator/Collisions/CollisionHorizon", 2.0),
        # our key (docs/contact.md): the original program does not read it; absent means its own law
        contact_model=rd.text("Simulator/Collisions/ContactModel") or "original",
        stop_time=rd.num("Simulator/StopCondition/StopConditionValue", 0.0),
        init_cm_time=rd.num("Simulator/StopCondition/InitCmTime", 0.0),
        actuation_start_time=rd.num("Simulator/StopCondition/ActuationStartTime", 0.0),
        temp_enabled=rd.flag("Environment/Thermal/TempEnabled", False),
        temp_base=temp_base,
        temp_amplitude=amplitude,
        temp_period=rd.num("Environment/Thermal/TempPeriod", 0.1),
        min_temp_fact=rd.num("Simulator/MinTempFact", 0.1),
        time_between_traces=rd.num("Environment/TimeBetweenTraces", 0.0),
        gravity_enabled=rd.flag("Environment/Gravity/GravEnabled", False),
        gravity_acc=rd.num("Environment/Gravity/GravAcc", -9.81),
        floor_enabled=rd.flag("Environment/Gravity/FloorEnabled", False),
        floor_slope_deg=rd.num("Environment/Gravity/FloorSlope", 0.0),
        # our fluid (docs/environment.md): a block of our own, which the original program does not read
        fluid_viscosity=rd.num("Environment/ViscousFluid/Viscosity", 0.0),
        fluid_density=rd.num("Environment/ViscousFluid/Density", 0.0),
        fluid_drag_coefficient=rd.num("Environment/ViscousFluid/DragCoefficient", 0.0),
        expand_only=rd.flag("Environment/ExpandOnly", False),
        contract_only=rd.flag("Environment/ContractOnly", False),
        fixed_regions=tuple(regions),
        materials=tuple(m for m, _ in palette),
    )
    materials = flat_to_xyz(flat.astype(np.uint8), (nx, ny, nz)).copy()
    return VxaBody(materials, flat_to_xyz(offsets, (nx, ny, nz)).copy(), params)


def _f(v: float) -> str:
    """Shortest text that reads back as the same double."""
    return repr(float(v))


# Settings the original program reads whether or not a feature is used; where a file leaves them out it
# reads uninitialised memory (bad_alloc or memory exhaustion, depending on what is there). Our model has
# none of these features: every value turns its feature off. The Simulator keys take the values of the
# authors' files, under which the reference traces were made.
_ORIGINAL_SIMULATOR_KEYS = """\
    <MaxTempFactChange>1e-05</MaxTempFactChange>
    <DampEvolvedStiffness>1</DampEvolvedStiffness>
    <MaxStiffnessChange>10000</MaxStiffnessChange>
    <MinElasticMod>5000000.0</MinElasticMod>
    <MaxElasticMod>500000000.0</MaxElasticMod>
    <ErrorThreshold>0</ErrorThreshold>
    <ThresholdTime>0</ThresholdTime>
    <MaxKP>0</MaxKP>
    <MaxKI>0</MaxKI>
    <MaxANTIWINDUP>0</MaxANTIWINDUP>"""
_ORIGINAL_ENVIRONMENT_BLOCKS = """\
    <LightSource>
      <X>0</X>
      <Y>0</Y>
      <Z>0</Z>
    </LightSource>
    <RegenerationModel>
      <TiltVectorsUpdatesPerTempCycle>0</TiltVectorsUpdatesPerTempCycle>
      <RegenerationModelUpdatesPerTempCycle>0</RegenerationModelUpdatesPerTempCycle>
      <NumHiddenRegenerationNeurons>0</NumHiddenRegenerationNeurons>
      <RegenerationModelInputBias>1</RegenerationModelInputBias>
    </RegenerationModel>
    <ForwardModel>
      <ForwardModelUpdatesPerTempCycle>0</ForwardModelUpdatesPerTempCycle>
    </ForwardModel>
    <Controller>
      <ControllerUpdatesPerTempCycle>0</ControllerUpdatesPerTempCycle>
    </Controller>
    <Signaling>
      <SignalingUpdatesPerTempCycle>0</SignalingUpdatesPerTempCycle>
      <DepolarizationsPerTempCycle>5</DepolarizationsPerTempCycle>
      <RepolarizationsPerTempCycle>1</RepolarizationsPerTempCycle>
    </Signaling>
    <GrowthAmplitude>0</GrowthAmplitude>
    <GrowthSpeedLimit>0</GrowthSpeedLimit>
    <GreedyGrowth>0</GreedyGrowth>
    <GreedyThreshold>0</GreedyThreshold>"""


def _fluid_block(p: PhysicsParams) -> str:
    """Our fluid's block (docs/environment.md), written only when a fluid is set: files without a fluid stay
    exactly as before it existed."""
    if not (p.fluid_viscosity or p.fluid_density or p.fluid_drag_coefficient):
        return ""
    return f"""
    <ViscousFluid>
      <Viscosity>{_f(p.fluid_viscosity)}</Viscosity>
      <Density>{_f(p.fluid_density)}</Density>
      <DragCoefficient>{_f(p.fluid_drag_coefficient)}</DragCoefficient>
    </ViscousFluid>"""


def _contact_model_xml(p: PhysicsParams) -> str:
    """Our contact-model key (docs/contact.md), written only for a law other than the original's: files
    with the original's law stay exactly as before the key existed."""
    if p.contact_model == "original":
        return ""
    return f"""
      <ContactModel>{p.contact_model}</ContactModel>"""


def write_vxa(path: str | Path, materials: np.ndarray, phase_offsets: np.ndarray,
              params: PhysicsParams | None = None) -> None:
    """Write a VXA file that VoxCad and the original program open and that `read_vxa` reads back exactly.

    The palette is written in id order with every id from 1 to the largest (gaps become unused
    copies of the first material), because a <Data> digit k selects the k-th palette entry.
    """
    params = _check_params(params)
    _check_body(materials, phase_offsets, params)
    nx, ny, nz = materials.shape
    top = max(m.id for m in params.materials)
    if top > 255 - ord("0"):
        raise ValueError(f"params.materials: id {top} cannot be written as one character (at most {255 - ord('0')})")
    by_id = {m.id: m for m in params.materials}
    filler = params.materials[0]
    mat_xml = []
    for k in range(1, top + 1):
        m = by_id.get(k, Material(k, f"Unused_{k}", filler.elastic_modulus, filler.density, filler.poisson, 0.0,
                                  filler.mu_static, filler.mu_dynamic))
        name = (m.name or f"Material_{k}").replace("&", "&amp;").replace("<", "&lt;")
        mat_xml.append(f"""      <Material ID="{k}">
        <MatType>0</MatType>
        <Name>{name}</Name>
        <Display>
          <Red>0.5</Red>
          <Green>0.5</Green>
          <Blue>0.5</Blue>
          <Alpha>1</Alpha>
        </Display>
        <Mechanical>
          <MatModel>0</MatModel>
          <Elastic_Mod>{_f(m.elastic_modulus)}</Elastic_Mod>
          <Plastic_Mod>0</Plastic_Mod>
          <Yield_Stress>0</Yield_Stress>
          <FailModel>0</FailModel>
          <Fail_Stress>0</Fail_Stress>
          <Fail_Strain>0</Fail_Strain>
          <Density>{_f(m.density)}</Density>
          <Poissons_Ratio>{_f(m.poisson)}</Poissons_Ratio>
          <CTE>{_f(m.cte)}</CTE>
          <uStatic>{_f(m.mu_static)}</uStatic>
          <uDynamic>{_f(m.mu_dynamic)}</uDynamic>
        </Mechanical>
      </Material>""")
    region_xml = []
    for r in params.fixed_regions:
        loads = "\n".join(f"        <{t}>0</{t}>" for t in _FORCE_TAGS)
        region_xml.append(f"""      <FRegion>
        <PrimType>0</PrimType>
        <X>{_f(r.corner[0])}</X>
        <Y>{_f(r.corner[1])}</Y>
        <Z>{_f(r.corner[2])}</Z>
        <dX>{_f(r.size[0])}</dX>
        <dY>{_f(r.size[1])}</dY>
        <dZ>{_f(r.size[2])}</dZ>
        <Radius>0</Radius>
        <R>0.4</R>
        <G>0.6</G>
        <B>0.4</B>
        <alpha>1</alpha>
        <DofFixed>{r.dof_fixed}</DofFixed>
{loads}
      </FRegion>""")
    flat_m = xyz_to_flat(materials).reshape(nz, nx * ny)  # one row per z layer
    flat_o = xyz_to_flat(phase_offsets).reshape(nz, nx * ny)
    data_layers = "\n".join(
        "        <Layer><![CDATA[" + "".join(chr(48 + int(v)) for v in row) + "]]></Layer>" for row in flat_m)
    po_layers = "\n".join(
        "        <Layer><![CDATA[" + ", ".join(_f(v) for v in row) + "]]></Layer>" for row in flat_o)
    p = params
    b = lambda v: "1" if v else "0"  # noqa: E731
    newline = "\n"
    text = f"""<?xml version="1.0" encoding="ISO-8859-1"?>
<VXA Version="1.0">
  <Simulator>
    <Integration>
      <Integrator>0</Integrator>
      <DtFrac>{_f(p.dt_frac)}</DtFrac>
    </Integration>
    <Damping>
      <BondDampingZ>{_f(p.bond_damping_z)}</BondDampingZ>
      <ColDampingZ>{_f(p.col_damping_z)}</ColDampingZ>
      <SlowDampingZ>{_f(p.slow_damping_z)}</SlowDampingZ>
    </Damping>
    <Collisions>
      <SelfColEnabled>{b(p.self_collisions)}</SelfColEnabled>
      <ColSystem>{p.col_system}</ColSystem>
      <CollisionHorizon>{_f(p.collision_horizon)}</CollisionHorizon>{_contact_model_xml(p)}
    </Collisions>
    <Features>
      <FluidDampEnabled>0</FluidDampEnabled>
      <PoissonKickBackEnabled>0</PoissonKickBackEnabled>
      <EnforceLatticeEnabled>0</EnforceLatticeEnabled>
    </Features>
    <StopCondition>
      <StopConditionType>2</StopConditionType>
      <StopConditionValue>{_f(p.stop_time)}</StopConditionValue>
      <InitCmTime>{_f(p.init_cm_time)}</InitCmTime>
      <ActuationStartTime>{_f(p.actuation_start_time)}</ActuationStartTime>
    </StopCondition>
    <EquilibriumMode>
      <EquilibriumModeEnabled>0</EquilibriumModeEnabled>
    </EquilibriumMode>
    <MinTempFact>{_f(p.min_temp_fact)}</MinTempFact>
{_ORIGINAL_SIMULATOR_KEYS}
  </Simulator>
  <Environment>
    <Boundary_Conditions>
      <NumBCs>{len(p.fixed_regions)}</NumBCs>
{newline.join(region_xml)}
    </Boundary_Conditions>
    <Gravity>
      <GravEnabled>{b(p.gravity_enabled)}</GravEnabled>
      <GravAcc>{_f(p.gravity_acc)}</GravAcc>
      <FloorEnabled>{b(p.floor_enabled)}</FloorEnabled>
      <FloorSlope>{_f(p.floor_slope_deg)}</FloorSlope>
    </Gravity>{_fluid_block(p)}
    <Thermal>
      <TempEnabled>{b(p.temp_enabled)}</TempEnabled>
      <TempAmplitude>{_f(p.temp_amplitude)}</TempAmplitude>
      <TempBase>{_f(p.temp_base)}</TempBase>
      <VaryTempEnabled>1</VaryTempEnabled>
      <TempPeriod>{_f(p.temp_period)}</TempPeriod>
    </Thermal>
{_ORIGINAL_ENVIRONMENT_BLOCKS}
    <TimeBetweenTraces>{_f(p.time_between_traces)}</TimeBetweenTraces>
    <SavePassiveData>0</SavePassiveData>
    <StickyFloor>0</StickyFloor>
    <BlockPushing>0</BlockPushing>
    <BlockMaterial>0</BlockMaterial>
    <ContractOnly>{b(p.contract_only)}</ContractOnly>
    <ExpandOnly>{b(p.expand_only)}</ExpandOnly>
    <FallingProhibited>0</FallingProhibited>
    <FluidEnvironment>0</FluidEnvironment>
    <AggregateDragCoefficient>0</AggregateDragCoefficient>
  </Environment>
  <VXC Version="0.93">
    <Lattice>
      <Lattice_Dim>{_f(p.lattice_dim)}</Lattice_Dim>
      <X_Dim_Adj>1</X_Dim_Adj>
      <Y_Dim_Adj>1</Y_Dim_Adj>
      <Z_Dim_Adj>1</Z_Dim_Adj>
      <X_Line_Offset>0</X_Line_Offset>
      <Y_Line_Offset>0</Y_Line_Offset>
      <X_Layer_Offset>0</X_Layer_Offset>
      <Y_Layer_Offset>0</Y_Layer_Offset>
    </Lattice>
    <Voxel>
      <Vox_Name>BOX</Vox_Name>
      <X_Squeeze>1</X_Squeeze>
      <Y_Squeeze>1</Y_Squeeze>
      <Z_Squeeze>1</Z_Squeeze>
    </Voxel>
    <Palette>
{newline.join(mat_xml)}
    </Palette>
    <Structure Compression="ASCII_READABLE">
      <X_Voxels>{nx}</X_Voxels>
      <Y_Voxels>{ny}</Y_Voxels>
      <Z_Voxels>{nz}</Z_Voxels>
      <numRegenerationModelSynapses>0</numRegenerationModelSynapses>
      <numForwardModelSynapses>0</numForwardModelSynapses>
      <numControllerSynapses>0</numControllerSynapses>
      <Data>
{data_layers}
      </Data>
      <PhaseOffset>
{po_layers}
      </PhaseOffset>
    </Structure>
  </VXC>
</VXA>
"""
    from softcoevo.runio import atomic_write_bytes

    atomic_write_bytes(path, text.encode("latin-1"))
