"""Tests of softcoevo.figures: content of each figure (via the matplotlib objects) and the built files."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

import synthetic_results as syn
from softcoevo.figures.animation import auto_factor, magnified, rest_positions
from softcoevo.figures.common import plt
from softcoevo.figures.convergence import plot_convergence
from softcoevo.figures.morphology import exposed_faces, plot_morphologies
from softcoevo.figures.phasemap import effective_phase, plot_phase_map
from softcoevo.figures.violins import plot_robustness, violin_order
from softcoevo.stats.groups import collect_runs
from softcoevo.stats.robust import read_robustness


def test_fig1_lines_bands_and_threshold(tmp_path):
    cfg = syn.make_study(tmp_path, seeds=(0, 1, 2), generations=6, strategies=("NF", "NW", "NFW"), n_values=(1, 2, 3))
    # NW n=3 with a single seed: a line but no band; NFW: no runs at all
    for seed in (1, 2):
        (tmp_path / f"coevolution/NW/n3/seed{seed}/generations.tsv").unlink()
    c = collect_runs(tmp_path, strategies=["NF", "NW", "NFW", "NR"], n_values=[1, 2, 3], seeds=[0, 1, 2])
    c.curves = c.curves[c.curves.strategy != "NFW"]
    fig, axes = plot_convergence(c.curves, strategies=["NF", "NW", "NFW", "NR"], n_values=[1, 2, 3], threshold_m=0.005)
    assert len(axes) == 4
    assert len(axes["NF"].get_lines()) == 3 + 1  # one per n + threshold
    assert len(axes["NF"].collections) == 3  # three CI bands
    assert len(axes["NW"].get_lines()) == 4 and len(axes["NW"].collections) == 2  # n=3 has one seed: no band
    assert len(axes["NFW"].get_lines()) == 1 and any("no runs" in t.get_text() for t in axes["NFW"].texts)
    thr = axes["NF"].get_lines()[-1]
    assert np.allclose(thr.get_ydata(), 0.005)
    # the n=2 line is the mean over seeds of the sam rows (controller rows carry 99 and must not appear)
    line = axes["NF"].get_lines()[1]
    expected = np.mean([syn.curve(syn.NF_FINALS[2] + 1e-5 * (s - 1), 6) for s in range(3)], axis=0)
    assert np.allclose(line.get_ydata(), expected)
    assert line.get_label().startswith("n=2")
    plt.close(fig)


def test_fig2_violins_order_and_marks(tmp_path):
    syn.write_robustness(tmp_path, k=80)
    df = read_robustness(tmp_path / "robustness" / "robustness.tsv")
    roles = {"afpo": "afpo", "coevolution": "coevolution", "x": "published"}
    assert violin_order(["coevolution", "x", "afpo"], roles) == ["afpo", "x", "coevolution"]
    fig, ax, parts = plot_robustness(df, roles=roles)
    assert len(parts["bodies"]) == 2
    assert [t.get_text().split("\n")[0] for t in ax.get_xticklabels()] == ["afpo", "coevolution"]
    # median marks at the medians (in mm) of the non-diverged values
    segs = parts["cmedians"].get_segments()
    for seg, sam in zip(segs, ["afpo", "coevolution"]):
        ok = df[(df.sam == sam) & ~df.diverged]["displacement_yz"]
        assert seg[0][1] == pytest.approx(ok.median() * 1000)
    assert parts["cmaxes"].get_segments()[1][0][1] == pytest.approx(df[df.sam == "coevolution"]["displacement_yz"].max() * 1000)
    assert "1 diverged" in ax.get_xticklabels()[0].get_text()
    plt.close(fig)


def test_fig3_colours_and_panels():
    m = np.zeros((4, 3, 2), dtype=np.uint8)
    m[0] = 1
    m[1] = 3
    m[2, 0, 0] = 4
    fig, axes = plot_morphologies([("A", m), ("B", m[::-1])], passive_alpha=0.1)
    assert len(axes) == 2 and axes[0].get_title().startswith("(a) A")
    assert "7 active, 6 passive, 11 empty" in axes[1].get_title()
    # two surfaces: passive and active, each one collection of its exposed faces
    assert len(axes[0].collections) == 2
    passive_fc, active_fc = (c.get_facecolor() for c in axes[0].collections)
    # passive: the x=0 slab, a 1x3x2 box with 2*(3 + 2 + 6) = 22 unit faces (faces touching active
    # voxels stay: they bound the passive surface); active: the same box at x=1 (22) plus the voxel
    # (2,0,0), which adds 6 faces and hides 2 shared ones -> 26
    assert len(passive_fc) == 22
    assert len(active_fc) == 26
    assert np.allclose(passive_fc[:, 3], 0.1) and np.all(passive_fc[:, 2] > passive_fc[:, 0])  # translucent blue
    assert np.allclose(active_fc[:, 3], 1.0) and np.all(active_fc[:, 0] > active_fc[:, 2])  # opaque red
    assert len(exposed_faces(np.ones((1, 1, 1), bool))) == 6
    assert len(exposed_faces(np.ones((2, 1, 1), bool))) == 10  # the shared face is hidden
    assert len(exposed_faces(np.ones((2, 2, 2), bool))) == 24
    f = exposed_faces(np.ones((1, 1, 1), bool))
    assert sorted(map(tuple, f.mean(axis=1))) == sorted(
        [(0, .5, .5), (1, .5, .5), (.5, 0, .5), (.5, 1, .5), (.5, .5, 0), (.5, .5, 1)])
    plt.close(fig)


def test_phase_map_shows_fractional_phase_at_active_voxels():
    assert np.allclose(effective_phase(np.array([-0.25, 1.75, 6.283])), [0.75, 0.75, 0.283])
    m = syn.body(seed=4)
    o = np.random.default_rng(0).uniform(-6, 6, m.shape)
    fig, axes = plot_phase_map(m, o, title="t")
    assert len(axes) == 8
    z = 3
    img = axes[z].get_images()[1].get_array()  # [y, x]
    x, y = np.argwhere(m[:, :, z] == 3)[0]
    assert img[y, x] == pytest.approx(np.mod(o[x, y, z], 1.0))
    xp, yp = np.argwhere(m[:, :, z] == 1)[0]
    assert np.ma.is_masked(img[yp, xp]) or np.isnan(img[yp, xp])
    plt.close(fig)
    with pytest.raises(ValueError, match="differ"):
        plot_phase_map(m, o[:, :, :4])


def test_animation_helpers():
    rest = rest_positions((2, 1, 1), 0.05)
    assert np.allclose(rest[1, 0, 0], [0.075, 0.025, 0.025])
    hist = np.broadcast_to(rest, (3, 2, 1, 1, 3)).copy()
    hist[2, 1, 0, 0, 2] += 0.001
    mag = magnified(hist, rest, factor=10)
    assert mag[2, 1, 0, 0, 2] == pytest.approx(0.025 + 0.01)
    assert auto_factor(hist, rest, lattice_m=0.05, target_voxels=2.0) == 100.0


def test_build_figures_files(tmp_path):
    from softcoevo.figures.build import build_figures

    cfg = syn.make_study(tmp_path / "res", seeds=(0, 1), generations=4, strategies=("NF", "NW"), n_values=(1, 2))
    syn.write_robustness(tmp_path / "res", k=60)
    syn.write_method_bodies(tmp_path / "res", cfg)
    out = tmp_path / "figs"
    written, gaps = build_figures(syn.study(cfg), results=tmp_path / "res", out=out)
    assert gaps == []
    names = {p.name for p in written}
    expected = {f"{s}.{e}" for s in ("fig1_convergence", "fig2_robustness", "fig3_morphologies", "best_sam_phase_map",
                                     "fig2_methods_robustness") for e in ("png", "pdf")}
    assert names == expected | {"best_sam_animation.gif"}
    for name in names:
        assert (out / name).stat().st_size > 5000, name
    with Image.open(out / "fig1_convergence.png") as im:
        assert im.info["dpi"][0] == pytest.approx(300, abs=1)
        assert im.size[0] > 2000  # 10 in wide at 300 dpi (tight bbox)
    with Image.open(out / "best_sam_animation.gif") as gif:
        # one period 0.25 s at dt 3.2029 ms = 79 steps, a frame every 2 steps plus the initial state
        assert gif.n_frames == 79 // 2 + 1


def test_build_figures_partial_inputs(tmp_path):
    from softcoevo.figures.build import build_figures

    cfg = syn.make_study(tmp_path / "res", seeds=(0, 1), generations=3, strategies=("NF",), n_values=(1,), afpo_seeds=())
    (tmp_path / "res/coevolution/NF/n1/seed1/generations.tsv").unlink()
    written, gaps = build_figures(syn.study(cfg), results=tmp_path / "res", out=tmp_path / "f", animate=False)
    names = {p.name for p in written}
    assert "fig1_convergence.png" in names and "fig2_robustness.png" not in names
    assert any("seed1/generations.tsv: file is missing" in g for g in gaps)
    assert any(g.startswith("Fig. 2 skipped") and "robustness.tsv: file is missing" in g for g in gaps)
    assert any("no afpo best.json" in g for g in gaps)
    assert "fig3_morphologies.png" in names  # the coevolution SAM alone


def test_saved_figures_are_byte_reproducible(tmp_path):
    """The same figure saved twice gives identical PNG and PDF bytes (no creation date in the PDF)."""
    from softcoevo.figures.common import save_figure

    contents = []
    for attempt in range(2):
        fig, ax = plt.subplots()
        ax.plot([0, 1, 2], [0.0, 0.004, 0.003])
        paths = save_figure(fig, tmp_path / str(attempt), "fig")
        contents.append([p.read_bytes() for p in paths])
    assert contents[0] == contents[1]


def test_panel_labels_continue_after_z():
    from softcoevo.figures.morphology import panel_label

    assert [panel_label(i) for i in (0, 7, 8, 25, 26, 27, 51, 52, 701, 702)] == [
        "a", "h", "i", "z", "aa", "ab", "az", "ba", "zz", "aaa"]


def test_figures_draw_any_number_of_sams(tmp_path):
    """9 SAMs in sams.json and robustness.tsv (more than the 8 letters Fig. 3 once had): every figure is
    drawn, Fig. 3 with its panels four to a row, Fig. 2 with a violin each."""
    import json

    from softcoevo.figures.build import build_figures

    res = tmp_path / "res"
    cfg = syn.make_study(res, seeds=(0, 1), generations=3, strategies=("NF",), n_values=(1, 2), afpo_seeds=(0,))
    syn.write_robustness(res, k=20)
    syn.write_method_bodies(res, cfg)
    sams_path = res / "robustness/sams.json"
    sams = json.loads(sams_path.read_text())
    rows = (res / "robustness/robustness.tsv").read_text().splitlines()
    extra = [line for line in rows[1:] if line.startswith("coevolution\t")]
    for k in range(7):
        sams[f"user{k}"] = {**sams["coevolution"], "role": "user", "source": f"user{k}.json"}
        rows += [f"user{k}\t" + line.split("\t", 1)[1] for line in extra]
    sams_path.write_text(json.dumps(sams))
    (res / "robustness/robustness.tsv").write_text("\n".join(rows) + "\n")
    written, gaps = build_figures(syn.study(cfg), results=res, out=tmp_path / "figs", animate=False)
    assert gaps == []
    assert {"fig2_robustness.png", "fig3_morphologies.png"} <= {p.name for p in written}

    body = np.ones((4, 2, 2), dtype=np.uint8)  # small: quick to draw
    body[1:3] = 3
    fig, axes = plot_morphologies([(f"S{k}", body) for k in range(9)])
    assert [ax.get_title().split(")")[0] for ax in axes] == [f"({c}" for c in "abcdefghi"]
    assert len({round(ax.get_position().y0, 6) for ax in axes}) == 3  # three rows
    assert len({round(ax.get_position().x0, 6) for ax in axes}) == 4  # of up to four panels
