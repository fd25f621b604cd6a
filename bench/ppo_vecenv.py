"""PPO throughput: rollout collection, DummyVecEnv vs a ``mujoco.batch.Batch`` VecEnv; training.

    python bench/ppo_vecenv.py [--rollouts N] [--threads 1 2] [--train-budget T] [--repeats R]
                               [--archs mlp-2-64 mlp-0-0] [--json]

1. Collection: timesteps/s of SB3's ``collect_rollouts`` (8 envs x 256 steps, policy mlp-2-64,
   torch on 1 thread) on the trainer's ``DummyVecEnv`` and on a prototype VecEnv whose 8
   simulations step as one persistent ``Batch`` on ``--threads`` threads. The VecEnvs take turns
   rollout by rollout (so the machine's load hits all alike); each batch rollout must equal the
   dummy's (same seed: observations, actions, rewards, episode starts). Best of N rollouts, per
   wall-clock second and per CPU second (the cost in a grid whose cores all run jobs).
2. Training: timesteps/s of ``PPO.learn`` (collection and updates) with the trainer's own model,
   1 torch thread, per architecture, on ``DummyVecEnv`` and on the 1-thread batch VecEnv (which
   must end with the same policy), and the CPU-hours a 2,000,000-step run takes.
"""

from __future__ import annotations

import argparse
import functools
import json
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from typing import Any

import mujoco
import mujoco.batch
import numpy as np
import torch
from stable_baselines3.common.vec_env import DummyVecEnv

from cpgmlp.episode import SUBSTEPS
from cpgmlp.physics import ACTION_SCALE, SpiderSim
from cpgmlp.profiles import profile
from cpgmlp.robot import hinge_names
from cpgmlp.trainers.base import DEFAULT_BUDGETS, RunSpec
from cpgmlp.trainers.ppo import HYPERPARAMETERS, make_env, make_model

PAPER_BUDGET = DEFAULT_BUDGETS["ppo"]


class BatchVecEnv(DummyVecEnv):
    """The trainer's environments with their physics stepped as one persistent ``Batch``.

    Each environment keeps its own reward logic and ``MjData``; its simulation's ``step`` is
    replaced by a copy of the batch row (``get_data``) followed by ``mj_rnePostConstraint``,
    which ``Batch`` does not run. Reset environments reset their batch row.
    """

    def __init__(self, base: DummyVecEnv, nthread: int) -> None:
        super().__init__([functools.partial(lambda env: env, env) for env in base.envs])
        self.sims: list[SpiderSim] = [env.unwrapped.sim for env in self.envs]
        model = self.sims[0].model
        self.batch = mujoco.batch.Batch(model, self.num_envs, nthread=nthread, persistent=True)
        self.ctrl = self.batch.bind("ctrl")
        self.actuators = np.array([model.actuator(name).id for name in hinge_names()])
        for index, sim in enumerate(self.sims):
            sim.step = functools.partial(self._fetch, index)

    def _fetch(self, index: int, action: np.ndarray) -> None:
        sim = self.sims[index]
        self.batch.get_data(index, sim.data)
        mujoco.mj_rnePostConstraint(sim.model, sim.data)

    def reset(self) -> Any:
        observations = super().reset()
        self.batch.reset()
        return observations

    def step_wait(self) -> Any:
        applied = np.clip(np.asarray(self.actions, dtype=float), -1.0, 1.0)
        self.ctrl[:, self.actuators] = applied * ACTION_SCALE
        self.batch.step(nstep=SUBSTEPS)
        observations, rewards, dones, infos = super().step_wait()
        if dones.any():
            self.batch.reset(ids=np.flatnonzero(dones))
        return observations, rewards, dones, infos


def _spec(arch: str, budget: int) -> RunSpec:
    return RunSpec("gym", "ppo", arch, seed=1, budget=budget, profile=profile("paper"))


class _Collector:
    """A seeded PPO model collecting rollouts on ``env`` with its own torch random stream."""

    def __init__(self, env: DummyVecEnv) -> None:
        spec = _spec("mlp-2-64", HYPERPARAMETERS.rollout_size)
        self.model = make_model(spec)
        self.model.set_env(env)
        self.model.set_random_seed(spec.seed)
        _, self.callback = self.model._setup_learn(total_timesteps=10**9, callback=None)
        self.callback.on_training_start(locals(), globals())
        self.rng = torch.get_rng_state()

    def collect(self) -> dict[str, np.ndarray]:
        """One rollout (the policy is never updated); its buffer's contents."""
        torch.set_rng_state(self.rng)
        buffer = self.model.rollout_buffer
        self.model.collect_rollouts(
            self.model.env, self.callback, buffer, n_rollout_steps=HYPERPARAMETERS.n_steps
        )
        self.rng = torch.get_rng_state()
        return {
            name: getattr(buffer, name).copy()
            for name in ("observations", "actions", "rewards", "episode_starts")
        }


