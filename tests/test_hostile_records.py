"""What a file says is checked before it is believed, and every input is bounded before work starts (issue 34).

One section per class of the issue, each with cases of its own:

1. a checkpoint's contents (non-finite or out-of-range genes, emptied populations, cached simulations and
   best-ever records beyond what a simulation gives, counters that disagree with the rows);
2. records without the digest that vouches for them, forged claims that a re-simulation contradicts,
   run.json sections of the wrong type, physics a config could not set;
3. bounds before work (file sizes before parsing, steps before a simulation, frames a page holds, numeric
   options);
4. what each file of a results directory or published folder is (FIFOs, links, hard links, the lock);
5. the engine's refusals name the case file.

Every refusal is the CLI's one line (status 2, no traceback) naming the file and the field, and a refused
record leaves the files it would have changed as they were.
"""

from __future__ import annotations

import gzip
import hashlib
import json
import math
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from softcoevo import cli, records
from softcoevo.layout import CHECKPOINT_JSON, LOCK, RUN_FILES

ROOT = Path(__file__).resolve().parents[1]
VICTIM = "precious: must stay as it is\n"


def _config(tmp: Path, **physics) -> Path:
    path = tmp / "c.yaml"
    path.write_text(yaml.safe_dump({
        "physics": {"stop_time_s": 0.02, **physics},
        "encoding": {"sam_neat_config": str(ROOT / "config/neat/morphology.cfg"),
                     "controller_neat_config": str(ROOT / "config/neat/controller.cfg")},
        "coevolution": {"population_size": 4, "generations": 1, "n_values": [1]},
        "afpo": {"population_size": 4, "generations": 1},
        "robustness": {"n_controllers": 3, "strategy": "NF", "published_sams": str(tmp / "absent.json")},
    }))
    return path


def _refused(capsys, args: list[str], *expected: str) -> str:
    """The CLI refuses with status 2 and one line holding each of ``expected``."""
    assert cli.main(args) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and err.count("\n") == 1, err
    for text in expected:
        assert text in err, (text, err)
    return err


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """(config, coevolution run, AFPO run): two tiny finished runs, copied by each test that damages one."""
    tmp = tmp_path_factory.mktemp("runs")
    cfg = _config(tmp)
    assert cli.main(["coevolve", "--config", str(cfg), "--strategy", "NF", "--n", "1", "--seed", "0",
                     "--out", str(tmp / "coev")]) == 0
    assert cli.main(["afpo", "--config", str(cfg), "--seed", "0", "--out", str(tmp / "afpo")]) == 0
    return cfg, tmp / "coev", tmp / "afpo"


def _copy(run: Path, tmp_path: Path) -> Path:
    target = tmp_path / run.name
    shutil.copytree(run, target)
    return target


def _args(cfg: Path, run: Path) -> list[str]:
    if run.name == "coev":
        return ["coevolve", "--config", str(cfg), "--strategy", "NF", "--n", "1", "--seed", "0", "--out", str(run)]
    return ["afpo", "--config", str(cfg), "--seed", "0", "--out", str(run)]


def _edit_checkpoint(run: Path, edit) -> None:
    path = run / CHECKPOINT_JSON
    state = json.loads(path.read_text())
    edit(state)
    path.write_text(json.dumps(state, allow_nan=True))


def _outputs(run: Path) -> dict[str, bytes]:
    return {name: (run / name).read_bytes() for name in RUN_FILES}


# -- 1. a checkpoint's contents ---------------------------------------------------------------------
def _first_node(state, population="sam"):
    return state[population]["population"][0]["nodes"][0]


def _cache_columns(state, dz: float):
    cache = state["evaluator"]["cache"]
    values = np.full(2 * cache["size"], dz, dtype="<f8")
    cache["displacements"] = __import__("base64").b64encode(values.tobytes()).decode()
    cache["diverged"] = __import__("base64").b64encode(bytes(cache["size"])).decode()


def _set_best_ever(state, value: float):
    state["best"]["sam"]["fitness"] = value
    for row in state["rows"]:
        if row["population"] == "sam":
            row["best_ever_fitness"] = value  # consistent with the rows: the range alone refuses it


