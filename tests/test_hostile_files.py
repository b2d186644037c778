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


# -- a finished tiny study, its published folder, and files edited after the fact -------------------
def _study_config(tmp: Path, results: Path) -> Path:
    path = tmp / "study.yaml"
    path.write_text(yaml.safe_dump({
        "results_dir": str(results.relative_to(tmp)),
        "physics": {"stop_time_s": 0.02},
        "encoding": {"sam_neat_config": str(ROOT / "config/neat/morphology.cfg"),
                     "controller_neat_config": str(ROOT / "config/neat/controller.cfg")},
        "coevolution": {"strategies": ["NF"], "n_values": [1], "seeds": [0, 1], "generations": 1, "population_size": 4},
        "afpo": {"seeds": [0, 1], "generations": 1, "population_size": 4},
        "robustness": {"n_controllers": 3, "strategy": "NF", "published_sams": str(tmp / "absent.json")},
    }))
    return path


def _bests(results: Path) -> list[str]:
    return [str(results / f"coevolution/NF/n1/seed{k}/best.json") for k in (0, 1)]


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    """(checkout, config, results, published): two coevolution and two AFPO runs, robustness, a published folder."""
    tmp = tmp_path_factory.mktemp("study")
    results = tmp / "results"
    config = _study_config(tmp, results)
    with pytest.MonkeyPatch.context() as mp:
        mp.chdir(tmp)  # the checkout: the config lies inside it
        for k in (0, 1):
            assert cli.main(["coevolve", "--config", str(config), "--strategy", "NF", "--n", "1", "--seed", str(k),
                             "--out", str(results / f"coevolution/NF/n1/seed{k}")]) == 0
            assert cli.main(["afpo", "--config", str(config), "--seed", str(k), "--out", str(results / f"afpo/seed{k}")]) == 0
        assert cli.main(["robustness", "--config", str(config), "--coevolution", *_bests(results),
                         "--out", str(results / "robustness")]) == 0
        assert cli.main(["publish", "--config", str(config), "--results", str(results), "--out", str(tmp / "published")]) == 0
    return tmp, config, results, tmp / "published"


@pytest.fixture
def copy(study, tmp_path, monkeypatch):
    """A copy of the study's checkout to damage, as the current directory."""
    import shutil

    src = study[0]
    shutil.copytree(src, tmp_path / "checkout", symlinks=True)
    monkeypatch.chdir(tmp_path / "checkout")
    root = tmp_path / "checkout"
    return root, root / "study.yaml", root / "results", root / "published"


def _edit_best_fitness(run: Path, fitness: float) -> None:
    best = json.loads((run / "best.json").read_text())
    best["fitness"] = fitness
    (run / "best.json").write_text(json.dumps(best, indent=1) + "\n")


def test_an_edited_best_json_stops_the_robustness_test(copy, capsys):
    root, config, results, _ = copy
    _edit_best_fitness(results / "coevolution/NF/n1/seed1", 1e9)  # would make it "the fittest"
    args = ["robustness", "--config", str(config), "--coevolution", *_bests(results), "--out", str(root / "rob")]
    assert cli.main(args) == 2
    err = capsys.readouterr().err
    assert f"{results / 'coevolution/NF/n1/seed1/best.json'}: differs from the file its run wrote" in err
    assert not (root / "rob" / "robustness.tsv").exists()


def test_rows_cut_off_generations_tsv_stop_the_statistics(copy, capsys):
    root, config, results, _ = copy
    tsv = results / "afpo/seed0/generations.tsv"
    tsv.write_text("".join(tsv.read_text().splitlines(keepends=True)[:-1]))
    assert cli.main(["stats", "--config", str(config), "--results", str(results), "--out", str(root / "st")]) == 2
    assert f"{tsv}: differs from the file its run wrote" in capsys.readouterr().err


def test_an_edited_run_is_not_published(copy, capsys):
    root, config, results, _ = copy
    _edit_best_fitness(results / "afpo/seed1", 1.0)
    args = ["publish", "--config", str(config), "--results", str(results), "--out", str(root / "pub2")]
    assert cli.main(args) == 2
    assert f"{results / 'afpo/seed1/best.json'}: differs" in capsys.readouterr().err


def test_an_edited_published_run_stops_its_regeneration(copy, capsys):
    import gzip

    root, _, _, published = copy
    gz = published / "coevolution/NF/n1/seed0/generations.tsv.gz"
    rows = gzip.decompress(gz.read_bytes()).splitlines(keepends=True)
    gz.write_bytes(gzip.compress(b"".join(rows[:-2])))
    assert cli.main(["regenerate", "--published", str(published), "--out", str(root / "again")]) == 2
    assert f"{gz}: differs from the file its run wrote" in capsys.readouterr().err


