"""The three rewards of docs/methods.md §3 and the reward quirks of docs/methods.md §8.

Every reward is a pure function of an :class:`~cpgmlp.simulation.episode.EpisodeRecord`:
``step_terms`` gives
the weighted terms of the step reward of each control step ``k = 1..n``, ``step_rewards`` their sum,
``episodic`` the episode's value. Velocities are finite differences of the core position over one
control period. :class:`StepRewardQuirks` turns the true step reward into the one the environment
returns under the quirk switches (named in :mod:`cpgmlp.simulation.quirks`).
"""

from __future__ import annotations

import warnings
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from cpgmlp.simulation.episode import CONTROL_PERIOD, EpisodeRecord
from cpgmlp.simulation.quirks import check_quirks

REWARDS = ("speed", "gym", "kernels")
"""Reward names: R_s, R_g, R_k."""
SCALE = {"speed": 0.1, "gym": 20.0, "kernels": 1.0}
"""The smallest size of an episodic value that a share is taken of: 0.1 m/s of R_s, the R_g of
walking at 0.1 m/s for 10 s (200 steps of 0.1 m/s), a twentieth of R_k's maximum of 20; so a
slow, still or negative value gets a tolerance too (docs/methods.md §10.4)."""
SHARE = 0.8
"""Two episodic values agree when they differ by at most 1 − SHARE (20 %) of the first's size
(:func:`tolerance`)."""


def tolerance(reward: str, value: float) -> float:
    """How far from ``value`` (an episodic value of ``reward``) another may lie and still agree
    with it: 20 % of its size, or of the metric's :data:`SCALE` if that is larger."""
    return (1 - SHARE) * max(abs(value), SCALE[reward])


@dataclass(frozen=True)
class GymConstants:
    """Weights of R_g = forward·v_x - control·C - contact·F and its non-finite penalty."""

    forward: float = 1.0
    control: float = 0.5
    contact: float = 5e-4
    action_change_scale: float = 0.5
    """C = Σ_i (action_change_scale · |a_k,i - a_{k-1,i}|)²."""
    penalty_vx: float = -100.0
    penalty_control: float = 100.0
    penalty_contact: float = 100.0
    """Raw terms (v_x, C, F) substituted when a step is non-finite: step reward -150.05."""


GYM = GymConstants()


@dataclass(frozen=True)
class Kernel:
    """A weighted Gaussian kernel ``weight · exp(-sharpness · (value - target)²)``."""

    weight: float
    target: float
    sharpness: float

    def __call__(self, value: np.ndarray | float) -> np.ndarray:
        """The weighted kernel of ``value`` (elementwise)."""
        deviation = np.asarray(value, dtype=np.float64) - self.target
        return self.weight * np.exp(-self.sharpness * deviation**2)


KERNELS: Mapping[str, Kernel] = MappingProxyType(
    {
        "vx": Kernel(weight=0.625, target=0.5, sharpness=25.0),
        "vy": Kernel(weight=0.125, target=0.0, sharpness=5.0),
        "vz": Kernel(weight=0.125, target=0.0, sharpness=5.0),
        "z": Kernel(weight=0.125, target=0.2, sharpness=2000.0),
    }
)
"""The R_k terms in order; "vy" is applied to |v_y|, "z" to the core height."""


def check_reward(name: str) -> str:
    """Return ``name`` if it is a reward name, else raise ``ValueError``."""
    if name not in REWARDS:
        raise ValueError(f"unknown reward {name!r}; valid rewards: {', '.join(REWARDS)}")
    return name


def needs_contact(reward: str) -> bool:
    """Whether ``reward`` reads the episode's contact term F (only R_g does)."""
    return check_reward(reward) == "gym"


def _velocities(record: EpisodeRecord) -> np.ndarray:
    """``(n, 3)`` core velocities of steps 1..n."""
    pos = np.asarray(record.core_pos, dtype=np.float64)
    return np.diff(pos, axis=0) / CONTROL_PERIOD


def _steps_text(indices: np.ndarray, first_step: int) -> str:
    """Human-readable list of the step numbers at positions ``indices``."""
    steps = [str(int(i) + first_step) for i in indices]
    if len(steps) == 1:
        return f"step {steps[0]}"
    shown = ", ".join(steps[:5])
    return f"steps {shown}" + (f", … ({len(steps)} in all)" if len(steps) > 5 else "")