COEVOLUTION_CASES = {
    "NaN bias": (lambda s: _first_node(s).update(bias=float("nan")), "sam.population[0].nodes[0].bias: nan is not a finite"),
    "infinite response": (lambda s: _first_node(s, "controller").update(response=float("inf")),
                          "controller.population[0].nodes[0].response: inf is not a finite"),
    "bias beyond the NEAT range": (lambda s: _first_node(s).update(bias=1e6), "outside the NEAT config's range"),
    "unknown activation": (lambda s: _first_node(s).update(activation="os.system"), "not one of the NEAT config's options"),
    "connection to a missing node": (lambda s: s["sam"]["population"][0]["connections"][0].update(key=[-1, 999]),
                                     "connection to 999, which is not a node"),
    "emptied population": (lambda s: s["sam"].update(population=[]), "sam.population: empty"),
    "emptied species set": (lambda s: s["controller"]["species"].update(species=[]), "controller.species.species: empty"),
    "species without members": (lambda s: s["sam"]["species"]["species"][0].update(members=[]), "sam.species.species[0].members: empty"),
    "genome in a species that does not hold it": (lambda s: s["sam"]["species"]["genome_to_species"][0].__setitem__(1, 999),
                                                  "sam.species.genome_to_species[0]: genome"),
    "NaN in a species' fitness history": (lambda s: s["sam"]["species"]["species"][0].update(fitness_history=[float("nan")]),
                                          "fitness_history[0]: nan is not a finite"),
    "cache claiming 1e9 m": (lambda s: _cache_columns(s, 1e9), "evaluator.cache[0].reading: a simulation that did not fail reports 1000000000.0"),
    "cache claiming NaN without divergence": (lambda s: _cache_columns(s, float("nan")), "evaluator.cache[0].reading"),
    "best-ever of 1e300 m": (lambda s: _set_best_ever(s, 1e300), "best_ever_fitness: 1e+300 lies outside"),
    "best-ever disagreeing with the rows": (lambda s: s["best"]["sam"].update(fitness=0.5),
                                            "best.sam.fitness: 0.5, but the latest sam row's best-ever fitness"),
    "step counter behind the rows": (lambda s: s.update(half_step=1, finished=False), "rows: 4 rows for 2 completed steps"),
    "step counter beyond the run": (lambda s: s.update(half_step=9), "half_step: expected an integer in [-1, 3]"),
    "rows out of order": (lambda s: s["rows"][2].update(half_step=1), "rows[2].half_step: expected 2"),
    "counters that disagree with the rows": (lambda s: s["evaluator"]["counts"].__setitem__(1, 1), "evaluator.counts[1]: 1, but the rows add up"),
    "negative simulation count": (lambda s: s["rows"][0].update(n_simulations=-5), "rows[0].n_simulations: expected an integer >= 0"),
    "mean fitness of infinity": (lambda s: s["rows"][1].update(mean_fitness=float("inf")), "rows[1].mean_fitness: inf is not a finite"),
}


@pytest.mark.parametrize("kind", list(COEVOLUTION_CASES))
def test_a_coevolution_checkpoint_that_no_run_writes_is_refused_by_its_field(runs, tmp_path, capsys, kind):
    cfg, coev, _ = runs
    run = _copy(coev, tmp_path)
    edit, message = COEVOLUTION_CASES[kind]
    _edit_checkpoint(run, edit)
    before = _outputs(run)
    _refused(capsys, _args(cfg, run), f"{run / CHECKPOINT_JSON}: ", message, "delete it to restart")
    assert _outputs(run) == before  # the run never started from it


AFPO_CASES = {
    "NaN weight": (lambda s: s["population"][1]["controller"]["connections"][0].update(weight=float("nan")),
                   "population[1].controller.connections[0].weight: nan is not a finite"),
    "emptied population": (lambda s: s.update(population=[]), "population: empty"),
    "individual of 1e300 m": (lambda s: s["population"][0].update(fitness=1e300), "population[0].fitness: 1e+300 lies outside"),
    "best-ever of 1e300 m": (lambda s: s["best"].update(fitness=1e300), "best.fitness: 1e+300 lies outside"),
}


@pytest.mark.parametrize("kind", list(AFPO_CASES))
def test_an_afpo_checkpoint_that_no_run_writes_is_refused_by_its_field(runs, tmp_path, capsys, kind):
    cfg, _, afpo = runs
    run = _copy(afpo, tmp_path)
    edit, message = AFPO_CASES[kind]
    _edit_checkpoint(run, edit)
    _refused(capsys, _args(cfg, run), f"{run / CHECKPOINT_JSON}: ", message)


def test_the_untouched_checkpoints_pass_the_checks(runs, tmp_path):
    """Every case above is refused for its edit: the runs' own checkpoints pass (and resume as finished)."""
    cfg, coev, afpo = runs
    for run in (coev, afpo):
        copy = _copy(run, tmp_path)
        assert cli.main(_args(cfg, copy)) == 0


