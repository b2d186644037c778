"""softcoevo.method_robustness: every run's best SAM under the robustness test's first offset sets."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import synthetic_results as syn

from softcoevo import cli, layout
from softcoevo.bodies import load_best_json
from softcoevo.method_robustness import body_table, controller_count
from softcoevo.physics import simulate
from softcoevo.robustness import draw_offset_sets
from softcoevo.stats.methods import read_bodies


def _config(tmp_path: Path) -> dict:
    cfg = syn.make_study(tmp_path, seeds=(0, 1), generations=1, strategies=("NF",), n_values=(2,), afpo_seeds=(0,))
    cfg["robustness"]["n_controllers"] = 10
    cfg["methods_robustness"] = {"n_controllers": 3}
    return cfg


def test_each_body_is_summarised_over_the_first_sets_of_the_draw(tmp_path: Path) -> None:
    cfg = _config(tmp_path)
    (layout.coevolution_run_dir(tmp_path, "NF", 2, 1) / layout.BEST_JSON).unlink()  # a missing run is a note
    study = syn.study(cfg)
    assert controller_count(study) == 3
    table, notes = body_table(study, tmp_path, threads=1)
    assert len(notes) == 1 and "NF/n2/seed1/best.json: missing" in notes[0]
    assert list(zip(table["method"], table["seed"])) == [("coevolution", 0), ("afpo", 0)]
    # the same numbers from three direct simulations of the first three sets of the K = 10 draw
    sam = load_best_json(layout.coevolution_run_dir(tmp_path, "NF", 2, 0) / layout.BEST_JSON)
    sets = draw_offset_sets(10, seed=2024)[:3]
    z = np.array([simulate(sam.materials, s, study.physics.params()).displacement_z for s in sets])
    row = table.iloc[0]
    assert row["n_sets"] == 3 and row["n_diverged"] == 0
    assert row["mean_z"] == pytest.approx(z.mean(), rel=1e-12) and row["sd_z"] == pytest.approx(z.std(ddof=1), rel=1e-12)
    assert row["n_empty"] + row["n_passive"] + row["n_active"] == 1280


def test_command_writes_bodies_that_the_statistics_read(tmp_path: Path) -> None:
    import yaml

    cfg = _config(tmp_path)
    path = tmp_path / "config.yaml"
    path.write_text(yaml.safe_dump(cfg), encoding="utf-8")
    out = layout.methods_robustness_dir(tmp_path)
    assert cli.main(["methods-robustness", "--config", str(path), "--results", str(tmp_path), "--out", str(out), "--threads", "1"]) == 0
    bodies = read_bodies(out / layout.METHODS_BODIES_TSV)
    assert len(bodies) == 3 and set(bodies["method"]) == {"coevolution", "afpo"}


def test_more_controllers_than_the_robustness_draw_is_refused() -> None:
    from softcoevo.studyconfig import StudyConfigError, from_mapping

    with pytest.raises(StudyConfigError, match="methods_robustness.n_controllers"):
        from_mapping({"robustness": {"n_controllers": 10}, "methods_robustness": {"n_controllers": 11}}, check_files=False)
