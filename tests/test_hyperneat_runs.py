"""HyperNEAT controllers everywhere the CPPN controller runs: coevolution and AFPO, repeatable, resumable
after SIGKILL with the same bytes, and recorded in run.json."""

from __future__ import annotations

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

from softcoevo.afpo.loop import run_afpo
from softcoevo.coevolution.loop import run_coevolution
from softcoevo.bodies import load_best_json
from softcoevo.studyconfig import StudyConfig, from_mapping

ROOT = Path(__file__).resolve().parents[1]


def _config(generations: int = 3, substrate: str = "standard") -> StudyConfig:
    neat_file = "config/neat/hyperneat_controller.cfg" if substrate == "standard" else "config/neat/authors/hyperneat_controller.cfg"
    return from_mapping({
        "physics": {"stop_time_s": 0.02},
        "encoding": {"controller": "hyperneat", "sam_neat_config": str(ROOT / "config/neat/morphology.cfg"),
                     "controller_neat_config": str(ROOT / neat_file)},
        "hyperneat": {"substrate": substrate},
        "coevolution": {"population_size": 5, "generations": generations, "n_values": [1, 2]},
        "afpo": {"population_size": 5, "generations": generations},
    })


def _same(a: Path, b: Path) -> None:
    for name in ("best.json", "best.vxa", "genomes.json"):
        assert (a / name).read_bytes() == (b / name).read_bytes(), name
    strip = lambda p: [line.rsplit("\t", 1)[0] for line in (p / "generations.tsv").read_text().splitlines()]  # noqa: E731
    assert strip(a) == strip(b)
    ra, rb = (json.loads((p / "run.json").read_text()) for p in (a, b))
    ra.pop("execution"), rb.pop("execution")
    assert ra == rb


@pytest.mark.parametrize("substrate", ["standard", "authors"])
def test_coevolution_with_hyperneat_controllers_repeats_and_records_its_settings(tmp_path, substrate):
    cfg = _config(substrate=substrate)
    info = run_coevolution(cfg, tmp_path / "a", strategy="NF", n=2, seed=1, log=lambda s: None)
    run_coevolution(cfg, tmp_path / "b", strategy="NF", n=2, seed=1, threads=2, log=lambda s: None)
    _same(tmp_path / "a", tmp_path / "b")
    assert info["settings"]["hyperneat"]["substrate"] == substrate
    assert info["study_config"]["encoding"]["controller"] == "hyperneat" and "hyperneat" in info["study_config"]
    # best.json holds the offsets the best pair's HyperNEAT controller gave its SAM
    best = load_best_json(tmp_path / "a" / "best.json")
    assert np.isfinite(best.offsets).all() and np.all(np.abs(best.offsets) <= 2 * np.pi)


def test_afpo_with_hyperneat_controllers(tmp_path):
    info = run_afpo(_config(), tmp_path / "a", seed=0, log=lambda s: None)
    assert info["settings"]["hyperneat"]["substrate"] == "standard"
    assert np.isfinite(info["best_fitness"])


def test_a_cppn_run_records_no_hyperneat(tmp_path):
    cfg = from_mapping({"physics": {"stop_time_s": 0.02},
                        "encoding": {"sam_neat_config": str(ROOT / "config/neat/morphology.cfg"),
                                     "controller_neat_config": str(ROOT / "config/neat/controller.cfg")},
                        "coevolution": {"population_size": 4, "generations": 1, "n_values": [1]}})
    info = run_coevolution(cfg, tmp_path / "c", strategy="NF", n=1, seed=0, log=lambda s: None)
    assert "hyperneat" not in info["settings"] and "hyperneat" not in info["study_config"]


@pytest.mark.slow
def test_sigkill_and_resume_gives_the_same_files(tmp_path):
    cfg_path = tmp_path / "c.yaml"
    cfg_path.write_text(yaml.safe_dump(_config(generations=12).as_dict()))
    cli = lambda out: [sys.executable, "-m", "softcoevo.cli", "coevolve", "--config", str(cfg_path), "--strategy",  # noqa: E731
                       "NF", "--n", "2", "--seed", "3", "--out", str(out)]
    ref, killed = tmp_path / "ref", tmp_path / "killed"
    subprocess.run(cli(ref), check=True, capture_output=True, cwd=ROOT, timeout=300)
    proc = subprocess.Popen(cli(killed), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=ROOT)
    deadline = time.monotonic() + 120
    rows = lambda: len((killed / "generations.tsv").read_text().splitlines()) if (killed / "generations.tsv").is_file() else 0  # noqa: E731
    while rows() < 8 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.001)
    assert proc.poll() is None, "the run finished before it could be killed"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=30)
    done = subprocess.run(cli(killed), check=True, capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert "resuming after half-step" in done.stderr
    _same(ref, killed)


def test_the_evaluator_simulates_the_actuated_sites_and_records_every_site():
    # HyperNEAT offsets are queried at the actuated sites only for the simulations; the results must be
    # those of the full decode (the engine reads no other offset), and the record must hold every site
    from softcoevo.encoding.hyperneat import HyperNeatDecoder, decode_hyperneat_controller
    from softcoevo.studyconfig import hyperneat_settings
    from genome_samples import evolved_genomes
    from softcoevo.evaluation import Evaluator
    from softcoevo.physics import PhysicsParams

    scfg, sams = evolved_genomes(ROOT / "config/neat/morphology.cfg", n=6, generations=2, seed=1)
    ccfg, ctrls = evolved_genomes(ROOT / "config/neat/hyperneat_controller.cfg", n=4, generations=2, seed=2)
    s = hyperneat_settings()
    params = PhysicsParams.paper().replace(stop_time=0.02)
    sparse = Evaluator(scfg, ccfg, params=params, decode_controller=HyperNeatDecoder(s))
    full = Evaluator(scfg, ccfg, params=params,
                     decode_controller=lambda g, c, m, mode: decode_hyperneat_controller(g, c, m, s))
    pairs = [(a, b) for a in sams for b in ctrls]
    rs, rf = sparse.evaluate(pairs), full.evaluate(pairs)
    assert np.array_equal(rs.fitness, rf.fitness)
    for k, (sam, ctrl) in enumerate(pairs):
        m = sparse.materials_of(sam)
        assert np.array_equal(rs.offsets[k], rf.offsets[k])
        simulated = sparse.offsets_of(ctrl, sam)
        assert np.array_equal(simulated[m == 3], rf.offsets[k][m == 3]) and not simulated[m != 3].any()
    assert any(rf.offsets[k][sparse.materials_of(sam) != 3].any() for k, (sam, _) in enumerate(pairs))