def test_the_physical_bound_is_what_its_docstring_says():
    from softcoevo.physics import PhysicsParams

    paper = PhysicsParams.paper()
    assert records.max_displacement_m(paper) == pytest.approx(4 * 0.05 * math.sqrt(20**2 + 8**2 + 8**2))
    assert records.max_displacement_m(paper.replace(lattice_dim=0.01)) == pytest.approx(0.92, abs=0.005)
    fall = paper.replace(gravity_enabled=True, gravity_acc=-9.81, stop_time=2.0)
    assert records.max_displacement_m(fall) - records.max_displacement_m(paper) == pytest.approx(0.5 * 9.81 * 4)
    assert records.reading_bound(paper, "tip_angle") == math.pi
    # every fitness a published run recorded lies far inside it: the paper's 0.07-s task moves the end by
    # millimetres, the 12-s bend task by at most about 0.2 m, both well inside a tenth of the bound
    best = {p: json.loads(gzip.decompress(p.read_bytes()))["fitness"] for p in (ROOT / "reproduction").glob("*/afpo/*/best.json.gz")}
    paper_task = [f for p, f in best.items() if p.parts[-4] != "bend"]
    if paper_task:
        assert max(abs(f) for f in paper_task) < records.max_displacement_m(paper) / 100
    if best:
        assert max(abs(f) for f in best.values()) < records.max_displacement_m(paper) / 10


# -- 2. records without their proof, forged claims, run.json sections ---------------------------------
def _redigest(run: Path, **run_json_changes) -> None:
    """What an editor who knows the format does: recompute every digest run.json records."""
    info = json.loads((run / "run.json").read_text())
    for name in info["execution"]["outputs_sha256"]:
        info["execution"]["outputs_sha256"][name] = hashlib.sha256((run / name).read_bytes()).hexdigest()
    info.update(run_json_changes)
    (run / "run.json").write_text(json.dumps(info, indent=1))


def _edit_best(run: Path, **changes) -> dict:
    best = json.loads((run / "best.json").read_text())
    for key, value in changes.items():
        if "." in key:
            outer, inner = key.split(".")
            best[outer][inner] = value
        else:
            best[key] = value
    (run / "best.json").write_text(json.dumps(best, indent=1) + "\n")
    return best


def _robustness(cfg: Path, tmp_path: Path, *runs: Path, extra: tuple[str, ...] = ()) -> list[str]:
    return ["robustness", "--config", str(cfg), "--coevolution", *(str(r / "best.json") for r in runs),
            "--out", str(tmp_path / "rob"), *extra]


def test_a_best_json_without_its_run_json_is_refused_or_taken_as_unverified(runs, tmp_path, capsys):
    cfg, coev, _ = runs
    run = _copy(coev, tmp_path)
    (run / "run.json").unlink()
    _edit_best(run, fitness=0.5)
    _refused(capsys, _robustness(cfg, tmp_path, run), f"{run / 'best.json'}: no run.json", "--unverified")
    assert not (tmp_path / "rob").exists()
    assert cli.main(_robustness(cfg, tmp_path, run, extra=("--unverified",))) == 0
    out = capsys.readouterr().out
    sams = json.loads((tmp_path / "rob" / "sams.json").read_text())
    assert "unverified" in sams["coevolution"]["source"] and "unverified" in out


@pytest.mark.parametrize("forgery", ["fitness raised", "fitness and its re-simulation raised", "body swapped"])
def test_a_forged_best_json_with_recomputed_digests_is_refused_by_its_re_simulation(runs, tmp_path, capsys, forgery):
    cfg, coev, afpo = runs
    run = _copy(coev, tmp_path)
    if forgery == "fitness raised":
        _edit_best(run, fitness=0.01)
        field = "key 'fitness'"
    elif forgery == "fitness and its re-simulation raised":
        _edit_best(run, fitness=0.01, **{"resimulated.displacement_z": 0.01})
        field = "key 'resimulated.displacement_z'"
    else:  # the AFPO run's body under the coevolution run's claim
        other = json.loads((afpo / "best.json").read_text())
        _edit_best(run, phase_offsets=[v + 0.25 for v in other["phase_offsets"]])
        field = "key 'resimulated.displacement_z'"
    _redigest(run, best_fitness=json.loads((run / "best.json").read_text())["fitness"])
    _refused(capsys, _robustness(cfg, tmp_path, run, coev), f"{run / 'best.json'}: {field}", "re-simulat")
    # the same for a SAM given by hand, and for the viewer
    _refused(capsys, ["robustness", "--config", str(cfg), "--sam", f"mine={run / 'best.json'}", "--out", str(tmp_path / "r2")],
             f"{run / 'best.json'}: {field}")
    _refused(capsys, ["view", str(run), "--out", str(tmp_path / "p.html")], f"{run / 'best.json'}: {field}")


def test_an_intact_run_passes_its_re_simulation(runs, tmp_path):
    cfg, coev, afpo = runs
    assert cli.main(["robustness", "--config", str(cfg), "--coevolution", str(coev / "best.json"), "--afpo",
                     str(afpo / "best.json"), "--out", str(tmp_path / "rob")]) == 0
    assert cli.main(["view", str(coev), "--out", str(tmp_path / "p.html")]) == 0


