"""PPO/CPG on tiny budgets: the torch CPG, the policy, the run folder, replay and resume."""

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import torch

from cpgmlp import train
from cpgmlp.controllers import CPG, NEIGHBOURHOODS
from cpgmlp.evaluation import champion
from cpgmlp.robot import build_model
from cpgmlp.simulation.episode import EPISODE_STEPS, NUM_HINGES
from cpgmlp.simulation.rewards import episodic_all
from cpgmlp.training import trainers
from cpgmlp.training.conditions import GRID, PPO_CPG, parse_condition
from cpgmlp.training.run_folder import CURVE, FINAL_EPISODE, SUMMARY, RunRecord, read_episode
from cpgmlp.training.trainers import cma, ppo, ppo_cpg
from cpgmlp.training.trainers.ppo_cpg_policy import (
    X0,
    _ClippedRecurrence,
    cpg_trajectory,
    num_params,
    rk4_map,
    step_index,
)

ROLLOUT = ppo.HYPERPARAMETERS.rollout_size
BUDGET = 2 * ROLLOUT
"""Two rollouts: one learning-curve evaluation and checkpoint happen between policy updates."""


def make_spec(**changes):
    arguments = {"reward": "speed", "trainer": "ppocpg", "arch": "cpg-4", "seed": 1,
                 "budget": BUDGET, **changes}
    return train.make_spec(**arguments)


@pytest.fixture(scope="module")
def run_folder(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("runs") / "speed" / "ppocpg-cpg-4" / "seed-1"
    return train.train_run(make_spec(), out)


def random_genome(cpg: CPG, seed: int) -> np.ndarray:
    """Large enough genes that the state hits the clip at [-1, 1]."""
    return np.random.default_rng(seed).normal(0.0, 3.0, cpg.num_params)


@pytest.mark.parametrize("neighbourhood", NEIGHBOURHOODS)
def test_torch_cpg_equals_the_numpy_cpg(neighbourhood):
    cpg = CPG(neighbourhood)
    for seed in range(3):
        genome = random_genome(cpg, seed)
        expected = cpg.actions(genome, EPISODE_STEPS + 1)
        # the clip is exercised (c0's uncoupled oscillators stay inside the unit circle)
        assert (np.abs(expected) == 1.0).any() == (neighbourhood > 0)
        got = cpg_trajectory(cpg, torch.tensor(genome)).numpy()
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12)


def test_the_recurrences_gradient_is_autograds():
    cpg = CPG(6)
    genome = torch.tensor(random_genome(cpg, 4), requires_grad=True)
    start = cpg_trajectory(cpg, genome.detach()).numpy()[0]
    step_map = rk4_map(cpg, genome).detach().requires_grad_()
    states = np.concatenate([start, -start])
    assert torch.autograd.gradcheck(lambda m: _ClippedRecurrence.apply(m, states, 40), (step_map,))
    assert torch.autograd.gradcheck(lambda g: cpg_trajectory(cpg, g, 40), (genome,))


def test_the_mean_action_is_the_cpg_command_of_the_observed_step():
    model = ppo_cpg.make_model(make_spec(arch="cpg-2"))
    policy = model.policy
    cpg = CPG(2)
    genome = random_genome(cpg, 1)
    with torch.no_grad():
        policy.action_net.genome.copy_(torch.tensor(genome))
    steps = np.arange(EPISODE_STEPS + 1)
    observations = np.zeros((len(steps), NUM_HINGES + 1), np.float32)
    observations[:, -1] = steps / EPISODE_STEPS
    tensor = torch.as_tensor(observations)
    assert torch.equal(step_index(tensor), torch.as_tensor(steps))
    with torch.no_grad():
        mean = policy.get_distribution(tensor).mode().numpy()
    np.testing.assert_allclose(mean, cpg.actions(genome, len(steps)), rtol=0, atol=1e-6)
    np.testing.assert_array_equal(ppo_cpg.champion_genome(model), genome)


def test_the_env_observes_the_control_step():
    env = ppo_cpg.make_env(make_spec())
    observations = env.reset()
    assert observations.shape == (ppo.HYPERPARAMETERS.n_envs, NUM_HINGES + 1)
    assert (observations[:, -1] == 0).all()
    for k in range(1, 4):
        observations, *_ = env.step(np.zeros((env.num_envs, NUM_HINGES), np.float32))
        assert (observations[:, -1] == np.float32(k / EPISODE_STEPS)).all()


