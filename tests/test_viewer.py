"""`softcoevo view`: the page's embedded positions are the engine's, every SOURCE kind loads, bad input is
named, and (slow) the page renders in headless Chromium without JavaScript errors, in the body's colours."""

from __future__ import annotations

import gzip
import json
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from softcoevo.canvas import ACTIVE_PLUS, PASSIVE_SOFT, flat_to_xyz
from softcoevo.cli import main
from softcoevo.physics import PhysicsParams, simulate
from softcoevo.viewer.motion import compare_params
from softcoevo.viewer.page import COLOURS
from softcoevo.viewer.payload import positions, read_payload

REPO = Path(__file__).resolve().parents[1]
PAPER = REPO / "reproduction" / "paper"
GAP_RUN = PAPER / "coevolution" / "NF" / "n1" / "seed8"  # docs/results.md: the fittest gap body
SOLID_RUN = PAPER / "coevolution" / "NF" / "n1" / "seed3"  # no empty site, no collision share (evidence/runs.tsv)


def _best(run: Path) -> dict:
    return json.loads(gzip.decompress((run / "best.json.gz").read_bytes()))


def _body(best: dict) -> tuple[np.ndarray, np.ndarray]:
    dims = tuple(best["dims"])
    return (flat_to_xyz(np.asarray(best["materials"], dtype=np.uint8), dims),
            flat_to_xyz(np.asarray(best["phase_offsets"], dtype=np.float64), dims))


def _view(tmp_path: Path, *args: str, name: str = "page.html") -> tuple[dict, str]:
    out = tmp_path / name
    assert main(["view", *args, "--out", str(out)]) == 0
    text = out.read_text(encoding="utf-8")
    return read_payload(text, source=str(out)), text


def _loaded_resources(text: str) -> list[tuple[str, str]]:
    """(tag, address) of every element that would fetch something (script contents are not parsed as tags)."""
    from html.parser import HTMLParser

    found: list[tuple[str, str]] = []

    class Collector(HTMLParser):
        def handle_starttag(self, tag, attrs):
            for key, value in attrs:
                if key in ("src", "href") and value and not value.startswith("#"):
                    found.append((tag, value))

    Collector().feed(text)
    return found


def _assert_engine_positions(payload: dict, run: int, materials, offsets, params: PhysicsParams) -> None:
    """The page's positions of run ``run`` are the engine's, frame by frame, to half the stored unit."""
    k = payload["runs"][run]["record_every"]
    res = simulate(materials, offsets, params, record_every=k)
    page = positions(payload, run)
    engine = res.positions_history
    assert page.shape == engine.shape
    present = materials != 0
    np.testing.assert_array_equal(np.isnan(page[:, ~present]), True)
    err = np.abs(page[:, present] - engine[:, present])
    assert err.max() <= payload["runs"][run]["unit_m"] / 2 + 1e-12
    np.testing.assert_allclose(payload["runs"][run]["times_s"], np.arange(engine.shape[0]) * k * res.dt, atol=1e-9)
    assert payload["runs"][run]["displacement_z_m"] == pytest.approx(res.trace[-1, 3] - res.trace[0, 3], abs=1e-15)
    fe = res.free_end_ijk
    np.testing.assert_allclose(payload["runs"][run]["rise_m"], engine[:, fe[0], fe[1], fe[2], 2] - res.trace[0, 3], atol=1e-9)


def test_the_gap_body_page_holds_the_engines_positions_with_and_without_self_collision(tmp_path):
    payload, text = _view(tmp_path, str(GAP_RUN), "--compare", "self_collisions=off")
    best = _best(GAP_RUN)
    materials, offsets = _body(best)
    assert payload["materials"] == best["materials"]
    np.testing.assert_allclose(payload["phase_offsets"], best["phase_offsets"], atol=0.5e-4)
    assert [r["label"] for r in payload["runs"]] == ["source physics", "self_collisions=off"]
    paper = PhysicsParams.paper()  # the run's run.json names the paper preset
    _assert_engine_positions(payload, 0, materials, offsets, paper)
    _assert_engine_positions(payload, 1, materials, offsets, paper.replace(self_collisions=False))
    # every engine step is a frame (22 steps of the paper's physics: finer than its trace, every 4th step)
    assert payload["runs"][0]["frames"] == 23 and len(payload["runs"][0]["trace_times_s"]) == 6
    # the stored fitness is the page's reading of the first run; self-collision off leaves almost nothing
    assert payload["runs"][0]["displacement_z_m"] == pytest.approx(best["fitness"], abs=1e-12)
    assert abs(payload["runs"][1]["displacement_z_m"]) < 0.1 * best["fitness"]
    # offline: plotly.js is in the page, and no element of it loads anything from elsewhere
    assert _loaded_resources(text) == [] and "Plotly.newPlot" in text and len(text) > 3_000_000


