"""Physics checks of an episode: MuJoCo's warnings, and motion no servo-driven gait can make.

A simulation that blows up raises MuJoCo warnings (``data.warning``: bad qacc, ...). An exploit of
the contact model raises none: a gait that drives legs through each other or through the floor
can push the robot faster and higher than its servos could, and a champion may not walk on its
feet at all but on its side or its back. :func:`checked_rollout` replays an episode one physics
step at a time and measures what betrays all three; :data:`BOUNDS` are the limits a real gait
stays within (see ``docs/methods.md``, "Physics checks", for how they were chosen), and
:func:`flags` names every one an episode exceeds. :func:`tilted_rollout` and :func:`with_tilt`
add the tilt, the one check a single replay gives, to checks stored before it existed.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from cpgmlp.simulation.episode import CONTROL_PERIOD, EpisodeRecord
from cpgmlp.simulation.physics import SpiderSim
from cpgmlp.simulation.rewards import REWARDS, episodic, episodic_all, non_finite_terms
from cpgmlp.simulation.rollout import Controller, rollout
from cpgmlp.training.atomic import placed_after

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
    tilt_deg: float
    """Largest angle between the core's up axis and the vertical at any physics step (0 upright,
    90 on its side, 180 on its back)."""
    step_speed_m_s: float
    """Fastest horizontal core speed over one control step (0.05 s)."""
    mean_speed_m_s: float
    """Net horizontal displacement over the episode's duration."""
    self_contact_pairs: int
    """Most pairs of robot geoms touching each other at one physics step."""
    timestep_retention: float
    """Smallest share of its R_s a champion keeps when replayed with a finer physics timestep
    (:data:`REFINEMENTS`), for a champion that moves at least :attr:`retention_min_speed_m_s`."""
    retention_min_speed_m_s: float


BOUNDS = Bounds(penetration_m=0.04, core_height_m=0.3, tilt_deg=90.0, step_speed_m_s=3.0,
                mean_speed_m_s=1.5, self_contact_pairs=52, timestep_retention=0.5,
                retention_min_speed_m_s=0.1)
"""docs/methods.md §10 derives each bound from the robot's geometry and servos."""

REFINEMENTS = (2, 4)
"""The champion's episode is replayed with the physics timestep divided by each of these, on
the same 20 Hz control schedule (50 and 100 physics steps per control step)."""


class _Tilt:
    """Called after every physics step: tracks the core's largest tilt."""

    def __init__(self, core: int) -> None:
        self.core = core
        self.lowest_up = 1.0
        """The smallest vertical component of the core's up axis (its z axis) so far."""

    def __call__(self, data: mujoco.MjData) -> None:
        self.lowest_up = float(np.minimum(self.lowest_up, data.xmat[self.core, 8]))  # NaN stays

    @property
    def degrees(self) -> float:
        return float(np.degrees(np.arccos(np.clip(self.lowest_up, -1.0, 1.0))))


class _Inspector:
    """Called after every physics step: tracks penetration, self-contacts, core height and
    tilt."""

    def __init__(self, sim: SpiderSim) -> None:
        model = sim.model
        self.core = sim.core
        self.robot_geom = model.geom_bodyid != model.body("floor").id
        self.penetration = 0.0
        self.self_contacts = 0
        self.self_contact_pairs = 0
        self.core_height = -np.inf
        self.tilt = _Tilt(sim.core)

    def __call__(self, data: mujoco.MjData) -> None:
        self.core_height = max(self.core_height, float(data.xpos[self.core, 2]))
        self.tilt(data)
        ncon = data.ncon
        if ncon == 0:
            return
        contacts = data.contact
        self.penetration = max(self.penetration, float(-contacts.dist[:ncon].min()))
        geoms = contacts.geom[:ncon]
        mutual = self.robot_geom[geoms[:, 0]] & self.robot_geom[geoms[:, 1]]
        count = int(mutual.sum())
        if count:
            self.self_contacts = max(self.self_contacts, count)
            pairs = len(np.unique(np.sort(geoms[mutual], axis=1), axis=0))
            self.self_contact_pairs = max(self.self_contact_pairs, pairs)


