"""Tests of study-config validation: defaults filled from the schema, bad keys named."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from softcoevo.studyconfig import StudyConfigError, load_study_config, validate_study_config

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(autouse=True)
def _in_repo(monkeypatch):
    monkeypatch.chdir(REPO)  # NEAT config paths are relative to the working directory


def _write(tmp_path: Path, data: dict) -> Path:
    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_empty_config_gets_paper_defaults(tmp_path):
    cfg = load_study_config(_write(tmp_path, {}))
    assert cfg["coevolution"]["population_size"] == 25
    assert cfg["coevolution"]["n_values"] == [1, 2, 3, 5, 10]
    assert cfg["coevolution"]["seeds"] == list(range(10))
    assert cfg["afpo"]["population_size"] == 50
    assert cfg["robustness"]["n_controllers"] == 1000
    assert cfg["stats"]["threshold_voxel_lengths"] == 0.1


def test_defaults_are_not_shared_between_loads(tmp_path):
    first = load_study_config(_write(tmp_path, {}))
    first["coevolution"]["seeds"].append(99)
    second = load_study_config(_write(tmp_path, {}))
    assert 99 not in second["coevolution"]["seeds"]


def test_partial_section_keeps_other_defaults():
    cfg = validate_study_config({"coevolution": {"generations": 3}})
    assert cfg["coevolution"]["generations"] == 3
    assert cfg["coevolution"]["aggregation"] == "arithmetic"


@pytest.mark.parametrize(
    ("config", "key"),
    [
        ({"coevolution": {"strategies": ["NF", "XX"]}}, "coevolution.strategies.1"),
        ({"coevolution": {"aggregation": "median"}}, "coevolution.aggregation"),
        ({"coevolution": {"n_values": [0]}}, "coevolution.n_values.0"),
        ({"coevolution": {"generations": "many"}}, "coevolution.generations"),
        ({"colevolution": {}}, "<top level>"),
    ],
)
def test_schema_errors_name_the_key(config, key):
    with pytest.raises(StudyConfigError, match=f"key '{key}'"):
        validate_study_config(config, source="bad.yaml")


def test_nfw_needs_2n_collaborators():
    validate_study_config({"coevolution": {"strategies": ["NFW"], "n_values": [12]}, "robustness": {"strategy": "NFW"}})
    with pytest.raises(StudyConfigError, match=r"coevolution.n_values.*n=13.*NFW.*26"):
        validate_study_config({"coevolution": {"strategies": ["NFW"], "n_values": [13]}, "robustness": {"strategy": "NFW"}})


def test_n_larger_than_population():
    with pytest.raises(StudyConfigError, match="population_size is 5"):
        validate_study_config({"coevolution": {"population_size": 5, "n_values": [6]}})


def test_missing_neat_config_file():
    with pytest.raises(StudyConfigError, match=r"encoding.sam_neat_config.*nowhere.cfg"):
        validate_study_config({"encoding": {"sam_neat_config": "nowhere.cfg"}})


def test_missing_and_invalid_yaml_files(tmp_path):
    with pytest.raises(StudyConfigError, match="does not exist"):
        load_study_config(tmp_path / "absent.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("coevolution: [unclosed\n")
    with pytest.raises(StudyConfigError, match="not valid YAML"):
        load_study_config(bad)