def test_a_solid_body_from_its_compressed_best_json(tmp_path):
    payload, _ = _view(tmp_path, str(SOLID_RUN / "best.json.gz"))
    best = _best(SOLID_RUN)
    materials, offsets = _body(best)
    assert payload["materials"] == best["materials"] and 0 not in best["materials"]
    _assert_engine_positions(payload, 0, materials, offsets, PhysicsParams.paper())


def test_frames_every_k_steps(tmp_path):
    payload, _ = _view(tmp_path, str(SOLID_RUN), "--record-every", "4")
    materials, offsets = _body(_best(SOLID_RUN))
    assert payload["runs"][0]["frames"] == 22 // 4 + 1
    _assert_engine_positions(payload, 0, materials, offsets, PhysicsParams.paper())


CATHETERS = REPO.parent / "shared" / "published_sams" / "catheters.json"


def test_an_authors_layout_without_offsets_is_driven_in_phase(tmp_path):
    if not CATHETERS.is_file():
        pytest.skip(f"authors' published SAMs not available at {CATHETERS}")
    payload, _ = _view(tmp_path, f"{CATHETERS}#catheter_1")
    layout = json.loads(CATHETERS.read_text())["sams"]["catheter_1"]["materials"]
    assert payload["materials"] == layout and set(payload["phase_offsets"]) == {0.0}
    assert any("no phase offsets" in n for n in payload["notes"])
    materials = flat_to_xyz(np.asarray(layout, dtype=np.uint8), tuple(payload["dims"]))
    _assert_engine_positions(payload, 0, materials, np.zeros(materials.shape), PhysicsParams.paper())


def test_the_same_source_writes_the_same_bytes(tmp_path):
    _, first = _view(tmp_path, str(SOLID_RUN), name="a.html")
    _, second = _view(tmp_path, str(SOLID_RUN), name="b.html")
    assert first == second


def test_a_published_folder_shows_its_fittest_sam_of_a_method(tmp_path, monkeypatch):
    monkeypatch.chdir(REPO)  # published.json names its config relative to the checkout
    payload, _ = _view(tmp_path, "reproduction/paper", "--method", "afpo")
    fitness = {p: json.loads(gzip.decompress(p.read_bytes()))["fitness"] for p in PAPER.glob("afpo/seed*/best.json.gz")}
    fittest = max(fitness, key=fitness.get)
    assert payload["materials"] == _best(fittest.parent)["materials"]
    assert payload["fitness_m"] == fitness[fittest]


PUBLISHED = sorted(p.parent.name for p in (REPO / "reproduction").glob("*/published.json"))


@pytest.mark.slow
@pytest.mark.parametrize("folder", PUBLISHED)
def test_every_published_folder_can_be_viewed(tmp_path, monkeypatch, folder):
    """Each method's fittest SAM, simulated in the folder's config's physics, rises as its run recorded."""
    monkeypatch.chdir(REPO)
    for method in ("coevolution", "afpo"):
        payload, _ = _view(tmp_path, f"reproduction/{folder}", "--method", method, name=f"{method}.html")
        runs = {json.loads(gzip.decompress(p.read_bytes()))["fitness"]: p.parent
                for p in (REPO / "reproduction" / folder).glob(f"{method}/**/best.json.gz")}
        assert payload["fitness_m"] in runs, (folder, method)
        best = _best(runs[payload["fitness_m"]])
        assert payload["materials"] == best["materials"]
        assert payload["runs"][0]["displacement_z_m"] == best["resimulated"]["displacement_z"]


