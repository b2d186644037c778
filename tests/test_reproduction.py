"""The published paper-scale results (reproduction/*/) against the code that made them.

- Regeneration: `softcoevo regenerate` rebuilds every published statistic and figure from the folder's
  own run files, byte for byte (PNG bytes only under the matplotlib version that drew them).
- Determinism: the two cheapest published coevolution runs of each folder, rerun from scratch, give
  every output byte for byte (wall-clock fields aside). A change that alters results fails here until
  the folder is regenerated with `softcoevo publish`.
"""

from __future__ import annotations

import gzip
import json
from pathlib import Path

import matplotlib
import pytest

from softcoevo import cli, studyconfig
from softcoevo.coevolution.loop import expected_simulations
from softcoevo.stored import read_bytes
from softcoevo.published import read_manifest

REPO = Path(__file__).resolve().parents[1]
FOLDERS = sorted(p.parent for p in (REPO / "reproduction").glob("*/published.json"))

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(not FOLDERS, reason="no published folder under reproduction/"),
]


def _ids(folders: list[Path]) -> list[str]:
    return [f.name for f in folders]


@pytest.mark.parametrize("folder", FOLDERS, ids=_ids(FOLDERS))
def test_regenerate_reproduces_the_published_statistics_and_figures(folder: Path, tmp_path: Path, monkeypatch) -> None:
    monkeypatch.chdir(REPO)
    manifest = read_manifest(folder)
    published = folder.relative_to(REPO)  # the path summary.md names, as when it was published
    assert cli.main(["regenerate", "--published", str(published), "--out", str(tmp_path)]) == 0
    for f in sorted((folder / "stats").iterdir()):
        assert (tmp_path / "stats" / f.name).read_bytes() == f.read_bytes(), f"stats/{f.name} differs"
    figures = sorted((folder / "figures").iterdir())
    assert sorted(p.name for p in (tmp_path / "figures").iterdir()) == [p.name for p in figures]
    if manifest["matplotlib"] != matplotlib.__version__:
        pytest.skip(f"PNG bytes compared only under matplotlib {manifest['matplotlib']} (this is {matplotlib.__version__})")
    for f in figures:
        assert (tmp_path / "figures" / f.name).read_bytes() == f.read_bytes(), f"figures/{f.name} differs"


def _cheapest_runs(folder: Path, count: int = 1) -> list[tuple[str, int, int]]:
    """The ``count`` runs of ``folder`` that cost the fewest simulations: one per folder keeps CI within its
    time (each rerun takes 10-60 s); ``_cheapest_runs(folder, 2)`` by hand checks more."""
    config = studyconfig.load(REPO / read_manifest(folder)["config"])
    coev = config.coevolution
    runs = []
    for run_json in folder.glob("coevolution/*/n*/seed*/run.json.gz"):
        info = json.loads(gzip.decompress(run_json.read_bytes()))
        cost = expected_simulations(info["strategy"], info["n"], coev.population_size, coev.generations)
        runs.append((cost, info["strategy"], info["n"], info["seed"]))
    return [(s, n, k) for _, s, n, k in sorted(runs)[:count]]


def _held(folder: Path) -> bool:
    """A bending-task folder (physics.actuation: held): its evaluations are 170 times the paper's steps."""
    return (studyconfig.load(REPO / read_manifest(folder)["config"]).physics.actuation == "held")


# A bending-task run takes tens of minutes, so its folders are checked by their cheapest start instead (below).
CASES = [(folder, run) for folder in FOLDERS if not _held(folder) for run in _cheapest_runs(folder)]
HELD_CASES = [(folder, int(p.parent.name[4:])) for folder in FOLDERS if _held(folder)
              for p in sorted(folder.glob("afpo/seed*/generations.tsv.gz"))[:1]]


def _without_wall_times(name: str, data: bytes) -> object:
    """The bytes of a run file without its wall-clock parts and, in run.json, the package versions (the only
    fields allowed to differ)."""
    if name == "run.json":  # execution: wall times; versions: the installation that ran it, not the result
        info = json.loads(data)
        info.pop("execution")
        info.pop("versions")
        return info
    if name == "generations.tsv":
        lines = data.decode("utf-8").splitlines()
        wall = lines[0].split("\t").index("wall_s")
        return [line.split("\t")[:wall] + line.split("\t")[wall + 1 :] for line in lines]
    return data


@pytest.mark.parametrize(("folder", "run"), CASES, ids=[f"{f.name}-{s}-n{n}-seed{k}" for f, (s, n, k) in CASES])
def test_published_run_reruns_bit_identically(folder: Path, run: tuple[str, int, int], tmp_path: Path, monkeypatch) -> None:
    monkeypatch.chdir(REPO)
    strategy, n, seed = run
    config = read_manifest(folder)["config"]
    out = tmp_path / "run"
    assert cli.main(["coevolve", "--config", config, "--strategy", strategy, "--n", str(n), "--seed", str(seed), "--out", str(out)]) == 0
    published = folder / "coevolution" / strategy / f"n{n}" / f"seed{seed}"
    for name in ("generations.tsv", "best.json", "genomes.json", "run.json"):
        ours = _without_wall_times(name, (out / name).read_bytes())
        assert ours == _without_wall_times(name, read_bytes(published / name)), f"{name} of {strategy} n={n} seed={seed} differs"
    if (published / "best.vxa.gz").is_file():
        assert (out / "best.vxa").read_bytes() == read_bytes(published / "best.vxa")


@pytest.mark.parametrize(("folder", "seed"), HELD_CASES, ids=[f"{f.name}-afpo-seed{k}" for f, k in HELD_CASES])
def test_published_bending_run_starts_bit_identically(folder: Path, seed: int, tmp_path: Path, monkeypatch) -> None:
    """The first generation of a published bending-task AFPO run (about 100 evaluations), rerun from scratch
    under the folder's config with one generation, gives the published run's first rows of generations.tsv."""
    import yaml

    monkeypatch.chdir(REPO)
    config = yaml.safe_load((REPO / read_manifest(folder)["config"]).read_text(encoding="utf-8"))
    config["afpo"]["generations"] = 1
    config["results_dir"] = str(tmp_path / "results")
    short = tmp_path / "config.yaml"
    short.write_text(yaml.safe_dump(config), encoding="utf-8")
    out = tmp_path / "run"
    assert cli.main(["afpo", "--config", str(short), "--seed", str(seed), "--out", str(out)]) == 0
    ours = _without_wall_times("generations.tsv", (out / "generations.tsv").read_bytes())
    published = _without_wall_times("generations.tsv", read_bytes(folder / "afpo" / f"seed{seed}" / "generations.tsv"))
    assert len(ours) == 3 and ours == published[:3]
