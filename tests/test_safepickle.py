"""Checkpoints are loaded without running code from them, and a damaged one stops with a clear error."""

from __future__ import annotations

import os
import pickle
from pathlib import Path

import pytest
import yaml

from softcoevo import cli, safepickle
from softcoevo.layout import CHECKPOINT_PKL

ROOT = Path(__file__).resolve().parents[1]


class _Payload:
    """Unpickling this runs a shell command (the classic pickle attack)."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self):
        return (os.system, (f"touch '{self.marker}'",))


def _config(tmp_path: Path) -> str:
    path = tmp_path / "c.yaml"
    path.write_text(yaml.safe_dump({
        "physics": {"stop_time_s": 0.02},
        "encoding": {"sam_neat_config": str(ROOT / "config/neat/morphology.cfg"),
                     "controller_neat_config": str(ROOT / "config/neat/controller.cfg")},
        "coevolution": {"population_size": 4, "generations": 1, "n_values": [1]},
        "afpo": {"population_size": 4, "generations": 1},
    }))
    return str(path)


@pytest.mark.parametrize("command", ["coevolve", "afpo"])
def test_a_crafted_checkpoint_is_refused_and_runs_nothing(tmp_path, capsys, command):
    out = tmp_path / "run"
    out.mkdir()
    marker = tmp_path / "code-ran"
    (out / CHECKPOINT_PKL).write_bytes(pickle.dumps({"schema": "softcoevo/checkpoint/v1", "x": _Payload(marker)}))
    args = ["--strategy", "NF", "--n", "1"] if command == "coevolve" else []
    assert cli.main([command, "--config", _config(tmp_path), *args, "--seed", "0", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "refers to posix.system" in err and CHECKPOINT_PKL in err and "refusing" in err
    assert not marker.exists()


def test_a_truncated_checkpoint_names_the_file_and_what_to_do(tmp_path, capsys):
    out = tmp_path / "run"
    cfg = _config(tmp_path)
    args = ["coevolve", "--config", cfg, "--strategy", "NF", "--n", "1", "--seed", "0", "--out", str(out)]
    assert cli.main(args) == 0
    data = (out / CHECKPOINT_PKL).read_bytes()
    (out / CHECKPOINT_PKL).write_bytes(data[: len(data) // 2])
    assert cli.main(args) == 2
    err = capsys.readouterr().err
    assert f"{out / CHECKPOINT_PKL}: not a readable softcoevo pickle" in err and "delete it" in err


def test_real_checkpoints_and_genome_files_load(tmp_path):
    cfg = _config(tmp_path)
    assert cli.main(["coevolve", "--config", cfg, "--strategy", "NF", "--n", "1", "--seed", "0", "--out", str(tmp_path / "c")]) == 0
    assert cli.main(["afpo", "--config", cfg, "--seed", "0", "--out", str(tmp_path / "a")]) == 0
    for run in ("c", "a"):
        for name in (CHECKPOINT_PKL, "genomes.pkl"):
            path = tmp_path / run / name
            assert safepickle.load(path).keys() == pickle.loads(path.read_bytes()).keys()
