"""A finished run directory is reused only when its outputs are the files the run wrote, and its run.json
records only what shapes the run (so editing the analysis or scheduling keys never changes it)."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pytest

from softcoevo.afpo.loop import run_afpo
from softcoevo.coevolution.loop import run_coevolution
from softcoevo.layout import RUN_FILES as FILES
from softcoevo.studyconfig import from_mapping

ROOT = Path(__file__).resolve().parents[1]


def _config(**extra):
    cfg = {
        "physics": {"stop_time_s": 0.02},
        "encoding": {"sam_neat_config": str(ROOT / "config/neat/morphology.cfg"),
                     "controller_neat_config": str(ROOT / "config/neat/controller.cfg")},
        "coevolution": {"population_size": 4, "generations": 1, "n_values": [1]},
        "afpo": {"population_size": 4, "generations": 1},
    }
    cfg.update(extra)
    return from_mapping(cfg)


def _coevolve(out: Path, cfg=None) -> dict:
    return run_coevolution(cfg or _config(), out, strategy="NF", n=1, seed=0, log=lambda s: None)


def test_run_json_records_the_digest_of_every_other_output(tmp_path):
    info = _coevolve(tmp_path / "r")
    digests = info["execution"]["outputs_sha256"]
    assert sorted(digests) == sorted(f for f in FILES if f != "run.json")
    for name, digest in digests.items():
        assert hashlib.sha256((tmp_path / "r" / name).read_bytes()).hexdigest() == digest


@pytest.mark.parametrize("damage", ["truncate best.json", "edit run.json seed", "replace generations.tsv"])
def test_a_damaged_finished_run_is_refused_naming_the_file(tmp_path, damage):
    out = tmp_path / "r"
    _coevolve(out)
    if damage == "truncate best.json":
        path = out / "best.json"
        path.write_bytes(path.read_bytes()[:100])
    elif damage == "edit run.json seed":
        path = out / "run.json"
        info = json.loads(path.read_text())
        info["seed"] = 7
        path.write_text(json.dumps(info, indent=1))
    else:
        path = out / "generations.tsv"
        path.write_text(path.read_text().replace("sam", "SAM", 1))
    with pytest.raises(ValueError, match=rf"{path.name}: differs from the file this run wrote.*delete the run directory"):
        _coevolve(out)


def test_an_intact_finished_run_is_left_alone(tmp_path):
    out = tmp_path / "r"
    first = _coevolve(out)
    before = {f: (out / f).read_bytes() for f in FILES}
    assert _coevolve(out) == first
    assert {f: (out / f).read_bytes() for f in FILES} == before


def test_a_missing_output_is_written_again(tmp_path):
    out = tmp_path / "r"
    _coevolve(out)
    vxa = (out / "best.vxa").read_bytes()
    (out / "best.vxa").unlink()
    _coevolve(out)
    assert (out / "best.vxa").read_bytes() == vxa


def test_analysis_and_scheduling_keys_do_not_reach_run_json(tmp_path):
    plain = _coevolve(tmp_path / "a")
    other = _config(stats={"alpha": 0.01, "samples": ["final", "pooled"]}, results_dir=str(tmp_path / "elsewhere"),
                    threads=2, robustness={"n_controllers": 5}, resources={"min_runtime_minutes": 99})
    changed = _coevolve(tmp_path / "b", other)
    assert sorted(plain["study_config"]) == ["afpo", "coevolution", "encoding", "physics"]
    for info in (plain, changed):
        del info["execution"]
    assert changed == plain
    afpo = run_afpo(_config(), tmp_path / "c", seed=0, log=lambda s: None)
    assert sorted(afpo["study_config"]) == ["afpo", "coevolution", "encoding", "physics"]
