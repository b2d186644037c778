"""Tests of softcoevo.published: compressed run files read like plain ones, and a published folder gives the
same statistics as the results directory it was made from."""

from __future__ import annotations

import gzip
import json
import re
from pathlib import Path

import pandas as pd
import pytest
import yaml

from softcoevo import cli
from softcoevo.stored import read_bytes
from softcoevo.published import RUN_FILES, locate, read_manifest, write_gzip

REPO = Path(__file__).resolve().parents[1]


def test_locate_prefers_the_plain_file_and_falls_back_to_gz(tmp_path: Path) -> None:
    plain = tmp_path / "a.tsv"
    assert locate(plain) is None
    write_gzip(tmp_path / "a.tsv.gz", b"packed")
    assert locate(plain) == tmp_path / "a.tsv.gz"
    assert read_bytes(plain) == b"packed"
    plain.write_bytes(b"plain")
    assert locate(plain) == plain and read_bytes(plain) == b"plain"


def test_gzip_streams_carry_no_timestamp(tmp_path: Path) -> None:
    write_gzip(tmp_path / "x.gz", b"same content")
    first = (tmp_path / "x.gz").read_bytes()
    write_gzip(tmp_path / "x.gz", b"same content")
    assert (tmp_path / "x.gz").read_bytes() == first
    assert first[4:8] == b"\0\0\0\0"  # the gzip header's MTIME field (RFC 1952)
    assert gzip.decompress(first) == b"same content"


def test_missing_and_corrupt_files_are_named(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError, match="b.json"):
        read_bytes(tmp_path / "b.json")
    (tmp_path / "b.json.gz").write_bytes(b"not gzip at all")
    with pytest.raises(ValueError, match="b.json.gz.*gzip"):
        read_bytes(tmp_path / "b.json")
    with pytest.raises(ValueError, match="published.json"):
        read_manifest(tmp_path)


def _tiny_study(tmp_path: Path) -> tuple[Path, Path]:
    """Three NF n=1 runs, three AFPO runs and a robustness test of one generation each: (config, results)."""
    results = tmp_path / "results"
    cfg = {
        "results_dir": str(results),
        "encoding": {
            "sam_neat_config": str(REPO / "config/neat/morphology.cfg"),
            "controller_neat_config": str(REPO / "config/neat/controller.cfg"),
        },
        "coevolution": {"strategies": ["NF"], "n_values": [1, 2], "seeds": [0, 1, 2], "generations": 1, "population_size": 6},
        "afpo": {"seeds": [0, 1, 2], "generations": 1, "population_size": 6},
        "robustness": {"n_controllers": 4, "strategy": "NF", "published_sams": str(tmp_path / "absent.json")},
    }
    config = tmp_path / "tiny.yaml"
    config.write_text(yaml.safe_dump(cfg), encoding="utf-8")
    bests = []
    for n in (1, 2):
        for seed in (0, 1, 2):
            out = results / f"coevolution/NF/n{n}/seed{seed}"
            assert cli.main(["coevolve", "--config", str(config), "--strategy", "NF", "--n", str(n), "--seed", str(seed), "--out", str(out)]) == 0
            bests.append(str(out / "best.json"))
    afpo = []
    for seed in (0, 1, 2):
        out = results / f"afpo/seed{seed}"
        assert cli.main(["afpo", "--config", str(config), "--seed", str(seed), "--out", str(out)]) == 0
        afpo.append(str(out / "best.json"))
    assert cli.main(["robustness", "--config", str(config), "--coevolution", *bests, "--afpo", *afpo,
                     "--out", str(results / "robustness")]) == 0
    return config, results


@pytest.mark.slow
def test_published_folder_round_trip(tmp_path: Path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)  # the checkout: the config lies inside it
    config, results = _tiny_study(tmp_path)
    # one planned run is still "running": no run.json yet; it must be left out, not half-copied
    (results / "afpo/seed2/run.json").unlink()
    published = tmp_path / "published"
    assert cli.main(["publish", "--config", str(config), "--results", str(results), "--out", str(published)]) == 0

    assert not (published / "afpo/seed2").exists()
    for run in [*results.glob("coevolution/NF/n*/seed*"), *results.glob("afpo/seed[01]")]:
        target = published / run.relative_to(results)
        for name in RUN_FILES:
            assert gzip.decompress((target / f"{name}.gz").read_bytes()) == (run / name).read_bytes()
        assert not list(target.glob("*.pkl"))
    assert read_bytes(published / "robustness/robustness.tsv") == (results / "robustness/robustness.tsv").read_bytes()
    assert read_manifest(published)["config"] == "tiny.yaml"  # relative to the checkout
    assert sorted(p.name for p in (published / "figures").iterdir()) == [
        "best_sam_phase_map.png", "fig1_convergence.png", "fig2_robustness.png", "fig3_morphologies.png"]

    # the statistics of the folder equal those of the plain results directory (without the missing run)
    (results / "afpo/seed2/generations.tsv").unlink()
    plain = tmp_path / "plain-stats"
    assert cli.main(["stats", "--config", str(config), "--results", str(results), "--out", str(plain)]) == 0
    for table in sorted(plain.glob("*.tsv")):
        ours = pd.read_csv(published / "stats" / table.name, sep="\t")
        theirs = pd.read_csv(table, sep="\t")
        if "path" in theirs:  # the folders differ, the runs do not
            ours["path"] = ours["path"].str.replace(str(published), str(results))
        pd.testing.assert_frame_equal(ours, theirs, obj=table.name)

    # regenerating elsewhere reproduces every published file byte for byte
    again = tmp_path / "again"
    assert cli.main(["regenerate", "--published", str(published), "--out", str(again)]) == 0
    for sub in ("stats", "figures"):
        for f in sorted((published / sub).iterdir()):
            assert (again / sub / f.name).read_bytes() == f.read_bytes(), f"{sub}/{f.name}"


@pytest.mark.slow
def test_restored_runs_count_as_done(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    config, results = _tiny_study(tmp_path)
    published = tmp_path / "published"
    assert cli.main(["publish", "--config", str(config), "--results", str(results), "--out", str(published)]) == 0
    again = tmp_path / "again"
    assert cli.main(["restore", "--published", str(published), "--results", str(again)]) == 0
    originals = [p for p in results.glob("*/**/*") if p.name in RUN_FILES] + sorted((results / "robustness").iterdir())
    assert len(originals) == 9 * len(RUN_FILES) + 3
    for path in originals:  # every output, the offset sets (drawn again from the seed) included
        assert (again / path.relative_to(results)).read_bytes() == path.read_bytes(), path
    # Snakemake, pointed at the restored directory, evolves nothing again
    for name in ("Snakefile", "workflow", "config", "profiles"):
        (tmp_path / name).symlink_to(REPO / name)
    cfg = yaml.safe_load(config.read_text())
    cfg["results_dir"] = str(again)
    (tmp_path / "restored.yaml").write_text(yaml.safe_dump(cfg))
    import subprocess
    import sys

    res = subprocess.run([sys.executable, "-m", "snakemake", "-n", "--configfile", "restored.yaml"], cwd=tmp_path,
                         capture_output=True, text=True, timeout=300)
    out = res.stdout + res.stderr
    assert res.returncode == 0, out[-3000:]
    planned = set(re.findall(r"^rule (\w+):", out, re.M)) | set(re.findall(r"^localrule (\w+):", out, re.M))
    # only analyses of the restored runs (the tiny study published no methods' robustness), no run again
    assert planned <= {"methods_robustness", "stats", "figures", "viewer", "all"}, planned
    assert not planned & {"coevolution", "afpo", "robustness"}, planned
