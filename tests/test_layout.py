"""Tests of softcoevo.layout: the paths it gives, that the workflow plans exactly those paths, and that the
stats command writes exactly the tables the layout (and so the stats rule) names."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

import synthetic_results as syn
from softcoevo import layout
from softcoevo import studyconfig
from softcoevo.robustness import write_sams_json

REPO = Path(__file__).resolve().parents[1]


def test_run_directories_are_the_documented_ones():
    assert layout.coevolution_run_dir("res", "NFW", 10, 3) == Path("res/coevolution/NFW/n10/seed3")
    assert layout.afpo_run_dir(Path("/a/b"), 7) == Path("/a/b/afpo/seed7")
    assert layout.environment_results("res", "bench") == Path("res/environments/bench")
    assert layout.robustness_dir("res") / layout.SAMS_JSON == Path("res/robustness/sams.json")
    assert layout.RUN_FILES == ("generations.tsv", "best.json", "best.vxa", "genomes.json", "run.json")
    cfg = studyconfig.from_mapping({"coevolution": {"strategies": ["NF", "NR"], "n_values": [1, 5], "seeds": [0, 2]},
                                    "afpo": {"seeds": [4]}, "robustness": {"strategy": "NF"}}, check_files=False)
    dirs = [str(p) for p in layout.planned_run_dirs(cfg, "r")]
    assert dirs == [f"r/coevolution/{s}/n{n}/seed{k}" for s in ("NF", "NR") for n in (1, 5) for k in (0, 2)] + ["r/afpo/seed4"]


def test_locate_falls_back_to_the_gzip_sibling(tmp_path):
    assert layout.locate(tmp_path / "a.tsv") is None
    (tmp_path / "a.tsv.gz").write_bytes(b"")
    assert layout.locate(tmp_path / "a.tsv") == tmp_path / "a.tsv.gz"
    (tmp_path / "a.tsv").write_text("x\n")
    assert layout.locate(tmp_path / "a.tsv") == tmp_path / "a.tsv"


def test_sams_json_round_trip(tmp_path):
    record = {"coevolution": {"role": "coevolution", "dims": [3, 1, 1], "materials": [1, 3, 0]}}
    write_sams_json(tmp_path / "sams.json", record)
    assert layout.read_sams_json(tmp_path / "sams.json") == record
    assert layout.read_sams_json(tmp_path / "absent.json") == {}
    (tmp_path / "list.json").write_text("[1]")
    with pytest.raises(ValueError, match="list.json"):
        layout.read_sams_json(tmp_path / "list.json")


# -- the stats tables: what the command writes is what the layout names ------------------------------
@pytest.mark.parametrize(
    "samples, expected_claims",
    [
        (None, []),
        (["final", "pooled", "auc"], ["claims_pooled", "claims_auc"]),
        (["pooled"], []),
        (["pooled", "final"], ["claims_pooled"]),  # final's claims are claims.tsv whenever final is asked for
    ],
)
def test_stats_writes_exactly_the_tables_the_layout_names(tmp_path, samples, expected_claims):
    from softcoevo.stats.report import run_stats

    results = tmp_path / "results"
    cfg = syn.make_study(results, seeds=(0, 1, 2), generations=6, strategies=("NF", "NW"), n_values=(1, 2), afpo_seeds=(0, 1))
    syn.write_robustness(results, k=30)
    if samples is not None:
        cfg["stats"]["samples"] = samples
    run_stats(syn.study(cfg), results=results, out=tmp_path / "stats")
    written = sorted(p.name for p in (tmp_path / "stats").iterdir())
    assert written == sorted(layout.stats_files(syn.study(cfg)))
    claims = sorted(n for n in written if n.startswith("claims_"))
    assert claims == sorted(f"{c}.tsv" for c in expected_claims)


# -- the workflow plans the layout's paths -------------------------------------------------------------
def _planned_outputs(workdir: Path, configfile: str) -> set[str]:
    """Every output of every job of a forced dry run (Snakemake's own listing)."""
    res = subprocess.run(
        [sys.executable, "-m", "snakemake", "-n", "--forceall", "--configfile", configfile],
        cwd=workdir, capture_output=True, text=True, timeout=300, env={**os.environ, "PYTHONUNBUFFERED": "1"},
    )
    assert res.returncode == 0, (res.stdout + res.stderr)[-3000:]
    outputs: set[str] = set()
    for line in re.findall(r"^\s+output: (.+)$", res.stdout + res.stderr, re.M):
        outputs.update(p.strip() for p in line.split(","))
    return outputs


def _layout_outputs(cfg: studyconfig.StudyConfig) -> set[str]:
    """The same list built from softcoevo.layout alone."""
    root = Path(cfg.results_dir)
    out = {str(d / f) for d in layout.planned_run_dirs(cfg, root) for f in layout.RUN_FILES}
    out |= {str(layout.robustness_dir(root) / f) for f in layout.ROBUSTNESS_FILES}
    out |= {str(layout.stats_dir(root) / f) for f in layout.stats_files(cfg)}
    out |= {str(layout.figures_dir(root) / f) for f in layout.figure_names(cfg)}
    if cfg.methods_robustness.enabled:
        out.add(str(layout.methods_robustness_dir(root) / layout.METHODS_BODIES_TSV))
    out |= {str(layout.viewer_page(root, m)) for m in layout.VIEWER_METHODS}
    env = cfg.environments
    if env is not None:
        for preset in env.presets:
            if preset != cfg.physics.preset:
                base = layout.environment_results(root, preset)
                out |= {str(layout.coevolution_run_dir(base, env.strategy, env.n, k) / f)
                        for k in cfg.coevolution.seeds for f in layout.RUN_FILES}
        out |= {str(layout.environments_dir(root) / f) for f in layout.ENVIRONMENT_FILES}
    return out


@pytest.mark.parametrize("configfile", ["config/smoke.yaml", "config/environments-small.yaml"])
def test_the_rules_plan_the_layout_paths(tmp_path, configfile):
    for name in ("Snakefile", "workflow", "config", "profiles"):
        (tmp_path / name).symlink_to(REPO / name)
    cfg = studyconfig.from_mapping(yaml.safe_load((REPO / configfile).read_text(encoding="utf-8")), check_files=False)
    assert _planned_outputs(tmp_path, configfile) == _layout_outputs(cfg)
