"""AFPO loop: the generation scheme, progress beyond random search, reproducibility and resume."""

import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from softcoevo.coevolution.neatdata import read_genomes
from softcoevo.afpo.loop import AfpoSettings, run_afpo
from softcoevo.studyconfig import StudyConfig, StudyConfigError, from_mapping

ROOT = Path(__file__).resolve().parents[1]


def _raw(pop=6, generations=4, stop=0.02, active=False) -> dict:
    physics = {} if stop is None else {"stop_time_s": stop}
    return {
        "physics": physics,
        "encoding": {"sam_neat_config": str(ROOT / "config/neat/morphology.cfg"),
                     "controller_neat_config": str(ROOT / "config/neat/controller.cfg")},
        "afpo": {"population_size": pop, "generations": generations, "active_voxels_objective": active},
    }


def _config(**kwargs) -> StudyConfig:
    return from_mapping(_raw(**kwargs))


def _rows(out):
    lines = (Path(out) / "generations.tsv").read_text().splitlines()
    head = lines[0].split("\t")
    return [dict(zip(head, line.split("\t"))) for line in lines[1:]]


def _same(a, b):
    for name in ("best.json", "best.vxa", "genomes.json"):
        assert (Path(a) / name).read_bytes() == (Path(b) / name).read_bytes(), name
    strip = lambda p: [line.rsplit("\t", 1)[0] for line in (Path(p) / "generations.tsv").read_text().splitlines()]  # noqa: E731
    assert strip(a) == strip(b)
    ja, jb = (json.loads((Path(p) / "run.json").read_text()) for p in (a, b))
    del ja["execution"], jb["execution"]
    assert ja == jb


def test_bad_input():
    # the seed is the run's own argument: the loop checks it
    with pytest.raises(ValueError, match="seed"):
        AfpoSettings.from_study_config(_config(), seed=-1)
    # config values are checked once, by studyconfig
    for key, value in (("population_size", 1), ("generations", -1), ("active_voxels_objective", "yes")):
        raw = _raw()
        raw["afpo"][key] = value
        with pytest.raises(StudyConfigError, match=f"key 'afpo.{key}'"):
            from_mapping(raw)


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    out = tmp_path_factory.mktemp("afpo") / "run"
    info = run_afpo(_config(), out, seed=0, log=lambda s: None)
    return out, info


def test_generation_scheme(small):
    out, info = small
    rows = _rows(out)
    assert [int(r["generation"]) for r in rows] == [0, 1, 2, 3, 4]
    assert all(r["population"] == "afpo" and r["half_step"] == r["generation"] for r in rows)
    # generation 0 simulates the population; later ones only the P copies plus one newcomer
    assert [int(r["n_simulations"]) + int(r["n_cache_hits"]) for r in rows] == [6, 7, 7, 7, 7]
    assert info["counts"]["pairs"] == 6 + 4 * 7
    g = read_genomes(Path(out) / "genomes.json")
    pop = g["population"]
    assert len(pop) == 6 and [p["id"] for p in pop] == sorted(p["id"] for p in pop)
    ids = [p["id"] for p in pop]
    assert max(ids) <= 6 + 4 * 7  # one id per individual ever made
    assert all(0 <= p["age"] <= 4 and p["sam"].key == p["controller"].key == p["id"] for p in pop)
    best = json.loads((Path(out) / "best.json").read_text())
    assert best["method"] == "afpo" and best["strategy"] is None
    assert best["sam_genome_key"] == best["controller_genome_key"] == g["best_sam"].key
    assert best["fitness"] == max(float(r["best_ever_fitness"]) for r in rows)
    assert best["resimulated"]["displacement_z"] == best["fitness"]


def test_repeat_threads_and_seed(small, tmp_path):
    out, _ = small
    run_afpo(_config(), tmp_path / "b", seed=0, threads=2, log=lambda s: None)
    _same(out, tmp_path / "b")
    run_afpo(_config(), tmp_path / "c", seed=1, log=lambda s: None)
    assert (tmp_path / "c" / "genomes.json").read_bytes() != (out / "genomes.json").read_bytes()


def test_active_voxel_objective_runs(tmp_path):
    info = run_afpo(_config(generations=2, active=True), tmp_path / "a", seed=2, log=lambda s: None)
    assert info["settings"]["active_voxels_objective"] is True
    pop = read_genomes(tmp_path / "a" / "genomes.json")["population"]
    assert all(isinstance(p["n_active"], int) and p["n_active"] >= 0 for p in pop)


