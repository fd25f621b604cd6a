"""What every trainer takes and returns."""

from __future__ import annotations

import importlib
import numbers
import random
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import numpy as np

from cpgmlp.controllers import CPG, MLP, architecture
from cpgmlp.robot import servo_set
from cpgmlp.simulation.episode import EpisodeRecord
from cpgmlp.simulation.quirks import QuirkSet

DEFAULT_BUDGETS = {"cma": 10_000, "ppo": 2_000_000}
"""The paper's budgets: CMA-ES evaluations (2,000,000 control steps / 200 per episode) and PPO
timesteps."""


def popsize(num_params: int) -> int:
    """pycma's default population size, 4 + floor(3 ln N)."""
    return 4 + int(3 * np.log(num_params))


def is_integer(value: Any) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def check_seed(seed: Any) -> int:
    """``seed`` if it is an integer >= 1, else a ``ValueError`` naming it (pycma treats seed 0
    as time-based, so it would not reproduce)."""
    if not is_integer(seed) or seed < 1:
        zero = " (pycma treats seed 0 as time-based)" if is_integer(seed) and seed == 0 else ""
        raise ValueError(f"seed {seed!r} is invalid: seeds are integers >= 1{zero}")
    return int(seed)


def check_count(name: str, value: Any, minimum: int = 1) -> int:
    """``value`` if it is an integer >= ``minimum``, else a ``ValueError`` naming ``name``."""
    if not is_integer(value) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


@dataclass(frozen=True)
class RunSpec:
    """One training run: a (reward, trainer, architecture, seed) cell of the grid, its seed and
    counts checked on creation (:func:`check_seed`, :func:`check_count`).

    ``budget`` counts evaluations for CMA-ES and timesteps for PPO; ``workers`` is the number of
    threads evaluating CMA-ES populations and ``checkpoint_every`` the generations between
    CMA-ES checkpoints (results depend on neither; PPO checkpoints at its curve points).
    """

    reward: str
    trainer: str
    arch: str
    seed: int
    budget: int
    quirk_set: QuirkSet
    servo: str
    workers: int = 1
    checkpoint_every: int = 10

    def __post_init__(self) -> None:
        check_seed(self.seed)
        servo_set(self.servo)
        for name in ("budget", "workers", "checkpoint_every"):
            check_count(name, getattr(self, name))


@dataclass
class TrainingResult:
    """A finished run: champion, its final evaluation episode and the learning curve.

    ``champion`` is the CMA-ES genome (``numpy.ndarray``) or the PPO model
    (``stable_baselines3.PPO``). ``curve`` rows are dicts with at least ``evaluations`` or
    ``timesteps`` and the champion-so-far metrics. ``used`` counts evaluations or timesteps.
    ``options``: the trainer's configuration as resolved for this run (CMA-ES's x0, σ0,
    population size and pycma options; PPO's hyperparameters and policy), for the run record.
    """

    champion: Any
    final_episode: EpisodeRecord
    curve: list[dict[str, float]]
    used: int
    stop_reason: str
    extra: dict[str, Any] = field(default_factory=dict)
    options: dict[str, Any] = field(default_factory=dict)


class MissingChampionError(ValueError):
    """A run folder without its champion file."""


@runtime_checkable
class TrainerImplementation(Protocol):
    """The functions a trainer's module (:attr:`Trainer.module`) defines at module level."""

    def train(self, spec: RunSpec, workdir: Path, progress: bool = False) -> TrainingResult:
        """Train ``spec`` in ``workdir``, resuming its checkpoint there if it has one."""

    def save_champion(self, champion: Any, path: Path) -> None:
        """Save a :attr:`TrainingResult.champion` as the file ``path``."""

    def load_policy(self, path: Path, arch: str) -> Any:
        """The champion saved at ``path`` as :func:`cpgmlp.simulation.rollout.rollout` takes it."""

    def load_genome(self, path: Path, arch: str) -> np.ndarray:
        """The champion saved at ``path`` as a genome of ``arch``'s controller
        (:func:`cpgmlp.controllers.architecture`), which replays it as :meth:`replay` does."""

    def replay(self, path: Path, arch: str, model: Any) -> EpisodeRecord:
        """The episode of the champion saved at ``path`` on the MjModel ``model``, on the
        trainer's own engine."""


IMPLEMENTATION_FUNCTIONS = tuple(name for name, value in vars(TrainerImplementation).items()
                                 if callable(value) and not name.startswith("_"))
"""The names of :class:`TrainerImplementation`'s functions."""


def check_implementation(module: Any) -> TrainerImplementation:
    """``module`` if it defines every function of :class:`TrainerImplementation`, else a
    ``TypeError`` naming it and the missing ones."""
    missing = [name for name in IMPLEMENTATION_FUNCTIONS
               if not callable(getattr(module, name, None))]
    if missing:
        raise TypeError(f"trainer module {getattr(module, '__name__', module)!r} does not define "
                        f"{', '.join(missing)} (see "
                        "cpgmlp.training.trainers.base.TrainerImplementation)")
    return module


