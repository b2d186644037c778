"""Hostile inputs: planted links, bad case files, bad bookkeeping entries. Each kind of input has a small
helper that builds it, so that a new case is one more test (or one more parameter) using a helper.

Planted links: the project must neither write through a symlink planted under a name it writes (the
link's target stays byte for byte as it was; a dangling link's target is not created) nor write into or
delete from a directory that a symlink redirects out of the tree it belongs to.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

from softcoevo import layout, runio

VICTIM_TEXT = "precious: must stay as it is\n"


# -- helpers: planted links ----------------------------------------------------------------------
def plant_link_to_file(link: Path, tmp_path: Path) -> Path:
    """A symlink at ``link`` to a file outside the tree holding :data:`VICTIM_TEXT`; returns the target."""
    target = tmp_path / "outside" / f"victim-{link.name.lstrip('.')}"
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text(VICTIM_TEXT)
    link.parent.mkdir(parents=True, exist_ok=True)
    link.symlink_to(target)
    return target


def plant_dangling_link(link: Path, tmp_path: Path) -> Path:
    """A symlink at ``link`` to a path outside the tree that does not exist; returns that path."""
    target = tmp_path / "outside" / f"absent-{link.name.lstrip('.')}"
    target.parent.mkdir(parents=True, exist_ok=True)
    link.parent.mkdir(parents=True, exist_ok=True)
    link.symlink_to(target)
    return target


def plant_link_to_dir(link: Path, tmp_path: Path) -> Path:
    """A symlink at ``link`` to a directory outside the tree holding one victim file; returns the directory."""
    target = tmp_path / "outside" / f"dir-{link.name.lstrip('.')}"
    target.mkdir(parents=True, exist_ok=True)
    (target / "victim.txt").write_text(VICTIM_TEXT)
    link.parent.mkdir(parents=True, exist_ok=True)
    link.symlink_to(target, target_is_directory=True)
    return target


def assert_untouched_file(target: Path) -> None:
    assert target.read_text() == VICTIM_TEXT


def assert_untouched_dir(target: Path) -> None:
    assert sorted(p.name for p in target.iterdir()) == ["victim.txt"]
    assert (target / "victim.txt").read_text() == VICTIM_TEXT


# -- the run lock ----------------------------------------------------------------------------------
def test_a_lock_file_symlink_is_refused_and_its_target_untouched(tmp_path):
    run = tmp_path / "run"
    target = plant_link_to_file(run / layout.LOCK, tmp_path)
    with pytest.raises(ValueError, match=rf"{run / layout.LOCK}: is a symbolic link"):
        runio.prepare_run_dir(run)
    assert_untouched_file(target)


def test_a_dangling_lock_file_symlink_does_not_create_its_target(tmp_path):
    run = tmp_path / "run"
    target = plant_dangling_link(run / layout.LOCK, tmp_path)
    with pytest.raises(ValueError, match="is a symbolic link"):
        runio.prepare_run_dir(run)
    assert not os.path.lexists(target)


def test_a_symlinked_run_directory_is_refused(tmp_path):
    target = plant_link_to_dir(tmp_path / "results" / "run", tmp_path)
    with pytest.raises(ValueError, match="is a symbolic link; give the real directory"):
        runio.prepare_run_dir(tmp_path / "results" / "run")
    assert_untouched_dir(target)


# -- directories the analysis writes into and deletes from -----------------------------------------
def _synthetic_results(root: Path):
    import synthetic_results as syn

    cfg = syn.make_study(root, seeds=(0, 1), generations=3, strategies=("NF",), n_values=(1, 2), afpo_seeds=(0,))
    return syn.study(cfg)


def test_stats_refuse_a_symlinked_stats_dir(tmp_path):
    from softcoevo.stats.report import run_stats

    res = tmp_path / "res"
    config = _synthetic_results(res)
    target = plant_link_to_dir(layout.stats_dir(res), tmp_path)
    with pytest.raises(ValueError, match=r"stats' is a symbolic link"):
        run_stats(config, results=res, out=layout.stats_dir(res))
    assert_untouched_dir(target)


def test_figures_refuse_a_symlinked_directory_under_the_results(tmp_path):
    from softcoevo.figures.build import build_figures

    res = tmp_path / "res"
    config = _synthetic_results(res)
    (res / "plots").mkdir()
    target = plant_link_to_dir(res / "plots" / "deep", tmp_path)
    with pytest.raises(ValueError, match=r"deep' is a symbolic link; the directories under"):
        build_figures(config, results=res, out=res / "plots" / "deep" / "figures", animate=False)
    assert_untouched_dir(target)


@pytest.mark.parametrize("planted", [layout.STATS, layout.FIGURES, ".figures-staging"])
def test_regenerate_refuses_symlinked_output_dirs_of_the_published_folder(tmp_path, planted):
    from softcoevo.published import regenerate

    res = tmp_path / "res"
    config = _synthetic_results(res)
    target = plant_link_to_dir(res / planted, tmp_path)
    with pytest.raises(ValueError, match=rf"{planted}' is a symbolic link"):
        regenerate(config, published=res)
    assert_untouched_dir(target)


# -- helpers: bad case files and results files -----------------------------------------------------
def json_case(tmp_path: Path, edit=None, *, name: str = "case.json") -> Path:
    """A valid voxelyze_ref/v1 case (a 4x2x2 body, the paper's physics), changed by ``edit(data)``."""
    import json

    data = {"schema": "voxelyze_ref/v1", "case": "tiny",
            "input": {"dims": [4, 2, 2], "materials": [1, 3, 3, 1] * 4, "phase_offsets": [0.0] * 16,
                      "physics": {"bond_damping_z": 1.0, "stop_time_s": 0.01,
                                  "materials": {"1": {"E_Pa": 5e6, "density_kg_m3": 1e6, "u_static": 1.0},
                                                "3": {"E_Pa": 5e6, "density_kg_m3": 1e6, "CTE": 0.01}}}}}
    if edit is not None:
        edit(data)
    path = tmp_path / name
    path.write_text(json.dumps(data) if not isinstance(data, str) else data)
    return path


def vxa_case(tmp_path: Path, old: str = "", new: str = "", *, name: str = "case.vxa") -> Path:
    """A valid VXA file of a small body (write_vxa), with the text ``old`` replaced by ``new``."""
    import numpy as np

    from softcoevo.physics import PhysicsParams, write_vxa

    m = np.ones((4, 2, 2), dtype=np.uint8)
    m[1:3] = 3
    path = tmp_path / name
    write_vxa(path, m, np.zeros(m.shape), PhysicsParams.paper().replace(stop_time=0.01))
    if old:
        text = path.read_text(encoding="latin-1")
        assert old in text, old
        path.write_text(text.replace(old, new, 1), encoding="latin-1")
    return path


def assert_cli_names(capsys, args: list[str], *expected: str) -> None:
    """The CLI refuses with status 2 and one line naming each of ``expected`` (no traceback)."""
    from softcoevo import cli

    assert cli.main(args) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and err.count("\n") == 1, err
    for text in expected:
        assert text in err, (text, err)


def test_the_valid_helper_cases_simulate(capsys):
    """The helpers' unedited files are good ones: every failure below is the edit's."""
    import tempfile

    from softcoevo import cli

    with tempfile.TemporaryDirectory() as d:
        for path in (json_case(Path(d)), vxa_case(Path(d))):
            assert cli.main(["simulate", str(path)]) == 0, capsys.readouterr().err


def _set(path: str, value):
    """An edit of a JSON case: the value at a dotted path (created where absent)."""
    def edit(data):
        *parents, last = path.split(".")
        node = data
        for key in parents:
            node = node[key]
        node[last] = value
    return edit


# the config schema's rules (physics.floor_slope_deg, physics.floor_*_friction, physics.fluid_*) hold for cases
SCHEMA_RULE_CASES = [
    ("input.physics.floor_slope_deg", 90.0, "physics.floor_slope_deg"),
    ("input.physics.floor_slope_deg", -135.0, "physics.floor_slope_deg"),
    ("input.physics.materials.1.u_static", -0.5, "physics.floor_static_friction"),
    ("input.physics.materials.3.u_dynamic", -0.1, "physics.floor_kinetic_friction"),
    ("input.physics.fluid_viscosity_Pa_s", -1.0, "fluid_viscosity"),
]


@pytest.mark.parametrize(("key", "value", "rule"), SCHEMA_RULE_CASES)
def test_json_cases_obey_the_config_schemas_physics_rules(tmp_path, capsys, key, value, rule):
    case = json_case(tmp_path, _set(key, value))
    assert_cli_names(capsys, ["simulate", str(case)], str(case), rule, repr(value))


def test_vxa_cases_obey_the_config_schemas_physics_rules(tmp_path, capsys):
    case = vxa_case(tmp_path, "<uStatic>1.0</uStatic>", "<uStatic>-2.0</uStatic>")
    assert_cli_names(capsys, ["simulate", str(case)], str(case), "physics.floor_static_friction", "-2.0")


BAD_JSON_CASES = {
    "negative damping": (_set("input.physics.bond_damping_z", -0.5), "bond_damping_z must be >= 0"),
    "fractional dims": (_set("input.dims", [4.5, 2, 2]), "input.dims must be three whole numbers"),
    "material lacking E_Pa": (_set("input.physics.materials.1", {"density_kg_m3": 1e6}), "'E_Pa'"),
    "input is a list": (_set("input", [1, 2]), "malformed case file"),
    "fixed region is a number": (_set("input.physics.fixed_region", 7), "malformed case file"),
    "materials is a list": (_set("input.physics.materials", [1]), "malformed case file"),
    "huge integer modulus": (_set("input.physics.materials.1.E_Pa", 10**400), "out of range"),
    "nested too deeply": (lambda data: data["input"].update(materials="@"), "nested too deeply"),
}


@pytest.mark.parametrize("kind", list(BAD_JSON_CASES))
def test_bad_json_cases_are_named_errors(tmp_path, capsys, kind):
    edit, message = BAD_JSON_CASES[kind]
    case = json_case(tmp_path, edit)
    if kind == "nested too deeply":  # 100000 nested lists: json's recursion limit
        case.write_text(case.read_text().replace('"@"', "[" * 100_000 + "]" * 100_000))
    assert_cli_names(capsys, ["simulate", str(case)], str(case), message)


@pytest.mark.parametrize(("old", "new", "message"), [
    ("<X_Voxels>4</X_Voxels>", "<X_Voxels>4.5</X_Voxels>", "must be whole numbers"),
    ("<X_Voxels>4</X_Voxels>", "<X_Voxels>1e400</X_Voxels>", "must be whole numbers"),
    ("<Y_Voxels>2</Y_Voxels>", "<Y_Voxels>two</Y_Voxels>", "must be whole numbers"),
])
def test_bad_vxa_cases_are_named_errors(tmp_path, capsys, old, new, message):
    case = vxa_case(tmp_path, old, new)
    assert_cli_names(capsys, ["simulate", str(case)], str(case), message)


BAD_SAMS_ENTRIES = {
    "entry is a number": (7, "entry 'x': expected an object"),
    "materials of strings": ({"dims": [1, 1, 2], "materials": ["a", "b"]}, "materials must be a flat list of integer"),
    "materials not filling dims": ({"dims": [2, 2, 2], "materials": [1, 3]}, "holds 2 ids, dims [2, 2, 2] need 8"),
    "dims with a fraction": ({"dims": [2.5, 2, 2], "materials": [1] * 10}, "dims must be three positive integers"),
    "role not a string": ({"role": ["afpo"]}, "role must be a string"),
    "fitness not a number": ({"fitness": "high"}, "fitness must be a finite number or null"),
}


@pytest.mark.parametrize("kind", list(BAD_SAMS_ENTRIES))
def test_bad_sams_json_entries_are_named_errors(tmp_path, kind):
    import json

    from softcoevo.errors import InputFileError

    entry, message = BAD_SAMS_ENTRIES[kind]
    path = tmp_path / "sams.json"
    path.write_text(json.dumps({"x": entry}))
    with pytest.raises(InputFileError, match=re.escape(f"{path}: ") + ".*" + re.escape(message)):
        layout.read_sams_json(path)


def test_a_deeply_nested_sams_json_is_a_named_error(tmp_path):
    from softcoevo.errors import InputFileError

    path = tmp_path / "sams.json"
    path.write_text('{"x": ' + "[" * 100_000 + "]" * 100_000 + "}")
    with pytest.raises(InputFileError, match="nested too deeply"):
        layout.read_sams_json(path)


def test_figures_name_a_bad_sams_json_entry(tmp_path):
    import json

    from softcoevo.errors import InputFileError
    from softcoevo.figures.build import build_figures

    res = tmp_path / "res"
    config = _synthetic_results(res)
    (res / "robustness").mkdir()
    (res / "robustness" / "sams.json").write_text(json.dumps({"coevolution": {"role": "coevolution", "materials": "1,3"}}))
    with pytest.raises(InputFileError, match="sams.json: entry 'coevolution': materials must be"):
        build_figures(config, results=res, out=tmp_path / "figs", animate=False)


# -- the workflow's attempt marker -------------------------------------------------------------------
def test_a_planted_attempt_marker_link_is_replaced_not_followed(tmp_path):
    """A run under the workflow (--attempt) writes its attempt marker by a fresh file renamed over the name,
    reads it only when it is a plain file, and removes it at the end: the planted link's target stays."""
    import subprocess
    import sys

    import yaml

    root = Path(__file__).resolve().parents[1]
    cfg = tmp_path / "c.yaml"
    cfg.write_text(yaml.safe_dump({
        "encoding": {"sam_neat_config": str(root / "config/neat/morphology.cfg"),
                     "controller_neat_config": str(root / "config/neat/controller.cfg")},
        "coevolution": {"population_size": 6, "generations": 1, "n_values": [1]},
    }))
    run = tmp_path / "run"
    target = plant_link_to_file(run / layout.ATTEMPT_MARKER, tmp_path)
    res = subprocess.run([sys.executable, "-m", "softcoevo.cli", "coevolve", "--config", str(cfg), "--strategy", "NF",
                          "--n", "1", "--seed", "0", "--out", str(run), "--attempt", "0123456789abcdef"],
                         capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    assert_untouched_file(target)
    assert not os.path.lexists(run / layout.ATTEMPT_MARKER)  # the attempt is over
    assert runio.outputs_complete(run)


def test_the_workflow_writes_its_used_config_through_no_planted_link(tmp_path):
    """The config file the workflow writes while it parses: a planted configs/ link is refused by name."""
    import subprocess
    import sys

    root = Path(__file__).resolve().parents[1]
    for name in ("Snakefile", "workflow", "config", "profiles"):
        (tmp_path / name).symlink_to(root / name)
    target = plant_link_to_dir(tmp_path / "res" / layout.CONFIGS, tmp_path)
    res = subprocess.run([sys.executable, "-m", "snakemake", "--list-rules", "--configfile", "config/smoke.yaml",
                          "--config", "results_dir=res"], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert res.returncode != 0
    out = res.stdout + res.stderr
    assert "cannot write the used config: results_dir: " in out and f"{layout.CONFIGS}' is a symbolic link" in out, out
    assert_untouched_dir(target)


def test_restore_refuses_a_planted_link_in_the_results_dir(tmp_path):
    """`restore` unpacks published runs into the results directory: a planted link below it (here the
    coevolution/ folder) is refused by name and nothing is written through it."""
    import yaml

    from softcoevo import studyconfig
    from softcoevo.published import read_manifest, restore_runs

    root = Path(__file__).resolve().parents[1]
    published = root / "reproduction" / "hyperneat-n2"
    config = studyconfig.from_mapping(yaml.safe_load((root / read_manifest(published)["config"]).read_text()),
                                      check_files=False)
    res = tmp_path / "res"
    target = plant_link_to_dir(res / layout.COEVOLUTION_RUN.split("/")[0], tmp_path)
    with pytest.raises(ValueError, match=r"coevolution' is a symbolic link; the directories under"):
        restore_runs(config, published=published, results=res)
    assert_untouched_dir(target)
