"""Run folders: validation, atomic completion, the episode table and aggregation."""

import json

import numpy as np
import pytest

from cpgmlp import runs
from cpgmlp.physics import SpiderSim
from cpgmlp.rollout import rollout


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory):
    root = tmp_path_factory.mktemp("runs")
    spec = runs.make_spec("gym", "cma", "cpg-0", seed=2, budget=10)
    out = runs.run_dir(root, "gym", "cma", "cpg-0", 2)
    runs.train_run(spec, out)
    return out


def test_make_spec_defaults_are_the_papers():
    cma = runs.make_spec("speed", "cma", "cpg-4", 1)
    assert cma.budget == 10_000 and cma.profile.name == "paper" and cma.profile.servo == "legacy"
    assert set(cma.profile.quirks) == {"gym-reward-stall", "timeout-as-terminal", "reward-lag"}
    ppo = runs.make_spec("speed", "ppo", "mlp-1-8", 1, profile_name="corrected", servo="optuna")
    assert ppo.budget == 2_000_000 and ppo.profile.quirks == () and ppo.profile.servo == "optuna"


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"reward": "fast"}, "'fast'"),
        ({"trainer": "sgd"}, "'sgd'"),
        ({"arch": "cpg-5"}, "5"),
        ({"seed": 0}, "got 0"),
        ({"seed": -3}, "got -3"),
        ({"budget": 0}, "budget 0"),
        ({"profile_name": "papr"}, "'papr'"),
        ({"servo": "fast"}, "'fast'"),
        ({"workers": 0}, "got 0"),
    ],
)
def test_make_spec_names_the_bad_value(kwargs, match):
    arguments = {"reward": "speed", "trainer": "cma", "arch": "cpg-4", "seed": 1, **kwargs}
    with pytest.raises(ValueError, match=match):
        runs.make_spec(**arguments)


def test_finished_run_folder(finished_run):
    summary = json.loads((finished_run / runs.SUMMARY).read_text())
    for key in ("reward", "trainer", "arch", "depth", "width", "neighbourhood", "seed", "params",
                "budget", "evaluations", "stop_reason", "profile", "quirks", "metrics",
                "wall_time_s", "versions", "git_commit", "host", "command"):
        assert key in summary, key
    assert summary["versions"]["mujoco"] == "4.0.1"
    assert summary["evaluations"] == 10 and summary["params"] == 8
    assert not runs.partial_dir(finished_run).exists()
    with pytest.raises(runs.RunExistsError, match="already holds a finished run"):
        runs.train_run(runs.make_spec("gym", "cma", "cpg-0", seed=2, budget=10), finished_run)


def test_episode_table_round_trips_exactly(tmp_path):
    record = rollout(np.sin(np.arange(200)[:, None] * 0.3 + np.arange(8)), SpiderSim())
    runs.write_episode(record, tmp_path / "e.csv")
    back = runs.read_episode(tmp_path / "e.csv")
    for field in ("time", "core_pos", "action", "contact", "feet"):
        np.testing.assert_array_equal(getattr(back, field), getattr(record, field))


def test_collect_runs_names_missing_and_corrupt_runs(finished_run, tmp_path):
    table = runs.collect_runs([finished_run])
    assert list(table.columns) == list(runs.RUN_COLUMNS)
    assert table.loc[0, "condition"] == "cma-cpg-0" and table.loc[0, "group"] == "CMA/CPG"
    corrupt = tmp_path / "corrupt"
    corrupt.mkdir()
    (corrupt / runs.SUMMARY).write_text("{not json")
    missing = tmp_path / "missing"
    with pytest.raises(ValueError, match="2 unusable") as error:
        runs.collect_runs([finished_run, corrupt, missing])
    assert "corrupt" in str(error.value) and "missing" in str(error.value)


def test_unfinished_folder_is_never_published(tmp_path):
    partial = tmp_path / "run.partial"
    partial.mkdir()
    with pytest.raises(RuntimeError, match=r"summary\.json"):
        runs.finish(partial, tmp_path / "run")
    assert not (tmp_path / "run").exists()
