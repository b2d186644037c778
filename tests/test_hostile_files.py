"""Hostile files read back by softcoevo: checkpoints and genomes, published folders, digests, YAML configs.

Each test builds a file an attacker or a careless user could leave behind and checks that softcoevo
refuses it with a message naming the file, in bounded time and memory, and never crashes or follows it
outside where it belongs. Extend it with new files of this kind (inputs given on the command line go to
tests/test_hostile_inputs.py).
"""

from __future__ import annotations

import io
import json
import pickle
import pickletools
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from softcoevo import cli
from softcoevo.layout import CHECKPOINT_JSON, LEGACY_CHECKPOINT_PKL

ROOT = Path(__file__).resolve().parents[1]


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


# -- pickles ----------------------------------------------------------------------------------------
class _ObjectArrayFromRawBytes:
    """Pickles as an ndarray of object dtype whose data are 8 raw bytes (0x41...): the dtype's flags are
    rewritten through pickle's BUILD step so that numpy takes the bytes as an object pointer."""


class _FlaggedObjectDtype:
    pass


class _Crafter(pickle.Pickler):
    def reducer_override(self, obj):
        if isinstance(obj, _ObjectArrayFromRawBytes):
            from numpy._core.multiarray import _reconstruct

            return _reconstruct, (np.ndarray, (0,), b"b"), (1, (1,), _FlaggedObjectDtype(), False, b"\x41" * 8)
        if isinstance(obj, _FlaggedObjectDtype):
            build, args, state = np.dtype(object).__reduce__()
            return build, args, state[:-1] + (0x3F & ~0x02,)  # object flags without NPY_LIST_PICKLE
        return NotImplemented


def _crafted_pickle() -> bytes:
    buf = io.BytesIO()
    _Crafter(buf, protocol=4).dump({"schema": "softcoevo/checkpoint/v1", "x": _ObjectArrayFromRawBytes()})
    return buf.getvalue()


def _names(data: bytes) -> set[str]:
    """The globals a pickle names (the two strings before each STACK_GLOBAL, memoised ones included)."""
    pushed, memo, names = [], {}, set()
    for op, arg, _ in pickletools.genops(data):
        if op.name in ("SHORT_BINUNICODE", "BINUNICODE", "UNICODE"):
            pushed.append(arg)
        elif op.name == "MEMOIZE":
            memo[len(memo)] = pushed[-1] if pushed else None
        elif op.name in ("BINGET", "LONG_BINGET", "GET"):
            pushed.append(memo[arg])
        elif op.name == "STACK_GLOBAL":
            names.add(f"{pushed[-2]}.{pushed[-1]}")
        elif op.name == "GLOBAL":
            names.add(arg.replace(" ", "."))
    return names


def test_the_crafted_pickle_names_only_numpy_reconstruction():
    # what an allow-list of numpy's array reconstruction (softcoevo's old loader) let through
    assert _names(_crafted_pickle()) == {"numpy._core.multiarray._reconstruct", "numpy.ndarray", "numpy.dtype"}


def test_the_crafted_pickle_crashes_a_process_that_unpickles_it(tmp_path):
    # documents the danger: no pickle loader is a boundary (the check runs in a child process)
    path = tmp_path / "crafted.pkl"
    path.write_bytes(_crafted_pickle())
    code = f"import pickle; s = pickle.loads(open({str(path)!r}, 'rb').read()); print(s['x'])"
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, timeout=60)
    if proc.returncode == 0:
        pytest.skip("this numpy reads the crafted array without crashing")
    assert proc.returncode != 0


@pytest.mark.parametrize("name", [LEGACY_CHECKPOINT_PKL, CHECKPOINT_JSON])
@pytest.mark.parametrize("command", ["coevolve", "afpo"])
def test_a_crafted_pickle_in_a_run_directory_is_refused_without_a_crash(tmp_path, name, command):
    out = tmp_path / "run"
    out.mkdir()
    (out / name).write_bytes(_crafted_pickle())
    args = ["--strategy", "NF", "--n", "1"] if command == "coevolve" else []
    proc = subprocess.run([sys.executable, "-m", "softcoevo.cli", command, "--config", _config(tmp_path), *args,
                           "--seed", "0", "--out", str(out)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2, proc.stderr  # a named error, not a signal (-11 on the old loader)
    assert str(out / name) in proc.stderr and "pickle" in proc.stderr
    assert ("delete the run directory" if name == LEGACY_CHECKPOINT_PKL else "delete it") in proc.stderr
    assert not (out / "best.json").exists()


# -- checkpoints that are JSON but not what softcoevo writes ---------------------------------------
@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("finished")
    cfg = _config(tmp)
    args = ["coevolve", "--config", cfg, "--strategy", "NF", "--n", "1", "--seed", "0", "--out", str(tmp / "run")]
    assert cli.main(args) == 0
    return tmp / "run", args


def _resume_error(tmp_path, finished, edit, capsys) -> str:
    import shutil

    run, args = finished
    copy = tmp_path / "copy"
    shutil.copytree(run, copy)
    state = json.loads((copy / CHECKPOINT_JSON).read_text())
    edit(state)
    (copy / CHECKPOINT_JSON).write_text(json.dumps(state))
    assert cli.main([*args[:-1], str(copy)]) == 2
    return capsys.readouterr().err


def test_a_checkpoint_value_of_the_wrong_type_is_named_by_its_place(tmp_path, finished, capsys):
    def edit(state):
        state["sam"]["population"][2]["nodes"][0]["bias"] = "x" * 100000

    err = _resume_error(tmp_path, finished, edit, capsys)
    assert f"{CHECKPOINT_JSON}: sam.population[2].nodes[0].bias: expected a number" in err
    assert "delete it to restart the run" in err and len(err) < 1000


def test_a_truncated_checkpoint_names_the_file_and_what_to_do(tmp_path, finished, capsys):
    import shutil

    run, args = finished
    copy = tmp_path / "copy"
    shutil.copytree(run, copy)
    data = (copy / CHECKPOINT_JSON).read_bytes()
    (copy / CHECKPOINT_JSON).write_bytes(data[: len(data) // 2])
    assert cli.main([*args[:-1], str(copy)]) == 2
    err = capsys.readouterr().err
    assert f"{copy / CHECKPOINT_JSON}: not valid JSON" in err and "delete it" in err


def test_a_deeply_nested_checkpoint_is_a_named_error(tmp_path, capsys):
    out = tmp_path / "run"
    out.mkdir()
    (out / CHECKPOINT_JSON).write_text("[" * 200000 + "]" * 200000)
    args = ["coevolve", "--config", _config(tmp_path), "--strategy", "NF", "--n", "1", "--seed", "0", "--out", str(out)]
    assert cli.main(args) == 2
    assert f"{out / CHECKPOINT_JSON}: nested deeper" in capsys.readouterr().err


def test_a_huge_identity_value_is_shown_bounded(tmp_path, finished, capsys):
    def edit(state):
        state["identity"]["seed"] = [list(range(1000))] * 1000

    err = _resume_error(tmp_path, finished, edit, capsys)
    assert "the checkpoint was made with seed=[[0, 1, 2, 3, 4, 5, ...]" in err and len(err) < 1000
