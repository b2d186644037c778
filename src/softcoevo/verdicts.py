"""The verdict matrix of the README: the paper's claims as rows, the published arms as columns.

Why: a reader should see at a glance what every published study found, and no one should copy a
verdict into the README by hand. Each cell is read from an arm's claims table
(``reproduction/<arm>/stats/claims.tsv``, written by ``softcoevo stats``): the verdict and at most one
number, short enough for a table (``CELL_LIMIT``). Every folder under the published root that has a
claims table is an arm, so a newly published study appears as a column by itself. The block sits
between two marker comments in README.md; ``softcoevo verdicts --write README.md`` rewrites it and
``tests/test_readme.py`` fails when the README differs from what this module makes.
Standard library only: it reads a few small TSV files.
"""

from __future__ import annotations

import csv
import io
import math
import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from softcoevo import layout

BEGIN = "<!-- verdicts: begin (written by `softcoevo verdicts --write README.md`; do not edit) -->"
END = "<!-- verdicts: end -->"
CELL_LIMIT = 40
"""Most characters in a cell of the matrix."""
LEAD_ARM = "paper"
"""The study of the paper's description: its column comes first, the others follow by name."""
CLAIMS_COLUMNS: tuple[str, ...] = ("key", "claim", "verdict", "numbers", "p_values", "p")
"""The columns of claims.tsv the matrix reads (``stats.claims.claims_frame`` writes them)."""
VERDICT_WORDS: dict[str, str] = {
    "supported": "supported",
    "not supported": "not supported",
    "not testable at this scale": "not testable",
    "not applicable": "not applicable",
}
"""The claims table's verdicts as a cell spells them (the legend says what "not testable" stands for, and what
"not applicable" does where an arm has one)."""
NOT_APPLICABLE_LEGEND = (" \"not applicable\": the claim is about a measurement the arm does not make (the paper's "
                         "threshold, a corner's rise after 0.07 s, in an arm with another reading; docs/statistics.md).")


@dataclass(frozen=True)
class Row:
    """How the matrix shows one claim: its label and which number its cells carry."""

    label: str
    number: Callable[[dict[str, str]], str | None]


def _p(row: dict[str, str]) -> str | None:
    """The p-value that decides the verdict (claims.tsv ``p``), where the claim has a test."""
    try:
        p = float(row["p"])
    except ValueError:
        return None
    return f"p {p:.2g}" if math.isfinite(p) else None


def _matched(pattern: str, fmt: Callable[[re.Match[str]], str], *, column: str = "numbers") -> Callable[[dict[str, str]], str | None]:
    """A number read from the claim's ``numbers`` (or ``p_values``) text; absent when the pattern does not match."""
    compiled = re.compile(pattern)

    def number(row: dict[str, str]) -> str | None:
        m = compiled.search(row[column])
        return fmt(m) if m else None

    return number


_FLOAT = r"(-?\d+(?:\.\d*)?(?:e[-+]?\d+)?)"
_NF_PEAK = _matched(r"\bNF: peak " + _FLOAT + " m", lambda m: f"NF {float(m[1]) * 1e3:.2f} mm")
_NF_LOW = _matched(r"\bNF: peak lower bound " + _FLOAT + " m", lambda m: f"NF ≥ {float(m[1]) * 1e3:.2f} mm")
_NF_RUNS = _matched(r"\bNF: (\d+) of (\d+) runs", lambda m: f"NF {m[1]}/{m[2]} runs")
_KW = _matched(r"Kruskal-Wallis H=[^,]*, p=" + _FLOAT, lambda m: f"KW p {float(m[1]):.2g}", column="p_values")
_FRIEDMAN = _matched(r"Friedman chi2=[^,]*, p=" + _FLOAT, lambda m: f"Friedman p {float(m[1]):.2g}", column="p_values")
_DZ_VALUE = _matched(r"Cohen's d_z " + _FLOAT, lambda m: f"d_z {float(m[1]):.2f}")


def _DZ(row: dict[str, str]) -> str | None:
    """Cohen's d_z, or that the two SAMs are one body (stats.claims: no effect size between a body and itself)."""
    return "the same body" if " are the same body " in row["numbers"] else _DZ_VALUE(row)

ROWS: dict[str, Row] = {
    "threshold": Row("NF alone reaches the threshold: mean best curve, the paper's rule (NF's peak)", _NF_PEAK),
    "threshold_median": Row("… on the median best curve (NF's peak)", _NF_PEAK),
    "threshold_interval": Row("… on the mean curve's 95 % interval (NF's lower bound)", _NF_LOW),
    "threshold_runs": Row("… counted run by run (NF's runs reaching it)", _NF_RUNS),
    "normality_final": Row("NF's final fitness is not normal (Shapiro–Wilk)", _p),
    "ranking": Row("NF: n=2 > n=3 = n=5 > n=1 > n=10 (Dunn; Kruskal–Wallis p)", _KW),
    "ranking_blocked": Row("… with the seed as the block (Conover; Friedman p)", _FRIEDMAN),
    "normality_robustness": Row("robustness samples are not normal (Shapiro–Wilk)", _p),
    "robustness_afpo": Row("the coevolved SAM is more robust than AFPO's, fittest body each (Cohen's d_z)", _DZ),
    "robustness_published": Row("… than the authors' AFPO SAM `catheter_1` (Cohen's d_z)", _DZ),
    "robustness_methods": Row("coevolution finds more robust SAMs than AFPO, every run's best SAM (Mann–Whitney)", _p),
    "versus": Row("these controllers beat the compared study's (Mann–Whitney, NF per n)", _p),
    "environments": Row("SAMs do best in the environment they evolved in (Mann–Whitney)", _p),
}
"""The claims the matrix knows by key, in the claims table's order; a claim not named here is shown under
its own text with the decisive p."""


