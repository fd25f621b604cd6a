"""SpiderEnv, the rollout engine and their agreement (docs/methods.md §2, §3, §8)."""

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import cpgmlp  # noqa: F401  (registers the environment)
from cpgmlp.simulation import rewards
from cpgmlp.simulation.env import ENV_ID, SpiderEnv
from cpgmlp.simulation.episode import CONTROL_PERIOD, EPISODE_STEPS
from cpgmlp.simulation.physics import SpiderSim
from cpgmlp.simulation.rollout import rollout


def gait(steps: int = EPISODE_STEPS, frequency: float = 1.0) -> np.ndarray:
    t = np.arange(1, steps + 1)[:, None] * CONTROL_PERIOD
    phase = np.arange(8)[None, :] * np.pi / 4
    return 0.8 * np.sin(2 * np.pi * frequency * t + phase)


def run_env(env: SpiderEnv, actions: np.ndarray):
    obs, _ = env.reset()
    observations, returned, infos, ends = [obs], [], [], []
    for action in actions:
        obs, reward, terminated, truncated, info = env.step(action)
        observations.append(obs)
        returned.append(reward)
        infos.append(info)
        ends.append((terminated, truncated))
    return np.array(observations), np.array(returned), infos, ends


@pytest.mark.parametrize("reward", rewards.REWARDS)
def test_check_env_of_both_libraries(reward):
    env = SpiderEnv(reward=reward)
    gym_check_env(env, skip_render_check=True)
    sb3_check_env(SpiderEnv(reward=reward), warn=True)


def test_registered_and_spaces():
    env = gym.make(ENV_ID, reward="gym")
    assert env.observation_space == gym.spaces.Box(-1, 1, (8,), np.float32)
    assert env.action_space == gym.spaces.Box(-1, 1, (8,), np.float32)
    obs, info = env.reset(seed=1)
    assert obs.dtype == np.float32 and obs.shape == (8,)
    np.testing.assert_array_equal(obs, np.zeros(8, np.float32))
    np.testing.assert_allclose(info["core_position"], [0, 0, 0.075])


def test_bad_arguments_name_the_value():
    with pytest.raises(ValueError, match="'fast'"):
        SpiderEnv(reward="fast")
    with pytest.raises(ValueError, match="'reward-lagg'"):
        SpiderEnv(quirks=["reward-lagg"])
    with pytest.raises(ValueError, match="'turbo'"):
        SpiderEnv(servo="turbo")


@pytest.mark.parametrize(("quirks", "terminated"), [((), False), (("timeout-as-terminal",), True)])
def test_episode_ends_after_200_steps(quirks, terminated):
    env = SpiderEnv(quirks=quirks)
    _, _, _, ends = run_env(env, np.zeros((EPISODE_STEPS, 8)))
    assert all(end == (False, False) for end in ends[:-1])
    assert ends[-1] == (terminated, not terminated)


def test_same_actions_same_results_bit_for_bit():
    actions = gait()
    first = run_env(SpiderEnv(reward="gym"), actions)
    second = run_env(SpiderEnv(reward="gym"), actions)
    np.testing.assert_array_equal(first[0], second[0])
    np.testing.assert_array_equal(first[1], second[1])
    env = SpiderEnv(reward="gym")
    again = run_env(env, actions)
    again = run_env(env, actions)  # a reset really returns to spawn
    np.testing.assert_array_equal(first[1], again[1])


def test_observation_is_the_state_before_the_action():
    env = SpiderEnv()
    env.reset()
    sim = env.sim
    obs, *_ = env.step(np.full(8, 0.5))
    expected = np.clip(sim.data.qpos[7:15] / (np.pi / 2), -1, 1).astype(np.float32)
    np.testing.assert_array_equal(obs, expected)
    assert (obs > 0).all()  # the servos moved towards the target


@pytest.mark.parametrize("reward", rewards.REWARDS)
def test_env_terms_add_up_and_match_the_rollout_record(reward):
    actions = gait()
    _, returned, infos, _ = run_env(SpiderEnv(reward=reward), actions)
    for value, info in zip(returned, infos, strict=True):
        terms = [v for k, v in info.items() if k.startswith("reward_")]
        assert value == sum(terms)
    record = rollout(actions)
    np.testing.assert_array_equal(
        np.array([info["core_position"] for info in infos]), record.core_pos[1:]
    )
    np.testing.assert_allclose(returned, rewards.step_rewards(reward, record), rtol=1e-12)
    total = returned.sum()
    expected = rewards.episodic(reward, record)
    if reward == "gym":
        assert total == pytest.approx(expected, rel=1e-12)
    else:  # speed and kernels are per second: sum of step rewards over 10 s
        assert total / 10.0 == pytest.approx(expected, rel=1e-12)


