"""Tests of cpgmlp.simulation.rewards against values worked out by hand from docs/methods.md §3 and
§8."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from cpgmlp.simulation import rewards
from cpgmlp.simulation.episode import EpisodeRecord
from cpgmlp.simulation.quirks import QUIRKS, check_quirks, ends_as_terminal
from cpgmlp.simulation.rewards import (
    GYM,
    KERNELS,
    REWARDS,
    StepRewardQuirks,
    check_reward,
    episodic,
    episodic_all,
    needs_contact,
    rest_reward,
    step_rewards,
    step_terms,
)

Z0 = 0.075


def make_record(
    n: int,
    dx: float = 0.0,
    dy: float = 0.0,
    dz: float = 0.0,
    z: float = Z0,
    action: np.ndarray | None = None,
    contact: float = 0.0,
) -> EpisodeRecord:
    """A record of ``n`` steps moving the core by (dx, dy, dz) per step from (0, 0, z)."""
    k = np.arange(n + 1, dtype=np.float64)
    core_pos = np.stack([dx * k, dy * k, z + dz * k], axis=1)
    return EpisodeRecord(
        time=0.05 * k,
        core_pos=core_pos,
        action=np.zeros((n + 1, 8)) if action is None else action,
        contact=np.full(n + 1, contact),
        feet=np.zeros((n + 1, 4, 3)),
    )


def random_record(n: int = 200, seed: int = 3) -> EpisodeRecord:
    rng = np.random.default_rng(seed)
    action = rng.uniform(-1, 1, (n + 1, 8))
    action[0] = 0.0
    core_pos = np.cumsum(rng.normal(0.0, 0.01, (n + 1, 3)), axis=0)
    core_pos[:, 2] += Z0
    return EpisodeRecord(
        time=0.05 * np.arange(n + 1),
        core_pos=core_pos,
        action=action,
        contact=rng.uniform(0.0, 50.0, n + 1),
        feet=np.zeros((n + 1, 4, 3)),
    )


def kernels_by_hand(vx: float, vy: float, vz: float, z: float) -> float:
    return (
        0.625 * math.exp(-25 * (vx - 0.5) ** 2)
        + 0.125 * math.exp(-5 * vy**2)
        + 0.125 * math.exp(-5 * vz**2)
        + 0.125 * math.exp(-2000 * (z - 0.2) ** 2)
    )


@pytest.fixture
def no_warnings():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        yield


# --- constants and names ------------------------------------------------------------------------


def test_names():
    assert REWARDS == ("speed", "gym", "kernels")
    assert QUIRKS == ("gym-reward-stall", "timeout-as-terminal", "reward-lag")


def test_constants():
    assert (GYM.forward, GYM.control, GYM.contact, GYM.action_change_scale) == (1.0, 0.5, 5e-4, 0.5)
    assert (GYM.penalty_vx, GYM.penalty_control, GYM.penalty_contact) == (-100.0, 100.0, 100.0)
    assert list(KERNELS) == ["vx", "vy", "vz", "z"]
    table = {name: (k.weight, k.target, k.sharpness) for name, k in KERNELS.items()}
    assert table == {
        "vx": (0.625, 0.5, 25.0),
        "vy": (0.125, 0.0, 5.0),
        "vz": (0.125, 0.0, 5.0),
        "z": (0.125, 0.2, 2000.0),
    }
    with pytest.raises(TypeError):
        KERNELS["vx"] = KERNELS["vy"]  # type: ignore[index]


def test_term_names_in_order():
    record = make_record(3)
    assert list(step_terms("speed", record)) == ["forward"]
    assert list(step_terms("gym", record)) == ["forward", "control", "contact"]
    assert list(step_terms("kernels", record)) == ["vx", "vy", "vz", "z"]


@pytest.mark.parametrize("reward", REWARDS)
def test_terms_add_up_exactly(reward, no_warnings):
    record = random_record()
    terms = step_terms(reward, record)
    total = np.zeros(record.steps)
    for values in terms.values():
        assert values.shape == (record.steps,)
        assert values.dtype == np.float64
        total = total + values
    assert np.array_equal(step_rewards(reward, record), total)


# --- forward motion -----------------------------------------------------------------------------


def test_constant_forward_motion(no_warnings):
    record = make_record(200, dx=0.01)  # 0.2 m/s
    np.testing.assert_allclose(step_rewards("speed", record), 0.01, rtol=1e-9)
    np.testing.assert_allclose(step_rewards("gym", record), 0.2, rtol=1e-9)
    gym = step_terms("gym", record)
    assert np.all(gym["control"] == 0.0) and np.all(gym["contact"] == 0.0)
    expected_k = 0.625 * math.exp(-25 * 0.09) + 0.25 + 0.125 * math.exp(-2000 * 0.125**2)
    np.testing.assert_allclose(step_rewards("kernels", record), expected_k, rtol=1e-9)
    assert episodic("speed", record) == pytest.approx(0.2, rel=1e-12)
    assert episodic("gym", record) == pytest.approx(40.0, rel=1e-9)
    assert episodic("kernels", record) == pytest.approx(200 * expected_k / 10, rel=1e-9)
    assert episodic_all(record) == {
        "speed": episodic("speed", record),
        "gym": episodic("gym", record),
        "kernels": episodic("kernels", record),
    }


def test_backward_motion_is_negative(no_warnings):
    record = make_record(10, dx=-0.02)
    assert episodic("speed", record) == pytest.approx(-0.4)
    assert episodic("gym", record) == pytest.approx(10 * -0.4)


def test_kernels_lateral_and_vertical(no_warnings):
    # v_y = -0.4 m/s uses |v_y|; v_z = +0.4 m/s; z_k is the height at row k (after the step).
    record = make_record(4, dy=-0.02, dz=0.02, z=0.1)
    terms = step_terms("kernels", record)
    np.testing.assert_allclose(terms["vx"], 0.625 * math.exp(-25 * 0.25))
    np.testing.assert_allclose(terms["vy"], 0.125 * math.exp(-5 * 0.16), rtol=1e-12)
    np.testing.assert_allclose(terms["vz"], 0.125 * math.exp(-5 * 0.16), rtol=1e-12)
    z_k = [0.12, 0.14, 0.16, 0.18]
    np.testing.assert_allclose(
        terms["z"], [0.125 * math.exp(-2000 * (z - 0.2) ** 2) for z in z_k], rtol=1e-9
    )


def test_kernels_peak_is_one(no_warnings):
    record = make_record(5, dx=0.025, z=0.2)  # v_x = 0.5, at the target height
    np.testing.assert_allclose(step_rewards("kernels", record), 1.0, rtol=1e-12)
    assert episodic("kernels", record) == pytest.approx(5 * 1.0 / 0.25)


def test_episodic_relations(no_warnings):
    record = random_record(seed=11)
    for reward in REWARDS:
        total = float(np.sum(step_rewards(reward, record)))
        expected = total if reward == "gym" else total / 10.0
        assert episodic(reward, record) == pytest.approx(expected, rel=1e-12, abs=1e-12)
    x = record.core_pos[:, 0]
    assert episodic("speed", record) == (x[-1] - x[0]) / 10.0


def test_episodic_of_short_record_uses_its_duration(no_warnings):
    record = make_record(20, dx=0.01)  # 1 s
    assert episodic("speed", record) == pytest.approx(0.2)
    expected_k = 0.625 * math.exp(-25 * 0.09) + 0.25 + 0.125 * math.exp(-2000 * 0.125**2)
    assert episodic("kernels", record) == pytest.approx(20 * expected_k / 1.0)


def test_episodic_needs_a_step():
    with pytest.raises(ValueError, match="at least one"):
        episodic("speed", make_record(0))


# --- rest, actions, contact ---------------------------------------------------------------------


def test_rest(no_warnings):
    record = make_record(10)
    assert np.all(step_rewards("speed", record) == 0.0)
    assert np.all(step_rewards("gym", record) == 0.0)
    rest_k = 0.625 * math.exp(-6.25) + 0.125 + 0.125 + 0.125 * math.exp(-2000 * (Z0 - 0.2) ** 2)
    np.testing.assert_allclose(step_rewards("kernels", record), rest_k, rtol=1e-15)
    assert episodic_all(record) == pytest.approx({"speed": 0.0, "gym": 0.0, "kernels": 20 * rest_k})


def test_action_jump(no_warnings):
    action = np.zeros((6, 8))
    action[1:, 2] = 1.0  # one hinge 0 -> 1 at step 1
    action[2:, 2] = -1.0  # then 1 -> -1 at step 2: C = (0.5 * 2)^2 = 1
    record = make_record(5, action=action)
    terms = step_terms("gym", record)
    np.testing.assert_array_equal(terms["control"], [-0.125, -0.5, 0.0, 0.0, 0.0])
    np.testing.assert_array_equal(step_rewards("gym", record), [-0.125, -0.5, 0.0, 0.0, 0.0])
    assert episodic("gym", record) == -0.625
    assert np.all(step_rewards("speed", record) == 0.0)  # actions affect only gym


def test_action_change_summed_over_hinges(no_warnings):
    action = np.zeros((2, 8))
    action[1] = 0.5  # C = 8 * (0.25)^2 = 0.5
    terms = step_terms("gym", make_record(1, action=action))
    assert terms["control"][0] == pytest.approx(-0.25)


def test_contact_term(no_warnings):
    record = make_record(4, dx=0.01, contact=4.0)
    contact = record.contact.copy()
    contact[0] = 1e6  # row 0 is the reset state: never part of a step reward
    record = EpisodeRecord(record.time, record.core_pos, record.action, contact, record.feet)
    terms = step_terms("gym", record)
    np.testing.assert_allclose(terms["contact"], -0.002, rtol=1e-12)
    np.testing.assert_allclose(step_rewards("gym", record), 0.2 - 0.002, rtol=1e-9)


def test_transition_matches_full_record(no_warnings):
    record = random_record(seed=5)
    for reward in REWARDS:
        full = step_rewards(reward, record)
        for k in (1, 57, 200):
            one = step_rewards(reward, record.rows(k - 1, k + 1))
            assert one.shape == (1,)
            assert one[0] == full[k - 1]


# --- non-finite values --------------------------------------------------------------------------


def with_nan(record: EpisodeRecord, field: str, index: tuple) -> EpisodeRecord:
    values = {name: getattr(record, name).copy() for name in ("core_pos", "action", "contact")}
    values[field][index] = np.nan
    return EpisodeRecord(record.time, feet=record.feet, **values)


def test_gym_nan_contact_alone_is_zero(no_warnings):
    record = with_nan(make_record(5, dx=0.01, contact=4.0), "contact", (3,))
    terms = step_terms("gym", record)
    np.testing.assert_allclose(terms["contact"], [-0.002, -0.002, 0.0, -0.002, -0.002])
    np.testing.assert_allclose(terms["forward"], 0.2, rtol=1e-9)
    assert step_rewards("gym", record)[2] == pytest.approx(0.2)


def test_gym_nan_position_gives_penalty():
    record = with_nan(make_record(8, dx=0.01, contact=4.0), "core_pos", (5, 0))
    with pytest.warns(RuntimeWarning, match=r"gym reward.*steps 5, 6"):
        terms = step_terms("gym", record)
    assert terms["forward"][4] == -100.0 and terms["forward"][5] == -100.0
    assert terms["control"][4] == -50.0
    assert terms["contact"][4] == pytest.approx(-0.05)
    with pytest.warns(RuntimeWarning):
        reward = step_rewards("gym", record)
    np.testing.assert_allclose(reward[[4, 5]], -150.05, rtol=1e-12)
    np.testing.assert_allclose(reward[[0, 1, 2, 3, 6, 7]], 0.2 - 0.002, rtol=1e-9)
    with pytest.warns(RuntimeWarning):
        assert episodic("gym", record) == pytest.approx(2 * -150.05 + 6 * 0.198)


def test_gym_nan_action_gives_penalty_and_names_step():
    record = with_nan(make_record(3), "action", (2, 7))
    with pytest.warns(RuntimeWarning, match="steps 42, 43"):  # steps 2 and 3 of a cut record
        reward = step_rewards("gym", record, first_step=41)
    np.testing.assert_allclose(reward, [0.0, -150.05, -150.05], rtol=1e-12)


def test_gym_inf_contact_and_nan_position_gives_penalty():
    record = make_record(2)
    record.contact[1] = np.inf
    record.core_pos[1, 0] = np.inf
    with pytest.warns(RuntimeWarning, match="step"):
        reward = step_rewards("gym", record)
    np.testing.assert_allclose(reward, -150.05, rtol=1e-12)


def test_speed_nan_is_zero_with_warning():
    record = with_nan(make_record(8, dx=0.01), "core_pos", (5, 0))
    with pytest.warns(RuntimeWarning, match=r"speed reward.*steps 5, 6"):
        reward = step_rewards("speed", record)
    np.testing.assert_allclose(reward, [0.01] * 4 + [0.0, 0.0] + [0.01] * 2, rtol=1e-9)
    assert episodic("speed", record) == pytest.approx(0.08 / 0.4)  # x_8 - x_0 is finite


def test_speed_episodic_falls_back_to_steps_when_displacement_is_nan():
    record = with_nan(make_record(8, dx=0.01), "core_pos", (8, 0))
    with pytest.warns(RuntimeWarning, match="step 8"):
        value = episodic("speed", record)
    assert value == pytest.approx(0.07 / 0.4)


def test_kernels_nan_is_zero_with_warning():
    record = with_nan(make_record(8, dx=0.01), "core_pos", (5, 2))
    with pytest.warns(RuntimeWarning, match=r"kernels reward.*steps 5, 6"):
        terms = step_terms("kernels", record)
    np.testing.assert_allclose(terms["vx"], 0.625 * math.exp(-25 * 0.09), rtol=1e-9)
    np.testing.assert_allclose(terms["vy"], 0.125)
    np.testing.assert_allclose(terms["vz"][[4, 5]], 0.0)
    np.testing.assert_allclose(terms["vz"][[0, 1, 2, 3, 6, 7]], 0.125)
    assert terms["z"][4] == 0.0 and terms["z"][5] > 0.0
    for values in terms.values():
        assert np.all(np.isfinite(values))


def test_many_bad_steps_are_summarised():
    record = make_record(30)
    record.core_pos[:, 0] = np.nan
    with pytest.warns(RuntimeWarning, match=r"steps 1, 2, 3, 4, 5, … \(30 in all\)"):
        reward = step_rewards("speed", record)
    assert np.all(reward == 0.0)


# --- rest reward and quirks ---------------------------------------------------------------------


def test_rest_reward():
    assert rest_reward("speed", np.array([0.0, 0.0, Z0])) == 0.0
    assert rest_reward("gym", np.array([0.0, 0.0, Z0])) == 0.0
    by_hand = 0.625 * math.exp(-6.25) + 0.25 + 0.125 * math.exp(-2000 * 0.125**2)
    assert rest_reward("kernels", np.array([1.0, 2.0, Z0])) == pytest.approx(by_hand, rel=1e-15)
    assert rest_reward("kernels", np.array([0.0, 0.0, 0.2])) == pytest.approx(
        0.625 * math.exp(-6.25) + 0.375, rel=1e-15
    )


def run_episodes(quirks_obj: StepRewardQuirks, episodes: list[list[float]], z0: float = Z0):
    """Returned rewards per episode; the last step of each episode has ``episode_over``."""
    out = []
    for rewards_true in episodes:
        quirks_obj.reset(np.array([0.0, 0.0, z0]))
        out.append([quirks_obj(r, i == len(rewards_true) - 1) for i, r in enumerate(rewards_true)])
    return out


EPISODES = [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [7.0, 8.0]]


@pytest.mark.parametrize("reward", REWARDS)
@pytest.mark.parametrize("quirks", [(), ("timeout-as-terminal",)])
def test_no_reward_quirks_pass_through(reward, quirks):
    assert run_episodes(StepRewardQuirks(reward, quirks), EPISODES) == EPISODES


@pytest.mark.parametrize("reward", ["speed", "gym"])
def test_lag_speed_gym(reward):
    got = run_episodes(StepRewardQuirks(reward, ["reward-lag"]), EPISODES)
    assert got == [[0.0, 1.0, 2.0], [0.0, 4.0, 5.0], [0.0, 7.0]]


def test_lag_kernels_starts_at_rest_value():
    rest = 0.625 * math.exp(-25 * 0.25) + 0.125 + 0.125 + 0.125 * math.exp(-2000 * 0.125**2)
    assert rest == pytest.approx(0.25 + 0.001207, abs=1e-6)  # 0.625 e^-6.25 ≈ 0.0012068
    got = run_episodes(StepRewardQuirks("kernels", ["reward-lag"]), EPISODES)
    assert got[0][0] == pytest.approx(rest, rel=1e-15)
    assert got[1][0] == pytest.approx(rest, rel=1e-15)
    assert [e[1:] for e in got] == [[1.0, 2.0], [4.0, 5.0], [7.0]]
    high = run_episodes(StepRewardQuirks("kernels", ["reward-lag"]), [[1.0]], z0=0.2)
    assert high[0][0] == pytest.approx(0.625 * math.exp(-6.25) + 0.375, rel=1e-15)


def test_lag_of_real_rewards_matches_shifted_record(no_warnings):
    record = random_record(n=20, seed=9)
    true = step_rewards("kernels", record)
    lag = StepRewardQuirks("kernels", ["reward-lag"])
    lag.reset(record.core_pos[0])
    got = [lag(float(r), k == 19) for k, r in enumerate(true)]
    assert got[0] == rest_reward("kernels", record.core_pos[0])
    assert got[1:] == list(true[:-1])


def test_stall_gym_freezes_after_first_episode():
    got = run_episodes(StepRewardQuirks("gym", ["gym-reward-stall"]), EPISODES)
    assert got == [[1.0, 2.0, 3.0], [3.0, 3.0, 3.0], [3.0, 3.0]]


def test_stall_only_on_episode_end():
    stall = StepRewardQuirks("gym", ["gym-reward-stall"])
    stall.reset(np.zeros(3))
    assert [stall(r, False) for r in (1.0, 2.0, 3.0)] == [1.0, 2.0, 3.0]
    assert stall(4.0, True) == 4.0
    stall.reset(np.zeros(3))
    assert stall(9.0, False) == 4.0


@pytest.mark.parametrize("reward", ["speed", "kernels"])
def test_stall_is_noop_for_other_rewards(reward):
    got = run_episodes(StepRewardQuirks(reward, ["gym-reward-stall"]), EPISODES)
    assert got == EPISODES


def test_lag_and_stall_gym():
    got = run_episodes(StepRewardQuirks("gym", ["reward-lag", "gym-reward-stall"]), EPISODES)
    assert got == [[0.0, 1.0, 2.0], [2.0, 2.0, 2.0], [2.0, 2.0]]


def test_lag_and_stall_kernels_is_lag_only():
    both = run_episodes(StepRewardQuirks("kernels", ["reward-lag", "gym-reward-stall"]), EPISODES)
    assert both == run_episodes(StepRewardQuirks("kernels", ["reward-lag"]), EPISODES)


def test_all_quirks_gym():
    got = run_episodes(StepRewardQuirks("gym", QUIRKS), EPISODES)
    assert got == [[0.0, 1.0, 2.0], [2.0, 2.0, 2.0], [2.0, 2.0]]


def test_quirks_need_reset():
    with pytest.raises(RuntimeError, match="reset"):
        StepRewardQuirks("gym")(1.0, False)


def test_ends_as_terminal():
    assert ends_as_terminal(["timeout-as-terminal"]) is True
    assert ends_as_terminal(QUIRKS) is True
    assert ends_as_terminal(["reward-lag", "gym-reward-stall"]) is False
    assert ends_as_terminal(()) is False


# --- validation ---------------------------------------------------------------------------------


def test_check_reward():
    for reward in REWARDS:
        assert check_reward(reward) == reward
    with pytest.raises(ValueError, match=r"'walk'.*speed, gym, kernels"):
        check_reward("walk")


def test_only_the_gym_reward_needs_the_contact_term():
    assert [reward for reward in REWARDS if needs_contact(reward)] == ["gym"]


def test_check_quirks():
    assert check_quirks(iter(["reward-lag"])) == ("reward-lag",)
    assert check_quirks(QUIRKS) == QUIRKS
    with pytest.raises(ValueError, match=r"'lag'.*gym-reward-stall, timeout-as-terminal"):
        check_quirks(["reward-lag", "lag"])
    with pytest.raises(ValueError, match="'reward-lag'"):
        check_quirks("reward-lag")


@pytest.mark.parametrize(
    "call",
    [
        lambda: step_terms("Speed", make_record(2)),
        lambda: step_rewards("Speed", make_record(2)),
        lambda: episodic("Speed", make_record(2)),
        lambda: rest_reward("Speed", np.zeros(3)),
        lambda: needs_contact("Speed"),
        lambda: StepRewardQuirks("Speed"),
    ],
)
def test_unknown_reward_rejected_everywhere(call):
    with pytest.raises(ValueError, match="'Speed'"):
        call()


def test_unknown_quirk_rejected_by_env_helpers():
    with pytest.raises(ValueError, match="'stall'"):
        StepRewardQuirks("gym", ["stall"])
    with pytest.raises(ValueError, match="'timeout'"):
        ends_as_terminal(["timeout"])


def test_module_has_no_mutable_weights():
    with pytest.raises(AttributeError):
        rewards.GYM.contact = 5e-3  # type: ignore[misc]
