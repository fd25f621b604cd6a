"""What every trainer takes and returns."""

from __future__ import annotations

import random
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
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


class MissingChampionError(ValueError):
    """A run folder without its champion file."""


@dataclass(frozen=True)
class Trainer:
    """What the rest of the package knows of a trainer; each trainer module defines one as
    ``TRAINER``, and :func:`cpgmlp.trainers.get` finds it by name.

    Attributes:
        name: the trainer's name in conditions and run folders (``cma``, ``ppo``).
        unit: what its budget counts (``evaluations``, ``timesteps``).
        default_budget: the paper's budget.
        minimum_unit: what its smallest budget is (``one generation``, ...).
        champion_file: the champion's file name in a run folder.
        minimum_budget: the smallest budget for a controller of ``num_params`` parameters.
        train: ``train(spec, workdir, progress)``, resuming ``workdir``'s checkpoint.
        save_champion: ``save_champion(champion, path)``.
        load_policy: ``load_policy(path, arch)``, the saved champion as
            :func:`cpgmlp.rollout.rollout` takes it (a controller or an open-loop sequence).
        replay: ``replay(path, arch, model)``, the saved champion's episode on the engine the
            trainer evaluates with.
    """

    name: str
    unit: str
    default_budget: int
    minimum_unit: str
    champion_file: str
    minimum_budget: Callable[[int], int]
    train: Callable[..., TrainingResult]
    save_champion: Callable[[Any, Path], None]
    load_policy: Callable[[Path, str], Any]
    replay: Callable[[Path, str, Any], EpisodeRecord]

    def champion_policy(self, folder: Path, arch: str) -> Any:
        """The champion of the run folder ``folder``; :class:`MissingChampionError` naming the
        file if it is not there."""
        path = Path(folder) / self.champion_file
        if not path.is_file():
            raise MissingChampionError(
                f"run folder {str(folder)!r} has no champion file {self.champion_file}")
        return self.load_policy(path, arch)

    def champion_episode(self, folder: Path, arch: str, model: Any) -> EpisodeRecord:
        """The episode of the run folder's champion on ``model``, as the trainer evaluates it."""
        self.champion_policy(folder, arch)  # names a missing champion file
        return self.replay(Path(folder) / self.champion_file, arch, model)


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
