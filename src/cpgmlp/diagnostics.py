"""Physics checks of an episode: MuJoCo's warnings, and motion no servo-driven gait can make.

A simulation that blows up raises MuJoCo warnings (``data.warning``: bad qacc, ...). An exploit of
the contact model raises none: a gait that drives legs through each other or through the floor
can push the robot faster and higher than its servos could. :func:`inspect` replays an episode
one physics step at a time and measures what betrays both; :data:`BOUNDS` are the limits a real
gait stays within (see ``docs/methods.md``, "Physics checks", for how they were chosen), and
:func:`flags` names every one an episode exceeds.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from cpgmlp.episode import CONTROL_PERIOD, EpisodeRecord
from cpgmlp.physics import SpiderSim
from cpgmlp.rewards import REWARDS, non_finite_terms
from cpgmlp.rollout import Controller, rollout

WARNINGS = {int(getattr(mujoco.mjtWarning, name)): name.removeprefix("mjWARN_").lower()
            for name in dir(mujoco.mjtWarning) if name.startswith("mjWARN_")}
"""MuJoCo's warning kinds by index: ``badqacc``, ``contactfull``, ..."""


@dataclass(frozen=True)
class Bounds:
    """Limits of a real gait of the spider45 over a 10 s episode."""

    penetration_m: float
    """Deepest contact penetration at any physics step."""
    core_height_m: float
    """Highest core-origin height at any physics step (the core rests at 0.075)."""
    step_speed_m_s: float
    """Fastest horizontal core speed over one control step (0.05 s)."""
    mean_speed_m_s: float
    """Net horizontal displacement over the episode's duration."""


BOUNDS = Bounds(penetration_m=0.04, core_height_m=0.3, step_speed_m_s=3.0, mean_speed_m_s=1.5)


class _Inspector:
    """Called after every physics step: tracks penetration, self-contacts and core height."""

    def __init__(self, sim: SpiderSim) -> None:
        model = sim.model
        self.core = sim.core
        self.robot_geom = model.geom_bodyid != model.body("floor").id
        self.penetration = 0.0
        self.self_contacts = 0
        self.core_height = -np.inf

    def __call__(self, data: mujoco.MjData) -> None:
        self.core_height = max(self.core_height, float(data.xpos[self.core, 2]))
        ncon = data.ncon
        if ncon == 0:
            return
        contacts = data.contact
        self.penetration = max(self.penetration, float(-contacts.dist[:ncon].min()))
        geoms = contacts.geom[:ncon]
        mutual = self.robot_geom[geoms[:, 0]] & self.robot_geom[geoms[:, 1]]
        self.self_contacts = max(self.self_contacts, int(mutual.sum()))


def inspect(policy: Controller | np.ndarray,
            sim: SpiderSim) -> tuple[EpisodeRecord, dict[str, Any]]:
    """Replay one episode of ``policy`` (as :func:`cpgmlp.rollout.rollout`, bit for bit) and
    return its record with its physics checks: MuJoCo's warnings by kind, the deepest
    penetration, the most simultaneous contacts between robot geoms, the core's highest point,
    its fastest and mean horizontal speed, the non-finite reward terms per reward, and the
    :func:`flags` these raise."""
    inspector = _Inspector(sim)
    record = rollout(policy, sim, each_substep=inspector)
    horizontal = np.asarray(record.core_pos, dtype=np.float64)[:, :2]
    with np.errstate(invalid="ignore"):
        step_speed = np.linalg.norm(np.diff(horizontal, axis=0), axis=1) / CONTROL_PERIOD
        mean_speed = float(np.linalg.norm(horizontal[-1] - horizontal[0]) / record.duration)
    checks: dict[str, Any] = {
        "mujoco_warnings": {name: int(sim.data.warning[index].number)
                            for index, name in WARNINGS.items()
                            if sim.data.warning[index].number},
        "max_penetration_m": inspector.penetration,
        "max_self_contacts": inspector.self_contacts,
        "max_core_height_m": inspector.core_height,
        "max_step_speed_m_s": float(np.nanmax(step_speed)) if np.isfinite(step_speed).any()
        else float("nan"),
        "mean_speed_m_s": mean_speed,
        "non_finite_terms": {reward: non_finite_terms(reward, record) for reward in REWARDS},
    }
    checks["flags"] = flags(checks)
    return record, checks


def flags(checks: dict[str, Any], bounds: Bounds = BOUNDS) -> list[str]:
    """The names of the checks an episode fails; empty for a physically plausible episode."""
    raised = [f"mujoco-{name}" for name in checks["mujoco_warnings"]]
    limits = (("penetration", "max_penetration_m", bounds.penetration_m),
              ("core-height", "max_core_height_m", bounds.core_height_m),
              ("step-speed", "max_step_speed_m_s", bounds.step_speed_m_s),
              ("mean-speed", "mean_speed_m_s", bounds.mean_speed_m_s))
    for name, key, limit in limits:
        value = checks[key]
        if not np.isfinite(value) or value > limit:
            raised.append(name)
    if any(checks["non_finite_terms"].values()):
        raised.append("non-finite")
    return raised
