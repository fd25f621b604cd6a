"""Physics checks: MuJoCo's warnings and motion no servo-driven gait makes are caught."""

import numpy as np
import pytest

from cpgmlp.diagnostics import BOUNDS, WARNINGS, checked_rollout, flags
from cpgmlp.physics import SpiderSim
from cpgmlp.robot import build_model
from cpgmlp.rollout import rollout

TIME = np.arange(1, 201) * 0.05


def square_wave(frequency: float) -> np.ndarray:
    """Bang-bang commands on every hinge, phases spread over half a period."""
    return np.sign(np.sin(2 * np.pi * frequency * TIME[:, None] + np.linspace(0, np.pi, 8)))


def checks_of(**changes):
    base = {"mujoco_warnings": {}, "max_penetration_m": 0.001, "max_self_contacts": 0,
            "max_self_contact_pairs": 0, "max_core_height_m": 0.08, "max_step_speed_m_s": 0.5,
            "mean_speed_m_s": 0.2, "timestep_retention": 0.9,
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
    from cpgmlp.diagnostics import REFINEMENTS, refined_replays, timestep_retention
    from cpgmlp.physics import control_substeps
    from cpgmlp.rewards import episodic_all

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