class MissingContactError(ValueError):
    """R_g asked of an episode recorded without the contact term."""


def _zero_non_finite(reward: str, terms: dict[str, np.ndarray], first_step: int) -> None:
    """Set non-finite terms to 0 in place, warning with the affected steps."""
    bad = np.zeros(len(next(iter(terms.values()))), dtype=bool)
    for values in terms.values():
        bad |= ~np.isfinite(values)
    if bad.any():
        for values in terms.values():
            values[~np.isfinite(values)] = 0.0
        where = _steps_text(np.flatnonzero(bad), first_step)
        warnings.warn(
            f"{reward} reward: non-finite term at {where} set to 0", RuntimeWarning, stacklevel=3
        )


def _speed_raw(record: EpisodeRecord) -> dict[str, np.ndarray]:
    x = np.asarray(record.core_pos, dtype=np.float64)[:, 0]
    return {"forward": np.diff(x)}


def _gym_raw(record: EpisodeRecord) -> dict[str, np.ndarray]:
    """Unweighted v_x, C and F of each step."""
    if record.contact is None:
        raise MissingContactError(
            "the gym reward needs the contact term, and this episode was recorded without it "
            "(rollout_many(..., contact=False))"
        )
    vx = _velocities(record)[:, 0]
    action = np.asarray(record.action, dtype=np.float64)
    change = np.sum((GYM.action_change_scale * np.abs(np.diff(action, axis=0))) ** 2, axis=1)
    return {"forward": vx, "control": change,
            "contact": np.array(record.contact[1:], dtype=np.float64)}


def _kernel_inputs(velocity: np.ndarray, z: np.ndarray) -> dict[str, np.ndarray]:
    """The value each kernel of ``KERNELS`` is applied to."""
    return {"vx": velocity[..., 0], "vy": np.abs(velocity[..., 1]), "vz": velocity[..., 2], "z": z}


def _kernels_raw(record: EpisodeRecord) -> dict[str, np.ndarray]:
    z = np.asarray(record.core_pos, dtype=np.float64)[1:, 2]
    inputs = _kernel_inputs(_velocities(record), z)
    return {name: kernel(inputs[name]) for name, kernel in KERNELS.items()}


_RAW = {"speed": _speed_raw, "gym": _gym_raw, "kernels": _kernels_raw}


def _raw_terms(reward: str, record: EpisodeRecord) -> dict[str, np.ndarray]:
    """The terms of each step before non-finite values are replaced."""
    with np.errstate(invalid="ignore", over="ignore"):
        return _RAW[check_reward(reward)](record)


def _gym_terms(terms: dict[str, np.ndarray], first_step: int) -> dict[str, np.ndarray]:
    """Weighted R_g terms: a non-finite contact term alone becomes 0, a step whose v_x or C is
    still non-finite gets the penalty terms."""
    vx, change, contact = terms["forward"], terms["control"], terms["contact"]
    contact[~np.isfinite(contact)] = 0.0
    bad = ~(np.isfinite(vx) & np.isfinite(change))
    if bad.any():
        vx[bad] = GYM.penalty_vx
        change[bad] = GYM.penalty_control
        contact[bad] = GYM.penalty_contact
        where = _steps_text(np.flatnonzero(bad), first_step)
        warnings.warn(
            f"gym reward: non-finite term at {where}; using the penalty step reward",
            RuntimeWarning,
            stacklevel=3,
        )
    return {
        "forward": GYM.forward * vx,
        "control": -GYM.control * change,
        "contact": -GYM.contact * contact,
    }


def non_finite_terms(reward: str, record: EpisodeRecord) -> int:
    """How many of the reward's step terms in ``record`` are non-finite (and so replaced by 0 or
    by the gym penalty in :func:`step_terms`)."""
    return int(sum(np.count_nonzero(~np.isfinite(values))
                   for values in _raw_terms(reward, record).values()))


