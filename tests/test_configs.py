"""Config files that extend a base, and configs with servo settings (cpgmlp.training.configs)."""

import re
from pathlib import Path

import pytest
import yaml

from cpgmlp.training.configs import chain, load_config, merged, setting_configs


def write(folder: Path, name: str, content: dict) -> Path:
    path = folder / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(content))
    return path


def test_mappings_merge_while_lists_and_scalars_replace_and_null_removes():
    base = {"name": "base", "seeds": [1, 2, 3], "budgets": {"cma": 10, "ppo": 20},
            "conditions": {"speed": ["a"], "gym": ["b"]}, "train": False}
    changes = {"seeds": [4], "budgets": {"ppo": 30, "vkd": 5}, "conditions": {"gym": None},
               "train": True}
    assert merged(base, changes) == {
        "name": "base", "seeds": [4], "budgets": {"cma": 10, "ppo": 30, "vkd": 5},
        "conditions": {"speed": ["a"]}, "train": True}
    assert base["budgets"] == {"cma": 10, "ppo": 20}  # the base is left as it was
    assert merged({"conditions": ["a", "b"]}, {"conditions": {"speed": ["c"]}}) == {
        "conditions": {"speed": ["c"]}}


def test_a_config_is_its_chain_of_bases_with_its_own_keys_over_them(tmp_path):
    paper = write(tmp_path, "paper.yaml", {"name": "paper", "seeds": [1, 2], "servo": "x",
                                           "budgets": {"cma": 10, "ppo": 20}})
    legacy = write(tmp_path / "settings", "legacy.yaml",
                   {"extends": "../paper.yaml", "name": "legacy", "servo": "legacy"})
    early = write(tmp_path / "settings", "early.yaml",
                  {"extends": "legacy.yaml", "name": "early", "budgets": {"ppo": 5}})
    assert [path.resolve() for path in chain(early)] == [paper, legacy, early]
    assert load_config(early) == {"name": "early", "seeds": [1, 2], "servo": "legacy",
                                  "budgets": {"cma": 10, "ppo": 5}}
    assert load_config(paper) == yaml.safe_load(paper.read_text())


def test_a_missing_base_is_named_in_one_line(tmp_path):
    config = write(tmp_path, "tiny.yaml", {"extends": "paper.yaml", "name": "tiny"})
    with pytest.raises(ValueError) as error:
        load_config(config)
    assert str(error.value) == (f"config {config} extends {tmp_path / 'paper.yaml'}, "
                                "which does not exist")
    with pytest.raises(ValueError, match=re.escape("config nowhere.yaml, which does not exist")):
        load_config("nowhere.yaml")


def test_a_cycle_of_bases_is_named_in_one_line(tmp_path):
    first = write(tmp_path, "first.yaml", {"extends": "second.yaml", "name": "first"})
    second = write(tmp_path, "second.yaml", {"extends": "first.yaml", "name": "second"})
    with pytest.raises(ValueError) as error:
        load_config(first)
    assert str(error.value) == (f"config {second} extends {tmp_path / 'first.yaml'}, which "
                                "extends it back (a cycle)")
    itself = write(tmp_path, "itself.yaml", {"extends": "itself.yaml"})
    with pytest.raises(ValueError, match="a cycle"):
        load_config(itself)


@pytest.mark.parametrize(("content", "named"), [
    ("- a list\n", "is not a mapping"),
    ("extends: [a.yaml, b.yaml]\n", "extends must name one file, not ['a.yaml', 'b.yaml']"),
])
def test_a_config_file_of_the_wrong_shape_is_named(tmp_path, content, named):
    path = tmp_path / "bad.yaml"
    path.write_text(content)
    with pytest.raises(ValueError, match=f"config {path}") as error:
        load_config(path)
    assert named in str(error.value)


def test_each_setting_is_the_config_on_its_servo_set_under_its_own_folders():
    config = {"name": "screen", "servo": "study", "seeds": [1, 2, 3], "data_root": "runs",
              "report_root": "report", "conditions": {"speed": ["a"], "gym": ["b"]},
              "settings": {"legacy": None, "optuna": {"seeds": [1], "conditions": {"gym": None}}}}
    studies = setting_configs(config)
    assert list(studies) == ["legacy", "optuna"]
    assert studies["legacy"] == {"name": "screen-legacy", "servo": "legacy", "seeds": [1, 2, 3],
                                 "data_root": "runs/legacy", "report_root": "report/legacy",
                                 "conditions": {"speed": ["a"], "gym": ["b"]}}
    assert studies["optuna"]["seeds"] == [1]
    assert studies["optuna"]["conditions"] == {"speed": ["a"]}
    assert studies["optuna"]["data_root"] == "runs/optuna"
    assert setting_configs({key: value for key, value in config.items()
                            if key != "settings"}) == {}