def checked_rollout(policy: Controller | np.ndarray,
                    sim: SpiderSim) -> tuple[EpisodeRecord, dict[str, Any]]:
    """Replay one episode of ``policy`` (as :func:`cpgmlp.simulation.rollout.rollout`, bit for bit)
    and
    return its episode with its physics checks: MuJoCo's warnings by kind, the deepest
    penetration, the most simultaneous contacts (points and geom pairs) between robot geoms,
    the core's highest point and largest tilt, its fastest and mean horizontal speed, the
    non-finite reward terms per reward, the episode's metrics replayed with finer timesteps
    (:func:`refined_replays`) and the :func:`flags` these raise."""
    inspector = _Inspector(sim)
    episode = rollout(policy, sim, each_substep=inspector)
    horizontal = np.asarray(episode.core_pos, dtype=np.float64)[:, :2]
    with np.errstate(invalid="ignore"):
        step_speed = np.linalg.norm(np.diff(horizontal, axis=0), axis=1) / CONTROL_PERIOD
        mean_speed = float(np.linalg.norm(horizontal[-1] - horizontal[0]) / episode.duration)
    checks: dict[str, Any] = {
        "mujoco_warnings": {name: int(sim.data.warning[index].number)
                            for index, name in WARNINGS.items()
                            if sim.data.warning[index].number},
        "max_penetration_m": inspector.penetration,
        "max_self_contacts": inspector.self_contacts,
        "max_self_contact_pairs": inspector.self_contact_pairs,
        "max_core_height_m": inspector.core_height,
        "max_tilt_deg": inspector.tilt.degrees,
        "max_step_speed_m_s": float(np.nanmax(step_speed)) if np.isfinite(step_speed).any()
        else float("nan"),
        "mean_speed_m_s": mean_speed,
        "non_finite_terms": {reward: non_finite_terms(reward, episode) for reward in REWARDS},
        "refined_timestep": refined_replays(policy, sim.model),
    }
    checks["timestep_retention"] = timestep_retention(episodic("speed", episode),
                                                      checks["refined_timestep"])
    checks["flags"] = flags(checks)
    return episode, checks


def tilted_rollout(policy: Controller | np.ndarray,
                   sim: SpiderSim) -> tuple[EpisodeRecord, float]:
    """Replay one episode of ``policy`` (as :func:`cpgmlp.simulation.rollout.rollout`, bit for bit)
    and
    return it with the core's largest tilt in degrees (``max_tilt_deg`` of
    :func:`checked_rollout`), without the other checks' finer-timestep replays."""
    tilt = _Tilt(sim.core)
    return rollout(policy, sim, each_substep=tilt), tilt.degrees


def with_tilt(checks: dict[str, Any], tilt_deg: float,
              bounds: Bounds = BOUNDS) -> dict[str, Any]:
    """Stored ``checks`` with ``max_tilt_deg`` added after the core height and its flag raised
    if it exceeds the bound, every other value kept. ``ValueError`` if the stored flags are not
    those this version's bounds give to the stored values: such checks are rewritten whole
    (``cpgmlp check --write``), not completed."""
    added = placed_after(checks, "max_core_height_m", "max_tilt_deg", tilt_deg)
    try:
        raised = flags(added, bounds)
    except KeyError as missing:
        raise ValueError(f"the stored physics checks lack {missing}: rewrite them whole "
                         "(cpgmlp check --write)") from None
    if _without_tilt(raised) != _without_tilt(checks["flags"]):
        raise ValueError(f"the stored physics flags {checks['flags']} are not those of this "
                         f"version's bounds ({raised}): rewrite the checks whole "
                         "(cpgmlp check --write)")
    return {**added, "flags": raised}


def _without_tilt(raised: list[str]) -> list[str]:
    return [flag for flag in raised if flag != "tilt"]


def refined_replays(policy: Controller | np.ndarray,
                    model: mujoco.MjModel) -> dict[str, dict[str, float]]:
    """The metrics of ``policy``'s episode replayed with the physics timestep of ``model``
    divided by each of :data:`REFINEMENTS`, on the same control schedule: ``{"dt/2": {speed,
    gym, kernels}, "dt/4": ...}``. A gait keeps roughly its metrics; an exploit of the
    integrator or of the contact model loses them."""
    replays = {}
    for factor in REFINEMENTS:
        refined = copy.deepcopy(model)
        refined.opt.timestep = model.opt.timestep / factor
        replays[f"dt/{factor}"] = episodic_all(rollout(policy, SpiderSim(refined)))
    return replays


def timestep_retention(speed: float, replays: dict[str, dict[str, float]]) -> float | None:
    """The smallest share of ``speed`` (R_s) kept by the finer-timestep ``replays``; None for
    an episode slower than :attr:`Bounds.retention_min_speed_m_s`, whose share means nothing."""
    if not speed >= BOUNDS.retention_min_speed_m_s:
        return None
    return min(replay["speed"] for replay in replays.values()) / speed


def flags(checks: dict[str, Any], bounds: Bounds = BOUNDS) -> list[str]:
    """The names of the checks an episode fails; empty for a physically plausible episode."""
    raised = [f"mujoco-{name}" for name in checks["mujoco_warnings"]]
    limits = (("penetration", "max_penetration_m", bounds.penetration_m),
              ("core-height", "max_core_height_m", bounds.core_height_m),
              ("tilt", "max_tilt_deg", bounds.tilt_deg),
              ("step-speed", "max_step_speed_m_s", bounds.step_speed_m_s),
              ("mean-speed", "mean_speed_m_s", bounds.mean_speed_m_s))
    for name, key, limit in limits:
        value = checks[key]
        if not np.isfinite(value) or value > limit:
            raised.append(name)
    if checks["max_self_contact_pairs"] > bounds.self_contact_pairs:
        raised.append("self-contacts")
    retention = checks["timestep_retention"]
    if retention is not None and not retention >= bounds.timestep_retention:
        raised.append("timestep")
    if any(checks["non_finite_terms"].values()):
        raised.append("non-finite")
    return raised