def step_terms(reward: str, record: EpisodeRecord, *, first_step: int = 1) -> dict[str, np.ndarray]:
    """Weighted terms of the step reward of every step ``k = 1..n``, each of shape ``(n,)``.

    - speed: ``forward`` = x_k - x_{k-1} (m).
    - gym: ``forward`` = v_x, ``control`` = -0.5·C, ``contact`` = -5e-4·F_k. A non-finite contact
      term alone is set to 0 silently; a step whose v_x or C is still non-finite gets the raw terms
      v_x = -100, C = 100, F = 100 (step reward -150.05) and a ``RuntimeWarning``.
    - kernels: ``vx``, ``vy``, ``vz``, ``z`` per ``KERNELS``.

    The released code defines no penalty for speed and kernels: here a non-finite term is set to
    0 with a ``RuntimeWarning``. Warnings name steps counted from ``first_step`` (the number of the
    record's first step, for a transition cut from a longer episode). Never raises on bad physics.
    """
    terms = _raw_terms(reward, record)
    if reward == "gym":
        return _gym_terms(terms, first_step)
    _zero_non_finite(reward, terms, first_step)
    return terms


def step_rewards(reward: str, record: EpisodeRecord, *, first_step: int = 1) -> np.ndarray:
    """Step rewards of steps ``1..n``: the terms of ``step_terms`` added in their order."""
    terms = iter(step_terms(reward, record, first_step=first_step).values())
    total = next(terms).copy()
    for values in terms:
        total += values
    return total


def episodic(reward: str, record: EpisodeRecord) -> float:
    """Episodic value: speed (x_n - x_0)/T in m/s, gym Σ step rewards, kernels Σ step rewards / T.

    ``T`` is the record's duration. If speed's displacement is non-finite, the sum of its
    (zeroed, warned) step rewards over ``T`` is used instead.
    """
    check_reward(reward)
    if record.steps < 1:
        raise ValueError(f"episodic {reward} reward needs at least one control step, got 0")
    if reward == "speed":
        x = np.asarray(record.core_pos, dtype=np.float64)[:, 0]
        with np.errstate(invalid="ignore", over="ignore"):
            value = float((x[-1] - x[0]) / record.duration)
        if np.isfinite(value):
            return value
    total = float(np.sum(step_rewards(reward, record)))
    return total if reward == "gym" else total / record.duration


def episodic_all(record: EpisodeRecord) -> dict[str, float]:
    """Episodic values of all rewards, keyed by reward name."""
    return {reward: episodic(reward, record) for reward in REWARDS}


def rest_reward(reward: str, core_pos0: np.ndarray) -> float:
    """Step reward at rest (zero velocity, core at ``core_pos0``): 0 for speed and gym."""
    if check_reward(reward) != "kernels":
        return 0.0
    inputs = _kernel_inputs(np.zeros(3), np.float64(core_pos0[2]))
    return float(sum(float(kernel(inputs[name])) for name, kernel in KERNELS.items()))


class StepRewardQuirks:
    """The step reward an environment returns, given the true one, under the quirks of the
    released code (docs/methods.md §8).

    - ``reward-lag``: step k returns the true reward of step k-1; the first step of an episode
      returns ``rest_reward``.
    - ``gym-reward-stall`` (gym only, else no effect): once the first episode of this instance has
      ended, every later step returns the value returned at that episode's last step, across resets.
    - No quirks: the true reward passes through. ``timeout-as-terminal`` does not touch rewards.

    Call ``reset`` at every environment reset, then once per step.
    """

    def __init__(self, reward: str, quirks: Iterable[str] = ()) -> None:
        self.reward = check_reward(reward)
        self.quirks = check_quirks(quirks)
        self._lag = "reward-lag" in self.quirks
        self._stall = "gym-reward-stall" in self.quirks and reward == "gym"
        self._previous: float | None = None
        self._stalled: float | None = None

    def reset(self, core_pos0: np.ndarray) -> None:
        """Start an episode whose reset state has core position ``core_pos0``."""
        self._previous = rest_reward(self.reward, core_pos0)

    def __call__(self, true_reward: float, episode_over: bool) -> float:
        """The reward returned for a step whose true reward is ``true_reward``.

        ``episode_over`` is true on the last step of an episode (terminated or truncated).
        """
        if self._previous is None:
            raise RuntimeError("StepRewardQuirks: call reset() before the first step")
        if self._stalled is not None:
            return self._stalled
        returned = self._previous if self._lag else float(true_reward)
        self._previous = float(true_reward)
        if self._stall and episode_over:
            self._stalled = returned
        return returned
