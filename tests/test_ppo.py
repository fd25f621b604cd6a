"""The PPO trainer on tiny budgets: determinism, quirks, architecture, curve, champion, resume."""

import itertools
import tempfile
from dataclasses import replace
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch
from stable_baselines3.common.vec_env import DummyVecEnv

from cpgmlp.simulation.episode import EPISODE_STEPS
from cpgmlp.simulation.physics import SpiderSim
from cpgmlp.simulation.quirks import QUIRKS, quirk_set
from cpgmlp.simulation.rewards import REWARDS, episodic_all
from cpgmlp.simulation.rollout import rollout
from cpgmlp.training import trainers
from cpgmlp.training.trainers import ppo
from cpgmlp.training.trainers.base import RunSpec, TrainingResult

ROLLOUT = ppo.HYPERPARAMETERS.rollout_size
BUDGET = 2 * ROLLOUT
"""Two rollouts: one learning-curve evaluation happens between policy updates."""


def make_spec(**changes) -> RunSpec:
    spec = RunSpec("gym", "ppo", "mlp-1-4", seed=3, budget=BUDGET,
                   quirk_set=quirk_set("paper"), servo="legacy")
    return replace(spec, **changes)


def parameters(model) -> list[torch.Tensor]:
    return [p.detach().clone() for p in model.policy.parameters()]


def assert_same_parameters(a, b) -> None:
    for x, y in zip(parameters(a), parameters(b), strict=True):
        assert torch.equal(x, y)


@pytest.fixture(scope="module")
def paper_run(tmp_path_factory) -> tuple[RunSpec, Path, TrainingResult]:
    spec = make_spec()
    workdir = tmp_path_factory.mktemp("paper-run")
    return spec, workdir, ppo.train(spec, workdir)


def test_hyperparameters_are_the_spec():
    h = ppo.HYPERPARAMETERS
    assert (h.n_envs, h.n_steps, h.batch_size, h.n_epochs) == (8, 256, 32, 10)
    assert (h.learning_rate, h.gamma, h.gae_lambda, h.clip_range) == (2.5e-4, 0.99, 0.95, 0.2)
    assert (h.ent_coef, h.vf_coef, h.max_grad_norm) == (0.0, 0.5, 0.5)
    assert h.normalize_advantage and h.device == "cpu"
    model = ppo.make_model(make_spec())
    for name, value in h.ppo_kwargs().items():
        if name == "device":
            assert model.device.type == value
        elif name == "clip_range":
            assert model.clip_range(1.0) == value
        else:
            assert getattr(model, name) == value, name
    assert model.n_envs == 8 and model.seed == 3


