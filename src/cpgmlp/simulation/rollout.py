"""The evaluation engine: episodes of controllers or of fixed action sequences (docs/methods.md §2).

:func:`rollout` runs one episode on a :class:`~cpgmlp.simulation.physics.SpiderSim`;
:func:`rollout_many`
runs a population at once on a ``mujoco.batch.Batch`` thread pool, with identical results.
"""

from __future__ import annotations

from collections.abc import Callable

import mujoco
import mujoco.batch
import numpy as np

from cpgmlp.simulation.episode import (
    CONTROL_PERIOD,
    EPISODE_STEPS,
    FEET,
    NUM_HINGES,
    EpisodeRecord,
)
from cpgmlp.simulation.physics import SpiderSim, clip_action, observation, servo_targets

Controller = Callable[[np.ndarray], np.ndarray]
"""Maps an observation (8 hinge angles / (pi/2)) to an action in [-1, 1]^8."""


class _Recorder:
    """Preallocated rows of an episode record."""

    def __init__(self, steps: int) -> None:
        self.core_pos = np.empty((steps + 1, 3))
        self.action = np.zeros((steps + 1, NUM_HINGES))
        self.contact = np.empty(steps + 1)
        self.feet = np.empty((steps + 1, len(FEET), 3))

    def read(self, k: int, sim: SpiderSim) -> None:
        self.contact[k] = sim.read(self.core_pos[k], self.feet[k])

    def record(self) -> EpisodeRecord:
        time = np.arange(len(self.contact)) * CONTROL_PERIOD
        return EpisodeRecord(time, self.core_pos, self.action, self.contact, self.feet)


def rollout(
    policy: Controller | np.ndarray,
    sim: SpiderSim | None = None,
    steps: int = EPISODE_STEPS,
    each_substep: Callable[[mujoco.MjData], None] | None = None,
) -> EpisodeRecord:
    """Run one episode from spawn and return its record.

    Args:
        policy: a controller called with the observation before each step, or a fixed
            ``(steps, 8)`` action sequence (open loop).
        sim: the simulation to use (a new one with the default servo set if omitted).
        steps: control steps in the episode.
        each_substep: called with the data after every physics step (inspection only).
    """
    sim = sim if sim is not None else SpiderSim()
    actions = None if callable(policy) else _check_actions(policy, steps)
    recorder = _Recorder(steps)
    sim.reset()
    recorder.read(0, sim)
    for k in range(1, steps + 1):
        sim.step(actions[k - 1] if actions is not None else policy(sim.observation()),
                 each_substep)
        recorder.action[k] = sim.action
        recorder.read(k, sim)
    return recorder.record()


def _check_actions(actions: np.ndarray, steps: int) -> np.ndarray:
    actions = np.asarray(actions, dtype=float)
    if actions.shape != (steps, NUM_HINGES):
        raise ValueError(f"action sequence has shape {actions.shape}, expected ({steps}, 8)")
    if not np.isfinite(actions).all():
        bad = np.argwhere(~np.isfinite(actions))[0]
        raise ValueError(f"action sequence has a non-finite value at step {bad[0]}, hinge {bad[1]}")
    return actions


PopulationController = Callable[[np.ndarray], np.ndarray]
"""Maps a population's observations ``(P, 8)`` to its actions ``(P, 8)``."""


