"""Ctrl-C stops a long simulation within a second: the engine checks for it between steps."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from softcoevo.physics import PhysicsParams, write_vxa


def _cli(*args: str) -> list[str]:
    return [sys.executable, "-c", "import sys; from softcoevo.cli import main; sys.exit(main(sys.argv[1:]))", *args]


@pytest.mark.slow
def test_ctrl_c_stops_a_long_simulation_within_a_second(tmp_path):
    m = np.ones((20, 8, 8), dtype=np.uint8)
    m[5:15, 2:6, 2:6] = 3
    case = tmp_path / "long.vxa"
    write_vxa(case, m, np.zeros(m.shape), PhysicsParams.paper().replace(stop_time=1000.0))  # hours of simulation
    proc = subprocess.Popen(_cli("simulate", str(case)), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(3.0)  # well inside the simulation (start-up takes about a second)
    assert proc.poll() is None, proc.communicate()
    t0 = time.monotonic()
    proc.send_signal(signal.SIGINT)
    try:
        _, err = proc.communicate(timeout=10)
    finally:
        proc.kill()
    assert time.monotonic() - t0 < 1.0
    assert proc.returncode == 130, err
    assert "interrupted" in err
