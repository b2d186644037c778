"""Hostile inputs: planted links, bad case files, bad bookkeeping entries. Each kind of input has a small
helper that builds it, so that a new case is one more test (or one more parameter) using a helper.

Planted links: the project must neither write through a symlink planted under a name it writes (the
link's target stays byte for byte as it was; a dangling link's target is not created) nor write into or
delete from a directory that a symlink redirects out of the tree it belongs to.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from softcoevo import layout, runio

VICTIM_TEXT = "precious: must stay as it is\n"


# -- helpers: planted links ----------------------------------------------------------------------
def plant_link_to_file(link: Path, tmp_path: Path) -> Path:
    """A symlink at ``link`` to a file outside the tree holding :data:`VICTIM_TEXT`; returns the target."""
    target = tmp_path / "outside" / f"victim-{link.name.lstrip('.')}"
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text(VICTIM_TEXT)
    link.parent.mkdir(parents=True, exist_ok=True)
    link.symlink_to(target)
    return target


def plant_dangling_link(link: Path, tmp_path: Path) -> Path:
    """A symlink at ``link`` to a path outside the tree that does not exist; returns that path."""
    target = tmp_path / "outside" / f"absent-{link.name.lstrip('.')}"
    target.parent.mkdir(parents=True, exist_ok=True)
    link.parent.mkdir(parents=True, exist_ok=True)
    link.symlink_to(target)
    return target


def plant_link_to_dir(link: Path, tmp_path: Path) -> Path:
    """A symlink at ``link`` to a directory outside the tree holding one victim file; returns the directory."""
    target = tmp_path / "outside" / f"dir-{link.name.lstrip('.')}"
    target.mkdir(parents=True, exist_ok=True)
    (target / "victim.txt").write_text(VICTIM_TEXT)
    link.parent.mkdir(parents=True, exist_ok=True)
    link.symlink_to(target, target_is_directory=True)
    return target


def assert_untouched_file(target: Path) -> None:
    assert target.read_text() == VICTIM_TEXT


def assert_untouched_dir(target: Path) -> None:
    assert sorted(p.name for p in target.iterdir()) == ["victim.txt"]
    assert (target / "victim.txt").read_text() == VICTIM_TEXT


# -- the run lock ----------------------------------------------------------------------------------
def test_a_lock_file_symlink_is_refused_and_its_target_untouched(tmp_path):
    run = tmp_path / "run"
    target = plant_link_to_file(run / layout.LOCK, tmp_path)
    with pytest.raises(ValueError, match=rf"{run / layout.LOCK}: is a symbolic link"):
        runio.prepare_run_dir(run)
    assert_untouched_file(target)


def test_a_dangling_lock_file_symlink_does_not_create_its_target(tmp_path):
    run = tmp_path / "run"
    target = plant_dangling_link(run / layout.LOCK, tmp_path)
    with pytest.raises(ValueError, match="is a symbolic link"):
        runio.prepare_run_dir(run)
    assert not os.path.lexists(target)


def test_a_symlinked_run_directory_is_refused(tmp_path):
    target = plant_link_to_dir(tmp_path / "results" / "run", tmp_path)
    with pytest.raises(ValueError, match="is a symbolic link; give the real directory"):
        runio.prepare_run_dir(tmp_path / "results" / "run")
    assert_untouched_dir(target)


# -- directories the analysis writes into and deletes from -----------------------------------------
def _synthetic_results(root: Path):
    import synthetic_results as syn

    cfg = syn.make_study(root, seeds=(0, 1), generations=3, strategies=("NF",), n_values=(1, 2), afpo_seeds=(0,))
    return syn.study(cfg)


def test_stats_refuse_a_symlinked_stats_dir(tmp_path):
    from softcoevo.commands.stats import run_stats

    res = tmp_path / "res"
    config = _synthetic_results(res)
    target = plant_link_to_dir(layout.stats_dir(res), tmp_path)
    with pytest.raises(ValueError, match=r"stats' is a symbolic link"):
        run_stats(config, results=res, out=layout.stats_dir(res))
    assert_untouched_dir(target)


def test_figures_refuse_a_symlinked_directory_under_the_results(tmp_path):
    from softcoevo.figures.build import build_figures

    res = tmp_path / "res"
    config = _synthetic_results(res)
    (res / "plots").mkdir()
    target = plant_link_to_dir(res / "plots" / "deep", tmp_path)
    with pytest.raises(ValueError, match=r"deep' is a symbolic link; the directories under"):
        build_figures(config, results=res, out=res / "plots" / "deep" / "figures", animate=False)
    assert_untouched_dir(target)


@pytest.mark.parametrize("planted", [layout.STATS, layout.FIGURES, ".figures-staging"])
def test_regenerate_refuses_symlinked_output_dirs_of_the_published_folder(tmp_path, planted):
    from softcoevo.published import regenerate

    res = tmp_path / "res"
    config = _synthetic_results(res)
    target = plant_link_to_dir(res / planted, tmp_path)
    with pytest.raises(ValueError, match=rf"{planted}' is a symbolic link"):
        regenerate(config, published=res)
    assert_untouched_dir(target)
