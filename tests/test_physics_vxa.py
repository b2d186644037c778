"""softcoevo.physics.vxa: the authors' VXA files give the reference simulation; write/read round trip."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from softcoevo.physics import Material, PhysicsParams, Region, read_vxa, simulate, write_vxa
from softcoevo.physics.refcase import load_refcase

REF_DIR = Path(__file__).parents[1].parent / "shared" / "voxelyze_ref"
AUTHORS = ["authors_neat_fittest", "authors_ga_fittest", "authors_hyperneat_fittest"]


def _need(path: Path) -> Path:
    if not path.is_file():
        pytest.skip(f"reference file {path} not found (../shared/voxelyze_ref is absent)")
    return path


@pytest.mark.parametrize("name", AUTHORS)
def test_authors_vxa_gives_the_reference_simulation(name):
    vxa = read_vxa(_need(REF_DIR / "vxa" / f"{name}.vxa"))
    case = load_refcase(_need(REF_DIR / f"{name}.json"))
    np.testing.assert_array_equal(vxa.materials, case.materials)
    np.testing.assert_array_equal(vxa.phase_offsets, case.phase_offsets)
    # TempAmp 39.4714242553 without TempAmplitude: amplitude = TempAmp - TempBase (MODEL.md 2)
    assert vxa.params.temp_amplitude == pytest.approx(14.4714242553, abs=1e-12)
    assert vxa.params.stop_time == 0.07 and vxa.params.self_collisions and vxa.params.dt_frac == 0.9
    r = simulate(vxa.materials, vxa.phase_offsets, vxa.params)
    out = case.data["output"]
    np.testing.assert_array_equal(r.trace, np.asarray(out["trace"]["rows"]))
    assert r.dt == out["dt_s"] and r.num_steps == out["num_steps"]


def _random_body(seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    m = rng.choice(np.array([0, 1, 2, 3, 4], dtype=np.uint8), size=(5, 3, 4))
    m[-1, -1, -1] = 1
    return m, rng.uniform(-6.3, 6.3, size=m.shape)


def test_round_trip_is_exact(tmp_path):
    m, o = _random_body(0)
    params = PhysicsParams.paper().replace(
        stop_time=0.0321, gravity_enabled=True, gravity_acc=-9.81, floor_enabled=True, temp_base=20.0,
        temp_amplitude=11.25, slow_damping_z=0.02, fixed_regions=(Region((0, 0, 0), (0.2, 1, 1), 7),),
    )
    path = tmp_path / "body.vxa"
    write_vxa(path, m, o, params)
    back = read_vxa(path)
    np.testing.assert_array_equal(back.materials, m)
    np.testing.assert_array_equal(back.phase_offsets, o)
    assert back.params.replace(materials=params.materials) == params
    for a, b in zip(back.params.materials, params.materials):
        assert (a.id, a.elastic_modulus, a.density, a.poisson, a.cte, a.mu_static, a.mu_dynamic) == \
               (b.id, b.elastic_modulus, b.density, b.poisson, b.cte, b.mu_static, b.mu_dynamic)
    r1 = simulate(m, o, params)
    r2 = simulate(back.materials, back.phase_offsets, back.params)
    np.testing.assert_array_equal(r1.final_positions, r2.final_positions)


def test_written_file_layout(tmp_path):
    """One CDATA <Layer> per z with x fastest, offsets comma-separated, palette in id order."""
    m = np.zeros((3, 2, 2), np.uint8)
    m[2, 1, 0] = 3  # flat index 2 + 3*1 = 5 in layer 0
    m[0, 0, 1] = 1  # flat index 0 in layer 1
    o = np.zeros(m.shape)
    o[2, 1, 0] = 0.25
    path = tmp_path / "b.vxa"
    write_vxa(path, m, o)
    text = path.read_text(encoding="latin-1")
    assert "<Layer><![CDATA[000003]]></Layer>" in text
    assert "<Layer><![CDATA[100000]]></Layer>" in text
    assert "<Layer><![CDATA[0.0, 0.0, 0.0, 0.0, 0.0, 0.25]]></Layer>" in text
    assert text.index('<Material ID="1">') < text.index('<Material ID="4">')
    assert "<X_Voxels>3</X_Voxels>" in text and "<StopConditionType>2</StopConditionType>" in text


def test_palette_gaps_are_filled_so_digits_keep_their_meaning(tmp_path):
    params = PhysicsParams.paper().replace(materials=(Material(1, "a"), Material(3, "b", cte=0.01)))
    m = np.array([[[1]], [[3]]], dtype=np.uint8)
    write_vxa(tmp_path / "g.vxa", m, np.zeros(m.shape), params)
    back = read_vxa(tmp_path / "g.vxa")
    assert [x.id for x in back.params.materials] == [1, 2, 3]
    assert back.params.material(3).cte == 0.01


def test_defaults_and_errors(tmp_path):
    minimal = """<VXA Version="1.0"><Simulator><StopCondition><StopConditionType>2</StopConditionType>
    <StopConditionValue>0.01</StopConditionValue></StopCondition></Simulator>
    <VXC><Lattice><Lattice_Dim>0.05</Lattice_Dim></Lattice><Palette><Material><Mechanical>
    <Elastic_Mod>5e6</Elastic_Mod><Density>1e6</Density></Mechanical></Material></Palette>
    <Structure Compression="ASCII_READABLE"><X_Voxels>2</X_Voxels><Y_Voxels>1</Y_Voxels><Z_Voxels>1</Z_Voxels>
    <Data><Layer><![CDATA[11]]></Layer></Data></Structure></VXC></VXA>"""
    path = tmp_path / "min.vxa"
    path.write_text(minimal)
    v = read_vxa(path)
    # MODEL.md section 2 defaults
    assert (v.params.dt_frac, v.params.bond_damping_z, v.params.col_damping_z, v.params.slow_damping_z) == (0.9, 0.1, 1.0, 1.0)
    assert not v.params.self_collisions and not v.params.temp_enabled and v.params.time_between_traces == 0.0
    assert v.params.fixed_regions == () and v.params.gravity_acc == -9.81
    np.testing.assert_array_equal(v.phase_offsets, 0.0)
    bad = path.with_name("bad.vxa")
    bad.write_text(minimal.replace("[11]", "[1]"))
    with pytest.raises(ValueError, match="layer 0 has 1 digits"):
        read_vxa(bad)
    bad.write_text(minimal.replace("[11]", "[12]"))
    with pytest.raises(ValueError, match="palette has 1"):
        read_vxa(bad)
    bad.write_text(minimal.replace("<StopConditionType>2", "<StopConditionType>1"))
    with pytest.raises(ValueError, match="StopConditionType"):
        read_vxa(bad)
    bad.write_text("<VXA><oops")
    with pytest.raises(ValueError, match="XML"):
        read_vxa(bad)


# Blocks and keys the original program reads from every file (it does not check that they are there):
# the Environment and Structure elements of a VXA file as the original program writes them (the authors'
# files in ../shared/voxelyze_ref/vxa/ are such files). Left out of the comparison: SurfMesh and GA
# (written by VoxCad for display and by the GA driver, not read by the simulation), and TempAmp (we write
# the equivalent TempAmplitude, which the original prefers, MODEL.md 2).
REQUIRED_BLOCKS = (
    "Environment/RegenerationModel/RegenerationModelUpdatesPerTempCycle",
    "Environment/ForwardModel/ForwardModelUpdatesPerTempCycle",
    "Environment/Controller/ControllerUpdatesPerTempCycle",
    "Environment/Signaling/SignalingUpdatesPerTempCycle",
    "Environment/LightSource/X",
    "VXC/Structure/numControllerSynapses",
)
NOT_READ = ("Simulator/SurfMesh", "Simulator/GA", "Environment/Thermal/TempAmp")


def _element_paths(root) -> set[str]:
    out: set[str] = set()

    def walk(e, prefix):
        for c in e:
            path = f"{prefix}/{c.tag}" if prefix else c.tag
            out.add(path)
            walk(c, path)

    walk(root, "")
    return out


def test_written_files_carry_every_block_the_original_program_reads(tmp_path):
    import xml.etree.ElementTree as ET

    from softcoevo.physics import PhysicsParams, write_vxa

    m = np.ones((5, 3, 3), dtype=np.uint8)
    m[2, 1, 1] = 3
    path = tmp_path / "body.vxa"
    write_vxa(path, m, np.zeros(m.shape), PhysicsParams.paper())
    ours = _element_paths(ET.parse(path).getroot())
    for block in REQUIRED_BLOCKS:
        assert block in ours, block
    original = Path(__file__).resolve().parents[2] / "shared/voxelyze_ref/vxa/authors_neat_fittest.vxa"
    if not original.is_file():
        pytest.skip(f"{original} absent: checked against the listed blocks only")
    theirs = {p for p in _element_paths(ET.parse(original).getroot()) if not p.startswith(NOT_READ)}
    assert sorted(theirs - ours) == []
