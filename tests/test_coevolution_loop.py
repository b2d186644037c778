"""The round-robin loop: schedule, bad input, outputs, reproducibility (repeat, threads, SIGKILL + resume)."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from softcoevo.coevolution.neatdata import read_genomes
from softcoevo.coevolution.loop import (
    expected_simulations,
    half_step_population,
    n_half_steps,
    run_coevolution,
)
from softcoevo.studyconfig import StudyConfig, StudyConfigError, from_mapping

ROOT = Path(__file__).resolve().parents[1]
COMPARED = ("best.json", "best.vxa", "genomes.json")


def _raw(pop=5, generations=3, aggregation="arithmetic", stop=0.02) -> dict:
    return {
        "physics": {"stop_time_s": stop},
        "encoding": {"sam_neat_config": str(ROOT / "config/neat/morphology.cfg"),
                     "controller_neat_config": str(ROOT / "config/neat/controller.cfg")},
        "coevolution": {"population_size": pop, "generations": generations, "aggregation": aggregation,
                        "n_values": [1, 2]},
    }


def _config(**kwargs) -> StudyConfig:
    return from_mapping(_raw(**kwargs))


def _tsv_without_wall(path):
    lines = Path(path).read_text().splitlines()
    assert lines[0].split("\t")[-1] == "wall_s"
    return [line.rsplit("\t", 1)[0] for line in lines]


def _run_json_without_execution(path):
    info = json.loads(Path(path).read_text())
    assert "threads" in info["execution"] and "wall_s" in info["execution"]
    del info["execution"]
    return info


def assert_same_outputs(a, b):
    for name in COMPARED:
        assert (Path(a) / name).read_bytes() == (Path(b) / name).read_bytes(), name
    assert _tsv_without_wall(Path(a) / "generations.tsv") == _tsv_without_wall(Path(b) / "generations.tsv")
    assert _run_json_without_execution(Path(a) / "run.json") == _run_json_without_execution(Path(b) / "run.json")


# -- schedule ----------------------------------------------------------------------------------------
def test_half_step_count_and_order():
    assert n_half_steps(200) == 401
    pops = [half_step_population(h) for h in range(1, n_half_steps(200) + 1)]
    assert pops.count("sam") == 201 and pops.count("controller") == 200
    assert pops[0] == "sam" and pops[-1] == "sam" and half_step_population(0) == "sam"
    assert all(a != b for a, b in zip(pops, pops[1:]))
    # study-setup.md section 5 totals
    assert [expected_simulations("NF", n, 25, 200) for n in (1, 2, 3, 5, 10)] == [10650, 20675, 30700, 50750, 100875]
    assert expected_simulations("NFW", 10, 25, 200) == 201125


# -- bad input ---------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "config, kwargs, message",
    [
        ({}, dict(strategy="NX", n=1), r"strategy.*'NX'.*NF, NW, NFW, NR"),
        ({}, dict(strategy="NF", n=0), r"n: .*>= 1"),
        ({}, dict(strategy="NF", n=6), r"n=6.*population_size is 5.*n <= 5"),
        ({}, dict(strategy="NFW", n=3), r"2n=6.*population_size is 5.*n <= 2"),
        ({}, dict(strategy="NF", n=1, seed=-1), r"seed: expected an integer >= 0"),
        # k = 4 is allowed (adjacent pairs averaged); k = 8 (NFW, n = 4, not in the config's n_values) has no weight vector
        (dict(pop=8, aggregation="weighted"), dict(strategy="NFW", n=4),
         r"'weighted' has no weight vector for k=8.*allowed k: 1, 2, 3, 4, 5, 6, 7, 10, 20"),
    ],
)
def test_bad_run_arguments_are_refused_before_anything_runs(tmp_path, config, kwargs, message):
    """The run's own arguments (strategy, n, seed) are checked against the config by the loop."""
    out = tmp_path / "run"
    with pytest.raises(ValueError, match=message):
        run_coevolution(_config(**config), out, **{"seed": 0, **kwargs})
    assert not out.exists()


@pytest.mark.parametrize(
    "change, message",
    [
        (("coevolution", "aggregation", "mode"), r"key 'coevolution.aggregation'.*'mode' is not one of"),
        (("coevolution", "population_size", 1), r"key 'coevolution.population_size'"),
        (("coevolution", "generations", -1), r"key 'coevolution.generations'"),
        (("coevolution", "diverged_fitness", float("inf")), r"key 'coevolution.diverged_fitness': expected a finite number"),
        (("encoding", "mode", "cnn"), r"key 'encoding.mode'"),
        (("encoding", "sam_neat_config", "/nonexistent.cfg"), r"key 'encoding.sam_neat_config'.*nonexistent"),
    ],
)
def test_bad_config_values_are_refused_by_the_config(change, message):
    """Config values are checked once, by studyconfig; the loop receives them typed and never again."""
    raw = _raw()
    section, key, value = change
    raw[section][key] = value
    with pytest.raises(StudyConfigError, match=message):
        from_mapping(raw)