class Target(gym.Env):
    """A task PPO learns in a few rollouts: reward -mean((action - 0.5)^2), 200 steps."""

    observation_space = gym.spaces.Box(-1.0, 1.0, (8,), np.float32)
    action_space = gym.spaces.Box(-1.0, 1.0, (8,), np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.steps = 0
        return np.zeros(8, np.float32), {}

    def step(self, action):
        self.steps += 1
        reward = -float(np.mean((np.clip(action, -1, 1) - 0.5) ** 2))
        return np.zeros(8, np.float32), reward, False, self.steps >= EPISODE_STEPS, {}


def test_ppo_with_the_papers_settings_learns_a_simple_target():
    env = DummyVecEnv([Target] * ppo.HYPERPARAMETERS.n_envs)
    model = ppo.make_model(make_spec(arch="mlp-1-4"), env=env)

    def distance_to_target() -> float:
        return np.abs(ppo.deterministic_policy(model, "mlp-1-4")(np.zeros(8)) - 0.5).mean()

    before = distance_to_target()
    model.learn(4 * ROLLOUT)
    after = distance_to_target()
    assert after < 0.8 * before  # 0.5 -> 0.37: steadily nearer the target


def test_same_seed_twice_is_bit_identical_and_evaluations_do_not_perturb(paper_run, tmp_path):
    spec, _, first = paper_run
    second = ppo.train(spec, tmp_path)
    assert first.curve == second.curve
    assert episodic_all(first.final_episode) == episodic_all(second.final_episode)
    np.testing.assert_array_equal(first.final_episode.action, second.final_episode.action)
    assert_same_parameters(first.champion, second.champion)
    # The same model trained without the curve callback ends with the same policy.
    bare = ppo.make_model(spec)
    bare.learn(total_timesteps=spec.budget)
    assert_same_parameters(first.champion, bare)


def test_another_seed_gives_another_policy():
    a, b = ppo.make_model(make_spec(seed=1)), ppo.make_model(make_spec(seed=2))
    assert not all(torch.equal(x, y) for x, y in zip(parameters(a), parameters(b), strict=True))


def test_paper_quirks_reach_the_training_env(paper_run):
    _, _, result = paper_run
    envs = result.champion.get_env().envs
    assert len(envs) == 8
    for env in envs:
        assert set(env.unwrapped.quirks) == set(QUIRKS)
        assert env.unwrapped.reward_name == "gym"


def test_corrected_quirk_set_has_no_quirks():
    model = ppo.make_model(make_spec(quirk_set=quirk_set("corrected"), reward="kernels"))
    for env in model.get_env().envs:
        assert env.unwrapped.quirks == ()
        assert env.unwrapped.reward_name == "kernels"


@pytest.mark.parametrize(("name", "bootstrapped"), [("paper", False), ("corrected", True)])
def test_timeout_as_terminal_decides_sb3_bootstrapping(name, bootstrapped):
    env = ppo.make_env(make_spec(quirk_set=quirk_set(name)))
    env.reset()
    zeros = np.zeros((env.num_envs, 8), dtype=np.float32)
    for _ in range(EPISODE_STEPS - 1):
        _, _, dones, infos = env.step(zeros)
        assert not dones.any()
        assert not any(info["TimeLimit.truncated"] for info in infos)
    _, _, dones, infos = env.step(zeros)
    assert dones.all()
    for info in infos:
        assert info["TimeLimit.truncated"] is bootstrapped
        assert "terminal_observation" in info


@pytest.mark.parametrize(
    ("arch", "count", "layers"),
    [
        ("mlp-0-0", 89, []),
        ("mlp-1-1", 44, [1]),
        ("mlp-1-8", 27 * 8 + 17, [8]),
        ("mlp-2-4", 2 * 16 + 29 * 4 + 17, [4, 4]),
        ("mlp-2-64", 2 * 64**2 + 29 * 64 + 17, [64, 64]),
    ],
)
def test_policy_architecture_matches_the_condition(arch, count, layers):
    policy = ppo.make_model(make_spec(arch=arch)).policy
    assert sum(p.numel() for p in policy.parameters()) == count
    assert policy.net_arch == {"pi": layers, "vf": layers}
    assert policy.activation_fn is torch.nn.Tanh and policy.ortho_init
    assert torch.equal(policy.log_std, torch.zeros(8))


@pytest.mark.parametrize("arch", ["mlp-1", "mlp-0-4", "mlp-3-8", "cpg-4", "mlp-2-x"])
def test_bad_architecture_names_the_value(arch):
    with pytest.raises(ValueError, match=f"'{arch}'"):
        ppo.make_model(make_spec(arch=arch))


def test_bad_trainer_or_budget(tmp_path):
    with pytest.raises(ValueError, match="'cma'"):
        trainers.PPO.train(make_spec(trainer="cma"), tmp_path)
    with pytest.raises(ValueError, match="budget"):
        trainers.PPO.train(make_spec(budget=0), tmp_path)


def test_evaluation_points():
    assert ppo.evaluation_points(BUDGET) == [ROLLOUT, 2 * ROLLOUT]
    assert ppo.evaluation_points(1) == [ROLLOUT]
    paper = ppo.evaluation_points(2_000_000)
    assert len(paper) == 10
    assert paper[0] == 98 * ROLLOUT and paper[-1] == 977 * ROLLOUT
    assert all(b - a in (97 * ROLLOUT, 98 * ROLLOUT) for a, b in itertools.pairwise(paper))


def test_curve_rows_and_result(paper_run):
    spec, _, result = paper_run
    assert [row["timesteps"] for row in result.curve] == ppo.evaluation_points(spec.budget)
    for row in result.curve:
        assert set(row) == {"timesteps", *REWARDS}
        assert all(np.isfinite(value) for value in row.values())
    assert result.curve[-1] == {"timesteps": BUDGET, **episodic_all(result.final_episode)}
    assert result.curve[0] != result.curve[-1]
    assert result.used == result.champion.num_timesteps == BUDGET
    assert result.stop_reason == "budget"
    assert torch.get_num_threads() == 1


def test_final_episode_replays_from_the_saved_model(paper_run):
    spec, workdir, result = paper_run
    model = ppo.load_champion(workdir / ppo.MODEL_FILE)
    assert_same_parameters(model, result.champion)
    replay = rollout(ppo.deterministic_policy(model, spec.arch), SpiderSim(servo=spec.servo))
    assert episodic_all(replay) == episodic_all(result.final_episode)
    np.testing.assert_array_equal(replay.core_pos, result.final_episode.core_pos)
    np.testing.assert_array_equal(replay.action, result.final_episode.action)


@pytest.mark.parametrize("arch", ["mlp-0-0", "mlp-1-4", "mlp-2-8"])
def test_deterministic_policy_is_the_clipped_gaussian_mean_in_float64(arch):
    model = ppo.make_model(make_spec(arch=arch))
    observations = np.random.default_rng(0).uniform(-1, 1, (50, 8)).astype(np.float32)
    with torch.no_grad():
        mean = model.policy.get_distribution(torch.as_tensor(observations)).mode().numpy()
    policy = ppo.deterministic_policy(model, arch)
    actions = np.array([policy(observation) for observation in observations])
    assert actions.dtype == np.float64
    np.testing.assert_allclose(actions, np.clip(mean, -1, 1), rtol=0, atol=1e-6)  # torch: float32


def test_load_champion_names_a_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError, match=r"nothing\.zip"):
        ppo.load_champion(tmp_path / "nothing.zip")


