"""softcoevo works as a normally installed package: a wheel built from the checkout, installed into a fresh
virtual environment, runs `coevolve` and `stats` from a directory outside the checkout."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]


def _run(cmd: list[str], cwd: Path, timeout: float = 900) -> subprocess.CompletedProcess:
    res = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout)
    assert res.returncode == 0, f"{cmd}\n{res.stdout[-3000:]}\n{res.stderr[-3000:]}"
    return res


@pytest.mark.slow
def test_a_wheel_install_runs_the_study_commands(tmp_path):
    wheels = tmp_path / "wheels"
    _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--wheel-dir", str(wheels), str(REPO)], cwd=tmp_path)
    (wheel,) = wheels.glob("softcoevo-*.whl")
    venv = tmp_path / "venv"
    _run([sys.executable, "-m", "venv", str(venv)], cwd=tmp_path)
    python = venv / "bin" / "python"
    _run([str(python), "-m", "pip", "install", "--quiet", str(wheel)], cwd=tmp_path)

    work = tmp_path / "elsewhere"  # no checkout here: only a config and its NEAT files
    (work / "neat").mkdir(parents=True)
    for name in ("morphology.cfg", "controller.cfg"):
        shutil.copy(REPO / "config" / "neat" / name, work / "neat" / name)
    smoke = yaml.safe_load((REPO / "config" / "smoke.yaml").read_text())
    smoke["coevolution"].update(strategies=["NF"], n_values=[1], seeds=[0, 1, 2])
    smoke["afpo"]["seeds"] = [0]  # not run: the statistics report it as a gap
    smoke["encoding"] = {"sam_neat_config": "neat/morphology.cfg", "controller_neat_config": "neat/controller.cfg"}
    smoke["results_dir"] = "results"
    (work / "study.yaml").write_text(yaml.safe_dump(smoke))
    softcoevo = str(venv / "bin" / "softcoevo")
    for seed in (0, 1, 2):
        _run([softcoevo, "coevolve", "--config", "study.yaml", "--strategy", "NF", "--n", "1", "--seed", str(seed),
              "--out", f"results/coevolution/NF/n1/seed{seed}"], cwd=work)
    _run([softcoevo, "stats", "--config", "study.yaml", "--results", "results", "--out", "results/stats"], cwd=work)
    summary = (work / "results" / "stats" / "summary.md").read_text()
    assert "NF final best fitness is not normally distributed" in summary
    # the installed package, not the checkout, did the work
    where = _run([str(python), "-c", "import softcoevo; print(softcoevo.__file__)"], cwd=work).stdout
    assert str(venv) in where and str(REPO) not in where