def test_cli_bad_strategy_exits_2_with_message(tmp_path):
    cfg_path = tmp_path / "c.yaml"
    cfg_path.write_text(yaml.safe_dump({"coevolution": {"population_size": 5, "n_values": [1]}}))
    proc = subprocess.run([sys.executable, "-m", "softcoevo.cli", "coevolve", "--config", str(cfg_path), "--strategy",
                           "BEST", "--n", "1", "--seed", "0", "--out", str(tmp_path / "r")],
                          capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert proc.returncode == 2, proc.stderr
    assert "strategy" in proc.stderr and "NF, NW, NFW, NR" in proc.stderr
    assert not (tmp_path / "r").exists()


# -- a small run -------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("coev") / "run"
    lines = []
    info = run_coevolution(_config(), out, strategy="NF", n=2, seed=0, threads=1, log=lines.append)
    return out, info, lines


def test_small_run_outputs(small_run):
    out, info, lines = small_run
    rows = [dict(zip(r[0].split("\t"), r_)) for r in [(Path(out) / "generations.tsv").read_text().splitlines()]
            for r_ in [x.split("\t") for x in r[1:]]]
    assert len(rows) == 1 + n_half_steps(3) == len(lines)
    assert [r["population"] for r in rows] == ["sam"] + ["sam", "controller"] * 3 + ["sam"]
    assert [int(r["generation"]) for r in rows] == [0, 1, 1, 2, 2, 3, 3, 4]
    pairs = [int(r["n_simulations"]) + int(r["n_cache_hits"]) for r in rows]
    assert pairs == [25] + [10] * 7  # P^2, then P * n per half-step
    assert sum(pairs) == expected_simulations("NF", 2, 5, 3) == info["counts"]["pairs"]
    # the best-ever columns never decrease and are the running max of the per-half-step best
    for pop in ("sam", "controller"):
        sub = [r for r in rows if r["population"] == pop]
        be = [float(r["best_ever_fitness"]) for r in sub]
        assert be == sorted(be)
    sam_best = max(float(r["best_fitness"]) for r in rows if r["population"] == "sam")
    best = json.loads((Path(out) / "best.json").read_text())
    assert best["fitness"] == sam_best == info["best_fitness"]
    assert best["schema"] == "softcoevo/best/v1" and best["dims"] == [20, 8, 8] and best["n"] == 2
    assert len(best["materials"]) == 1280 and len(best["phase_offsets"]) == 1280
    assert "ETA" in lines[-1] and "sims/s" in lines[-1] and "best " in lines[-1] and "mean " in lines[-1]


def test_best_json_is_consistent_with_the_genome_and_physics(small_run):
    from softcoevo.coevolution.neatpop import load_population_config
    from softcoevo.encoding import decode_morphology
    from softcoevo.physics import PhysicsParams, simulate

    out, info, _ = small_run
    best = json.loads((Path(out) / "best.json").read_text())
    genomes = read_genomes(Path(out) / "genomes.json")
    assert genomes["best_sam"].key == best["sam_genome_key"]
    assert len(genomes["sam_population"]) == 5 and len(genomes["controller_population"]) == 5
    cfg = load_population_config(str(ROOT / "config/neat/morphology.cfg"), 5)
    m = decode_morphology(genomes["best_sam"], cfg, mode="feedforward")
    flat = np.asarray(best["materials"], dtype=np.uint8).reshape(8, 8, 20).transpose(2, 1, 0)
    np.testing.assert_array_equal(flat, m)
    offsets = np.asarray(best["phase_offsets"]).reshape(8, 8, 20).transpose(2, 1, 0)
    direct = simulate(m, offsets, PhysicsParams.paper().replace(stop_time=0.02))
    assert best["resimulated"]["displacement_z"] == direct.displacement_z
    assert best["resimulated"]["diverged"] is False
    assert (Path(out) / "best.vxa").read_text().lstrip().startswith("<?xml")


def test_repeat_and_two_threads_are_bit_identical(small_run, tmp_path):
    out, _, _ = small_run
    run_coevolution(_config(), tmp_path / "again", strategy="NF", n=2, seed=0, threads=2, log=lambda s: None)
    assert_same_outputs(out, tmp_path / "again")
    run_coevolution(_config(), tmp_path / "other", strategy="NF", n=2, seed=1, threads=1, log=lambda s: None)
    assert (tmp_path / "other" / "genomes.json").read_bytes() != (out / "genomes.json").read_bytes()


def test_finished_run_is_a_noop(small_run):
    out, info, _ = small_run
    def mtimes():  # the lock file records each process that looked at the directory: not an output
        return {p.name: p.stat().st_mtime_ns for p in Path(out).iterdir() if p.name != ".lock"}

    before = mtimes()
    lines = []
    again = run_coevolution(_config(), out, strategy="NF", n=2, seed=0, threads=1, log=lines.append)
    assert again == json.loads((Path(out) / "run.json").read_text())
    assert "nothing to do" in lines[0]
    assert mtimes() == before


def test_resume_with_other_settings_is_refused(small_run):
    out, _, _ = small_run
    with pytest.raises(ValueError, match="n=2 but this run has n=1"):
        run_coevolution(_config(), out, strategy="NF", n=1, seed=0, log=lambda s: None)


@pytest.mark.parametrize("strategy, n, aggregation", [("NR", 2, "geometric"), ("NFW", 1, "weighted"), ("NW", 1, "harmonic")])
def test_other_strategies_run_and_repeat(tmp_path, strategy, n, aggregation):
    cfg = _config(pop=4, generations=2, aggregation=aggregation)
    a = run_coevolution(cfg, tmp_path / "a", strategy=strategy, n=n, seed=3, log=lambda s: None)
    run_coevolution(cfg, tmp_path / "b", strategy=strategy, n=n, seed=3, log=lambda s: None)
    assert_same_outputs(tmp_path / "a", tmp_path / "b")
    k = 2 * n if strategy == "NFW" else n
    assert a["counts"]["pairs"] == 16 + 5 * 4 * k


# -- SIGKILL and resume ------------------------------------------------------------------------------
def _cli(cfg_path, out, threads=1):
    return [sys.executable, "-m", "softcoevo.cli", "coevolve", "--config", str(cfg_path), "--strategy", "NF",
            "--n", "1", "--seed", "4", "--out", str(out), "--threads", str(threads)]


def _rows(out):
    try:
        return len((Path(out) / "generations.tsv").read_text().splitlines()) - 1
    except FileNotFoundError:
        return 0


def test_sigkill_and_resume_gives_the_same_files(tmp_path):
    cfg_path = tmp_path / "c.yaml"
    cfg_path.write_text(yaml.safe_dump(_config(pop=5, generations=12).as_dict()))
    ref, killed = tmp_path / "ref", tmp_path / "killed"
    subprocess.run(_cli(cfg_path, ref), check=True, capture_output=True, cwd=ROOT, timeout=120)
    total = 1 + n_half_steps(12)
    kills = 0
    for kill_after in (2, 12):
        proc = subprocess.Popen(_cli(cfg_path, killed), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=ROOT)
        deadline = time.monotonic() + 60
        while _rows(killed) < kill_after and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.001)
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGKILL)
            kills += 1
        proc.wait(timeout=30)
    assert kills >= 1, "the run finished before it could be killed"
    assert _rows(killed) < total
    done = subprocess.run(_cli(cfg_path, killed, threads=2), check=True, capture_output=True, text=True, cwd=ROOT,
                          timeout=120)
    assert "resuming after half-step" in done.stderr
    assert_same_outputs(ref, killed)
    sessions = json.loads((killed / "run.json").read_text())["execution"]["sessions"]
    assert len(sessions) == kills + 1


