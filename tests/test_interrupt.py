"""Ctrl-C stops a long simulation within a second of engine time, and a Ctrl-C during the CLI's start-up
(while the command's modules load) is never lost: both exit with status 130 and say "interrupted".

Timing on a loaded machine: the test waits for the CLI by CPU time, not wall time. A fixed sleep once
sent the signal while the CLI was still importing (start-up took longer than the sleep), where an
imported library could swallow the KeyboardInterrupt and the simulation then ran on; the CLI now defers
a start-up SIGINT until its imports are done, and the test signals only once the child has used more
CPU than its whole start-up needs, then bounds the CPU time the child uses after the signal.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from softcoevo.physics import PhysicsParams, write_vxa
from terminal import default_sigint

PROC = Path("/proc")


def _cli(*args: str, before: str = "") -> list[str]:
    return [sys.executable, "-c", f"import sys; from softcoevo import cli; {before}sys.exit(cli.main(sys.argv[1:]))", *args]


def _long_case(tmp_path: Path) -> Path:
    m = np.ones((20, 8, 8), dtype=np.uint8)
    m[5:15, 2:6, 2:6] = 3
    case = tmp_path / "long.vxa"
    write_vxa(case, m, np.zeros(m.shape), PhysicsParams.paper().replace(stop_time=1000.0))  # hours of simulation
    return case


def _cpu_seconds(pid: int) -> float:
    """User + system CPU time of a live process (Linux /proc/PID/stat)."""
    fields = (PROC / str(pid) / "stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


@pytest.mark.slow
@pytest.mark.skipif(not (PROC / "self" / "stat").is_file(), reason="needs Linux /proc for the child's CPU time")
def test_ctrl_c_stops_a_long_simulation_within_a_second(tmp_path):
    proc = subprocess.Popen(_cli("simulate", str(_long_case(tmp_path))), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, preexec_fn=default_sigint)
    try:
        # the CLI's start-up (imports, reading the case) takes well under 1 s of CPU: at 2 s it is simulating
        deadline = time.monotonic() + 300
        while _cpu_seconds(proc.pid) < 2.0:
            assert proc.poll() is None and time.monotonic() < deadline, proc.communicate()
            time.sleep(0.05)
        cpu_at_signal = _cpu_seconds(proc.pid)
        proc.send_signal(signal.SIGINT)
        deadline = time.monotonic() + 60  # wall time: generous, the CPU bound below is the real check
        while True:
            pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
            if pid:
                break
            assert time.monotonic() < deadline, "the CLI still runs 60 s after SIGINT"
            time.sleep(0.02)
        proc.returncode = os.waitstatus_to_exitcode(status)
        err = proc.stderr.read()
    finally:
        if proc.returncode is None:
            proc.kill()
            proc.wait()
    assert usage.ru_utime + usage.ru_stime - cpu_at_signal < 1.0  # the engine stopped at its next step
    assert proc.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err


def test_ctrl_c_while_the_command_loads_is_not_lost(tmp_path):
    """The SIGINT arrives exactly while the CLI imports the command's module: on a loaded machine, that
    is where a signal sent after a fixed sleep lands. The run must stop (status 130), not run on."""
    before = ("import os, signal; real = cli.importlib.import_module; "
              "cli.importlib.import_module = lambda *a: (os.kill(os.getpid(), signal.SIGINT), real(*a))[1]; ")
    res = subprocess.run(_cli("simulate", str(_long_case(tmp_path)), before=before), capture_output=True, text=True,
                         timeout=300, preexec_fn=default_sigint)
    assert res.returncode == 130, res.stderr
    assert "softcoevo simulate: interrupted" in res.stderr and "Traceback" not in res.stderr