def test_a_vxa_file_runs_in_its_own_physics(tmp_path):
    vxa = tmp_path / "best.vxa"
    vxa.write_bytes(gzip.decompress((SOLID_RUN / "best.vxa.gz").read_bytes()))
    payload, _ = _view(tmp_path, str(vxa))
    from softcoevo.physics import read_vxa

    body = read_vxa(vxa)
    _assert_engine_positions(payload, 0, body.materials, body.phase_offsets, body.params)


def test_a_json_case_of_any_lattice(tmp_path):
    # a 4x2x2 bilayer: active + on top, passive below; one layer's offsets a quarter cycle later
    dims = (4, 2, 2)
    materials = [PASSIVE_SOFT] * 8 + [ACTIVE_PLUS] * 8  # flat order: z = 0 first
    offsets = [0.0] * 8 + [0.25] * 8
    case = {"schema": "voxelyze_ref/v1", "case": "bilayer",
            "input": {"dims": list(dims), "materials": materials, "phase_offsets": offsets, "physics": {"stop_time_s": 0.05}}}
    path = tmp_path / "case.json"
    path.write_text(json.dumps(case))
    payload, _ = _view(tmp_path, str(path))
    from softcoevo.physics.refcase import load_refcase

    c = load_refcase(path)
    assert payload["dims"] == list(dims) and payload["label"] == "bilayer"
    _assert_engine_positions(payload, 0, c.materials, c.phase_offsets, c.params)


def test_compare_changes_only_the_named_scalar_fields():
    paper = PhysicsParams.paper()
    assert compare_params(paper, "self_collisions=off") == paper.replace(self_collisions=False)
    assert compare_params(paper, "stop_time=0.1, col_system=2") == paper.replace(stop_time=0.1, col_system=2)
    from softcoevo.physics.presets import physics_params_from_config

    assert compare_params(paper, "preset=bench") == physics_params_from_config({"preset": "bench"}) != paper
    assert compare_params(paper, "contact_model=voxelyze2") == paper.replace(contact_model="voxelyze2")
    for bad, words in [("preset=moon", "unknown preset"), ("self_collisions=maybe", "on/off"), ("col_system=2.5", "integer"),
                       ("materials=1", "KEY=VALUE"), ("nonsense", "KEY=VALUE"), ("stop_time=fast", "number"),
                       ("lattice_dim=0.01", "KEY=VALUE"), ("contact_model=hertz", "contact_model")]:
        with pytest.raises(ValueError, match=words):
            compare_params(paper, bad)


@pytest.mark.parametrize("args, words", [
    (["missing/best.json"], "does not exist"),
    ([str(REPO / "config")], "neither a run directory"),
    ([str(REPO / "README.md")], "unsupported file type"),
    ([str(SOLID_RUN / "best.vxa.gz")], "name its run directory"),
    ([str(SOLID_RUN), "--compare", "gravity=on"], "not KEY=VALUE"),
])
def test_bad_input_is_named(tmp_path, capsys, args, words):
    assert main(["view", *args, "--out", str(tmp_path / "p.html")]) == 2
    err = capsys.readouterr().err
    assert "softcoevo view: error:" in err and words in err
    assert not (tmp_path / "p.html").exists()


def test_the_page_must_be_html(tmp_path, capsys):
    assert main(["view", str(SOLID_RUN), "--out", str(tmp_path / "p.png")]) == 2
    assert "must name an .html file" in capsys.readouterr().err


# -- in a real browser ------------------------------------------------------------------------------------
def _chromium() -> str:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        found = shutil.which(name)
        if found:
            return found
    pytest.skip("no Chromium on PATH (Debian: apt-get install chromium; .ci/run installs it): the browser test needs one")


def _browse(browser: str, url: str, *action: str, budget_ms: int = 8000) -> subprocess.CompletedProcess:
    """Chromium headless on ``url`` (software WebGL), ``budget_ms`` of the page's virtual time, then ``action``."""
    return subprocess.run(
        [browser, "--headless=new", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
         "--hide-scrollbars", "--window-size=1400,1100", f"--virtual-time-budget={budget_ms}", *action, url],
        capture_output=True, text=True, timeout=240)