def test_initial_and_half_step_fitness_recomputed_by_hand(tmp_path):
    """Half-step 0 is the arithmetic mean over all partners even with 'weighted'; half-step 1 uses the
    top-n controllers of half-step 0 and the weighted rule; checked with direct decode + simulate."""
    from softcoevo.coevolution.loop import CoevolutionRun, CoevolutionSettings
    from softcoevo.encoding import decode_controller, decode_morphology
    from softcoevo.physics import simulate

    cfg = _config(pop=4, generations=1, aggregation="weighted")
    run = CoevolutionRun(CoevolutionSettings.from_study_config(cfg, strategy="NF", n=2, seed=7), tmp_path / "r",
                         log=lambda s: None)
    run._fresh()

    def direct(sam, ctrl):
        m = decode_morphology(sam, run.sam_cfg, mode="feedforward")
        return simulate(m, decode_controller(ctrl, run.ctrl_cfg, m, mode="feedforward"), run.params).displacement_z

    sams = dict(run.sam.population)
    ctrls = dict(run.ctrl.population)
    run._initial()
    table = {(s, c): direct(sams[s], ctrls[c]) for s in sams for c in ctrls}
    for s in sams:
        assert sams[s].fitness == pytest.approx(np.mean([table[s, c] for c in ctrls]), rel=1e-12, abs=1e-15)
    for c in ctrls:
        assert ctrls[c].fitness == pytest.approx(np.mean([table[s, c] for s in sams]), rel=1e-12, abs=1e-15)
    top2 = sorted(ctrls, key=lambda c: (-ctrls[c].fitness, c))[:2]
    run._half_step(1)
    assert run.sam.generation == 1 and run.ctrl.generation == 0
    for key, g in run.sam.population.items():
        hi, lo = sorted((direct(g, ctrls[c]) for c in top2), reverse=True)
        assert g.fitness == pytest.approx(0.6 * hi + 0.4 * lo, rel=1e-12, abs=1e-15)


def test_finished_run_rewrites_outputs_a_workflow_deleted(small_run, tmp_path):
    import shutil

    out, _, _ = small_run
    copy_dir = tmp_path / "copy"
    shutil.copytree(out, copy_dir)
    for name in ("best.json", "generations.tsv", "genomes.json"):
        (copy_dir / name).unlink()
    lines = []
    run_coevolution(_config(), copy_dir, strategy="NF", n=2, seed=0, threads=1, log=lines.append)
    assert "writing them again" in lines[0] and len(lines) == 1
    assert_same_outputs(out, copy_dir)
