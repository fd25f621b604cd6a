"""What every trainer takes and returns."""

from __future__ import annotations

import random
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from cpgmlp.episode import EpisodeRecord
from cpgmlp.profiles import Profile

DEFAULT_BUDGETS = {"cma": 10_000, "ppo": 2_000_000}
"""The paper's budgets: CMA-ES evaluations (2,000,000 control steps / 200 per episode) and PPO
timesteps."""


@dataclass(frozen=True)
class RunSpec:
    """One training run: a (reward, trainer, architecture, seed) cell of the grid.

    ``budget`` counts evaluations for CMA-ES and timesteps for PPO; ``workers`` is the number of
    threads evaluating CMA-ES populations and ``checkpoint_every`` the generations between
    CMA-ES checkpoints (results depend on neither; PPO checkpoints at its curve points).
    """

    reward: str
    trainer: str
    arch: str
    seed: int
    budget: int
    profile: Profile
    workers: int = 1
    checkpoint_every: int = 10


@dataclass
class TrainingResult:
    """A finished run: champion, its final evaluation episode and the learning curve.

    ``champion`` is the CMA-ES genome (``numpy.ndarray``) or the PPO model
    (``stable_baselines3.PPO``). ``curve`` rows are dicts with at least ``evaluations`` or
    ``timesteps`` and the champion-so-far metrics. ``used`` counts evaluations or timesteps.
    """

    champion: Any
    final_episode: EpisodeRecord
    curve: list[dict[str, float]]
    used: int
    stop_reason: str
    extra: dict[str, Any] = field(default_factory=dict)


def seed_everything(seed: int) -> None:
    """Seed Python's, numpy's and torch's global generators with ``seed``.

    pycma (option ``seed``) and stable-baselines3 (``PPO(seed=...)``) seed these again
    themselves; this makes every run start from the same state whatever ran before it in the
    process. The environment has no randomness (deterministic spawn, no reset noise).
    """
    import torch

    random.seed(seed)
    np.random.seed(seed)
    torch.manual_seed(seed)
