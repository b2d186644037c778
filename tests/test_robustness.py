"""Tests of softcoevo.robustness and the `softcoevo robustness` command."""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from softcoevo.bodies import LoadedSam
from softcoevo.bodies import UNVERIFIED_MARK
from softcoevo.robustness import Arm, choose_arms, draw_offset_sets, parse_user_sam, simulate_arms, write_outputs
from synthetic_results import body, write_best

REPO = Path(__file__).parents[1]
PUBLISHED = REPO.parent / "shared" / "published_sams" / "catheters.json"


def test_offset_sets_reproducible_and_in_range():
    a = draw_offset_sets(50, seed=7)
    b = draw_offset_sets(50, seed=7)
    assert a.shape == (50, 20, 8, 8) and a.dtype == np.float64
    assert np.array_equal(a, b)
    assert not np.array_equal(a, draw_offset_sets(50, seed=8))
    # independent expectation: the same Generator stream drawn directly
    direct = np.random.default_rng(7).uniform(-2 * np.pi, 2 * np.pi, size=(50, 20, 8, 8))
    assert np.array_equal(a, direct)
    assert a.min() >= -2 * np.pi and a.max() < 2 * np.pi
    # uniform on [-2pi, 2pi]: mean 0, variance (4pi)^2/12; 64000 draws -> tight bounds
    assert abs(a.mean()) < 0.05
    assert abs(a.var() - (4 * np.pi) ** 2 / 12) < 0.1
    # a prefix of a larger K is the same sets
    assert np.array_equal(draw_offset_sets(10, seed=7), a[:10])


def test_offset_sets_bad_arguments():
    with pytest.raises(ValueError, match="n_controllers"):
        draw_offset_sets(0, seed=1)
    with pytest.raises(ValueError, match="robustness.seed"):
        draw_offset_sets(5, seed=-1)


def _arm(label: str, seed: int, role: str = "user") -> Arm:
    return Arm(LoadedSam(materials=body(seed=seed), offsets=None, label=label, source="mem"), role)


def test_same_sets_for_every_sam_and_matches_single_simulations():
    from softcoevo.physics import simulate

    sets = draw_offset_sets(6, seed=3)
    arms = [_arm("a", 1), _arm("b", 2)]
    table = simulate_arms(arms, sets, threads=2)
    assert list(table.columns) == ["sam", "set_index", "displacement_z", "displacement_yz", "diverged"]
    assert len(table) == 12
    # each row equals a direct single simulation with that SAM and that set (same sets for every SAM)
    for arm in arms:
        for i in (0, 5):
            r = simulate(arm.sam.materials, sets[i])
            row = table[(table["sam"] == arm.sam.label) & (table["set_index"] == i)].iloc[0]
            assert row["displacement_z"] == r.displacement_z
            assert row["displacement_yz"] == r.displacement_yz
    # thread count does not change results
    assert table.equals(simulate_arms(arms, sets, threads=1))


def test_duplicate_labels_rejected():
    with pytest.raises(ValueError, match="unique"):
        simulate_arms([_arm("a", 1), _arm("a", 2)], draw_offset_sets(2, seed=0))


def test_choose_arms_fittest_and_published(tmp_path):
    coev = []
    for i, f in enumerate([0.004, 0.011, 0.007]):
        p = tmp_path / "coevolution" / "NF" / f"n{i + 1}" / "seed0" / "best.json"
        write_best(p, method="coevolution", fitness=f, n=i + 1, seed=i)
        coev.append(p)
    afpo = [tmp_path / "afpo" / f"seed{i}" / "best.json" for i in range(2)]
    write_best(afpo[0], method="afpo", fitness=0.006, strategy=None, n=None, seed=10)
    write_best(afpo[1], method="afpo", fitness=0.002, strategy=None, n=None, seed=11)
    user = tmp_path / "u.json"
    write_best(user, method="afpo", fitness=0.1, strategy=None, n=None, seed=12)
    # synthetic best.json files: no run.json vouches for them (softcoevo.bodies.vouched_best)
    arms, notes = choose_arms(coev, afpo, user_sams=[f"mine={user}"], published=tmp_path / "absent.json", unverified=True)
    assert [(a.sam.label, a.role) for a in arms] == [("coevolution", "coevolution"), ("afpo", "afpo"), ("mine", "user")]
    assert arms[0].sam.source == str(coev[1]) + UNVERIFIED_MARK and arms[1].sam.source == str(afpo[0]) + UNVERIFIED_MARK
    assert notes and "absent.json" in notes[0] and "skipped" in notes[0]
    if PUBLISHED.is_file():
        arms, notes = choose_arms(coev, afpo, published=PUBLISHED, unverified=True)
        assert arms[-1].sam.label == "catheter_1" and arms[-1].role == "published" and not notes


