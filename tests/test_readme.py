"""The README: short, its quick start exactly the three commands, its verdict matrix what `softcoevo verdicts`
makes from the published claims tables (this test fails when they differ), its links and those of the pages
it sends a reader to pointing at files that exist."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest

from softcoevo import verdicts
from softcoevo.cli import main

REPO = Path(__file__).resolve().parents[1]
README = REPO / "README.md"
PAGES = [README, *(REPO / "docs" / f"{name}.md" for name in ("claims", "speed", "overview", "engine", "viewer", "beyond"))]


@pytest.fixture
def in_repo(monkeypatch):
    monkeypatch.chdir(REPO)


def _table(block: str) -> list[list[str]]:
    """The matrix's rows (header first, the rule line left out), each a list of cells."""
    rows = [line for line in block.splitlines() if line.startswith("| ")]
    return [[c.strip() for c in re.split(r"(?<!\\)\|", row)[1:-1]] for row in rows]


def test_the_readmes_matrix_is_the_one_the_claims_tables_give(in_repo):
    assert verdicts.readme_block(README) == verdicts.block("reproduction"), (
        "README.md's verdict matrix differs from the published claims tables: run `softcoevo verdicts --write README.md`")


def test_the_check_command_agrees(in_repo, capsys):
    assert main(["verdicts", "--check", "README.md"]) == 0
    assert "up to date" in capsys.readouterr().out


def test_the_readme_is_short_and_its_quick_start_is_the_three_commands():
    text = README.read_text(encoding="utf-8")
    assert len(text.splitlines()) <= 150
    quick = text.split("## Quick start", 1)[1].split("```bash", 1)[1].split("```", 1)[0]
    commands = [line.split("#", 1)[0].strip() for line in quick.strip().splitlines()]
    assert commands == ["pip install -r environment.txt", "snakemake --cores 2", "pytest"]
    first_screen = "\n".join(text.splitlines()[:40])
    for place in ("results/stats/summary.md", "results/figures/", "viewer_coevolution.html"):
        assert place in first_screen


def test_every_cell_is_short_and_every_arm_a_column(in_repo):
    arms = verdicts.published_arms("reproduction")
    with_claims = sorted(p.parent.parent.name for p in (REPO / "reproduction").glob("*/stats/claims.tsv"))
    assert sorted(a.name for a in arms) == with_claims and len(with_claims) >= 7
    table = _table(verdicts.block("reproduction"))
    assert table[0][1:] == [f"[{a.name}](reproduction/{a.name})" for a in arms]
    assert table[0][1] == "[paper](reproduction/paper)"  # the paper's own study leads
    for row in table[1:]:
        assert len(row) == len(arms) + 1
        assert all(len(cell) <= verdicts.CELL_LIMIT for cell in row[1:]), row


def test_the_paper_arms_cells_carry_the_numbers_of_its_claims(in_repo):
    """Against the numbers docs/claims.md quotes for reproduction/paper (written from summary.md by hand)."""
    (paper,) = [a for a in verdicts.published_arms("reproduction") if a.name == "paper"]
    cell = {key: verdicts.cell(paper.claims[key], key) for key in paper.claims}
    assert cell["threshold"] == "not supported, NF 5.84 mm"  # NF's mean best curve peaks at 5.84 mm; NR's crosses too
    assert cell["threshold_median"] == "supported, NF 5.61 mm"
    assert cell["threshold_runs"] == "supported, NF 49/50 runs"
    assert cell["normality_final"] == "supported, p 0.036"
    assert cell["ranking"] == "not testable, KW p 0.7"  # Kruskal-Wallis p = 0.70
    assert cell["ranking_blocked"] == "not supported, Friedman p 0.72"
    assert cell["robustness_afpo"] == "not supported, d_z -0.33"
    assert cell["robustness_published"] == "supported, d_z 1.08"


def _claims_row(key: str, claim: str, verdict: str, numbers: str = "—", p: str = "") -> str:
    return "\t".join([key, claim, numbers, "—", verdict, "", p, ""])


HEADER = "\t".join(["key", "claim", "numbers", "p_values", "verdict", "note", "p", "p_holm"])


def test_a_newly_published_arm_becomes_a_column(tmp_path):
    root = tmp_path / "reproduction"
    shutil.copytree(REPO / "reproduction" / "paper" / "stats", root / "paper" / "stats")
    (root / "bend" / "stats").mkdir(parents=True)
    (root / "bend" / "stats" / "claims.tsv").write_text("\n".join([
        HEADER,
        _claims_row("threshold", "NF is the only strategy reaching the threshold", "supported", "NF: peak 0.00612 m reaches"),
        _claims_row("midline", "the free end bends upward at its midline", "not supported", p="0.0123"),
    ]) + "\n", encoding="utf-8")
    (root / "evidence").mkdir()  # a folder without a claims table is no arm
    table = _table(verdicts.block(root))
    assert [c.split("]")[0].lstrip("[") for c in table[0][1:]] == ["paper", "bend"]
    rows = {row[0]: row[1:] for row in table[1:]}
    assert rows[verdicts.ROWS["threshold"].label] == ["not supported, NF 5.84 mm", "supported, NF 6.12 mm"]
    # a claim the matrix does not know: its own text, the decisive p; a dash in the arm that lacks it
    assert rows["the free end bends upward at its midline"] == ["—", "not supported, p 0.012"]
    assert rows[verdicts.ROWS["robustness_afpo"].label][1] == "—"


def test_write_replaces_only_the_block_and_check_sees_a_stale_one(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(REPO)
    readme = tmp_path / "README.md"
    readme.write_text(f"# title\n\nbefore\n\n{verdicts.BEGIN}\n| stale |\n{verdicts.END}\n\nafter\n", encoding="utf-8")
    assert main(["verdicts", "--check", str(readme)]) == 1
    assert "differs from the claims tables" in capsys.readouterr().err
    assert main(["verdicts", "--write", str(readme)]) == 0
    text = readme.read_text(encoding="utf-8")
    assert text.startswith("# title\n\nbefore\n\n") and text.endswith("\n\nafter\n")
    assert verdicts.readme_block(readme) == verdicts.block("reproduction")
    assert main(["verdicts", "--check", str(readme)]) == 0


def test_bad_inputs_are_named(tmp_path, capsys):
    readme = tmp_path / "README.md"
    readme.write_text("# no markers\n", encoding="utf-8")
    assert main(["verdicts", "--published", str(REPO / "reproduction"), "--check", str(readme)]) == 2
    assert "README.md: needs one line" in capsys.readouterr().err
    bad = tmp_path / "pub" / "arm" / "stats" / "claims.tsv"
    bad.parent.mkdir(parents=True)
    bad.write_text("key\tclaim\n", encoding="utf-8")
    assert main(["verdicts", "--published", str(tmp_path / "pub")]) == 2
    assert "claims.tsv: no column verdict, numbers, p_values, p" in capsys.readouterr().err
    assert main(["verdicts", "--published", str(tmp_path / "absent")]) == 2
    assert "no such directory of published folders" in capsys.readouterr().err


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_links_point_at_files_that_exist(page):
    text = page.read_text(encoding="utf-8")
    targets = re.findall(r"\]\(([^)\s]+)\)", text)
    assert targets or page != README
    for target in targets:
        if re.match(r"[a-z]+://", target) or target.startswith("#"):
            continue
        path = (page.parent / target.split("#", 1)[0]).resolve()
        assert path.exists(), f"{page.name}: link {target} points at nothing"