@pytest.mark.parametrize("neighbourhood", NEIGHBOURHOODS)
def test_parameter_count_is_the_policys(neighbourhood):
    arch = f"cpg-{neighbourhood}"
    policy = ppo_cpg.make_model(make_spec(arch=arch)).policy
    counted = sum(p.numel() for p in policy.parameters())
    assert trainers.PPOCPG.count_params(arch) == num_params(arch) == counted
    assert parse_condition(f"ppocpg-{arch}").num_params == counted
    # genome θ, one log-std per hinge and the linear critic on 8 angles and the step
    assert counted == CPG(neighbourhood).num_params + NUM_HINGES + (NUM_HINGES + 2)
    assert torch.equal(policy.action_net.genome, torch.full_like(policy.action_net.genome, X0))
    assert torch.equal(policy.log_std, torch.zeros(NUM_HINGES))


def test_conditions_beyond_the_grid():
    assert [c.name for c in PPO_CPG] == [f"ppocpg-cpg-{k}" for k in NEIGHBOURHOODS]
    assert {c.group for c in PPO_CPG} == {"PPO/CPG"}
    assert len(GRID) == 35 and not set(PPO_CPG) & set(GRID)
    with pytest.raises(ValueError, match="'ppocpg-mlp-1-4'"):
        parse_condition("ppocpg-mlp-1-4")


def test_run_folder_is_complete_and_replays_bit_for_bit(run_folder):
    for name in (SUMMARY, CURVE, FINAL_EPISODE, "champion.npy", ppo.MODEL_FILE):
        assert (run_folder / name).is_file(), name
    summary = json.loads((run_folder / SUMMARY).read_text())
    assert summary["group"] == "PPO/CPG" and summary["used"] == BUDGET
    assert summary["params"] == num_params("cpg-4")
    curve = pd.read_csv(run_folder / CURVE)
    assert list(curve["timesteps"]) == ppo.evaluation_points(BUDGET)
    replayed = champion.replay(RunRecord.load(run_folder))
    assert episodic_all(replayed) == summary["metrics"]
    recorded = read_episode(run_folder)
    np.testing.assert_array_equal(replayed.action, recorded.action)
    np.testing.assert_array_equal(replayed.core_pos, recorded.core_pos)
    # the champion is a CPG genome that CMA-ES's replay plays identically
    as_cma = cma.replay(run_folder / "champion.npy", "cpg-4", build_model())
    np.testing.assert_array_equal(as_cma.core_pos, replayed.core_pos)


def test_one_update_changes_the_genome(run_folder):
    genome = np.load(run_folder / "champion.npy")
    assert genome.shape == (CPG(4).num_params,)
    assert not np.array_equal(genome, np.full_like(genome, X0))
    curve = pd.read_csv(run_folder / CURVE)
    assert not curve.iloc[0].equals(curve.iloc[-1])


def test_a_killed_and_resumed_run_is_identical_to_an_uninterrupted_one(run_folder, tmp_path,
                                                                       interrupt):
    interrupt.after_first_checkpoint(ppo._CurveCheckpoint)
    with pytest.raises(KeyboardInterrupt):
        ppo_cpg.train(make_spec(), tmp_path)
    interrupt.off()
    torch.manual_seed(12345)  # whatever ran in between: the checkpoint restores every generator
    np.random.seed(12345)
    resumed = ppo_cpg.train(make_spec(), tmp_path)
    assert resumed.extra["resumed_from"] == ROLLOUT and resumed.used == BUDGET
    np.testing.assert_array_equal(resumed.champion, np.load(run_folder / "champion.npy"))
    curve = pd.read_csv(run_folder / CURVE)
    assert resumed.curve == curve.to_dict("records")
    summary = json.loads((run_folder / SUMMARY).read_text())
    assert episodic_all(resumed.final_episode) == summary["metrics"]


def test_a_committed_model_loads_with_its_genome_as_the_champion():
    """A committed PPO/CPG run's model.zip names its policy class at the module path of the
    version that trained it; it loads, and its policy's genome is the run's champion."""
    folder = Path(__file__).resolve().parents[1] / "results/paper/runs/speed/ppocpg-cpg-6/seed-1"
    model = ppo_cpg.load_model(folder / "model.zip")
    assert np.array_equal(ppo_cpg.champion_genome(model), np.load(folder / "champion.npy"))