def test_bad_user_sam_rejected(tmp_path):
    bad = tmp_path / "bad.json"
    write_best(bad, method="afpo", fitness=0.1, strategy=None, n=None)
    data = json.loads(bad.read_text())
    data["materials"][17] = 5
    bad.write_text(json.dumps(data))
    with pytest.raises(ValueError, match=r"bad\.json: unknown material ids \[5\]"):
        choose_arms([], [], user_sams=[f"x={bad}"])
    data["materials"] = data["materials"][:100]
    bad.write_text(json.dumps(data))
    with pytest.raises(ValueError, match=r"bad\.json: key 'materials' has 100 values, expected 1280"):
        choose_arms([], [], user_sams=[f"x={bad}"])
    with pytest.raises(ValueError, match="LABEL=PATH"):
        parse_user_sam("nolabel.json")


def test_write_outputs(tmp_path):
    sets = draw_offset_sets(3, seed=1)
    arms = [_arm("a", 1, "coevolution")]
    table = pd.DataFrame({"sam": "a", "set_index": [0, 1, 2], "displacement_z": [0.1, np.nan, 0.3],
                          "displacement_yz": [0.2, np.nan, 0.4], "diverged": [False, True, False]})
    write_outputs(tmp_path, offset_sets=sets, table=table, arms=arms)
    assert np.array_equal(np.load(tmp_path / "offset_sets.npy"), sets)
    back = pd.read_csv(tmp_path / "robustness.tsv", sep="\t")
    assert back["diverged"].tolist() == [False, True, False]
    assert np.isnan(back["displacement_z"][1]) and back["displacement_yz"][2] == 0.4
    sams = json.loads((tmp_path / "sams.json").read_text())
    assert sams["a"]["role"] == "coevolution"
    assert sams["a"]["n_active"] + sams["a"]["n_passive"] + sams["a"]["n_empty"] == 1280


def test_catheter_1_matches_reference_engine_statistics():
    """The authors' AFPO SAM under random U[-2pi, 2pi] sets: study-setup.md measured, on the
    reference Voxelyze build with 1000 sets, a mean dz of 0.00153 m and a mean yz distance of 0.00222 m."""
    if not PUBLISHED.is_file():
        pytest.skip(f"authors' published SAMs not available at {PUBLISHED}")
    from softcoevo.bodies import load_published

    arm = Arm(load_published(PUBLISHED, "catheter_1"), "published")
    t0 = time.perf_counter()
    table = simulate_arms([arm], draw_offset_sets(300, seed=2024), threads=2)
    wall = time.perf_counter() - t0
    assert not table["diverged"].any()
    # sampling sd of dz is ~8e-4 m: the difference of two independent means (300 and 1000 sets)
    # has sd ~5e-5 m, so 2e-4 m is a 4-sigma bound; yz sd ~1.1e-3 m -> 3e-4 m bound
    assert abs(table["displacement_z"].mean() - 0.00153) < 2e-4
    assert abs(table["displacement_yz"].mean() - 0.00222) < 3e-4
    assert wall < 30  # 300 simulations: seconds, so 3000 take well under a minute


def test_cli_end_to_end(tmp_path, monkeypatch):
    from softcoevo.cli import main

    coev = tmp_path / "c" / "best.json"
    afpo = tmp_path / "a" / "best.json"
    write_best(coev, method="coevolution", fitness=0.01, seed=1)
    write_best(afpo, method="afpo", fitness=0.005, strategy=None, n=None, seed=2)
    cfg = tmp_path / "cfg.yaml"
    cfg.write_text(f"robustness:\n  n_controllers: 4\n  seed: 11\n  published_sams: {tmp_path / 'none.json'}\n")
    monkeypatch.chdir(REPO)  # the config's NEAT files are relative to the repository
    out = tmp_path / "rob"
    assert main(["robustness", "--config", str(cfg), "--coevolution", str(coev), "--afpo", str(afpo), "--out", str(out), "--threads", "1",
                 "--unverified"]) == 0
    table = pd.read_csv(out / "robustness.tsv", sep="\t")
    assert table.groupby("sam").size().to_dict() == {"afpo": 4, "coevolution": 4}
    assert np.array_equal(np.load(out / "offset_sets.npy"), draw_offset_sets(4, seed=11))
    assert set(json.loads((out / "sams.json").read_text())) == {"coevolution", "afpo"}


def test_offset_phases_are_not_exactly_uniform_as_docs_statistics_says() -> None:
    """[-2pi, 2pi] cycles is 4pi = 12.57 cycles: 13 of them cover frac in [0, 0.283) and [0.717, 1), 12 the middle."""
    from softcoevo.robustness import draw_offset_sets

    frac = np.mod(draw_offset_sets(200, seed=5), 1.0).ravel()
    edge = 2 * np.pi % 1.0
    outer = (frac < edge) | (frac >= 1 - edge)
    expected_outer = 13 * 2 * edge / (4 * np.pi)  # share of the draw whose phase lies in the outer parts
    assert abs(outer.mean() - expected_outer) < 0.005
    assert abs(outer.mean() - 2 * edge) > 0.02  # uniform phase would give 2 * 0.283