def rollout_many(
    policy: PopulationController | np.ndarray,
    population: int | None = None,
    model: mujoco.MjModel | None = None,
    workers: int = 1,
    steps: int = EPISODE_STEPS,
    contact: bool = True,
    spawn_offsets: np.ndarray | None = None,
) -> list[EpisodeRecord]:
    """One episode each for a population, stepped as one ``mujoco.batch.Batch``.

    Every simulation is bit-identical to :func:`rollout` of the same controller, for any
    number of ``workers`` (the batch's threads).

    Args:
        policy: a population controller (``population`` is then required), or open-loop action
            sequences ``(P, steps, 8)``.
        population: number of simulations for a closed-loop controller.
        model: the compiled spider model (default servo set if omitted).
        workers: threads stepping the batch.
        steps: control steps per episode.
        contact: whether to compute the contact term (only the gym reward reads it; it costs a
            copy of each simulation's MjData per step). Without it the records' ``contact`` is
            None, and the gym reward of such a record raises instead of reading 0.
        spawn_offsets: ``(P, nq)`` offsets added to each simulation's spawn ``qpos`` before
            the reset state is computed (``mj_forward``); None is the deterministic spawn.
    """
    if callable(policy):
        if population is None or population < 1:
            raise ValueError(f"a population controller needs population >= 1, got {population}")
        actions = None
    else:
        actions = np.asarray(policy, dtype=float)
        if actions.ndim != 3 or actions.shape[1:] != (steps, NUM_HINGES):
            raise ValueError(
                f"action sequences have shape {actions.shape}, expected (P, {steps}, 8)"
            )
        population = len(actions)
    if workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    sim = SpiderSim(model)
    batch = _PopulationBatch(sim, population, workers, contact)
    recorder = _PopulationRecorder(population, steps, contact)
    batch.reset(spawn_offsets)
    batch.read(recorder, 0)
    for k in range(1, steps + 1):
        action = actions[:, k - 1] if actions is not None else policy(batch.observation())
        clip_action(action, out=recorder.action[:, k])
        batch.step(recorder.action[:, k])
        batch.read(recorder, k)
    return recorder.records()


class _PopulationRecorder:
    """Preallocated rows of a population's episode records."""

    def __init__(self, population: int, steps: int, contact: bool) -> None:
        self.population = population
        self.core_pos = np.empty((population, steps + 1, 3))
        self.action = np.zeros((population, steps + 1, NUM_HINGES))
        self.contact = np.empty((population, steps + 1)) if contact else None
        self.feet = np.empty((population, steps + 1, len(FEET), 3))

    def records(self) -> list[EpisodeRecord]:
        time = np.arange(self.core_pos.shape[1]) * CONTROL_PERIOD
        return [
            EpisodeRecord(time, self.core_pos[i], self.action[i],
                          None if self.contact is None else self.contact[i], self.feet[i])
            for i in range(self.population)
        ]


class _PopulationBatch:
    """A persistent batch of spider simulations read like :class:`SpiderSim`.

    ``mujoco.batch`` does not run ``mj_rnePostConstraint``; the contact term is computed per
    simulation from a copy of its MjData (``get_data``), exactly as :class:`SpiderSim` does.
    """

    def __init__(self, sim: SpiderSim, population: int, workers: int, contact: bool) -> None:
        self.sim = sim
        self.contact = contact
        self.batch = mujoco.batch.Batch(sim.model, nsim=population, nthread=workers,
                                        persistent=True)
        self._ctrl = self.batch.bind("ctrl")
        self._qpos = self.batch.bind("qpos")
        self._xpos = self.batch.bind("xpos")
        self._site_xpos = self.batch.bind("site_xpos")

    def reset(self, spawn_offsets: np.ndarray | None = None) -> None:
        self.batch.reset()
        if spawn_offsets is not None:
            offsets = np.asarray(spawn_offsets, dtype=float)
            if offsets.shape != self._qpos.shape:
                raise ValueError(f"spawn offsets have shape {offsets.shape}, expected "
                                 f"{self._qpos.shape}")
            self._qpos += offsets
            self.batch.forward()

    def step(self, action: np.ndarray) -> None:
        self._ctrl[:, self.sim.actuators] = servo_targets(action)
        self.batch.step(nstep=self.sim.substeps)

    def observation(self) -> np.ndarray:
        return observation(self._qpos[:, self.sim.qpos_index])

    def read(self, recorder: _PopulationRecorder, k: int) -> None:
        recorder.core_pos[:, k] = self._xpos[:, self.sim.core]
        recorder.feet[:, k] = self._site_xpos[:, self.sim.feet]
        if not self.contact:
            return
        data = self.sim.data
        for i in range(self.batch.nsim):
            self.batch.get_data(i, data)
            mujoco.mj_rnePostConstraint(self.sim.model, data)
            recorder.contact[i, k] = self.sim.contact()