class MatrixError(ValueError):
    """A claims table or a README that the matrix cannot be read from or written into."""


@dataclass(frozen=True)
class Arm:
    """One published study: its folder name and its claims by key (each a claims.tsv row)."""

    name: str
    claims: dict[str, dict[str, str]]


def read_claims(path: Path) -> dict[str, dict[str, str]]:
    """The rows of a claims.tsv by key, in the file's order; a missing column or key is an error naming the file."""
    text = path.read_text(encoding="utf-8")
    reader = csv.DictReader(io.StringIO(text), delimiter="\t", quoting=csv.QUOTE_NONE)
    missing = [c for c in CLAIMS_COLUMNS if c not in (reader.fieldnames or [])]
    if missing:
        raise MatrixError(f"{path}: no column {', '.join(missing)} (a claims table of `softcoevo stats` has them)")
    rows: dict[str, dict[str, str]] = {}
    for i, row in enumerate(reader, 2):
        if not row["key"]:
            raise MatrixError(f"{path}: line {i} has no key")
        rows[row["key"]] = {c: row[c] or "" for c in CLAIMS_COLUMNS}
    return rows


def published_arms(root: str | Path) -> list[Arm]:
    """Every folder under ``root`` with a claims table (``stats/claims.tsv``, or its ``.gz``): ``LEAD_ARM``
    first, the others by name."""
    root = Path(root)
    if not root.is_dir():
        raise MatrixError(f"{root}: no such directory of published folders")
    arms = []
    for folder in sorted(p for p in root.iterdir() if p.is_dir()):
        found = layout.locate(layout.stats_dir(folder) / "claims.tsv")
        if found is None:
            continue
        if found.suffix == ".gz":
            raise MatrixError(f"{found}: the matrix reads a plain claims.tsv (published folders keep stats/ uncompressed)")
        arms.append(Arm(folder.name, read_claims(found)))
    return sorted(arms, key=lambda a: (a.name != LEAD_ARM, a.name))


def cell(row: dict[str, str] | None, key: str) -> str:
    """A claim's verdict in one arm and at most one number; a dash where the arm does not test the claim."""
    if row is None:
        return "—"
    verdict = VERDICT_WORDS.get(row["verdict"], row["verdict"])
    number = ROWS[key].number(row) if key in ROWS else _p(row)
    text = f"{verdict}, {number}" if number else verdict
    if len(text) > CELL_LIMIT:
        raise MatrixError(f"claim {key!r}: the cell {text!r} is longer than {CELL_LIMIT} characters")
    return text


def _escaped(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def matrix(arms: list[Arm], *, root_link: str = "reproduction") -> str:
    """The markdown table (with its legend): a row per claim any arm tests, in the order the arms list
    them (``LEAD_ARM``'s first), a column per arm."""
    if not arms:
        raise MatrixError("no published folder has a claims table (stats/claims.tsv)")
    keys: list[str] = []
    for arm in arms:
        keys += [k for k in arm.claims if k not in keys]
    lines = [
        "| the paper's claim | " + " | ".join(f"[{a.name}]({root_link}/{a.name})" for a in arms) + " |",
        "|---|" + "---|" * len(arms),
    ]
    for key in keys:
        label = ROWS[key].label if key in ROWS else next(a.claims[key]["claim"] for a in arms if key in a.claims)
        lines.append(f"| {_escaped(label)} | " + " | ".join(_escaped(cell(a.claims.get(key), key)) for a in arms) + " |")
    lines += [
        "",
        "Each cell: the verdict of the arm's `stats/claims.tsv` (its primary reading of the data; the pooled and "
        "auc readings are in `claims_pooled.tsv`, `claims_auc.tsv`) and the number named in the row; p is the "
        "p-value the verdict reads; \"not testable\" is \"not testable at this scale\"; — the arm does not test "
        "the claim." + (NOT_APPLICABLE_LEGEND if any(r["verdict"] == "not applicable" for arm in arms for r in arm.claims.values()) else ""),
    ]
    return "\n".join(lines)


def block(root: str | Path = "reproduction") -> str:
    """The README's generated block: the markers and the matrix between them."""
    return f"{BEGIN}\n{matrix(published_arms(root), root_link=Path(root).as_posix())}\n{END}"


def _split(readme: str, path: Path) -> tuple[str, str, str]:
    """(before, the generated block, after) of the README's text; an error when the markers are not there once each."""
    if readme.count(BEGIN) != 1 or readme.count(END) != 1 or readme.index(BEGIN) > readme.index(END):
        raise MatrixError(f"{path}: needs one line {BEGIN!r} and, after it, one line {END!r}")
    start = readme.index(BEGIN)
    stop = readme.index(END) + len(END)
    return readme[:start], readme[start:stop], readme[stop:]


def readme_block(readme_path: str | Path) -> str:
    """The generated block as the README holds it now."""
    path = Path(readme_path)
    return _split(path.read_text(encoding="utf-8"), path)[1]


def updated_readme(readme_path: str | Path, root: str | Path = "reproduction") -> str:
    """The README's text with its block replaced by a fresh one (everything else unchanged)."""
    path = Path(readme_path)
    before, _, after = _split(path.read_text(encoding="utf-8"), path)
    return before + block(root) + after
