"""Outputs are written as new files renamed over their names: a symlink planted in an output directory is
replaced, its target never touched; an --out that cannot be a directory (or a file) is a clear error."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

import synthetic_results as syn
from softcoevo import cli
from softcoevo.physics import PhysicsParams, write_vxa


def _plant(directory: Path, names: list[str], victim: Path) -> None:
    directory.mkdir(parents=True, exist_ok=True)
    for name in names:
        (directory / name).symlink_to(victim)


def _check(directory: Path, names: list[str], victim: Path) -> None:
    assert victim.read_text() == "precious"
    for name in names:
        path = directory / name
        assert path.is_file() and not path.is_symlink(), name


@pytest.fixture()
def study(tmp_path):
    results = tmp_path / "results"
    cfg = syn.make_study(results, seeds=(0, 1, 2), generations=3, strategies=("NF",), n_values=(1, 2))
    syn.write_robustness(results, k=20)
    path = tmp_path / "c.yaml"
    path.write_text(yaml.safe_dump(cfg))
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    return path, results, victim


def test_stats_and_figures_replace_planted_symlinks(study, tmp_path):
    config, results, victim = study
    stats, figures = tmp_path / "stats", tmp_path / "figures"
    _plant(stats, ["summary.md", "dunn.tsv"], victim)
    _plant(figures, ["fig1_convergence.png", "fig2_robustness.pdf", "best_sam_animation.gif"], victim)
    assert cli.main(["stats", "--config", str(config), "--results", str(results), "--out", str(stats)]) == 0
    assert cli.main(["figures", "--config", str(config), "--results", str(results), "--out", str(figures)]) == 0
    _check(stats, ["summary.md", "dunn.tsv"], victim)
    _check(figures, ["fig1_convergence.png", "fig2_robustness.pdf", "best_sam_animation.gif"], victim)


def test_robustness_replaces_planted_symlinks(study, tmp_path):
    config, results, victim = study
    data = yaml.safe_load(config.read_text())
    data["robustness"]["n_controllers"] = 3
    config.write_text(yaml.safe_dump(data))
    out = tmp_path / "rob"
    names = ["offset_sets.npy", "robustness.tsv", "sams.json"]
    _plant(out, names, victim)
    assert cli.main(["robustness", "--config", str(config), "--coevolution", str(results / "coevolution/NF/n1/seed0/best.json"),
                     "--afpo", str(results / "afpo/seed0/best.json"), "--out", str(out), "--unverified"]) == 0
    _check(out, names, victim)


def test_simulate_out_replaces_a_planted_symlink_and_refuses_a_directory(tmp_path, capsys):
    m = np.ones((4, 2, 2), dtype=np.uint8)
    m[1:3, :, 1] = 3
    case = tmp_path / "body.vxa"
    write_vxa(case, m, np.zeros(m.shape), PhysicsParams.paper())
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    out = tmp_path / "sim.json"
    out.symlink_to(victim)
    (tmp_path / "sim.json.tmp").symlink_to(victim)  # the temporary name of earlier versions
    assert cli.main(["simulate", str(case), "--out", str(out)]) == 0
    _check(tmp_path, ["sim.json"], victim)
    assert cli.main(["simulate", str(case), "--out", str(tmp_path)]) == 2
    assert "is a directory" in capsys.readouterr().err


@pytest.mark.parametrize("command", ["stats", "figures"])
def test_an_out_under_a_file_is_a_clear_error(study, tmp_path, capsys, command):
    config, results, _ = study
    blocker = tmp_path / "a-file"
    blocker.write_text("x")
    assert cli.main([command, "--config", str(config), "--results", str(results), "--out", str(blocker / "sub")]) == 2
    assert f"--out: cannot create the directory '{blocker / 'sub'}'" in capsys.readouterr().err