@dataclass(frozen=True)
class Trainer:
    """What the rest of the package knows of a trainer, without importing its libraries.

    :data:`cpgmlp.training.trainers.TRAINERS` lists one per trainer; the work is done by the
    functions
    of its ``module``, imported on first use and checked against
    :class:`TrainerImplementation`.

    Attributes:
        name: the trainer's name in conditions and run folders (``cma``, ``ppo``).
        label: its name in the paper's group labels (``CMA`` of ``CMA/CPG``).
        kinds: the controller kinds it trains (``cpg``, ``mlp``).
        unit: what its budget counts (``evaluations``, ``timesteps``).
        default_budget: the paper's budget.
        smoke_budget: the smoke config's budget (a few seconds of training).
        minimum_unit: what its smallest budget is (``one generation``, ...).
        champion_file: the champion's file name in a run folder.
        count_params: the parameters it trains for an architecture (Table 1).
        minimum_budget: its smallest budget for an architecture (one generation, one
            rollout), computed without importing its libraries.
        seconds_per_unit: a generous estimate of wall seconds per budget unit on one thread.
        memory_mb: a generous estimate of a training job's memory.
        threaded: whether more threads make one run faster.
        options: the :class:`RunSpec` fields beyond the common ones that it reads.
        module: the module holding its :class:`TrainerImplementation` functions.
    """

    name: str
    label: str
    kinds: tuple[str, ...]
    unit: str
    default_budget: int
    smoke_budget: int
    minimum_unit: str
    champion_file: str
    count_params: Callable[[str], int]
    minimum_budget: Callable[[str], int]
    seconds_per_unit: float
    memory_mb: int
    threaded: bool
    options: tuple[str, ...]
    module: str

    @property
    def implementation(self) -> TrainerImplementation:
        """The trainer's module (imported on first use); ``TypeError`` if it lacks a function of
        :class:`TrainerImplementation`."""
        return check_implementation(importlib.import_module(self.module))

    def train(self, spec: RunSpec, workdir: Path, progress: bool = False) -> TrainingResult:
        """Train ``spec`` in ``workdir`` (resuming its checkpoint), after checking its budget,
        from the global generators seeded with ``spec.seed`` (:func:`seed_everything`, once the
        trainer's libraries are loaded)."""
        if spec.trainer != self.name:
            raise ValueError(f"the {self.name} trainer got a {spec.trainer!r} run")
        self.check_budget(spec.budget, spec.arch)
        implementation = self.implementation
        seed_everything(spec.seed)
        return implementation.train(spec, workdir, progress=progress)

    @property
    def trains(self) -> str:
        """Its controller kinds as a message names them: ``CPGs and MLPs``."""
        return " and ".join(f"{kind.upper()}s" for kind in self.kinds)

    def controller(self, arch: str) -> CPG | MLP:
        """The controller of ``arch``; ``ValueError`` unless its kind is one of :attr:`kinds`."""
        controller = architecture(arch)
        if controller.kind not in self.kinds:
            raise ValueError(f"{self.label} trains {self.trains} only, not the architecture "
                             f"{arch!r}")
        return controller

    def check_budget(self, budget: Any, arch: str) -> int:
        """``budget`` if it is at least the minimum for ``arch``, else a ``ValueError``."""
        minimum = self.minimum_budget(arch)
        if not is_integer(budget) or budget < minimum:
            raise ValueError(f"budget {budget!r} is below {minimum} {self.unit} "
                             f"({self.minimum_unit}) for {self.name}-{arch}")
        return int(budget)

    def save_champion(self, champion: Any, folder: Path) -> None:
        """Save ``champion`` as the run folder's champion file."""
        self.implementation.save_champion(champion, Path(folder) / self.champion_file)

    def champion_policy(self, folder: Path, arch: str) -> Any:
        """The champion of the run folder ``folder``; :class:`MissingChampionError` naming the
        file if it is not there."""
        return self.implementation.load_policy(self._champion_path(folder), arch)

    def champion_genome(self, folder: Path, arch: str) -> np.ndarray:
        """The run folder's champion as a genome of ``arch``'s controller (a PPO policy: its
        Gaussian mean's MLP), for evaluating it on the batch engine."""
        return self.implementation.load_genome(self._champion_path(folder), arch)

    def champion_episode(self, folder: Path, arch: str, model: Any) -> EpisodeRecord:
        """The episode of the run folder's champion on ``model``, as the trainer evaluates it."""
        return self.implementation.replay(self._champion_path(folder), arch, model)

    def runtime_seconds(self, budget: int, threads: int = 1) -> float:
        """A generous estimate of a run's training time."""
        return budget * self.seconds_per_unit / (max(1, threads) if self.threaded else 1)

    def _champion_path(self, folder: Path) -> Path:
        path = Path(folder) / self.champion_file
        if not path.is_file():
            raise MissingChampionError(
                f"run folder {str(folder)!r} has no champion file {self.champion_file}")
        return path


def seed_everything(seed: int) -> None:
    """Seed Python's, numpy's and, once a trainer has loaded it, torch's global generators with
    ``seed``.

    pycma (option ``seed``) and stable-baselines3 (``PPO(seed=...)``) seed these again
    themselves; this makes every run start from the same state whatever ran before it in the
    process. The environment has no randomness (deterministic spawn, no reset noise). A trainer
    that uses torch imports it with its module, before this is called; one that does not (CMA-ES)
    never pays for importing it.
    """
    random.seed(seed)
    np.random.seed(seed)
    torch = sys.modules.get("torch")
    if torch is not None:
        torch.manual_seed(seed)
