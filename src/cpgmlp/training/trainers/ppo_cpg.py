"""PPO/CPG: CPGs trained by PPO, beyond the paper (its §5's "fourth alternative";
docs/methods.md §5.4).

The actor is the CPG of the genome θ with a Gaussian head
(:mod:`cpgmlp.training.trainers.ppo_cpg_policy`);
everything else is the PPO trainer of :mod:`cpgmlp.training.trainers.ppo`: its hyperparameters, 8
environments (each ``SpiderEnv`` in :class:`StepObservation` in SB3's ``Monitor``), learning-curve
points, checkpoints and bit-identical resume. The deterministic policy is the open-loop CPG of θ,
so the curve, the final episode (:func:`genome_episode`) and :func:`replay` run θ through
``controllers.CPG`` on the CMA-ES batch engine, and the champion ``champion.npy`` replays exactly
as a CMA/CPG one.
"""

from __future__ import annotations

import dataclasses
import functools
from pathlib import Path

import numpy as np
from stable_baselines3 import PPO
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv

from cpgmlp.controllers import architecture
from cpgmlp.simulation.env import SpiderEnv
from cpgmlp.simulation.episode import EpisodeRecord
from cpgmlp.simulation.physics import SpiderSim
from cpgmlp.training.trainers import cma, ppo
from cpgmlp.training.trainers.base import RunSpec, TrainingResult
from cpgmlp.training.trainers.cma import load_genome, load_policy, replay, save_champion
from cpgmlp.training.trainers.ppo_cpg_policy import CPGPolicy, StepObservation, policy_kwargs
from cpgmlp.training.trainers.ppo_policy import HYPERPARAMETERS

__all__ = ["champion_genome", "genome_episode", "load_genome", "load_policy", "make_env",
           "make_model", "replay", "save_champion", "train"]


def make_env(spec: RunSpec) -> DummyVecEnv:
    """The training environments of ``spec``: ``n_envs`` monitored, step-observing
    ``SpiderEnv``."""
    factory = functools.partial(_monitored_env, spec.reward, spec.quirk_set.quirks, spec.servo)
    return DummyVecEnv([factory] * HYPERPARAMETERS.n_envs)


def _monitored_env(reward: str, quirks: tuple[str, ...], servo: str) -> Monitor:
    return Monitor(StepObservation(SpiderEnv(reward=reward, quirks=quirks, servo=servo)))


def make_model(spec: RunSpec, env: DummyVecEnv | None = None) -> PPO:
    """A fresh PPO model of the CPG ``spec.arch`` on ``env`` (default :func:`make_env`), seeded
    with ``spec.seed``."""
    return PPO(
        CPGPolicy,
        env if env is not None else make_env(spec),
        policy_kwargs=policy_kwargs(spec.arch),
        seed=spec.seed,
        verbose=0,
        **HYPERPARAMETERS.ppo_kwargs(),
    )


def load_model(path: Path | str) -> PPO:
    """The whole PPO/CPG model a run keeps for inspection (its ``model.zip``), on the CPU. The
    policy class is this package's :class:`CPGPolicy`, not the one the file names: runs made
    before the package's folders were its layers name it under ``cpgmlp.trainers``."""
    return PPO.load(path, device="cpu", custom_objects={"policy_class": CPGPolicy})


def champion_genome(model: PPO) -> np.ndarray:
    """The CPG genome θ of ``model``'s policy (a copy)."""
    return model.policy.genome()


def genome_episode(model: PPO, arch: str, sim: SpiderSim) -> EpisodeRecord:
    """The episode of the open-loop CPG of ``model``'s θ, on the batch engine CMA-ES evaluates
    a CPG genome with (``sim``'s model)."""
    return cma.evaluate_genomes(architecture(arch), champion_genome(model), sim.model)[0]


def train(spec: RunSpec, workdir: Path, progress: bool = False) -> TrainingResult:
    """Train the PPO/CPG policy of ``spec`` as :func:`cpgmlp.training.trainers.ppo.train` trains
    PPO,
    resuming ``workdir``'s checkpoint; the champion is the final genome θ."""
    result = ppo.train(spec, workdir, progress, make=make_model, play=genome_episode)
    return dataclasses.replace(result, champion=champion_genome(result.champion))
