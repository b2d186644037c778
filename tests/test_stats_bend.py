"""Statistics and figures of a bending-task study (physics.reading end_rise, read at rest; docs/bend.md) on a small
hand-made results directory: the paper's threshold claims are not applicable, the robustness claims and tables
read end_rise with the sets not at rest left out like diverged ones, and the paper's outputs keep their form."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import synthetic_results as syn
from softcoevo.method_robustness import BODY_COLUMNS, reading_columns, summarise, write_bodies
from softcoevo.physics.presets import reading_from_config
from softcoevo.stats.analysis import analyse
from softcoevo.stats.claims import NOT_APPLICABLE, SUPPORTED, THRESHOLD_KEYS, all_claims
from softcoevo.stats.measure import PAPER, Measure, measure_of
from softcoevo.stats.report import run_stats

BEND_PHYSICS = {"preset": "paper", "contact_model": "voxelyze2", "actuation": "held", "reading": "end_rise",
                "stop_time_s": 12.0, "slow_damping_z": 0.015, "rest_speed_m_s": 1.0e-4, "rest_window_s": 1.0}
SEEDS = (0, 1, 2, 3)

# robustness.tsv by hand: six offset sets; coevolution's set 5 is not at rest, AFPO's set 4 diverged
COEV_RISE = [0.10, 0.12, 0.08, 0.11, 0.09, 0.50]
AFPO_RISE = [0.05, 0.06, 0.04, 0.07, float("nan"), 0.05]
COEV_REST = [True, True, True, True, True, False]
AFPO_DIVERGED = [False, False, False, False, True, False]


def _bend_study(root: Path) -> dict:
    """NF and NR (n = 1) and AFPO, four seeds each, with end rises of about 0.1 m (far above the paper's 5 mm)."""
    cfg = syn.make_study(root, seeds=SEEDS, generations=4, strategies=("NF", "NR"), n_values=(1,), afpo_seeds=SEEDS)
    for s, base in (("NF", 0.10), ("NR", 0.08)):
        for seed in SEEDS:
            final = base + 0.001 * seed
            d = root / "coevolution" / s / "n1" / f"seed{seed}"
            syn.write_generations(d / "generations.tsv", syn.curve(final, 4))
            syn.write_best(d / "best.json", method="coevolution", fitness=final, strategy=s, n=1, seed=seed)
    cfg["physics"] = dict(BEND_PHYSICS)
    cfg["coevolution"]["generations"] = 4
    cfg["afpo"]["generations"] = 4
    cfg["methods_robustness"] = {"enabled": True}
    rob = root / "robustness"
    rob.mkdir(parents=True, exist_ok=True)
    rows = ["sam\tset_index\tdisplacement_z\tdisplacement_yz\tdiverged\tend_rise\ttip_angle\tat_rest"]
    for label, rises, rest, div in (("afpo", AFPO_RISE, [not d for d in AFPO_DIVERGED], AFPO_DIVERGED),
                                    ("coevolution", COEV_RISE, COEV_REST, [False] * 6)):
        for i, (r, ok, d) in enumerate(zip(rises, rest, div)):
            yz = "nan" if d else repr(2 * r)
            rows.append(f"{label}\t{i}\t{yz}\t{yz}\t{str(d).lower()}\t{r!r}\t{r / 0.5!r}\t{str(ok).lower()}")
    (rob / "robustness.tsv").write_text("\n".join(rows) + "\n", encoding="utf-8")
    sams = {label: {"role": label, "source": str(root / f"{label}/best.json"), "fitness": 0.1,
                    "materials": syn.body(seed=seed).transpose(2, 1, 0).ravel().tolist()}
            for label, seed in (("afpo", 1), ("coevolution", 2))}
    (rob / "sams.json").write_text(json.dumps(sams), encoding="utf-8")
    # bodies.tsv: NF's four bodies all above AFPO's four in end_rise (exact one-sided p = 1 / C(8, 4) = 1/70)
    bodies = []
    for method, s, values in (("coevolution", "NF", [0.10, 0.11, 0.12, 0.13]), ("coevolution", "NR", [0.02, 0.03, 0.04, 0.05]),
                              ("afpo", "AFPO", [0.01, 0.02, 0.03, 0.04])):
        for seed, v in zip(SEEDS, values):
            bodies.append({"method": method, "strategy": s, "n": 0 if method == "afpo" else 1, "seed": seed, "fitness": v,
                           "n_empty": 0, "n_passive": 632, "n_active": 648, "n_sets": 6, "n_diverged": 0, "n_not_at_rest": 1,
                           "mean_yz": 2 * v, "median_yz": 2 * v, "sd_yz": 1e-3, "mean_z": v, "median_z": v, "sd_z": 1e-3,
                           "mean_end_rise": v, "median_end_rise": v, "sd_end_rise": 1e-3, "mean_tip_angle": 2 * v,
                           "median_tip_angle": 2 * v, "sd_tip_angle": 1e-3})
    write_bodies(root / "methods_robustness", pd.DataFrame(bodies))
    return cfg


def test_the_measure_of_a_config() -> None:
    assert measure_of(syn.study(syn.make_study(Path("/nonexistent"), afpo_seeds=(0,)))) == PAPER
    assert PAPER.is_paper and PAPER.display == ("m", 1.0)
    bend = Measure("end_rise", at_rest=True)
    assert not bend.is_paper and bend.display == ("mm", 1000.0)
    assert Measure("tip_angle", at_rest=True).display == ("°", pytest.approx(180 / math.pi))
    assert not Measure("corner_rise", at_rest=True).is_paper  # the corner read at rest is not the paper's reading
    with pytest.raises(ValueError, match="unknown reading"):
        Measure("midline")


def test_threshold_claims_are_not_applicable_and_robustness_reads_end_rise(tmp_path: Path) -> None:
    a = analyse(tmp_path, config=syn.study(_bend_study(tmp_path)))
    assert a.measure == Measure("end_rise", at_rest=True)
    claims = {c.key: c for c in all_claims(a)}
    for key in THRESHOLD_KEYS:
        assert claims[key].verdict == NOT_APPLICABLE
        assert claims[key].note == ("the 0.1-voxel threshold is the paper's corner rise after 0.07 s; this study reads "
                                    "end_rise at rest (docs/bend.md)")
        assert math.isnan(claims[key].p)
    # the robustness pair: sets 0-3 (AFPO's set 4 diverged, coevolution's set 5 not at rest), by hand
    rob = claims["robustness_afpo"]
    assert "mean end_rise" in rob.claim
    assert "coevolution: mean 0.1025 m" in rob.numbers and "afpo: mean 0.055 m" in rob.numbers
    assert "4 paired sets" in rob.numbers
    assert "not at rest when read (left out like diverged sets): coevolution 1 of 6, afpo 0 of 6" in rob.numbers
    s = a.robustness_summary.set_index(["sam", "metric"])
    assert a.robustness_metrics == ("end_rise", "tip_angle", "displacement_yz", "displacement_z")
    assert s.loc[("coevolution", "end_rise"), "mean"] == pytest.approx(np.mean(COEV_RISE[:5]))  # set 5 left out
    assert s.loc[("afpo", "end_rise"), "mean"] == pytest.approx(np.mean([0.05, 0.06, 0.04, 0.07, 0.05]))
    assert s.loc[("coevolution", "displacement_yz"), "mean"] == pytest.approx(2 * np.mean(COEV_RISE[:5]))
    assert s.loc[("coevolution", "end_rise"), "n_not_at_rest"] == 1 and s.loc[("afpo", "end_rise"), "n_diverged"] == 1
    assert "end_rise" in claims["normality_robustness"].claim
    # the methods: NF's four bodies above AFPO's four, exact p = 1 / C(8, 4)
    m = claims["robustness_methods"]
    assert m.verdict == SUPPORTED and m.p == pytest.approx(1 / 70) and "mean end_rise" in m.claim
    assert "sets not at rest when read (left out like diverged ones): NF 4 of 24, AFPO 4 of 24" in m.numbers
    t = a.methods_tests
    assert t["metric"].drop_duplicates().tolist() == ["end_rise", "tip_angle", "displacement_yz", "displacement_z"]


def test_stats_and_verdict_cells_of_a_bending_study(tmp_path: Path) -> None:
    from softcoevo import verdicts

    cfg = _bend_study(tmp_path / "bend")
    run_stats(syn.study(cfg), results=tmp_path / "bend", out=tmp_path / "bend" / "stats")
    summary = (tmp_path / "bend" / "stats" / "summary.md").read_text(encoding="utf-8")
    assert "Fitness: end_rise (free-end slab's centroid rise, at rest), in metres" in summary
    assert "| not at rest |" in summary and "Fitness unit: metres (free-end corner z rise)" not in summary
    assert "excluded by the threshold rule" not in summary and "passes the threshold" not in summary
    rows = verdicts.read_claims(tmp_path / "bend" / "stats" / "claims.tsv")
    for key in THRESHOLD_KEYS:
        cell = verdicts.cell(rows[key], key)
        assert cell == "not applicable" and len(cell) <= verdicts.CELL_LIMIT
    (tmp_path / "pub").mkdir()
    (tmp_path / "pub" / "bend").symlink_to(tmp_path / "bend")
    assert "\"not applicable\": the claim is about a measurement" in verdicts.matrix(verdicts.published_arms(tmp_path / "pub"))


def test_two_fittest_sams_that_are_one_body_are_named_so(tmp_path: Path) -> None:
    """The bending arm's fittest coevolved and AFPO SAMs are both the filled interior: sams.json gives one body
    twice. Its readings under the same sets are then equal, every paired difference 0: the claim says the same
    body (not a failed test), and the verdict cell says so in place of an effect size."""
    from softcoevo import verdicts
    from softcoevo.stats.claims import NOT_SUPPORTED

    cfg = _bend_study(tmp_path)
    rob = tmp_path / "robustness"
    sams = json.loads((rob / "sams.json").read_text(encoding="utf-8"))
    sams["coevolution"]["materials"] = sams["afpo"]["materials"]
    (rob / "sams.json").write_text(json.dumps(sams), encoding="utf-8")
    lines = (rob / "robustness.tsv").read_text(encoding="utf-8").splitlines()
    afpo = [x.split("\t", 1)[1] for x in lines[1:] if x.startswith("afpo\t")]
    (rob / "robustness.tsv").write_text("\n".join([lines[0], *(f"afpo\t{x}" for x in afpo), *(f"coevolution\t{x}" for x in afpo)]) + "\n",
                                        encoding="utf-8")
    a = analyse(tmp_path, config=syn.study(cfg))
    assert a.same_bodies == frozenset({frozenset({"afpo", "coevolution"})})
    claim = {c.key: c for c in all_claims(a)}["robustness_afpo"]
    assert claim.verdict == NOT_SUPPORTED and claim.numbers.startswith("coevolution and afpo are the same body")
    assert "Cohen's d_z n/a" in claim.numbers and claim.note.startswith("the same body")
    row = {"verdict": claim.verdict, "numbers": claim.numbers, "p": "nan"}
    assert verdicts.cell(row, "robustness_afpo") == "not supported, the same body"


def test_a_paper_study_keeps_its_form(tmp_path: Path) -> None:
    """The paper's reading: the threshold claims are read, the robustness metric is displacement_yz, the summary's
    sentences and robustness table are the published ones (the regenerate tests check the bytes)."""
    cfg = syn.make_study(tmp_path, seeds=(0, 1, 2), generations=5, afpo_seeds=(0, 1))
    syn.write_robustness(tmp_path, k=20)
    a = analyse(tmp_path, config=syn.study(cfg))
    claims = {c.key: c for c in all_claims(a)}
    assert all(claims[k].verdict != NOT_APPLICABLE for k in THRESHOLD_KEYS)
    assert a.robustness_metric == "displacement_yz" and "n_not_at_rest" not in a.robustness_summary.columns
    assert "mean displacement_yz" in claims["robustness_afpo"].claim and "not at rest" not in claims["robustness_afpo"].numbers
    from softcoevo.stats.claims import render_summary

    text = render_summary(a, all_claims(a))
    assert "Threshold 0.1 voxel lengths = 0.005 m (see docs/statistics.md). Fitness unit: metres (free-end corner z rise)." in text
    assert "| SAM | role | metric | mean | median | min | max | diverged | Shapiro-Wilk p |" in text


def test_summarise_adds_the_readings_only_under_a_reading_at_rest() -> None:
    per_set = pd.DataFrame({"displacement_yz": [1.0, 2.0, 3.0, 4.0], "displacement_z": [0.5, 1.0, 1.5, 2.0],
                            "diverged": [False, False, False, True], "end_rise": [0.1, 0.2, 0.9, np.nan],
                            "tip_angle": [0.01, 0.02, 0.09, np.nan], "at_rest": [True, True, False, False]})
    paper = summarise(per_set[["displacement_yz", "displacement_z", "diverged"]])
    assert list(paper) == ["n_sets", "n_diverged", "mean_yz", "median_yz", "sd_yz", "mean_z", "median_z", "sd_z"]
    assert paper["mean_yz"] == pytest.approx(2.0)  # sets 0-2
    reading = reading_from_config(BEND_PHYSICS)
    bend = summarise(per_set, reading)
    assert set(bend) == {"n_sets", "n_diverged", "mean_yz", "median_yz", "sd_yz", "mean_z", "median_z", "sd_z",
                         *reading_columns(reading)}
    assert bend["n_diverged"] == 1 and bend["n_not_at_rest"] == 1
    assert bend["mean_yz"] == pytest.approx(1.5) and bend["mean_end_rise"] == pytest.approx(0.15)  # sets 0-1
    assert bend["sd_tip_angle"] == pytest.approx(np.std([0.01, 0.02], ddof=1))
    assert reading_columns(reading_from_config({"preset": "paper"})) == ()
    assert not set(reading_columns(reading)) & set(BODY_COLUMNS)


def test_figures_of_a_bending_study_read_the_reading(tmp_path: Path) -> None:
    from softcoevo.figures.convergence import plot_convergence
    from softcoevo.figures.violins import plot_methods_robustness, plot_robustness
    from softcoevo.stats.groups import collect_runs
    from softcoevo.stats.methods import read_bodies
    from softcoevo.stats.robust import read_robustness

    _bend_study(tmp_path)
    curves = collect_runs(tmp_path, strategies=["NF", "NR"], n_values=[1], seeds=list(SEEDS)).curves
    fig, axes = plot_convergence(curves, strategies=["NF", "NR"], n_values=[1], threshold_m=0.005,
                                 measure=Measure("end_rise", at_rest=True))
    ax = axes["NF"]
    assert ax.get_ylabel() == "best SAM end_rise at rest, mean over seeds (mm)"
    assert not [line for line in ax.get_lines() if line.get_linestyle() == "--"]  # no threshold line
    assert max(ax.get_lines()[0].get_ydata()) == pytest.approx(1000 * np.mean([0.10 + 0.001 * s for s in SEEDS]))
    _, paper_axes = plot_convergence(curves, strategies=["NF"], n_values=[1], threshold_m=0.005)
    assert paper_axes["NF"].get_ylabel() == "best SAM fitness, mean over seeds (m)"
    rob = read_robustness(tmp_path / "robustness" / "robustness.tsv")
    _, ax, parts = plot_robustness(rob, roles={"afpo": "afpo", "coevolution": "coevolution"}, metric="end_rise")
    assert ax.get_ylabel() == "end_rise: free-end slab's centroid rise (mm)"
    ticks = [t.get_text() for t in ax.get_xticklabels()]
    assert ticks == ["afpo\nour AFPO, K=6, 1 diverged", "coevolution\ncoevolution, K=6, 1 not at rest"]
    medians = parts["cmedians"].get_segments()
    assert medians[1][0][1] == pytest.approx(1000 * np.median(COEV_RISE[:5]))
    _, ax, _ = plot_robustness(rob, roles={}, metric="tip_angle")
    assert ax.get_ylabel() == "tip_angle: free-end slab's rotation about y (°)"
    _, ax = plot_methods_robustness(read_bodies(tmp_path / "methods_robustness" / "bodies.tsv"), strategies=["NF"], metric="end_rise")
    assert ax.get_ylabel() == "end_rise, per-body mean (mm)"


def test_a_held_animation_covers_the_run_not_a_period(tmp_path: Path) -> None:
    """Held actuation's period is 1e9 s: the animation shows the run (here 0.5 s), a frame every HELD_RECORD_EVERY steps."""
    from softcoevo.figures.animation import HELD_RECORD_EVERY, animate_sam
    from softcoevo.physics.presets import physics_params_from_config

    params = physics_params_from_config({**BEND_PHYSICS, "stop_time_s": 0.5})
    facts = animate_sam(syn.body(seed=3), np.full((20, 8, 8), 0.25), tmp_path / "a.gif", params=params)
    assert facts["num_steps"] * facts["dt"] == pytest.approx(0.5, abs=facts["dt"])  # the run, not 1e9 s
    assert facts["frames"] == facts["num_steps"] // HELD_RECORD_EVERY + 1
    assert facts["t_end"] <= 0.5


def test_a_study_selecting_on_the_tip_angle_reads_it_in_radians(tmp_path: Path) -> None:
    cfg = _bend_study(tmp_path)
    cfg["physics"]["reading"] = "tip_angle"
    a = analyse(tmp_path, config=syn.study(cfg))
    claims = {c.key: c for c in all_claims(a)}
    assert claims["threshold"].note.endswith("this study reads tip_angle at rest (docs/bend.md)")
    assert a.robustness_metrics[0] == "tip_angle" and "mean tip_angle" in claims["robustness_afpo"].claim
    # tip_angle = end_rise / 0.5 in the hand-made table: coevolution's mean over sets 0-3 is 0.205 rad
    assert "coevolution: mean 0.205 rad" in claims["robustness_afpo"].numbers
    assert "mean tip_angle" in claims["robustness_methods"].claim and " rad" in claims["robustness_methods"].numbers
