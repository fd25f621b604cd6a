"""``SpiderEnv``: the spider45 robot as a Gymnasium environment (docs/methods.md §2, §3, §8)."""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np

from cpgmlp.robot import DEFAULT_SERVO, ServoLike
from cpgmlp.simulation import rewards
from cpgmlp.simulation.episode import CONTROL_PERIOD, EPISODE_STEPS, FEET, NUM_HINGES, EpisodeRecord
from cpgmlp.simulation.physics import Sample, SpiderSim
from cpgmlp.simulation.quirks import check_quirks, ends_as_terminal

ENV_ID = "cpgmlp/Spider-v0"


class SpiderEnv(gym.Env[np.ndarray, np.ndarray]):
    """Walk the spider45 modular robot forward along +x.

    ## Description
    A core block with four two-hinge legs (hip, knee) on the diagonals, simulated in MuJoCo at
    2 ms per physics step with the ``implicitfast`` integrator. Each control step holds the action
    for 25 physics steps (20 Hz control); an episode lasts 10 s.

    ## Action Space
    ``Box(-1, 1, (8,), float32)``: target angles of the position servos divided by pi/2, in the
    order front hip, front knee, left hip, left knee, back hip, back knee, right hip, right knee.
    Actions are clipped to [-1, 1].

    ## Observation Space
    ``Box(-1, 1, (8,), float32)``: the 8 hinge angles (same order) divided by pi/2 and clipped;
    no velocities, orientation or time. The action of step k sees the observation before it.

    ## Rewards
    Chosen by ``reward`` (docs/methods.md §3); the weighted terms of each step are in ``info`` as
    ``reward_<term>`` and add up to the step reward (before quirks):

    - ``"speed"``: ``forward`` = x_k - x_{k-1} of the core (m).
    - ``"gym"``: ``forward`` = v_x, ``control`` = -0.5 sum (0.5 |a_k - a_{k-1}|)^2,
      ``contact`` = -5e-4 sum clip(cfrc_ext, -1, 1)^2.
    - ``"kernels"``: ``vx``, ``vy``, ``vz``, ``z``: RBF kernels of v_x (target 0.5), |v_y| (0),
      v_z (0) and the core height (0.2), weighted 0.625, 0.125, 0.125, 0.125.

    ## Episode End
    The episode never terminates early. After 200 control steps it is ``truncated`` (or
    ``terminated`` with the ``timeout-as-terminal`` quirk).

    ## Arguments
    - ``reward``: ``"speed" | "gym" | "kernels"``.
    - ``quirks``: names from ``cpgmlp.simulation.quirks.QUIRKS`` (``gym-reward-stall``,
      ``timeout-as-terminal``, ``reward-lag``) replicating the released code (docs/methods.md §8).
    - ``servo``: servo setting, ``"legacy" | "optuna" | "early"``, constants as
      ``"kp5-kv0.5-arm0.1"``, or a :class:`cpgmlp.robot.ServoSet`.

    ``info`` also holds ``core_position`` (x, y, z), ``x_position`` and ``step``.
    """

    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": ["rgb_array"],
        "render_fps": round(1 / CONTROL_PERIOD),
    }

    def __init__(
        self,
        reward: str = "speed",
        quirks: Iterable[str] = (),
        servo: ServoLike = DEFAULT_SERVO,
        render_mode: str | None = None,
    ) -> None:
        rewards.check_reward(reward)
        self.reward_name = reward
        self.quirks = tuple(quirks)
        check_quirks(self.quirks)
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f"unknown render_mode {render_mode!r}; expected None or 'rgb_array'")
        self.render_mode = render_mode
        self.sim = SpiderSim(servo=servo)
        self.observation_space = gym.spaces.Box(-1.0, 1.0, (NUM_HINGES,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (NUM_HINGES,), np.float32)
        self._returned = rewards.StepRewardQuirks(reward, self.quirks)
        self._timeout_terminates = ends_as_terminal(self.quirks)
        self._renderer = None
        self._step = 0
        self._last: tuple[Sample, np.ndarray] | None = None

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self.sim.reset()
        sample = self.sim.sample()
        self._step = 0
        self._last = (sample, np.zeros(NUM_HINGES))
        self._returned.reset(sample.core_pos)
        return self.sim.observation(), self._info(sample, {})

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self._last is None:
            raise RuntimeError("SpiderEnv.step called before reset")
        self.sim.step(np.asarray(action, dtype=float))
        applied = self.sim.action.copy()
        sample = self.sim.sample()
        self._step += 1
        previous, previous_action = self._last
        self._last = (sample, applied)
        terms = {
            name: float(value[0])
            for name, value in rewards.step_terms(
                self.reward_name,
                _transition(previous, previous_action, sample, applied),
                first_step=self._step,
            ).items()
        }
        over = self._step >= EPISODE_STEPS
        reward = self._returned(sum(terms.values()), over)
        terminated = over and self._timeout_terminates
        truncated = over and not self._timeout_terminates
        return self.sim.observation(), reward, terminated, truncated, self._info(sample, terms)

    def render(self) -> np.ndarray | None:
        if self.render_mode != "rgb_array":
            return None
        import mujoco

        from cpgmlp.simulation.gl import require_rendering

        if self._renderer is None:
            require_rendering()
            self._renderer = mujoco.Renderer(self.sim.model, height=480, width=640)
        self._renderer.update_scene(self.sim.data)
        return self._renderer.render()

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def _info(self, sample: Sample, terms: dict[str, float]) -> dict[str, Any]:
        info: dict[str, Any] = {f"reward_{name}": value for name, value in terms.items()}
        info["core_position"] = sample.core_pos.copy()
        info["x_position"] = float(sample.core_pos[0])
        info["step"] = self._step
        return info


def _transition(
    before: Sample, action_before: np.ndarray, after: Sample, action_after: np.ndarray
) -> EpisodeRecord:
    """The two-row record of one control step."""
    return EpisodeRecord(
        time=np.array([0.0, CONTROL_PERIOD]),
        core_pos=np.stack([before.core_pos, after.core_pos]),
        action=np.stack([action_before, action_after]),
        contact=np.array([before.contact, after.contact]),
        feet=np.stack([before.feet, after.feet]).reshape(2, len(FEET), 3),
    )
