"""Physics checks: MuJoCo's warnings and motion no servo-driven gait makes are caught."""

import numpy as np
import pytest

from cpgmlp import train
from cpgmlp.cli import main
from cpgmlp.evaluation.diagnostics import (
    BOUNDS,
    WARNINGS,
    checked_rollout,
    flags,
    tilted_rollout,
    with_tilt,
)
from cpgmlp.robot import build_model
from cpgmlp.simulation.physics import SpiderSim
from cpgmlp.simulation.rollout import rollout
from cpgmlp.training import run_folder
from cpgmlp.training.atomic import write_json_atomic

TIME = np.arange(1, 201) * 0.05


def square_wave(frequency: float) -> np.ndarray:
    """Bang-bang commands on every hinge, phases spread over half a period."""
    return np.sign(np.sin(2 * np.pi * frequency * TIME[:, None] + np.linspace(0, np.pi, 8)))


def checks_of(**changes):
    base = {"mujoco_warnings": {}, "max_penetration_m": 0.001, "max_self_contacts": 0,
            "max_self_contact_pairs": 0, "max_core_height_m": 0.08, "max_tilt_deg": 20.0,
            "max_step_speed_m_s": 0.5, "mean_speed_m_s": 0.2, "timestep_retention": 0.9,
            "non_finite_terms": {"speed": 0, "gym": 0, "kernels": 0}}
    return {**base, **changes}


def test_inspection_replays_the_rollout_bit_for_bit():
    actions = square_wave(2.0)
    record, _ = checked_rollout(actions, SpiderSim())
    reference = rollout(actions, SpiderSim())
    for field in ("core_pos", "action", "contact", "feet"):
        np.testing.assert_array_equal(getattr(record, field), getattr(reference, field))


def test_a_robot_at_rest_raises_no_flag():
    _, checks = checked_rollout(np.zeros((200, 8)), SpiderSim())
    assert checks["flags"] == [] and checks["mujoco_warnings"] == {}
    assert 0 < checks["max_penetration_m"] < 1e-3  # resting contact, MuJoCo's soft constraints
    assert checks["max_core_height_m"] == pytest.approx(0.075, abs=1e-3)
    assert checks["max_tilt_deg"] < 0.1
    assert checks["mean_speed_m_s"] < 1e-3 and checks["max_self_contacts"] == 0


def test_a_legacy_square_wave_gait_is_plausible_and_the_early_set_launches_it():
    _, legacy = checked_rollout(square_wave(2.0), SpiderSim(build_model("legacy")))
    assert legacy["flags"] == []
    _, early = checked_rollout(square_wave(2.0), SpiderSim(build_model("early")))
    # Light, weakly damped servos: legs driven into each other throw the robot half a metre up.
    assert early["max_core_height_m"] > 0.4 and early["max_self_contacts"] > 20
    assert {"penetration", "core-height"} <= set(early["flags"])