RUN_JSON_SECTIONS = {
    "execution a list": ("execution", [1, 2], "execution"),
    "settings a string": ("settings", "paper", "settings"),
    "counts a number": ("counts", 7, "counts"),
    "study_config a list": ("study_config", ["physics"], "study_config"),
    "best_fitness a string": ("best_fitness", "high", "best_fitness"),
    "best_fitness of 1e300": ("best_fitness", 1e300, "best_fitness"),
}


@pytest.mark.parametrize("kind", list(RUN_JSON_SECTIONS))
def test_run_json_sections_of_the_wrong_type_are_named(runs, tmp_path, capsys, kind):
    cfg, coev, _ = runs
    key, value, field = RUN_JSON_SECTIONS[kind]
    run = _copy(coev, tmp_path)
    info = json.loads((run / "run.json").read_text())
    info[key] = value
    (run / "run.json").write_text(json.dumps(info))
    where = f"{run / 'run.json'}: key '{field}"
    _refused(capsys, _robustness(cfg, tmp_path, run), where)
    _refused(capsys, ["view", str(run), "--out", str(tmp_path / "p.html")], where)
    _refused(capsys, _args(cfg, run), f"{run / 'run.json'}: ")  # a rerun: it differs from the digest the checkpoint keeps


@pytest.mark.parametrize(("key", "value", "rule"), [
    ("floor_slope_deg", 90.0, "physics.floor_slope_deg"),
    ("stop_time_s", -1.0, "physics.stop_time_s"),
    ("fluid_viscosity_pa_s", -3.0, "physics.fluid_viscosity_pa_s"),
    ("preset", "moon", "physics.preset"),
])
def test_view_refuses_physics_in_run_json_that_the_config_schema_refuses(runs, tmp_path, capsys, key, value, rule):
    _, coev, _ = runs
    run = _copy(coev, tmp_path)
    info = json.loads((run / "run.json").read_text())
    for section in (info["settings"], info["study_config"]):
        section["physics"][key] = value
    (run / "run.json").write_text(json.dumps(info))
    _refused(capsys, ["view", str(run), "--out", str(tmp_path / "p.html")], str(run / "run.json"), rule)
    assert not (tmp_path / "p.html").exists()


# -- 3. bounds before work --------------------------------------------------------------------------
def test_a_10_mb_config_is_refused_by_its_size_before_it_is_parsed(tmp_path, capsys, monkeypatch):
    path = tmp_path / "big.yaml"
    path.write_text("coevolution:\n  seeds: [" + "0, " * 3_500_000 + "0]\n")
    assert path.stat().st_size > 10 * 2**20
    monkeypatch.setattr(yaml, "safe_load", lambda *a, **k: pytest.fail("parsed before its size was checked"))
    t0 = time.monotonic()
    _refused(capsys, ["estimate", "--config", str(path)], f"{path}: larger than 1 MiB", "before parsing")
    assert time.monotonic() - t0 < 5