def test_restore_over_a_killed_partial_run_leaves_no_mix(copy):
    import shutil

    root, _, results, published = copy
    shutil.rmtree(results)
    run = results / "coevolution/NF/n1/seed0"
    run.mkdir(parents=True)  # a killed run: its first rows and its checkpoint, no other output
    (run / "generations.tsv").write_text("half_step\tpopulation\n0\tsam\n")
    (run / CHECKPOINT_JSON).write_text("{}")
    assert cli.main(["restore", "--published", str(published)]) == 0
    from softcoevo.layout import RUN_FILES
    from softcoevo.stored import read_bytes

    for name in RUN_FILES:
        assert (run / name).read_bytes() == read_bytes(published / "coevolution/NF/n1/seed0" / name), name
    assert not (run / CHECKPOINT_JSON).exists()


def test_restore_never_pairs_a_local_robustness_table_with_published_sams(copy):
    root, _, results, published = copy
    (results / "robustness/sams.json").unlink()
    (results / "robustness/robustness.tsv").write_text("sam\tset_index\n")  # a local one, left half-written
    assert cli.main(["restore", "--published", str(published)]) == 0
    from softcoevo.stored import read_bytes

    for name in ("robustness.tsv", "sams.json"):
        assert (results / "robustness" / name).read_bytes() == read_bytes(published / "robustness" / name)


def test_restore_leaves_an_intact_finished_local_run_alone(copy):
    root, _, results, published = copy
    run = results / "coevolution/NF/n1/seed1"
    before = {p.name: p.stat().st_mtime_ns for p in run.iterdir()}
    assert cli.main(["restore", "--published", str(published)]) == 0
    assert {p.name: p.stat().st_mtime_ns for p in run.iterdir() if p.name in before} == before


# -- published folders that point outside themselves ------------------------------------------------
def _set_manifest_config(published: Path, config: str) -> None:
    manifest = json.loads((published / "published.json").read_text())
    manifest["config"] = config
    (published / "published.json").write_text(json.dumps(manifest))


@pytest.mark.parametrize("where", ["parent", "absolute", "link"])
def test_a_manifest_config_outside_the_checkout_is_refused(copy, tmp_path, capsys, where):
    root, config, _, published = copy
    outside = tmp_path / "outside.yaml"
    outside.write_text(config.read_text())
    if where == "parent":
        _set_manifest_config(published, "../outside.yaml")
    elif where == "absolute":
        _set_manifest_config(published, str(outside))
    else:
        (root / "innocent.yaml").symlink_to(outside)
        _set_manifest_config(published, "innocent.yaml")
    assert cli.main(["regenerate", "--published", str(published), "--out", str(root / "again")]) == 2
    err = capsys.readouterr().err
    assert f"{published / 'published.json'}: config" in err and "outside the checkout" in err


def test_a_config_inside_the_folder_is_accepted(copy):
    import shutil

    root, config, _, published = copy
    shutil.copy(config, published / "study.yaml")
    _set_manifest_config(published, "published/study.yaml")
    assert cli.main(["restore", "--published", str(published), "--results", str(root / "again")]) == 0
    assert (root / "again/coevolution/NF/n1/seed0/best.json").is_file()


def test_a_published_config_cannot_send_restore_outside_the_checkout(copy, tmp_path, capsys):
    root, config, _, published = copy
    target = tmp_path / "elsewhere"
    data = yaml.safe_load(config.read_text())
    data["results_dir"] = str(target)
    (root / "evil.yaml").write_text(yaml.safe_dump(data))
    _set_manifest_config(published, "evil.yaml")
    assert cli.main(["restore", "--published", str(published)]) == 2
    assert "results_dir" in capsys.readouterr().err and not target.exists()
    assert cli.main(["restore", "--published", str(published), "--results", str(target)]) == 0  # when asked


def test_a_decompression_bomb_is_refused_within_the_bound(copy, capsys, monkeypatch):
    import gzip

    from softcoevo import stored

    root, _, _, published = copy
    monkeypatch.setattr(stored, "MAX_DECOMPRESSED_BYTES", 2**20)
    gz = published / "coevolution/NF/n1/seed0/best.vxa.gz"
    gz.write_bytes(gzip.compress(b"\0" * (2 * 2**20 + 1)))  # 2 KiB expanding to 2 MiB
    assert len(gz.read_bytes()) < 10000
    assert cli.main(["restore", "--published", str(published), "--results", str(root / "r2")]) == 2
    assert f"{gz}: decompresses to more than 1 MiB" in capsys.readouterr().err