def _random_search_best(cfg, budget, seed):
    """A second, independent search: `budget` fresh random (morphology, controller) pairs."""
    from neat.innovation import InnovationTracker

    from softcoevo.coevolution.neatpop import load_population_config
    from softcoevo.evaluation import Evaluator

    sam_cfg = load_population_config(cfg.encoding.sam_neat_config, 2)
    ctrl_cfg = load_population_config(cfg.encoding.controller_neat_config, 2)
    sam_cfg.genome_config.innovation_tracker = InnovationTracker()
    ctrl_cfg.genome_config.innovation_tracker = InnovationTracker()
    random.seed(seed)
    pairs = []
    for key in range(1, budget + 1):
        s, c = sam_cfg.genome_type(key), ctrl_cfg.genome_type(key)
        s.configure_new(sam_cfg.genome_config)
        c.configure_new(ctrl_cfg.genome_config)
        pairs.append((s, c))
    ev = Evaluator(sam_cfg, ctrl_cfg, params=cfg.physics.params(), threads=2)
    return float(ev.evaluate(pairs).fitness.max())


def test_afpo_beats_random_search_at_equal_budget(tmp_path):
    # Paper physics (22 steps): with the shortened test physics the fitness saturates.
    cfg = _config(pop=10, generations=20, stop=None)
    info = run_afpo(cfg, tmp_path / "r", seed=0, threads=2, log=lambda s: None)
    rows = _rows(tmp_path / "r")
    best_ever = [float(r["best_ever_fitness"]) for r in rows]
    assert best_ever == sorted(best_ever)  # never decreases
    assert [float(r["best_fitness"]) for r in rows] == best_ever  # the fittest always survives selection
    assert best_ever[-1] > 1.1 * best_ever[0]
    budget = info["counts"]["pairs"]
    assert budget == 10 + 20 * 11
    rs = _random_search_best(cfg, budget, seed=0)
    assert info["best_fitness"] > rs, (info["best_fitness"], rs)


def test_sigkill_and_resume(tmp_path):
    cfg_path = tmp_path / "c.yaml"
    cfg_path.write_text(yaml.safe_dump(_config(pop=6, generations=20).as_dict()))
    cmd = lambda out: [sys.executable, "-m", "softcoevo.cli", "afpo", "--config", str(cfg_path), "--seed", "5",  # noqa: E731
                       "--out", str(out)]
    subprocess.run(cmd(tmp_path / "ref"), check=True, capture_output=True, cwd=ROOT, timeout=120)
    out = tmp_path / "k"
    proc = subprocess.Popen(cmd(out), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=ROOT)
    deadline = time.monotonic() + 60
    while proc.poll() is None and time.monotonic() < deadline:
        try:
            if len((out / "generations.tsv").read_text().splitlines()) > 5:
                break
        except FileNotFoundError:
            pass
        time.sleep(0.001)
    assert proc.poll() is None, "the run finished before it could be killed"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=30)
    assert not (out / "best.json").exists()
    done = subprocess.run(cmd(out), check=True, capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert "resuming after generation" in done.stderr
    _same(tmp_path / "ref", out)


def test_one_generation_by_hand(tmp_path):
    """Ages grow, each parent gets one mutated copy of its age, one newcomer of age 0, P survive."""
    from softcoevo.afpo.loop import AfpoRun

    run = AfpoRun(AfpoSettings.from_study_config(_config(pop=5), seed=3), tmp_path / "r", log=lambda s: None)
    run._fresh()
    run._step()
    genes = lambda g: (tuple(map(str, g.nodes.values())), tuple(map(str, g.connections.values())))  # noqa: E731
    parents = [(ind.id, ind.age, genes(ind.sam), genes(ind.controller)) for ind in run.population]
    assert [p[1] for p in parents] == [0] * 5
    pools = []
    original = run._select
    run._select = lambda pool: pools.append(list(pool)) or original(pool)
    run._step()
    pool = pools[0]
    assert len(pool) == 11 and len(run.population) == 5
    old, copies, newcomer = pool[:5], pool[5:10], pool[10]
    assert [ind.id for ind in old] == [p[0] for p in parents] and all(ind.age == 1 for ind in old)
    assert [ind.age for ind in copies] == [1] * 5 and newcomer.age == 0
    assert [ind.id for ind in copies] == list(range(6, 11)) and newcomer.id == 11
    assert all(ind.sam.key == ind.controller.key == ind.id for ind in pool)
    # parents are untouched by the mutation of their copies; the copies are mutated descendants
    assert [(ind.id, ind.age - 1, genes(ind.sam), genes(ind.controller)) for ind in old] == parents
    assert sum(genes(c.sam) != p[2] or genes(c.controller) != p[3] for c, p in zip(copies, parents)) >= 4
    for c, parent in zip(copies, old):
        assert set(c.sam.nodes) & set(parent.sam.nodes) and set(c.controller.connections) & set(parent.controller.connections)
    fit = [ind.fitness for ind in pool]
    assert max(ind.fitness for ind in run.population) == max(fit)
