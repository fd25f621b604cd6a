"""PPO (stable-baselines3) on the spider: one run, its learning curve and checkpoints
(docs/methods.md §5.2).

The model trains on 8 ``SpiderEnv`` in a ``DummyVecEnv`` (each in SB3's ``Monitor``, which only
records episode returns) carrying the reward, quirks and servo set of the run.
:data:`HYPERPARAMETERS` holds every setting passed to ``PPO``.

Learning curve and checkpoints: at the first rollout boundary at or after each tenth of the
budget (see :func:`evaluation_points`), the current policy plays one deterministic episode
(:func:`deterministic_policy`, the Gaussian mean clipped to [-1, 1]) on a separate simulation, a
row ``{"timesteps", "speed", "gym", "kernels"}`` is appended to the curve, and ``model.zip`` and
``checkpoint.pkl`` are written to the work directory. These evaluations draw no random numbers
and touch no training environment, so the trained policy is the same with or without them.

Resume: ``checkpoint.pkl`` holds, in one file written atomically, the run's identity, the
curve, the model (with its optimiser), the 8 training environments as they are (simulations,
episode steps, quirk states, monitors) and the state of every random generator (Python's,
numpy's, torch's). :func:`train` continues it to the budget, bit for bit as an uninterrupted run.
A checkpoint that cannot be loaded (damaged, or written by another version) is set aside and
the run trains from its beginning (:mod:`cpgmlp.training.checkpoint`).
"""

from __future__ import annotations

import functools
import io
import json
import random
from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path
from typing import Any, cast

import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.logger import Logger
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv
from tqdm import tqdm

from cpgmlp.controllers import MLP
from cpgmlp.simulation.env import SpiderEnv
from cpgmlp.simulation.episode import EpisodeRecord
from cpgmlp.simulation.physics import SpiderSim
from cpgmlp.simulation.rewards import episodic_all
from cpgmlp.simulation.rollout import Controller, rollout
from cpgmlp.training import trainers
from cpgmlp.training.atomic import write_atomic
from cpgmlp.training.checkpoint import load_checkpoint, save_checkpoint
from cpgmlp.training.run_folder import CHECKPOINT, damaged
from cpgmlp.training.trainers.base import RunSpec, TrainingResult
from cpgmlp.training.trainers.ppo_policy import HYPERPARAMETERS, ppo_policy_kwargs

MODEL_FILE = "model.zip"
"""The checkpointed (finally: champion) model in the work directory."""
CURVE_POINTS = 10
"""Learning-curve evaluations per run: one per tenth of the budget."""


def _policy_kwargs(arch: str) -> dict[str, Any]:
    """``MlpPolicy`` kwargs of the ``mlp-<depth>-<width>`` architecture (docs/methods.md §4)."""
    controller = _mlp(arch)
    return ppo_policy_kwargs(controller.depth, controller.width)


def make_env(spec: RunSpec) -> DummyVecEnv:
    """The training environments of ``spec``: ``n_envs`` monitored ``SpiderEnv``."""
    factory = functools.partial(
        _monitored_env, spec.reward, spec.quirk_set.quirks, spec.servo
    )
    return DummyVecEnv([factory] * HYPERPARAMETERS.n_envs)


def _monitored_env(reward: str, quirks: tuple[str, ...], servo: str) -> Monitor:
    return Monitor(SpiderEnv(reward=reward, quirks=quirks, servo=servo))


def make_model(spec: RunSpec, env: DummyVecEnv | None = None) -> PPO:
    """A fresh PPO model of ``spec`` on ``env`` (default :func:`make_env`), seeded with
    ``spec.seed``."""
    return PPO(
        "MlpPolicy",
        env if env is not None else make_env(spec),
        policy_kwargs=_policy_kwargs(spec.arch),
        seed=spec.seed,
        verbose=0,
        **HYPERPARAMETERS.ppo_kwargs(),
    )


def actor_genome(model: PPO, arch: str) -> np.ndarray:
    """The actor of ``model`` (the policy network and ``action_net``, whose output is the
    Gaussian mean) as the genome of the MLP ``arch`` (docs/methods.md §4.2), its float32 weights
    exactly."""
    modules = [*model.policy.mlp_extractor.policy_net, model.policy.action_net]
    layers = [(module.weight.detach().double().numpy(), module.bias.detach().double().numpy())
              for module in modules if isinstance(module, torch.nn.Linear)]
    return _mlp(arch).genome(layers)


def _mlp(arch: str) -> MLP:
    """The MLP ``arch``; ``ValueError`` if it is another kind (PPO's ``kinds`` are MLPs only)."""
    return cast(MLP, trainers.PPO.controller(arch))


