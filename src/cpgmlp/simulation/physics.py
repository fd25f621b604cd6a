"""One spider in MuJoCo, stepped once per control step and read exactly as docs/methods.md §2 says.

Reading protocol: at reset, after ``mj_forward``; after each control step's 25th ``mj_step``, with
no extra ``mj_forward``, call ``mj_rnePostConstraint`` and read the core body's ``xpos``, the foot
sites and ``cfrc_ext``. These then describe one and the same state, one physics step before the
control step's end.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from cpgmlp.robot import DEFAULT_SERVO, ServoLike, build_model, hinge_names
from cpgmlp.simulation.episode import CONTROL_PERIOD, FEET, NUM_HINGES

ACTION_SCALE = math.pi / 2
"""Radians of control per unit of action; also the observation's angle scale."""


def clip_action(action: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """The control law's first half: the action clipped to [-1, 1] (docs/methods.md §2)."""
    return np.clip(action, -1.0, 1.0, out=out)


def servo_targets(action: np.ndarray) -> np.ndarray:
    """The control law's second half: a clipped action as servo targets, ``action * pi/2``."""
    return action * ACTION_SCALE


def observation(hinge_angles: np.ndarray) -> np.ndarray:
    """The observation of hinge angles (radians): divided by pi/2, clipped to [-1, 1], float32
    (docs/methods.md §2); also of a population's ``(P, 8)`` angles."""
    return np.clip(hinge_angles / ACTION_SCALE, -1.0, 1.0).astype(np.float32)


def control_substeps(model: mujoco.MjModel) -> int:
    """Physics steps per control step: the 0.05 s control period over the model's timestep (25
    at the study's 2 ms); ``ValueError`` naming a timestep that does not divide the period."""
    timestep = float(model.opt.timestep)
    substeps = round(CONTROL_PERIOD / timestep)
    if substeps < 1 or not math.isclose(substeps * timestep, CONTROL_PERIOD, rel_tol=1e-9):
        raise ValueError(f"timestep {timestep!r} does not divide the control period "
                         f"{CONTROL_PERIOD!r} s")
    return substeps


@dataclass(frozen=True)
class Sample:
    """What is read after a reset or a control step."""

    core_pos: np.ndarray
    feet: np.ndarray
    contact: float


class SpiderSim:
    """A spider simulation, stepped per control step and read per docs/methods.md §2.

    ``reset`` and ``step`` leave the data ready to read: :meth:`read` writes the core position
    and foot points into caller arrays (no allocation in the hot loop), :meth:`sample` returns
    them as a :class:`Sample`.
    """

    def __init__(self, model: mujoco.MjModel | None = None,
                 servo: ServoLike = DEFAULT_SERVO) -> None:
        self.model = model if model is not None else build_model(servo)
        self.data = mujoco.MjData(self.model)
        names = hinge_names()
        if len(names) != NUM_HINGES or self.model.nu != NUM_HINGES:
            raise ValueError(f"expected {NUM_HINGES} hinges, got {len(names)}")
        self.qpos_index = np.array([self.model.joint(n).qposadr[0] for n in names])
        self.actuators = np.array([self.model.actuator(n).id for n in names])
        self.feet = np.array([self.model.site(f"foot_{leg}").id for leg in FEET])
        self.core = self.model.body("core").id
        self.substeps = control_substeps(self.model)
        """Physics steps per control step (25 at the study's timestep)."""
        # Views into MjData, resolved once.
        self._ctrl = self.data.ctrl
        self._qpos = self.data.qpos
        self._core_xpos = self.data.xpos[self.core]
        self._site_xpos = self.data.site_xpos
        self._cfrc_ext = self.data.cfrc_ext
        self._cfrc_clipped = np.empty_like(self._cfrc_ext)
        self.action = np.zeros(NUM_HINGES)
        """The last applied action, clipped to [-1, 1]."""

    def __getstate__(self) -> dict[str, Any]:
        return {"model": self.model, "data": self.data, "action": self.action}

    def __setstate__(self, state: dict[str, Any]) -> None:
        """Unpickle into fresh views of a new MjData holding the pickled one's every value, so
        that a restored simulation continues bit for bit."""
        self.__init__(state["model"])
        mujoco.mj_copyData(self.data, self.model, state["data"])
        self.action[:] = state["action"]

    def reset(self) -> None:
        """Return to the spawn state (no noise) and compute it with ``mj_forward``."""
        mujoco.mj_resetData(self.model, self.data)
        self.action[:] = 0.0
        mujoco.mj_forward(self.model, self.data)
        mujoco.mj_rnePostConstraint(self.model, self.data)

    def step(self, action: np.ndarray,
             each_substep: Callable[[mujoco.MjData], None] | None = None) -> None:
        """Hold ``clip(action) * pi/2`` for one control period (25 physics steps at the study's
        timestep, :attr:`substeps`), then ``mj_rnePostConstraint``.

        ``each_substep``, if given, is called with the data after every physics step (for
        inspection only: the single steps give the same state as one ``nstep`` call).
        """
        clip_action(action, out=self.action)
        self._ctrl[self.actuators] = servo_targets(self.action)
        if each_substep is None:
            mujoco.mj_step(self.model, self.data, nstep=self.substeps)
        else:
            for _ in range(self.substeps):
                mujoco.mj_step(self.model, self.data)
                each_substep(self.data)
        mujoco.mj_rnePostConstraint(self.model, self.data)

    def read(self, core_pos: np.ndarray, feet: np.ndarray) -> float:
        """Write the core position ``(3,)`` and foot points ``(4, 3)``; return the contact term."""
        core_pos[:] = self._core_xpos
        np.take(self._site_xpos, self.feet, axis=0, out=feet)
        return self.contact()

    def contact(self) -> float:
        """The contact term F = sum over bodies and components of clip(cfrc_ext, -1, 1)^2."""
        clipped = self._cfrc_clipped
        np.minimum(self._cfrc_ext, 1.0, out=clipped)
        np.maximum(clipped, -1.0, out=clipped)
        flat = clipped.reshape(-1)
        return float(flat @ flat)

    def sample(self) -> Sample:
        """The current reading as a :class:`Sample`."""
        core_pos, feet = np.empty(3), np.empty((len(FEET), 3))
        contact = self.read(core_pos, feet)
        return Sample(core_pos, feet, contact)

    def observation(self) -> np.ndarray:
        """Hinge angles divided by pi/2, clipped to [-1, 1], float32 (:func:`observation`)."""
        return observation(self._qpos[self.qpos_index])