def _near(rgb: np.ndarray, colour: str, tol: float) -> np.ndarray:
    """Pixels within ``tol`` of ``colour``'s hue direction: shading scales a colour, so compare chromaticity."""
    target = np.array([int(colour[i:i + 2], 16) for i in (1, 3, 5)], dtype=float)
    px = rgb.astype(float)
    norm = np.linalg.norm(px, axis=-1, keepdims=True)
    chroma = px / np.maximum(norm, 1e-9)
    return (np.linalg.norm(chroma - target / np.linalg.norm(target), axis=-1) < tol) & (norm[..., 0] > 60)


@pytest.mark.slow
def test_the_page_renders_in_chromium_without_errors_in_the_bodys_colours(tmp_path):
    browser = _chromium()
    page = tmp_path / "gap.html"
    assert main(["view", str(GAP_RUN), "--compare", "self_collisions=off", "--out", str(page)]) == 0
    url = page.as_uri()
    dom = _browse(browser, url, "--dump-dom")
    assert dom.returncode == 0, dom.stderr[-2000:]
    html = dom.stdout
    body = re.search(r"<body([^>]*)>", html).group(1)
    assert "data-errors" not in re.search(r"<html([^>]*)>", html).group(1), re.search(
        r'<pre id="softcoevo-errors"[^>]*>(.*?)</pre>', html, re.S).group(1)
    assert 'data-viewer="ready"' in body, body
    n_voxels = sum(1 for m in _best(GAP_RUN)["materials"] if m != 0)
    assert f'data-drawn="{2 * n_voxels}"' in body  # every voxel of both runs, passive ones translucent

    # the controls' state from the address: phase colours, passive voxels hidden, x cut at 9, playing
    cut = _browse(browser, url + "#colour=phase&shell=hidden&x=0:9&play=1", "--dump-dom", budget_ms=2000)
    materials, _ = _body(_best(GAP_RUN))
    n_active_left = int(np.isin(materials[:10], (3, 4)).sum())
    assert f'data-drawn="{2 * n_active_left}"' in re.search(r"<body([^>]*)>", cut.stdout).group(1)
    assert "data-errors" not in re.search(r"<html([^>]*)>", cut.stdout).group(1)
    played = re.search(r'<output id="frame-out">t = [0-9.]+ s \(frame (\d+) of 22\)</output>', cut.stdout)
    assert played and int(played.group(1)) > 0, "the motion did not advance"

    # opaque passive voxels, cut open at y = 4 (the face towards the camera): the active voxels inside show
    shot = tmp_path / "shot.png"
    res = _browse(browser, url + "#shell=opaque&y=4:7", f"--screenshot={shot}")
    assert res.returncode == 0 and shot.is_file(), res.stderr[-2000:]
    from PIL import Image

    rgb = np.asarray(Image.open(shot).convert("RGB"))
    passive, active = _near(rgb, COLOURS[PASSIVE_SOFT], 0.08), _near(rgb, COLOURS[ACTIVE_PLUS], 0.08)
    assert passive.sum() > 20_000 and active.sum() > 5_000, (passive.sum(), active.sum())


def _bar_page(tmp_path: Path, config: Path, *, mirrored: bool = False, name: str = "bar.html") -> tuple[dict, str]:
    """A page of the designed bottom-half-active bar (softcoevo.beam.designed_bar) in the physics of ``config``."""
    from softcoevo import studyconfig
    from softcoevo.beam import designed_bar
    from softcoevo.physics.vxa import write_vxa

    m, o = designed_bar("bottom half active")
    if mirrored:
        m, o = m[:, :, ::-1].copy(), o[:, :, ::-1].copy()
    vxa = tmp_path / f"{name}.vxa"
    write_vxa(vxa, m, o, studyconfig.load(config).physics.params())
    return _view(tmp_path, str(vxa), "--config", str(config), name=name)