def train_until_the_first_checkpoint(spec, workdir, interrupt):
    """Train ``spec`` in ``workdir`` and stop it right after its first checkpoint, as a kill."""
    interrupt.after_first_checkpoint(ppo._CurveCheckpoint)
    with pytest.raises(KeyboardInterrupt):
        ppo.train(spec, workdir)
    interrupt.off()


def test_resume_from_a_checkpoint_finishes_at_the_budget(tmp_path, interrupt, monkeypatch):
    temporary = tmp_path / "tmp"
    temporary.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(temporary))
    monkeypatch.delenv("SB3_LOGDIR", raising=False)
    spec = make_spec(arch="mlp-0-0")
    workdir = tmp_path / "run"
    train_until_the_first_checkpoint(spec, workdir, interrupt)
    interrupted = ppo.load_champion(workdir / ppo.MODEL_FILE)
    assert interrupted.num_timesteps == ROLLOUT

    result = ppo.train(spec, workdir, progress=True)
    assert result.used == BUDGET and result.extra["resumed_from"] == ROLLOUT
    assert [row["timesteps"] for row in result.curve] == ppo.evaluation_points(BUDGET)
    assert all(np.isfinite(value) for row in result.curve for value in row.values())
    assert result.curve[-1] == {"timesteps": BUDGET, **episodic_all(result.final_episode)}
    assert list(temporary.glob("SB3-*")) == []  # neither learn left a logger folder behind

    with pytest.raises(ValueError, match="checkpoint of another run"):
        ppo.train(replace(spec, seed=4), workdir)


def test_a_killed_and_resumed_run_is_bit_identical_to_an_uninterrupted_one(paper_run, tmp_path,
                                                                            interrupt):
    spec, _, uninterrupted = paper_run
    train_until_the_first_checkpoint(spec, tmp_path, interrupt)
    torch.manual_seed(12345)  # whatever ran in between: the checkpoint restores every generator
    np.random.seed(12345)
    resumed = ppo.train(spec, tmp_path)
    assert resumed.extra["resumed_from"] == ROLLOUT
    assert_same_parameters(resumed.champion, uninterrupted.champion)
    assert resumed.curve == uninterrupted.curve
    for field in ("core_pos", "action", "contact", "feet"):
        np.testing.assert_array_equal(getattr(resumed.final_episode, field),
                                      getattr(uninterrupted.final_episode, field))


def test_a_finished_workdir_returns_its_champion(paper_run):
    spec, workdir, first = paper_run
    again = ppo.train(spec, workdir)
    assert again.used == BUDGET and again.extra["resumed_from"] == BUDGET
    assert again.curve == first.curve
    assert episodic_all(again.final_episode) == episodic_all(first.final_episode)