def test_reward_lag_shifts_by_one_step():
    actions = gait()
    _, plain, _, _ = run_env(SpiderEnv(reward="kernels"), actions)
    env = SpiderEnv(reward="kernels", quirks=["reward-lag"])
    _, lagged, _, _ = run_env(env, actions)
    np.testing.assert_array_equal(lagged[1:], plain[:-1])
    assert lagged[0] == pytest.approx(rewards.rest_reward("kernels", np.array([0, 0, 0.075])))


def test_gym_reward_stall_freezes_after_the_first_episode():
    actions = gait()
    env = SpiderEnv(reward="gym", quirks=["gym-reward-stall"])
    _, first, _, _ = run_env(env, actions)
    _, second, infos, _ = run_env(env, actions)
    _, plain, _, _ = run_env(SpiderEnv(reward="gym"), actions)
    np.testing.assert_array_equal(first, plain)
    assert (second == first[-1]).all()
    # The terms in info keep describing the physics.
    assert infos[0]["reward_forward"] != infos[1]["reward_forward"]


def test_rollout_of_controller_equals_open_loop_and_env():
    actions = gait()
    calls = iter(actions)
    seen = []

    def controller(obs):
        seen.append(obs)
        return next(calls)

    closed = rollout(controller, SpiderSim())
    open_loop = rollout(actions, SpiderSim())
    np.testing.assert_array_equal(closed.core_pos, open_loop.core_pos)
    np.testing.assert_array_equal(closed.feet, open_loop.feet)
    np.testing.assert_array_equal(closed.contact, open_loop.contact)
    env_obs, *_ = run_env(SpiderEnv(), actions)
    np.testing.assert_array_equal(np.array(seen), env_obs[:-1])


def test_rollout_record_layout():
    actions = gait() * 2  # out of range: clipped
    record = rollout(actions)
    assert record.steps == EPISODE_STEPS
    np.testing.assert_allclose(record.time, np.arange(201) * 0.05)
    np.testing.assert_array_equal(record.action[0], np.zeros(8))
    np.testing.assert_array_equal(record.action[1:], np.clip(actions, -1, 1))
    np.testing.assert_allclose(record.core_pos[0], [0, 0, 0.075])
    np.testing.assert_allclose(record.feet[0, :, 2], 0.0375, atol=1e-9)
    assert (record.contact >= 0).all() and record.contact[1:].max() > 0


def test_rollout_rejects_bad_action_sequences():
    with pytest.raises(ValueError, match=r"\(10, 8\)"):
        rollout(np.zeros((10, 8)))
    bad = np.zeros((200, 8))
    bad[3, 5] = np.nan
    with pytest.raises(ValueError, match="step 3, hinge 5"):
        rollout(bad)


def test_readings_follow_specs_protocol():
    """After the 25th mj_step, positions and forces describe the state before that substep."""
    sim = SpiderSim()
    sim.reset()
    action = np.full(8, 0.4)
    reference = mujoco.MjData(sim.model)
    reference.ctrl[:] = action * np.pi / 2
    mujoco.mj_step(sim.model, reference, nstep=24)
    before_last = reference.qpos.copy()
    mujoco.mj_step(sim.model, reference)
    assert not reference.cfrc_ext.any()  # mj_step alone leaves cfrc_ext uncomputed
    mujoco.mj_rnePostConstraint(sim.model, reference)
    expected_contact = float(np.sum(np.clip(reference.cfrc_ext, -1, 1) ** 2))

    sim.step(action)
    core, feet = np.empty(3), np.empty((4, 3))
    contact = sim.read(core, feet)
    assert contact == pytest.approx(expected_contact, rel=1e-12)
    assert contact > 0  # resting on the floor

    kinematics = mujoco.MjData(sim.model)
    kinematics.qpos[:] = before_last
    mujoco.mj_kinematics(sim.model, kinematics)
    np.testing.assert_allclose(core, kinematics.body("core").xpos, atol=1e-15)
    np.testing.assert_allclose(feet[0], kinematics.site("foot_front").xpos, atol=1e-15)
