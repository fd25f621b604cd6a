"""The two physics paths are one: CMA-ES's batch engine (``rollout_many``) and the env's
``SpiderSim`` (``rollout``, ``SpiderEnv``) give identical episodes and metrics."""

import gymnasium as gym
import numpy as np
import pytest

from cpgmlp.controllers import CPG, architecture
from cpgmlp.robot import build_model
from cpgmlp.simulation.episode import EPISODE_STEPS
from cpgmlp.simulation.physics import SpiderSim
from cpgmlp.simulation.rewards import GYM, REWARDS, MissingContactError, episodic, episodic_all
from cpgmlp.simulation.rollout import rollout, rollout_many
from cpgmlp.training.trainers.cma import evaluate_genomes

FIELDS = ("core_pos", "action", "contact", "feet")


def population(arch: str, size: int = 3) -> tuple[CPG, np.ndarray]:
    controller = architecture(arch)
    genomes = np.random.default_rng(11).normal(0.5, 0.5, (size, controller.num_params))
    return controller, genomes


def single_policy(controller, genome):
    """The controller of one genome as the env path runs it (open loop for a CPG)."""
    if isinstance(controller, CPG):
        return controller.actions(genome)
    return controller.policy(genome)


def env_episode(policy) -> dict[str, np.ndarray]:
    """Positions, applied actions, contact terms and feet read through the gymnasium env."""
    env = gym.make("cpgmlp/Spider-v0", reward="gym", quirks=())
    sim = env.unwrapped.sim
    obs, _ = env.reset(seed=1)
    first = sim.sample()
    rows = {"core_pos": [first.core_pos], "action": [np.zeros(8)], "feet": [first.feet],
            "contact": [first.contact]}
    for k in range(EPISODE_STEPS):
        action = policy[k] if isinstance(policy, np.ndarray) else policy(obs)
        obs, _, _, _, info = env.step(action)
        sample = sim.sample()
        np.testing.assert_array_equal(info["core_position"], sample.core_pos)
        assert info["reward_contact"] == -GYM.contact * sample.contact
        rows["core_pos"].append(sample.core_pos)
        rows["action"].append(sim.action.copy())
        rows["feet"].append(sample.feet)
        rows["contact"].append(sample.contact)
    return {name: np.array(values) for name, values in rows.items()}


@pytest.mark.parametrize("arch", ["cpg-4", "mlp-1-8"])
def test_batch_sequential_and_env_paths_are_identical(arch):
    controller, genomes = population(arch)
    model = build_model()
    one_worker = evaluate_genomes(controller, genomes, model, workers=1)
    two_workers = evaluate_genomes(controller, genomes, model, workers=2)
    for i, genome in enumerate(genomes):
        policy = single_policy(controller, genome)
        sequential = rollout(policy, SpiderSim(model))
        through_env = env_episode(policy)
        for field in FIELDS:
            reference = getattr(sequential, field)
            np.testing.assert_array_equal(getattr(one_worker[i], field), reference, err_msg=field)
            np.testing.assert_array_equal(getattr(two_workers[i], field), reference,
                                          err_msg=field)
            np.testing.assert_array_equal(through_env[field], reference, err_msg=field)
        metrics = episodic_all(sequential)
        assert episodic_all(one_worker[i]) == metrics == episodic_all(two_workers[i])
        assert np.ptp(sequential.contact) > 0  # the contact term is really read


def test_gym_reward_refuses_an_episode_recorded_without_contact():
    controller, genomes = population("cpg-2", size=2)
    model = build_model()
    without = evaluate_genomes(controller, genomes, model, contact=False)
    with_contact = evaluate_genomes(controller, genomes, model)
    for lean, full in zip(without, with_contact, strict=True):
        assert lean.contact is None
        for reward in REWARDS:
            if reward == "gym":
                with pytest.raises(MissingContactError, match="contact term"):
                    episodic(reward, lean)
            else:
                assert episodic(reward, lean) == episodic(reward, full)
    records = rollout_many(np.zeros((1, EPISODE_STEPS, 8)), model=model, contact=False)
    with pytest.raises(MissingContactError):
        episodic_all(records[0])