def _case(tmp_path: Path, *, stop_time: float, lattice: float = 0.05, dims=(20, 8, 8), name="case.json") -> Path:
    """A study-sized bilayer (passive below, active above) as a voxelyze_ref/v1 JSON case."""
    nx, ny, nz = dims
    layer = nx * ny
    materials = [1] * (layer * (nz // 2)) + [3] * (layer * (nz - nz // 2))
    path = tmp_path / name
    path.write_text(json.dumps({"schema": "voxelyze_ref/v1", "case": "bilayer", "input": {
        "dims": list(dims), "materials": materials, "phase_offsets": [0.0] * len(materials),
        "physics": {"stop_time_s": stop_time, "lattice_dim_m": lattice}}}))
    return path


def test_a_simulation_of_tens_of_millions_of_steps_is_refused_before_it_starts(tmp_path, capsys):
    case = _case(tmp_path, stop_time=60.0, lattice=1e-5, dims=(4, 2, 2))
    t0 = time.monotonic()
    err = _refused(capsys, ["simulate", str(case)], f"{case}: the simulation needs about", "engine steps",
                   "--max-steps 5,000,000", "give --max-steps")
    assert time.monotonic() - t0 < 10
    steps = int(err.split("about ")[1].split(" engine")[0].replace(",", ""))
    assert 50e6 < steps < 200e6  # 60 s at the time step of a 10 micrometre voxel of the paper's materials


def test_a_long_simulation_prints_its_estimate_and_progress(tmp_path, capsys, monkeypatch):
    from softcoevo import simbudget

    monkeypatch.setattr(simbudget, "PROGRESS_AFTER_S", 0.0)
    monkeypatch.setattr(simbudget, "PROGRESS_EVERY_S", 0.05)
    case = _case(tmp_path, stop_time=2.0)
    assert cli.main(["simulate", str(case), "--max-steps", "1000"]) == 0
    err = capsys.readouterr().err
    assert f"softcoevo simulate: {case}: about 625 engine steps of 0.0032 s" in err and "done in" in err


def test_the_step_estimate_is_the_engines_count():
    from softcoevo import simbudget
    from softcoevo.physics import PhysicsParams, simulate

    m = np.ones((6, 3, 3), dtype=np.uint8)
    m[:, :, 2] = 3
    o = np.zeros(m.shape)
    for stop in (0.07, 0.5, 1.3):
        params = PhysicsParams.paper().replace(stop_time=stop)
        assert simbudget.estimate(m, o, params).steps == simulate(m, o, params).num_steps


def test_the_viewer_shows_a_long_window_within_the_frames_a_page_holds(tmp_path, capsys):
    from softcoevo import simbudget
    from softcoevo.viewer.payload import read_payload

    case = _case(tmp_path, stop_time=20.0)  # the bending task's window: 6245 steps
    out = tmp_path / "long.html"
    assert cli.main(["view", str(case), "--out", str(out)]) == 0
    payload = read_payload(out.read_text(encoding="utf-8"), source=str(out))
    run = payload["runs"][0]
    assert 400 < run["frames"] <= simbudget.MAX_PAGE_FRAMES
    assert run["times_s"][-1] == pytest.approx(20.0, abs=run["record_every"] * run["dt_s"])  # the whole window
    assert any("a frame every" in note for note in payload["notes"])
    assert out.stat().st_size < 60 * 2**20


def test_frames_every_keeps_every_run_within_the_page_bound():
    from softcoevo import simbudget

    assert simbudget.frames_every(22, voxels=1280) == 1  # the paper's runs: every step, as before
    for steps, voxels, runs in ((18750, 1280, 1), (6250, 1280, 3), (10**7, 1280, 1), (5000, 10**6, 1)):
        k = simbudget.frames_every(steps, voxels=voxels, runs=runs)
        frames = steps // k + 1
        assert frames <= simbudget.MAX_PAGE_FRAMES and frames * 8 * voxels * runs <= simbudget.PAGE_BYTES + 8 * voxels * runs


@pytest.mark.parametrize(("args", "option"), [
    (["--threads", "0"], "--threads: expected an integer in [1, 1024], got 0"),
    (["--threads", str(10**30)], "--threads: expected an integer in [1, 1024]"),
])
def test_numeric_options_are_checked_at_the_cli(runs, tmp_path, capsys, args, option):
    cfg, coev, _ = runs
    _refused(capsys, _robustness(cfg, tmp_path, coev, extra=tuple(args)), option)


@pytest.mark.parametrize(("args", "option"), [
    (["--record-every", "0"], "--record-every: expected an integer in [1, 2147483647], got 0"),
    (["--record-every", "-3"], "--record-every: expected an integer in [1, 2147483647], got -3"),
    (["--max-steps", "0"], "--max-steps: expected an integer >= 1"),
    (["--record-every", str(10**20)], "--record-every: expected an integer in [1, 2147483647]"),
    (["--compare", "max_steps=99999999999999999999"], "--compare: max_steps takes an integer of the engine's range"),
    (["--compare", "temp_period=inf"], "--compare: temp_period takes a finite number"),
])
def test_the_viewers_numeric_options_are_checked_at_the_cli(runs, tmp_path, capsys, args, option):
    _, coev, _ = runs
    _refused(capsys, ["view", str(coev), "--out", str(tmp_path / "p.html"), *args], option)


def test_a_huge_case_file_is_refused_before_it_is_parsed(tmp_path, capsys):
    path = tmp_path / "huge.json"
    with open(path, "wb") as fh:
        fh.truncate(200 * 2**20)  # sparse: no disk, no time
    _refused(capsys, ["simulate", str(path)], f"{path}: 200.0 MiB", "before parsing")


def test_a_checkpoint_above_its_bound_is_refused_before_it_is_parsed(runs, tmp_path, capsys, monkeypatch):
    from softcoevo import runio

    cfg, coev, _ = runs
    run = _copy(coev, tmp_path)
    monkeypatch.setattr(runio, "MAX_CHECKPOINT_BYTES", 1000)
    _refused(capsys, _args(cfg, run), f"{run / CHECKPOINT_JSON}: ", "refused before reading it")


# -- 4. what each file is ---------------------------------------------------------------------------
def _in_child(args: list[str], cwd: Path, timeout: float = 60) -> subprocess.CompletedProcess:
    """The CLI in a child process: a file that blocks its reader must not hang the test."""
    return subprocess.run([sys.executable, "-m", "softcoevo.cli", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout)


@pytest.fixture(scope="module")
def published(runs, tmp_path_factory):
    """(checkout, published folder): the two runs published as a study of one coevolution and one AFPO run."""
    cfg, coev, afpo = runs
    root = tmp_path_factory.mktemp("checkout")
    results = root / "results"
    shutil.copytree(coev, results / "coevolution/NF/n1/seed0")
    shutil.copytree(afpo, results / "afpo/seed0")
    data = yaml.safe_load(cfg.read_text())
    data["results_dir"] = "results"
    data["coevolution"]["seeds"] = [0]
    data["afpo"]["seeds"] = [0]
    (root / "study.yaml").write_text(yaml.safe_dump(data))
    cwd = os.getcwd()
    os.chdir(root)
    try:
        assert cli.main(["robustness", "--config", "study.yaml", "--coevolution", "results/coevolution/NF/n1/seed0/best.json",
                         "--afpo", "results/afpo/seed0/best.json", "--out", "results/robustness"]) == 0
        assert cli.main(["publish", "--config", "study.yaml", "--results", "results", "--out", "published"]) == 0
    finally:
        os.chdir(cwd)
    return root, root / "published"


@pytest.fixture
def checkout(published, tmp_path, monkeypatch):
    root = tmp_path / "checkout"
    shutil.copytree(published[0], root, symlinks=True)
    monkeypatch.chdir(root)
    return root


@pytest.mark.parametrize("command", ["restore", "regenerate"])
def test_a_fifo_in_place_of_the_manifest_is_refused_without_blocking(checkout, command):
    manifest = checkout / "published" / "published.json"
    manifest.unlink()
    os.mkfifo(manifest)
    proc = _in_child([command, "--published", "published", *(["--results", "again"] if command == "restore" else [])],
                     cwd=checkout)
    assert proc.returncode == 2, proc.stderr
    assert "published.json: a FIFO (named pipe), not a regular file" in proc.stderr


def test_a_fifo_in_place_of_a_published_run_file_is_refused_without_blocking(checkout):
    gz = checkout / "published/coevolution/NF/n1/seed0/best.json.gz"
    gz.unlink()
    os.mkfifo(gz)
    proc = _in_child(["regenerate", "--published", "published", "--out", "again"], cwd=checkout)
    assert proc.returncode == 2 and "best.json.gz: a FIFO" in proc.stderr, proc.stderr


def test_a_published_run_without_its_run_json_is_refused_by_regenerate_and_restore(checkout, capsys):
    run = checkout / "published/coevolution/NF/n1/seed0"
    (run / "run.json.gz").unlink()
    best = json.loads(gzip.decompress((run / "best.json.gz").read_bytes()))
    best["fitness"] = 0.5
    (run / "best.json.gz").write_bytes(gzip.compress(json.dumps(best).encode(), mtime=0))
    for command in (["regenerate", "--published", "published", "--out", "again"],
                    ["restore", "--published", "published", "--results", "again"]):
        _refused(capsys, command, "published/coevolution/NF/n1/seed0: holds", "no run.json.gz, the record that vouches")
    assert not (checkout / "again/coevolution/NF/n1/seed0/best.json").exists()


@pytest.mark.parametrize("name", ["robustness/sams.json", "methods_robustness/bodies.tsv"])
def test_a_link_out_of_the_published_folder_is_refused_for_every_file_restore_copies(checkout, tmp_path, capsys, name):
    target = checkout / "published" / name
    secret = tmp_path / "secret.txt"
    secret.write_text(VICTIM)
    target.parent.mkdir(parents=True, exist_ok=True)
    target.unlink(missing_ok=True)
    target.symlink_to(secret)
    _refused(capsys, ["restore", "--published", "published", "--results", "again"],
             f"published/{name}: a link out of the published folder")
    assert not (checkout / "again" / name).exists() and secret.read_text() == VICTIM


@pytest.mark.parametrize("name", ["robustness/sams.json", "robustness/robustness.tsv"])
def test_a_link_out_of_the_results_is_not_published(checkout, tmp_path, capsys, name):
    target = checkout / "results" / name
    secret = tmp_path / "secret.txt"
    secret.write_text(target.read_text())
    target.unlink()
    target.symlink_to(secret)
    _refused(capsys, ["publish", "--config", "study.yaml", "--results", "results", "--out", "pub2"], f"results/{name}: a link out")


def test_a_link_inside_the_folder_is_no_file_of_the_project(checkout, capsys):
    run = checkout / "published/afpo/seed0"
    (run / "best.vxa.gz").unlink()
    (run / "best.vxa.gz").symlink_to(checkout / "published/coevolution/NF/n1/seed0/best.vxa.gz")
    _refused(capsys, ["restore", "--published", "published", "--results", "again"], "best.vxa.gz: a symbolic link")


def test_a_hard_link_in_place_of_a_run_file_is_refused(runs, tmp_path, capsys):
    cfg, coev, _ = runs
    run = _copy(coev, tmp_path)
    outside = tmp_path / "outside-best.json"
    os.link(run / "best.json", outside)  # the same bytes under a second name: the digest still matches
    _refused(capsys, _robustness(cfg, tmp_path, run), f"{run / 'best.json'}: a hard link (2 names")


def test_the_lock_writes_into_no_file_that_is_not_its_own(runs, tmp_path, capsys):
    cfg, coev, _ = runs
    run = _copy(coev, tmp_path)
    victim = tmp_path / "victim.txt"
    victim.write_text(VICTIM)
    (run / LOCK).unlink(missing_ok=True)
    os.link(victim, run / LOCK)
    _refused(capsys, _args(cfg, run), f"{run / LOCK}: a hard link")
    assert victim.read_text() == VICTIM


def test_a_fifo_lock_or_checkpoint_is_refused_without_blocking(runs, tmp_path):
    cfg, coev, _ = runs
    for name, words in ((LOCK, "not a regular file"), (CHECKPOINT_JSON, "a FIFO")):
        run = _copy(coev, tmp_path / name.strip("."))
        (run / name).unlink(missing_ok=True)
        os.mkfifo(run / name)
        proc = _in_child(_args(cfg, run), cwd=tmp_path)
        assert proc.returncode == 2 and f"{name}: {words}" in proc.stderr, proc.stderr


# -- 5. the engine's refusals name the case ---------------------------------------------------------
def test_an_engine_refusal_names_the_case_file(tmp_path, capsys):
    from softcoevo.commands.simulate import engine_call

    case = json.loads(_case(tmp_path, stop_time=0.05, dims=(4, 2, 2)).read_text())
    case["input"]["physics"]["materials"] = {"1": {"E_Pa": 1e300, "density_kg_m3": 1e-300},  # no finite time step
                                             "3": {"E_Pa": 5e6, "density_kg_m3": 1e6, "CTE": 0.01}}
    path = tmp_path / "stiff.json"
    path.write_text(json.dumps(case))
    for args in (["simulate", str(path)], ["view", str(path), "--out", str(tmp_path / "p.html")]):
        _refused(capsys, args, f"{path}: ", "time step is not a positive finite number")
    def fail(message):
        raise ValueError(message)

    with pytest.raises(ValueError, match="^case.vxa: simulate: boom$"):  # named by the case
        engine_call("case.vxa", lambda: fail("simulate: boom"))
    with pytest.raises(ValueError, match="^case.vxa: bad$"):  # a message that names it already is kept
        engine_call("case.vxa", lambda: fail("case.vxa: bad"))


def test_a_simulation_beyond_the_engines_own_bound_is_refused_before_it_starts(tmp_path, capsys):
    case = _case(tmp_path, stop_time=60.0, lattice=1e-6, dims=(2, 1, 2))  # about 940 million steps
    _refused(capsys, ["simulate", str(case), "--max-steps", str(10**12)], f"{case}: ", "more than the engine runs")


@pytest.mark.parametrize("plant", ["link out", "link inside", "hard link", "fifo"])
def test_regenerate_checks_the_robustness_files_for_what_they_are(checkout, tmp_path, plant):
    sams = checkout / "published/robustness/sams.json"
    elsewhere = tmp_path / "elsewhere.json"
    shutil.copy(sams, elsewhere)
    sams.unlink()
    if plant == "link out":
        sams.symlink_to(elsewhere)
    elif plant == "link inside":
        shutil.copy(elsewhere, checkout / "published/copy.json")
        sams.symlink_to(checkout / "published/copy.json")
    elif plant == "hard link":
        os.link(elsewhere, sams)
    else:
        os.mkfifo(sams)
    proc = _in_child(["regenerate", "--published", "published", "--out", "again"], cwd=checkout)
    assert proc.returncode == 2, proc.stderr
    words = {"link out": "a link out of the published folder", "link inside": "a symbolic link",
             "hard link": "a hard link", "fifo": "a FIFO"}[plant]
    assert "published/robustness/sams.json: " + words in proc.stderr, proc.stderr


def test_the_statistics_read_no_planted_sams_json(checkout, tmp_path, capsys):
    from softcoevo.layout import read_sams_json
    from softcoevo.errors import InputFileError

    sams = checkout / "results/robustness/sams.json"
    victim = tmp_path / "victim.json"
    victim.write_text(json.dumps({"x": {"role": "user"}}))
    sams.unlink()
    sams.symlink_to(victim)
    with pytest.raises(InputFileError, match="sams.json: a symbolic link"):
        read_sams_json(sams)
    sams.unlink()
    os.mkfifo(sams)
    with pytest.raises(InputFileError, match="sams.json: not a regular file"):
        read_sams_json(sams)


def test_offsets_beyond_the_engines_range_in_a_sam_file_are_named_by_it(runs, tmp_path, capsys):
    cfg, coev, _ = runs
    run = _copy(coev, tmp_path)
    best = json.loads((run / "best.json").read_text())
    _edit_best(run, phase_offsets=[1e300] + best["phase_offsets"][1:])
    _redigest(run)
    _refused(capsys, _robustness(cfg, tmp_path, run), f"{run / 'best.json'}: phase offsets beyond the engine's float32 range")


def test_an_engine_refusal_in_the_robustness_test_names_the_sam(tmp_path):
    from softcoevo.bodies import LoadedSam
    from softcoevo.physics import PhysicsParams
    from softcoevo.robustness import Arm, simulate_arms

    m = np.ones((4, 2, 2), dtype=np.uint8)
    sam = LoadedSam(materials=m, offsets=None, label="x", source="some/best.json")
    stiff = PhysicsParams.paper().replace(stop_time=1e4, max_steps=10)  # the engine refuses: steps beyond max_steps
    with pytest.raises(ValueError, match="^some/best.json: simulate"):
        simulate_arms([Arm(sam, "user")], np.zeros((1, 4, 2, 2)), params=stiff, threads=1)


# -- the bending task's readings (physics.reading): an angle's bound, a reading at rest ------------------
@pytest.fixture(scope="module")
def bend_run(tmp_path_factory):
    """A tiny coevolution run of the bending task read as the tip's angle (radians), held actuation."""
    tmp = tmp_path_factory.mktemp("bend")
    cfg = _config(tmp, preset="paper", contact_model="voxelyze2", actuation="held", reading="tip_angle",
                  stop_time_s=1.0, slow_damping_z=0.015, rest_speed_m_s=1.0e-4, rest_window_s=0.3)
    args = ["coevolve", "--config", str(cfg), "--strategy", "NF", "--n", "1", "--seed", "0", "--out", str(tmp / "coev")]
    assert cli.main(args) == 0
    return cfg, tmp / "coev"


def test_a_bending_run_passes_its_checks(bend_run, tmp_path):
    cfg, run = bend_run
    copy = _copy(run, tmp_path)
    assert cli.main(_args(cfg, copy)) == 0  # its checkpoint and run.json read back
    assert cli.main(_robustness(cfg, tmp_path, copy)) == 0  # its best.json re-simulated


def test_a_bending_checkpoint_claiming_an_angle_beyond_pi_is_refused(bend_run, tmp_path, capsys):
    cfg, run = bend_run
    copy = _copy(run, tmp_path)
    _edit_checkpoint(copy, lambda s: _cache_columns(s, 4.0))  # 4 rad: no tip turns that far
    _refused(capsys, _args(cfg, copy), "evaluator.cache[0].reading: a simulation that did not fail reports 4.0",
             "|value| <= 3.14")


def test_a_forged_tip_angle_is_refused_by_its_re_simulation(bend_run, tmp_path, capsys):
    cfg, run = bend_run
    copy = _copy(run, tmp_path)
    _edit_best(copy, fitness=1.0)
    _redigest(copy, best_fitness=1.0)
    _refused(capsys, _robustness(cfg, tmp_path, copy), f"{copy / 'best.json'}: key 'fitness'", "re-simulated")
    copy2 = _copy(run, tmp_path / "b")
    best = json.loads((copy2 / "best.json").read_text())
    best["resimulated"]["readings"]["tip_angle"] = 1.0
    (copy2 / "best.json").write_text(json.dumps(best, indent=1) + "\n")
    _redigest(copy2)
    _refused(capsys, _robustness(cfg, tmp_path, copy2), f"{copy2 / 'best.json'}: key 'resimulated.readings.tip_angle'")


def test_a_huge_neat_config_is_refused_before_parsing(tmp_path):
    from softcoevo.encoding.neatconfig import MAX_NEAT_CONFIG_BYTES, load_neat_config

    big = tmp_path / "big.cfg"
    big.write_text("[DefaultGenome]\n" + "# padding\n" * (MAX_NEAT_CONFIG_BYTES // 10 + 1))
    with pytest.raises(ValueError, match="refused before parsing"):
        load_neat_config(big)
    fifo = tmp_path / "fifo.cfg"
    os.mkfifo(fifo)
    with pytest.raises(ValueError, match="not a regular file"):
        load_neat_config(fifo)  # refused without opening: no hang