def test_a_bending_task_page_shows_the_bend(tmp_path):
    """The bending task (config/bend.yaml): the page gives the study's reading, the end slab's rise at rest, beside
    the corner's, in mm and degrees. The bar's rest is reproduction/evidence/task_beam.tsv's (read at 30 s there;
    docs/bend.md: within 0.1 mm of it from 9.9 s), and the slab's rise per frame ends at the reading."""
    import csv
    import math

    beam = next(r for r in csv.DictReader((REPO / "reproduction/evidence/task_beam.tsv").open(), delimiter="\t")
                if r["section"] == "8x8" and r["design"] == "bottom half active" and r["poisson"] == "0.35")
    payload, text = _bar_page(tmp_path, REPO / "config" / "bend.yaml")
    assert payload["reading"] == {"name": "end_rise", "unit": "m", "paper": False, "rest_speed_m_s": 1e-4, "rest_window_s": 1.0}
    run = payload["runs"][0]
    rise, angle, corner = (run["readings"][k] for k in ("end_rise", "tip_angle", "corner_rise"))
    assert 1e3 * rise == pytest.approx(float(beam["engine_rise_mm"]), abs=0.1)
    assert math.degrees(angle) == pytest.approx(float(beam["engine_angle_deg"]), abs=0.05)
    assert 1e3 * corner == pytest.approx(float(beam["corner_rise_mm"]), abs=0.1)
    assert corner == pytest.approx(run["displacement_z_m"], abs=1e-12) and run["at_rest"] is True
    if 3747 % run["record_every"] == 0:  # the last frame is the last step: the slab's rise there is the reading
        assert run["slab_rise_m"][-1] == pytest.approx(rise, abs=1e-9)
    assert len(run["slab_rise_m"]) == run["frames"] and abs(run["slab_rise_m"][0]) < 1e-9  # the lattice at t = 0
    line = (f"[source physics] at the end of the run: end slab&#x27;s centroid rise (end_rise) {1e3 * rise:.4f} mm (the "
            f"study&#x27;s reading), free-end corner rise {1e3 * corner:.4f} mm, end slab&#x27;s tip angle (tip_angle) "
            f"{math.degrees(angle):.3f}°; at rest when read")
    assert line in text
    assert "the study reads end_rise at rest (every voxel slower than 0.0001 m/s over the last 1 s)" in text


def test_a_bending_page_read_before_rest_says_so_and_a_mirrored_bar_bends_down(tmp_path):
    """At 2 s the bar still moves: the page says it was not at rest (a failed evaluation in the study). Its mirror
    image in z bends the other way by the same amount (the model's symmetry)."""
    import yaml

    cfg = yaml.safe_load((REPO / "config" / "bend.yaml").read_text())
    cfg["physics"]["stop_time_s"] = 2.0
    config = tmp_path / "bend-2s.yaml"
    config.write_text(yaml.safe_dump(cfg))
    up, text = _bar_page(tmp_path, config)
    down, _ = _bar_page(tmp_path, config, mirrored=True, name="mirror.html")
    assert up["runs"][0]["at_rest"] is False and "NOT at rest when read (a failed evaluation in the study)" in text
    a, b = up["runs"][0]["readings"], down["runs"][0]["readings"]
    assert a["end_rise"] > 0.01 and b["end_rise"] == pytest.approx(-a["end_rise"], rel=1e-3)
    assert b["tip_angle"] == pytest.approx(-a["tip_angle"], rel=1e-3)


def test_a_paper_page_gives_the_slab_beside_the_corner(tmp_path):
    """The paper's reading: its numbers name the corner as the study's reading; the solid NF body's end slab hardly
    moves while its corner rises (docs/results.md §8: the free end swells)."""
    payload, text = _view(tmp_path, str(SOLID_RUN))
    run = payload["runs"][0]
    assert payload["reading"]["paper"] and payload["reading"]["name"] == "corner_rise" and run["at_rest"] is None
    assert run["readings"]["corner_rise"] == run["displacement_z_m"]
    assert abs(run["readings"]["end_rise"]) < 0.1 * run["readings"]["corner_rise"]
    assert (f"[source physics] at the end of the run: free-end corner rise {1e3 * run['readings']['corner_rise']:.4f} mm "
            "(the study&#x27;s reading), end slab&#x27;s centroid rise (end_rise)") in text
