"""Run-directory outputs: atomic writes, TSV format, checkpoint round trip, refusal of old pickles."""

import os
import pickle  # only to write the old format, which must be refused

import pytest

from softcoevo import layout, runio

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _row(i, **over):
    row = dict(half_step=i, population="sam", generation=i, best_fitness=0.1 + i / 3, mean_fitness=1e-3,
               median_fitness=2e-3, best_ever_fitness=0.5, n_species=3, n_simulations=10,
               n_cache_hits=2, n_diverged=0, wall_s=1.23456)
    row.update(over)
    return row


def test_atomic_write_replaces_and_leaves_no_temp(tmp_path):
    target = tmp_path / "f.txt"
    runio.atomic_write_text(target, "old")
    runio.atomic_write_text(target, "new")
    assert target.read_text() == "new"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f.txt"]


def test_failed_write_keeps_old_file(tmp_path):
    target = tmp_path / "f.bin"
    runio.atomic_write_bytes(target, b"old")
    with pytest.raises(TypeError):
        runio.atomic_write_bytes(target, "not bytes")  # type: ignore[arg-type]
    assert target.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f.bin"]


def test_prepare_run_dir_removes_stale_temp_files(tmp_path):
    (tmp_path / ".checkpoint.json.abc.tmp").write_bytes(b"torn")
    runio.prepare_run_dir(tmp_path).release()
    assert [p.name for p in tmp_path.iterdir()] == [layout.LOCK]
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(ValueError, match="not a directory"):
        runio.prepare_run_dir(f)


def test_tsv_full_precision_and_header(tmp_path):
    rows = [_row(0), _row(1, population="controller", best_fitness=float("nan"))]
    runio.write_generations_tsv(tmp_path, rows)
    lines = (tmp_path / "generations.tsv").read_text().splitlines()
    assert lines[0].split("\t") == list(runio.GENERATION_COLUMNS)
    cells = dict(zip(runio.GENERATION_COLUMNS, lines[1].split("\t")))
    assert float(cells["best_fitness"]) == 0.1 + 0 / 3
    assert float(lines[2].split("\t")[3]) != float(lines[2].split("\t")[3])  # nan
    assert cells["wall_s"] == "1.235"
    assert cells["population"] == "sam" and lines[2].split("\t")[1] == "controller"
    bad = _row(0)
    del bad["n_diverged"]
    with pytest.raises(ValueError, match="n_diverged"):
        runio.format_generations_tsv([bad])


def test_checkpoint_round_trip_and_schema(tmp_path):
    assert runio.load_checkpoint(tmp_path) is None
    runio.save_checkpoint(tmp_path, {"half_step": 7, "x": [1, 2], "f": [0.1 + 0.2, float("inf"), -0.0]})
    state = runio.load_checkpoint(tmp_path)
    assert state["half_step"] == 7 and state["x"] == [1, 2]
    assert [v.hex() for v in state["f"]] == [(0.1 + 0.2).hex(), "inf", "-0x0.0p+0"]
    (tmp_path / "checkpoint.json").write_text('{"schema": "other"}')
    with pytest.raises(ValueError, match="not a softcoevo checkpoint"):
        runio.load_checkpoint(tmp_path)
    (tmp_path / "checkpoint.json").write_text('{"schema": ')
    with pytest.raises(ValueError, match="checkpoint.json: not valid JSON.*delete it"):
        runio.load_checkpoint(tmp_path)


def test_a_pickled_checkpoint_of_an_older_version_is_refused_unread(tmp_path):
    (tmp_path / "checkpoint.pkl").write_bytes(pickle.dumps({"schema": "softcoevo/checkpoint/v1"}))
    with pytest.raises(ValueError, match=r"checkpoint.pkl: a pickled checkpoint of an older softcoevo.*"
                                         r"delete the run directory"):
        runio.load_checkpoint(tmp_path)


def test_resume_identity_names_key():
    runio.check_resume_identity({"seed": 1, "n": 2}, {"seed": 1, "n": 2}, path="d")
    with pytest.raises(ValueError, match="n=2 but this run has n=3"):
        runio.check_resume_identity({"seed": 1, "n": 2}, {"seed": 1, "n": 3}, path="d")


def test_genomes_json_needs_its_schema(tmp_path):
    with pytest.raises(ValueError, match="schema"):
        runio.write_genomes_json(tmp_path, {"best_sam": {}})


def test_json_rejects_missing_keys(tmp_path):
    with pytest.raises(ValueError, match="lacks keys"):
        runio.write_best_json(tmp_path, {"schema": "x"})
    with pytest.raises(ValueError, match="execution"):
        runio.write_run_json(tmp_path, {"seed": 0})
    versions = runio.package_versions()
    assert versions["neat-python"] == "2.0.0"


def test_progress_line_and_durations():
    assert runio.format_duration(5) == "5s" and runio.format_duration(65) == "1m05s"
    assert runio.format_duration(3 * 3600 + 61) == "3h01m01s" and runio.format_duration(float("inf")) == "?"
    line = runio.progress_line("coevolve NF n=2 seed=0", _row(3), pairs_per_s=812.4, sims_per_s=600.2,
                               eta_s=125, total_steps=401)
    assert line.startswith("[coevolve NF n=2 seed=0] 3/401 sam gen 3: best 1.1 mean 0.001 ")
    assert "600 sims/s (812 evals/s)" in line and line.endswith("ETA 2m05s")


def test_best_record_flat_order():
    import numpy as np

    m = np.zeros((20, 8, 8), np.uint8)
    m[19, 7, 7] = 3
    m[1, 0, 0] = 1
    o = np.zeros((20, 8, 8))
    o[2, 1, 0] = 0.25

    class R:
        displacement_z, displacement_yz, diverged = float("nan"), float("nan"), True

    rec = runio.best_record(method="afpo", strategy=None, n=None, seed=0, materials=m, offsets=o, fitness=0.0,
                            resimulated=R, sam_genome_key=4, controller_genome_key=4, generation=2)
    assert rec["materials"][1] == 1 and rec["materials"][19 + 20 * (7 + 8 * 7)] == 3 and sum(rec["materials"]) == 4
    assert rec["phase_offsets"][2 + 20 * 1] == 0.25
    assert rec["resimulated"] == {"displacement_z": None, "displacement_yz": None, "diverged": True}