def test_mujoco_warnings_are_counted_and_flagged(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # MuJoCo writes its warnings to MUJOCO_LOG.TXT here
    sim = SpiderSim(build_model("legacy"))
    sim.model.actuator_gainprm[:, 0] = 1e9  # servos far too stiff for the timestep
    sim.model.actuator_biasprm[:, 1] = -1e9
    _, checks = checked_rollout(np.ones((200, 8)), sim)
    assert checks["mujoco_warnings"]["badqacc"] >= 1
    assert "mujoco-badqacc" in checks["flags"]
    assert set(WARNINGS.values()) >= {"badqacc", "badqpos", "badqvel", "contactfull"}


@pytest.mark.parametrize(("change", "flag"), [
    ({"max_penetration_m": BOUNDS.penetration_m * 1.01}, "penetration"),
    ({"max_core_height_m": BOUNDS.core_height_m * 1.01}, "core-height"),
    ({"max_tilt_deg": BOUNDS.tilt_deg * 1.01}, "tilt"),
    ({"max_tilt_deg": float("nan")}, "tilt"),
    ({"max_step_speed_m_s": BOUNDS.step_speed_m_s * 1.01}, "step-speed"),
    ({"mean_speed_m_s": BOUNDS.mean_speed_m_s * 1.01}, "mean-speed"),
    ({"mean_speed_m_s": float("nan")}, "mean-speed"),
    ({"max_self_contact_pairs": BOUNDS.self_contact_pairs + 1}, "self-contacts"),
    ({"timestep_retention": BOUNDS.timestep_retention * 0.99}, "timestep"),
    ({"timestep_retention": None}, None),  # too slow for a share to mean anything
    ({"non_finite_terms": {"speed": 0, "gym": 3, "kernels": 0}}, "non-finite"),
    ({"mujoco_warnings": {"badqacc": 2}}, "mujoco-badqacc"),
])
def test_each_bound_raises_its_flag(change, flag):
    assert flags(checks_of()) == []
    assert flags(checks_of(**change)) == ([flag] if flag else [])


def test_the_finer_timestep_replays_keep_the_control_schedule_and_a_plain_gait_keeps_its_speed():
    from cpgmlp.evaluation.diagnostics import REFINEMENTS, refined_replays, timestep_retention
    from cpgmlp.simulation.physics import control_substeps
    from cpgmlp.simulation.rewards import episodic_all

    model = build_model("legacy")
    assert REFINEMENTS == (2, 4) and control_substeps(model) == 25
    actions = np.sin(2 * np.pi * 1.0 * TIME[:, None] + np.linspace(0, np.pi, 8))
    replays = refined_replays(actions, model)
    assert model.opt.timestep == 0.002  # the model itself is not changed
    assert set(replays) == {"dt/2", "dt/4"}
    recorded = episodic_all(rollout(actions, SpiderSim(model)))
    fine = model.__copy__()
    fine.opt.timestep = 0.0005
    assert control_substeps(fine) == 100
    assert replays["dt/4"] == episodic_all(rollout(actions, SpiderSim(fine)))
    assert replays["dt/4"] != recorded
    retention = timestep_retention(recorded["speed"], replays)
    if recorded["speed"] >= BOUNDS.retention_min_speed_m_s:
        assert retention == min(r["speed"] for r in replays.values()) / recorded["speed"]
    fine.opt.timestep = 0.003
    with pytest.raises(ValueError, match=r"0\.003"):
        control_substeps(fine)


def on_its_back() -> SpiderSim:
    """A spider spawned upside down: turned by 180° about x, its core's top on the floor."""
    model = build_model()
    model.qpos0[3:7] = [0.0, 1.0, 0.0, 0.0]
    return SpiderSim(model)


def test_the_tilt_is_the_cores_largest_angle_from_the_vertical_and_flags_a_robot_on_its_back():
    actions = np.sin(2 * np.pi * 1.0 * TIME[:, None] + np.linspace(0, np.pi, 8))
    episode, tilt = tilted_rollout(actions, SpiderSim())
    reference, checks = checked_rollout(actions, SpiderSim())
    for field in ("core_pos", "action", "feet"):
        np.testing.assert_array_equal(getattr(episode, field), getattr(reference, field))
    assert tilt == checks["max_tilt_deg"] and 0 < tilt < BOUNDS.tilt_deg
    _, back = checked_rollout(np.zeros((200, 8)), on_its_back())
    assert back["max_tilt_deg"] == pytest.approx(180, abs=1)
    assert "tilt" in back["flags"]


def test_the_tilt_completes_stored_checks_keeping_every_other_value():
    stored = {**checks_of(), "flags": []}
    del stored["max_tilt_deg"]
    upright = with_tilt(stored, 12.5)
    assert list(upright) == [*list(stored)[:5], "max_tilt_deg", *list(stored)[5:]]
    assert upright == {**stored, "max_tilt_deg": 12.5}
    fallen = with_tilt({**stored, "timestep_retention": 0.1, "flags": ["timestep"]}, 170.0)
    assert fallen["flags"] == ["tilt", "timestep"] and fallen["timestep_retention"] == 0.1


@pytest.mark.parametrize(("change", "message"), [
    ({"flags": ["penetration"]}, "not those of this version's bounds"),
    ({"timestep_retention": None}, "lack 'timestep_retention'"),
])
def test_stored_checks_that_this_version_cannot_complete_are_refused(change, message):
    checks = {key: value for key, value in {**checks_of(), "flags": [], **change}.items()
              if key != "max_tilt_deg" and value is not None}
    with pytest.raises(ValueError, match=message):
        with_tilt(checks, 10.0)


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory):
    out = run_folder.run_dir(tmp_path_factory.mktemp("runs"), "speed", "cma", "cpg-0", 2)
    return train.train_run(train.make_spec("speed", "cma", "cpg-0", seed=2, budget=10), out)


def test_a_new_run_is_checked_for_tilt_and_an_older_summary_gains_it_alone(finished_run,
                                                                           tmp_path, capsys):
    summary_file = finished_run / run_folder.SUMMARY
    written = summary_file.read_text()
    summary = run_folder.RunRecord.load(finished_run).stored
    assert 0 < summary["physics_checks"]["max_tilt_deg"] < BOUNDS.tilt_deg
    older = tmp_path / "older"
    older.mkdir()
    for path in finished_run.iterdir():
        (older / path.name).write_bytes(path.read_bytes())
    checks = {k: v for k, v in summary["physics_checks"].items() if k != "max_tilt_deg"}
    write_json_atomic(older / run_folder.SUMMARY, {**summary, "physics_checks": checks})
    assert main(["check", str(older), "--add-missing"]) == 0
    assert (older / run_folder.SUMMARY).read_text() == written
    assert "tilted up to" in capsys.readouterr().out
    tampered = {**summary, "metrics": {**summary["metrics"], "gym": 1.0},
                "physics_checks": checks}
    write_json_atomic(older / run_folder.SUMMARY, tampered)
    assert main(["check", str(older), "--add-missing"]) == 2
    assert "physics checks not completed" in capsys.readouterr().err
    assert run_folder.RunRecord.load(older).stored == tampered


def test_complete_checks_are_left_as_they_are(finished_run, monkeypatch):
    def no_replay(*_):
        raise AssertionError("replayed")

    monkeypatch.setattr("cpgmlp.evaluation.diagnostics.tilted_rollout", no_replay)
    before = (finished_run / run_folder.SUMMARY).read_text()
    assert main(["check", str(finished_run), "--add-missing"]) == 0
    assert (finished_run / run_folder.SUMMARY).read_text() == before
