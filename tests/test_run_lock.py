"""One writer per run directory: a second process on the same --out stops at once, naming the directory
and the holder (under the workflow, --attempt, it waits instead); a lock left by a killed process does not
block the restart; a workflow attempt resumes only its own interrupted attempt."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from softcoevo import layout, runio

ROOT = Path(__file__).resolve().parents[1]


def test_a_second_lock_on_the_same_directory_is_refused(tmp_path):
    first = runio.prepare_run_dir(tmp_path / "run")
    with pytest.raises(ValueError, match=rf"run directory '{tmp_path / 'run'}' is in use by process {os.getpid()} on "):
        runio.prepare_run_dir(tmp_path / "run")
    first.release()
    runio.prepare_run_dir(tmp_path / "run").release()  # free again once released


def _cli(*args: str) -> list[str]:
    return [sys.executable, "-c", "import sys; from softcoevo.cli import main; sys.exit(main(sys.argv[1:]))", *args]


@pytest.mark.slow
@pytest.mark.parametrize("second", ["same seed", "other seed", "afpo"])
def test_concurrent_runs_on_one_directory(tmp_path, second):
    cfg = tmp_path / "c.yaml"
    cfg.write_text(yaml.safe_dump({
        "encoding": {"sam_neat_config": str(ROOT / "config/neat/morphology.cfg"),
                     "controller_neat_config": str(ROOT / "config/neat/controller.cfg")},
        "coevolution": {"population_size": 10, "generations": 100, "n_values": [1]},
        "afpo": {"population_size": 10, "generations": 100},
    }))
    out = tmp_path / "run"
    run = ["coevolve", "--config", str(cfg), "--strategy", "NF", "--n", "1", "--out", str(out)]
    holder = subprocess.Popen(_cli(*run, "--seed", "0"), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        while not (out / layout.CHECKPOINT_JSON).is_file():  # the holder is past its set-up and writing
            assert holder.poll() is None and time.monotonic() < deadline, holder.stderr.read()
            time.sleep(0.05)
        other = {"same seed": [*run, "--seed", "0"], "other seed": [*run, "--seed", "1"],
                 "afpo": ["afpo", "--config", str(cfg), "--seed", "0", "--out", str(out)]}[second]
        t0 = time.monotonic()
        res = subprocess.run(_cli(*other), capture_output=True, text=True, timeout=60)
        assert res.returncode == 2, res.stderr
        assert f"run directory '{out}' is in use by process {holder.pid} on " in res.stderr
        assert time.monotonic() - t0 < 20  # stops at once, without waiting for the holder
        assert holder.poll() is None  # the holder was not disturbed
    finally:
        holder.send_signal(signal.SIGKILL)
        holder.wait()
    # the killed holder's lock file is still there, but no longer locked: the restart resumes
    assert (out / layout.LOCK).is_file()
    res = subprocess.run(_cli(*run, "--seed", "0"), capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    assert "resuming after" in res.stderr


def test_a_waiting_lock_takes_over_once_the_holder_releases(tmp_path):
    """With wait=True a held lock is waited for (the waiter says so once), not refused."""
    import threading

    first = runio.prepare_run_dir(tmp_path / "run")
    said: list[str] = []
    got: list[runio.RunDirLock] = []
    waiter = threading.Thread(target=lambda: got.append(runio.prepare_run_dir(tmp_path / "run", wait=True, log=said.append)))
    waiter.start()
    deadline = time.monotonic() + 30
    while not said and time.monotonic() < deadline:
        time.sleep(0.01)
    assert not got  # still waiting while the first holds it
    assert len(said) == 1 and said[0].startswith(f"run directory '{tmp_path / 'run'}' is in use by process {os.getpid()} on ")
    assert said[0].endswith(": waiting for it to finish")
    first.release()
    waiter.join(timeout=30)
    assert got and got[0].waited
    got[0].release()
    assert not runio.prepare_run_dir(tmp_path / "run", wait=True).waited  # free: no waiting


def test_workflow_attempts_resume_only_their_own_interrupted_attempt(tmp_path):
    """--attempt (the workflow's job digest): a finished run started again by the same job is left alone;
    a different job (a forced or settings-triggered rerun) removes the checkpoint and computes afresh,
    with the same outputs; the marker exists only while an attempt runs."""
    import json

    cfg = tmp_path / "c.yaml"
    cfg.write_text(yaml.safe_dump({
        "encoding": {"sam_neat_config": str(ROOT / "config/neat/morphology.cfg"),
                     "controller_neat_config": str(ROOT / "config/neat/controller.cfg")},
        "coevolution": {"population_size": 6, "generations": 1, "n_values": [1]},
    }))
    out = tmp_path / "run"
    run = ["coevolve", "--config", str(cfg), "--strategy", "NF", "--n", "1", "--seed", "0", "--out", str(out)]

    def attempt(digest: str) -> str:
        res = subprocess.run(_cli(*run, "--attempt", digest), capture_output=True, text=True, timeout=600)
        assert res.returncode == 0, res.stderr[-3000:]
        assert not (out / layout.ATTEMPT_MARKER).exists()
        return res.stderr

    attempt("aaaa")
    first = (out / layout.BEST_JSON).read_bytes()
    # the marker a killed attempt leaves: the same job resumes (here: finds the run finished)
    (out / layout.ATTEMPT_MARKER).write_text("aaaa\n")
    log = attempt("aaaa")
    assert "resuming the interrupted attempt" in log and "nothing to do" in log
    log = attempt("bbbb")  # another job: start afresh
    assert f"not an interrupted attempt of this job: removing {out / layout.CHECKPOINT_JSON}" in log
    assert "nothing to do" not in log
    assert (out / layout.BEST_JSON).read_bytes() == first
    assert len(json.loads((out / layout.RUN_JSON).read_text())["execution"]["sessions"]) == 1