def deterministic_policy(model: PPO, arch: str) -> Controller:
    """The controller of ``model``'s current weights used for every evaluation: the Gaussian
    mean, clipped to [-1, 1], computed in float64 by the MLP ``arch`` as a CMA/MLP genome is
    (torch's float32 kernels round differently from one CPU to the next, and a closed loop
    amplifies that)."""
    return _mlp(arch).policy(actor_genome(model, arch))


Play = Callable[[PPO, str, SpiderSim], EpisodeRecord]
"""Plays the evaluation episode of a model of an architecture on a simulation."""


def deterministic_episode(model: PPO, arch: str, sim: SpiderSim) -> EpisodeRecord:
    """The episode of ``model``'s :func:`deterministic_policy` on ``sim``."""
    return rollout(deterministic_policy(model, arch), sim)


def load_champion(path: Path | str) -> PPO:
    """The PPO model saved at ``path`` (a ``model.zip``), on the CPU, without environments;
    :class:`~cpgmlp.training.run_folder.RunFolderError` naming the file and what to do if it cannot
    be
    read."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no PPO model at {str(path)!r}")
    try:
        return PPO.load(path, device="cpu")
    except Exception as error:  # truncated or garbled: BadZipFile, KeyError, EOFError, ...
        raise damaged(path, f"not a whole PPO model ({type(error).__name__}: {error})") from None


def evaluation_points(budget: int, rollout_size: int = HYPERPARAMETERS.rollout_size) -> list[int]:
    """Timesteps of the learning-curve rows of a run of ``budget`` timesteps.

    Each tenth of the budget (rounded up) is evaluated at the first rollout boundary at or after
    it; tenths falling in the same rollout share one row. The last row is the end of training,
    ``budget`` rounded up to whole rollouts.
    """
    return sorted({-(-t // rollout_size) * rollout_size for t in _thresholds(budget)})


def _thresholds(budget: int) -> list[int]:
    return [-(-j * budget // CURVE_POINTS) for j in range(1, CURVE_POINTS + 1)]


def _identity(spec: RunSpec) -> dict[str, Any]:
    """What a checkpoint must match to be resumed (JSON-normalised)."""
    identity = {
        "reward": spec.reward,
        "trainer": spec.trainer,
        "arch": spec.arch,
        "seed": spec.seed,
        "budget": spec.budget,
        "quirk_set": asdict(spec.quirk_set),
        "servo": spec.servo,
    }
    return json.loads(json.dumps(identity))


class _CurveCheckpoint(BaseCallback):
    """Evaluates (with ``play``), records and checkpoints at each pending tenth of the budget."""

    def __init__(self, spec: RunSpec, workdir: Path, curve: list[dict[str, float]],
                 play: Play) -> None:
        super().__init__()
        self.spec = spec
        self.play = play
        self.workdir = workdir
        self.curve = curve
        self.sim = SpiderSim(servo=spec.servo)
        done = curve[-1]["timesteps"] if curve else 0
        self.pending = [t for t in _thresholds(spec.budget) if t > done]

    def _on_step(self) -> bool:
        return True

    def episode(self) -> EpisodeRecord:
        """The evaluation episode of the current policy on ``self.sim``."""
        return self.play(self.model, self.spec.arch, self.sim)

    def _on_rollout_start(self) -> None:
        self._record_if_due()

    def _on_training_end(self) -> None:
        self._record_if_due()

    def _record_if_due(self) -> None:
        steps = self.model.num_timesteps
        if not self.pending or steps < self.pending[0]:
            return
        self.pending = [t for t in self.pending if t > steps]
        record = self.episode()
        self.curve.append({"timesteps": steps, **episodic_all(record)})
        write_atomic(self.workdir / MODEL_FILE, self.model.save)
        save_checkpoint(self.workdir / CHECKPOINT, _identity(self.spec),
                        _state(self.model, self.curve))


class _ProgressBar(BaseCallback):
    """A tqdm bar of timesteps and mean training-episode return, shown only on a terminal."""

    def __init__(self, total: int) -> None:
        super().__init__()
        self.total = total
        self.bar: tqdm | None = None

    def _on_training_start(self) -> None:
        self.bar = tqdm(
            total=self.total,
            initial=self.model.num_timesteps,
            unit="step",
            disable=None,
            dynamic_ncols=True,
        )

    def _on_step(self) -> bool:
        self.bar.update(self.training_env.num_envs)
        return True

    def _on_rollout_end(self) -> None:
        returns = [info["r"] for info in self.model.ep_info_buffer]
        if returns:
            self.bar.set_postfix(episode_return=f"{np.mean(returns):.3g}", refresh=False)

    def _on_training_end(self) -> None:
        self.bar.close()


def _random_states() -> dict[str, Any]:
    return {"python": random.getstate(), "numpy": np.random.get_state(),
            "torch": torch.get_rng_state()}


def _set_random_states(states: dict[str, Any]) -> None:
    random.setstate(states["python"])
    np.random.set_state(states["numpy"])
    torch.set_rng_state(states["torch"])


def _state(model: PPO, curve: list[dict[str, float]]) -> dict[str, Any]:
    """Everything :func:`_resume` needs to continue ``model``'s training exactly, checkpointed
    as the state of the run :func:`_identity` names (:mod:`cpgmlp.training.checkpoint`)."""
    archive = io.BytesIO()
    model.save(archive)
    return {"timesteps": model.num_timesteps, "curve": curve, "model": archive.getvalue(),
            "envs": model.get_env(), "random": _random_states()}


def _resume(spec: RunSpec, workdir: Path) -> tuple[PPO, list[dict[str, float]]] | None:
    """The checkpointed model (with its environments and random states restored) and curve in
    ``workdir``, if any: None if there is none, or if it could not be loaded and was set aside
    (:func:`~cpgmlp.training.checkpoint.load_checkpoint`); ``ValueError`` if it is of another
    run."""
    return load_checkpoint(workdir / CHECKPOINT, _identity(spec), _restored)


def _restored(state: Any) -> tuple[PPO, list[dict[str, float]]]:
    """The model (on its environments) and curve of the checkpointed ``state``, the random
    generators set from it."""
    model = PPO.load(io.BytesIO(state["model"]), env=state["envs"], device="cpu",
                     force_reset=False)
    curve = list(state["curve"])
    _set_random_states(state["random"])
    return model, curve


def train(spec: RunSpec, workdir: Path, progress: bool = False, *,
          make: Callable[[RunSpec], PPO] = make_model,
          play: Play = deterministic_episode) -> TrainingResult:
    """Train PPO for ``spec.budget`` timesteps, resuming ``workdir``'s checkpoint of ``spec``.

    ``make`` builds a fresh model; ``play`` plays its evaluation episode, at each curve point
    and at the end (:mod:`cpgmlp.training.trainers.ppo_cpg` passes its own, the open-loop CPG of θ).

    The champion is the final model; ``used`` is its timesteps, the budget rounded up to whole
    rollouts (8 x 256 = 2048 timesteps). SB3's logger writes nowhere (by default every
    ``learn`` makes an empty ``SB3-<time>`` folder in the temporary directory). Torch runs on
    one thread: the networks are tiny (intra-op threads cost more than they save), one thread
    keeps results bit-reproducible, and the cores go to parallel runs. This sets torch's
    process-wide thread count.
    """
    torch.set_num_threads(1)
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    resumed = _resume(spec, workdir)
    model, curve = resumed if resumed is not None else (make(spec), [])
    start = model.num_timesteps
    recorder = _CurveCheckpoint(spec, workdir, curve, play)
    callbacks: list[BaseCallback] = [recorder]
    if progress:
        callbacks.append(_ProgressBar(evaluation_points(spec.budget)[-1]))
    model.set_logger(Logger(folder=None, output_formats=[]))
    model.learn(
        total_timesteps=max(spec.budget - start, 0),
        callback=CallbackList(callbacks),
        reset_num_timesteps=resumed is None,
    )
    final = recorder.episode()
    return TrainingResult(
        champion=model,
        final_episode=final,
        curve=curve,
        used=model.num_timesteps,
        stop_reason="budget",
        extra={"resumed_from": start if resumed is not None else None},
        options={**asdict(HYPERPARAMETERS), "seed": spec.seed,
                 "policy": type(model.policy).__name__, "policy_kwargs": model.policy_kwargs},
    )


def save_champion(model: PPO, path: Path) -> None:
    model.save(path)


def load_policy(path: Path, arch: str) -> Controller:
    """The model saved at ``path`` as its deterministic controller."""
    return deterministic_policy(load_champion(path), arch)


def load_genome(path: Path, arch: str) -> np.ndarray:
    """The actor of the model saved at ``path`` as the genome of the MLP ``arch``
    (:func:`actor_genome`): its deterministic controller is ``architecture(arch).policy`` of it."""
    return actor_genome(load_champion(path), arch)


def replay(path: Path, arch: str, model: Any) -> EpisodeRecord:
    """The episode of the model saved at ``path``, on the env's simulation PPO trains on."""
    return rollout(load_policy(path, arch), SpiderSim(model))