@dataclass
class Rate:
    """Best-of-N timesteps per wall-clock second and per CPU second (all threads)."""

    wall: float
    cpu: float


def _best(timesteps: int, times: list[tuple[float, float]]) -> Rate:
    return Rate(timesteps / min(w for w, _ in times), timesteps / min(c for _, c in times))


def _timed(run: Callable[[], Any]) -> tuple[Any, tuple[float, float]]:
    wall, cpu = time.perf_counter(), time.process_time()
    result = run()
    return result, (time.perf_counter() - wall, time.process_time() - cpu)


def collection_rates(rollouts: int, threads: list[int]) -> dict[str, Rate]:
    """Collection rates per VecEnv, measured rollout by rollout in turn (the machine's load
    then hits all alike); every batch VecEnv's rollouts must equal the dummy's."""
    factories: dict[str, Callable[[], DummyVecEnv]] = {"dummy": _dummy}
    for nthread in threads:
        factories[f"batch_{nthread}thread"] = functools.partial(_batch, nthread)
    collectors = {name: _Collector(factory()) for name, factory in factories.items()}
    times: dict[str, list[tuple[float, float]]] = {name: [] for name in collectors}
    for _ in range(rollouts):
        reference = None
        for name, collector in collectors.items():
            buffers, elapsed = _timed(collector.collect)
            times[name].append(elapsed)
            reference = reference or buffers
            for field, values in reference.items():
                if not np.array_equal(buffers[field], values):
                    raise AssertionError(f"{name} differs from DummyVecEnv in {field}")
    return {name: _best(HYPERPARAMETERS.rollout_size, t) for name, t in times.items()}


def _dummy() -> DummyVecEnv:
    return make_env(_spec("mlp-2-64", 1))


def _batch(nthread: int) -> DummyVecEnv:
    return BatchVecEnv(_dummy(), nthread)


def training_rates(arch: str, budget: int, repeats: int) -> dict[str, Rate]:
    """``learn`` rates for ``arch`` on DummyVecEnv and on a 1-thread batch VecEnv, taking turns;
    both must end with the same policy parameters."""
    factories = {"dummy": _dummy, "batch_1thread": functools.partial(_batch, 1)}
    times: dict[str, list[tuple[float, float]]] = {name: [] for name in factories}
    for _ in range(repeats):
        final = {}
        for name, factory in factories.items():
            model = make_model(_spec(arch, budget))
            model.set_env(factory())
            model.set_random_seed(1)
            _, elapsed = _timed(functools.partial(model.learn, total_timesteps=budget))
            times[name].append(elapsed)
            final[name] = [p.detach().clone() for p in model.policy.parameters()]
        if not all(map(torch.equal, final["dummy"], final["batch_1thread"])):
            raise AssertionError(f"{arch}: batch training differs from DummyVecEnv's")
    return {name: _best(budget, t) for name, t in times.items()}


def _print_rates(rates: dict[str, Rate], hours: bool = False) -> None:
    dummy = rates["dummy"]
    for name, rate in rates.items():
        line = (
            f"  {name:14s} {rate.wall:7,.0f} timesteps/s wall ({rate.wall / dummy.wall:.2f}x)"
            f"  {rate.cpu:7,.0f} per CPU-s ({rate.cpu / dummy.cpu:.2f}x)"
        )
        if hours:
            line += f"  {PAPER_BUDGET / rate.cpu / 3600:.2f} CPU-h per 2M-step run"
        print(line)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rollouts", type=int, default=10, help="rollouts of 2048 per VecEnv")
    parser.add_argument(
        "--threads", type=int, nargs="+", default=[1, 2], help="Batch thread counts to try"
    )
    parser.add_argument("--train-budget", type=int, default=8192, help="timesteps per training")
    parser.add_argument("--repeats", type=int, default=3, help="trainings per architecture")
    parser.add_argument("--archs", nargs="+", default=["mlp-2-64", "mlp-0-0"])
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    torch.set_num_threads(1)
    make_model(_spec("mlp-0-0", 1))  # warm-up: torch's first optimizer imports its compiler
    collection = collection_rates(args.rollouts, args.threads)
    training = {arch: training_rates(arch, args.train_budget, args.repeats) for arch in args.archs}
    if args.json:
        as_dicts = {name: asdict(rate) for name, rate in collection.items()}
        trained = {a: {n: asdict(r) for n, r in rates.items()} for a, rates in training.items()}
        print(json.dumps({"collection": as_dicts, "training": trained}))
        return
    print(f"rollout collection (mlp-2-64, 8 envs x 256 steps, best of {args.rollouts} rollouts;")
    print("every batch rollout bit-identical to DummyVecEnv's):")
    _print_rates(collection)
    for arch, rates in training.items():
        print(
            f"training {arch} (collection + updates, 1 torch thread, {args.train_budget}"
            f" timesteps, best of {args.repeats}; same final policy on both):"
        )
        _print_rates(rates, hours=True)


if __name__ == "__main__":
    main()