def test_a_link_out_of_the_published_folder_is_refused(copy, tmp_path, capsys):
    root, _, _, published = copy
    gz = published / "coevolution/NF/n1/seed0/best.vxa.gz"
    secret = tmp_path / "secret.gz"
    secret.write_bytes(gz.read_bytes())
    gz.unlink()
    gz.symlink_to(secret)
    assert cli.main(["restore", "--published", str(published), "--results", str(root / "r2")]) == 2
    assert f"{gz}: a link out of the published folder" in capsys.readouterr().err


# -- YAML configs whose aliases expand beyond any study config ---------------------------------------
def _alias_bomb() -> str:
    """Nine levels of nine aliases each: under 400 bytes, 9**9 (387 million) strings once expanded."""
    lines = ['a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    for prev, cur in zip("abcdefgh", "bcdefghi"):
        lines.append(f"{cur}: &{cur} [" + ",".join([f"*{prev}"] * 9) + "]")
    lines.append("coevolution: {seeds: *i}")
    return "\n".join(lines) + "\n"


def test_the_alias_bomb_is_small():
    text = _alias_bomb()
    assert len(text.encode()) <= 389
    data = yaml.safe_load(text)
    assert data["coevolution"]["seeds"][0][0] is data["coevolution"]["seeds"][1][0]  # shared, not copied


def test_an_alias_bomb_config_is_refused_in_bounded_time(tmp_path):
    import time

    path = tmp_path / "bomb.yaml"
    path.write_text(_alias_bomb())
    t0 = time.monotonic()
    proc = subprocess.run([sys.executable, "-m", "softcoevo.cli", "estimate", "--config", str(path)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2, proc.stderr[-2000:]
    assert f"{path}: holds more than 100000 values once YAML aliases are expanded" in proc.stderr
    assert len(proc.stderr) < 1000 and time.monotonic() - t0 < 60


def test_the_workflow_refuses_an_alias_bomb_config_in_bounded_time(tmp_path):
    import time

    for name in ("Snakefile", "workflow", "config", "profiles"):
        (tmp_path / name).symlink_to(ROOT / name)
    (tmp_path / "bomb.yaml").write_text(_alias_bomb())
    t0 = time.monotonic()
    proc = subprocess.run([sys.executable, "-m", "snakemake", "-n", "--configfile", "bomb.yaml"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=300)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0 and "holds more than 100000 values" in out, out[-2000:]
    assert len(out) < 20000 and time.monotonic() - t0 < 120


def test_a_config_nested_too_deep_is_refused(tmp_path, capsys):
    path = tmp_path / "deep.yaml"
    path.write_text("coevolution: {seeds: " + "[" * 40 + "]" * 40 + "}\n")
    assert cli.main(["estimate", "--config", str(path)]) == 2
    assert f"{path}: nested more than 32 levels deep" in capsys.readouterr().err


def test_a_long_offending_value_is_shown_cut(tmp_path, capsys):
    path = tmp_path / "long.yaml"
    path.write_text(yaml.safe_dump({"coevolution": {"seeds": "x" * 50000}}))
    assert cli.main(["estimate", "--config", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"{path}: key 'coevolution.seeds'" in err and len(err) < 1000


def test_a_huge_value_in_a_sam_file_is_shown_bounded(tmp_path, capsys):
    path = tmp_path / "best.json"
    path.write_text(json.dumps({"schema": [list(range(100))] * 10000}))
    assert cli.main(["robustness", "--config", _config(tmp_path), "--coevolution", str(path),
                     "--out", str(tmp_path / "rob")]) == 2
    err = capsys.readouterr().err
    assert f"{path}: key 'schema' is [[0, 1, 2, 3, 4, 5, ...]" in err and len(err) < 1000


def test_an_edited_best_json_stops_the_figures(copy, capsys):
    root, config, results, _ = copy
    _edit_best_fitness(results / "coevolution/NF/n1/seed0", 5.0)
    args = ["figures", "--config", str(config), "--results", str(results), "--out", str(root / "fig")]
    assert cli.main(args) == 2
    assert f"{results / 'coevolution/NF/n1/seed0/best.json'}: differs" in capsys.readouterr().err


def test_an_edited_published_run_stops_the_evidence_tables(copy, tmp_path, capsys):
    import gzip

    root, _, _, published = copy
    gz = published / "afpo/seed1/best.json.gz"
    best = json.loads(gzip.decompress(gz.read_bytes()))
    best["fitness"] = 3.0
    gz.write_bytes(gzip.compress((json.dumps(best, indent=1) + "\n").encode()))
    args = ["evidence", "--published", str(published), "--out", str(root / "ev"),
            "--reference", str(tmp_path / "none"), "--published-sams", str(tmp_path / "none.json")]
    assert cli.main(args) == 2
    assert f"{gz}: differs" in capsys.readouterr().err
