"""Tests of study-config validation: defaults filled from the schema, bad keys named, the typed view."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pytest
import yaml

from softcoevo import studyconfig
from softcoevo.studyconfig import StudyConfig, StudyConfigError, from_mapping, load

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(autouse=True)
def _in_repo(monkeypatch):
    monkeypatch.chdir(REPO)  # NEAT config paths are relative to the working directory


def _write(tmp_path: Path, data: dict) -> Path:
    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_empty_config_gets_paper_defaults(tmp_path):
    cfg = load(_write(tmp_path, {}))
    assert cfg.coevolution.population_size == 25
    assert cfg.coevolution.n_values == (1, 2, 3, 5, 10)
    assert cfg.coevolution.seeds == tuple(range(10))
    assert cfg.afpo.population_size == 50
    assert cfg.robustness.n_controllers == 1000
    assert cfg.stats.threshold_voxel_lengths == 0.1
    # keys without a schema default are None, not a default restated here
    assert cfg.encoding.controller is None and cfg.stats.samples is None and cfg.stats.compare_with is None
    assert cfg.physics.stop_time_s is None and cfg.environments is None
    assert cfg.physics.params().stop_time == 0.07


def test_the_config_is_frozen_and_its_mapping_a_copy(tmp_path):
    first = load(_write(tmp_path, {}))
    with pytest.raises(dataclasses.FrozenInstanceError):
        first.coevolution.generations = 3  # type: ignore[misc]
    first.as_dict()["coevolution"]["seeds"].append(99)
    first.section("coevolution")["seeds"].append(98)
    assert first.as_dict()["coevolution"]["seeds"] == list(range(10))
    second = load(_write(tmp_path, {}))
    assert 99 not in second.coevolution.seeds
    assert hash(first) == hash(second) and first == second


def test_the_dataclasses_mirror_the_schema():
    """A field per schema key, no more, no less: a key added to the schema needs its field."""
    schema = studyconfig.load_schema()
    top = schema["properties"]
    assert [f.name for f in dataclasses.fields(StudyConfig) if f.name not in ("source", "_mapping")] == list(top)
    for name, cls in studyconfig._SECTIONS.items():
        assert [f.name for f in dataclasses.fields(cls)] == list(top[name]["properties"]), name
    assert [f.name for f in dataclasses.fields(studyconfig.HyperNeatSettings)] == list(top["hyperneat"]["properties"])
    assert [f.name for f in dataclasses.fields(studyconfig.CompareWith)] == list(top["stats"]["properties"]["compare_with"]["properties"])


def test_the_mapping_keeps_the_file_order_and_types():
    """run.json records sections as written: the user's keys first, in their order, then the defaults."""
    raw = {"coevolution": {"seeds": [3, 1], "diverged_fitness": 0, "generations": 2}, "physics": {"preset": "bench"}}
    cfg = from_mapping(raw)
    coev = cfg.section("coevolution")
    assert list(coev)[:3] == ["seeds", "diverged_fitness", "generations"]
    assert json.dumps(coev["diverged_fitness"]) == "0" and cfg.coevolution.diverged_fitness == 0
    assert list(cfg.as_dict())[:2] == ["coevolution", "physics"]
    assert cfg.section("environments") is None


def test_with_physics_validates_the_new_section():
    cfg = from_mapping({})
    bench = cfg.with_physics({"preset": "bench", "stop_time_s": 0.1})
    assert bench.physics.preset == "bench" and bench.physics.stop_time_s == 0.1
    assert bench.coevolution == cfg.coevolution and cfg.physics.preset == "paper"
    with pytest.raises(StudyConfigError, match="key 'physics.preset'"):
        cfg.with_physics({"preset": "moon"})


def test_partial_section_keeps_other_defaults():
    cfg = from_mapping({"coevolution": {"generations": 3}})
    assert cfg.coevolution.generations == 3
    assert cfg.coevolution.aggregation == "arithmetic"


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
        from_mapping(config, source="bad.yaml")


def test_nfw_needs_2n_collaborators():
    from_mapping({"coevolution": {"strategies": ["NFW"], "n_values": [12]}, "robustness": {"strategy": "NFW"}})
    with pytest.raises(StudyConfigError, match=r"coevolution.n_values.*n=13.*NFW.*26"):
        from_mapping({"coevolution": {"strategies": ["NFW"], "n_values": [13]}, "robustness": {"strategy": "NFW"}})


def test_n_larger_than_population():
    with pytest.raises(StudyConfigError, match="population_size is 5"):
        from_mapping({"coevolution": {"population_size": 5, "n_values": [6]}})


def test_missing_neat_config_file():
    with pytest.raises(StudyConfigError, match=r"encoding.sam_neat_config.*nowhere.cfg"):
        from_mapping({"encoding": {"sam_neat_config": "nowhere.cfg"}})


def test_missing_and_invalid_yaml_files(tmp_path):
    with pytest.raises(StudyConfigError, match="does not exist"):
        load(tmp_path / "absent.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("coevolution: [unclosed\n")
    with pytest.raises(StudyConfigError, match="not valid YAML"):
        load(bad)


def test_weighted_aggregation_needs_a_weight_vector_for_every_planned_run():
    from_mapping({"coevolution": {"aggregation": "weighted", "strategies": ["NF", "NFW"], "n_values": [1, 2]}})
    with pytest.raises(StudyConfigError, match=r"key 'coevolution.aggregation'.*k=8.*NFW with n=4"):
        from_mapping({"coevolution": {"aggregation": "weighted", "strategies": ["NF", "NFW"], "n_values": [1, 4]}})


def test_cross_key_rules_name_their_key():
    with pytest.raises(StudyConfigError, match=r"key 'robustness.strategy': 'NW' is not one of coevolution.strategies \['NF'\]"):
        from_mapping({"coevolution": {"strategies": ["NF"]}, "robustness": {"strategy": "NW"}})
    with pytest.raises(StudyConfigError, match="key 'coevolution.diverged_fitness': expected a finite number"):
        from_mapping({"coevolution": {"diverged_fitness": float("nan")}})


def test_rules_beyond_the_schema_of_physics_and_hyperneat():
    # the schema accepts an infinite time or maximum; the engine's parameters and the substrate do not
    with pytest.raises(StudyConfigError, match=r"key 'physics': PhysicsParams.stop_time must be finite"):
        from_mapping({"physics": {"stop_time_s": float("inf")}})
    with pytest.raises(StudyConfigError, match=r"key 'hyperneat': hyperneat.weight_max must be a positive number"):
        from_mapping({"hyperneat": {"weight_max": float("inf")}})


def test_neat_files_are_checked_unless_asked_not_to():
    with pytest.raises(StudyConfigError, match="encoding.controller_neat_config"):
        from_mapping({"encoding": {"controller_neat_config": "nowhere.cfg"}})
    cfg = from_mapping({"encoding": {"controller_neat_config": "nowhere.cfg"}}, check_files=False)
    assert cfg.encoding.controller_neat_config == "nowhere.cfg"


def test_a_config_that_is_no_mapping_is_refused(tmp_path):
    path = tmp_path / "list.yaml"
    path.write_text("- 1\n- 2\n")
    with pytest.raises(StudyConfigError, match="must be a mapping of keys, got list"):
        load(path)
