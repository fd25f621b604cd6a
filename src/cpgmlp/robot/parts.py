"""Every physical constant of the modules and of the world (docs/methods.md §1), in one place.

Lengths are metres along a module's outward axis ``x`` (its attachment face at ``x = 0``); box
sizes are half-extents (along ``x``, tangential, vertical), as in MJCF.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

PHYSICS_TIMESTEP = 0.002
"""Seconds per physics step (the compiled model's ``option.timestep``)."""

BLUE = (0.1, 0.1, 0.9, 1.0)
GREEN = (0.1, 0.7, 0.1, 1.0)
RED = (0.9, 0.1, 0.1, 1.0)


@dataclass(frozen=True)
class Box:
    """A box geom: half-extents, mass, colour and centre along the module's outward axis."""

    half: tuple[float, float, float]
    mass: float
    rgba: tuple[float, float, float, float]
    centre: float = 0.0


CORE_BOX = Box(half=(0.075, 0.075, 0.075), mass=1.363, rgba=BLUE)
CORE_FACE_DROP = 0.0375
"""The core's attachment points lie this far below its centre."""

BRICK_BOX = Box(half=(0.0375, 0.0375, 0.0375), mass=0.055, rgba=GREEN, centre=0.0375)
BRICK_LENGTH = 0.075

HINGE_STATOR_BOX = Box(half=(0.02178, 0.02574, 0.02574), mass=0.065, rgba=RED, centre=0.022)
HINGE_JOINT_OFFSET = 0.044
"""Distance from the hinge's attachment face to its joint (the rotor's inner face)."""
HINGE_ROTOR_BOX = Box(half=(0.0155, 0.026, 0.026), mass=0.040, rgba=RED, centre=0.0595)
HINGE_LENGTH = HINGE_ROTOR_BOX.centre + HINGE_ROTOR_BOX.half[0]
HINGE_RANGE = (-math.pi / 2, math.pi / 2)


@dataclass(frozen=True)
class ServoSet:
    """Position-servo constants: torque = kp (ctrl - q) - kv q_dot; joint armature."""

    kp: float
    kv: float
    armature: float

    @property
    def name(self) -> str:
        """The documented set's name (``legacy``, ...) if these are its constants, else the
        constants as a setting name, ``kp<kp>-kv<kv>-arm<armature>``."""
        for name, constants in SERVO_SETS.items():
            if constants == self:
                return name
        return f"kp{self.kp:g}-kv{self.kv:g}-arm{self.armature:g}"

    def as_dict(self) -> dict[str, float]:
        """The three constants, as a run's summary records them."""
        return {"kp": self.kp, "kv": self.kv, "armature": self.armature}


SERVO_SETS: dict[str, ServoSet] = {
    "legacy": ServoSet(kp=4.0, kv=0.5, armature=0.1),
    "optuna": ServoSet(kp=1.36051, kv=0.35555, armature=0.0811705),
    "early": ServoSet(kp=5.0, kv=0.05, armature=0.002),
}
"""The documented combinations of servo constants, by name (docs/methods.md §1.5)."""
DEFAULT_SERVO = "kp5-kv0.5-arm0.002"
"""The study's one robot, the servo identification's outcome (docs/methods.md §1.5): what
``cpgmlp train``, the train notebook and every model builder use unless told otherwise."""

ServoLike = str | ServoSet
"""A servo setting as a name (:func:`servo_set`) or as its constants."""

_NUMBER = r"(\d+(?:\.\d+)?)"
SERVO_PATTERN = rf"^kp{_NUMBER}-kv{_NUMBER}-arm{_NUMBER}$"
"""A servo setting given by its constants, ``kp5-kv0.5-arm0.1`` (decimal numbers, kp > 0)."""


def servo_set(setting: ServoLike) -> ServoSet:
    """The constants of a servo setting: a documented set's name or ``kp<kp>-kv<kv>-arm<a>``
    (:data:`SERVO_PATTERN`); a ``ValueError`` naming a bad setting."""
    if isinstance(setting, ServoSet):
        return setting
    if setting in SERVO_SETS:
        return SERVO_SETS[setting]
    match = re.fullmatch(SERVO_PATTERN, str(setting))
    if match is None or float(match[1]) <= 0:
        raise ValueError(
            f"unknown servo setting {setting!r}; expected one of {', '.join(SERVO_SETS)} or "
            f"constants as kp<kp>-kv<kv>-arm<armature> (kp > 0), such as kp5-kv0.5-arm0.1"
        )
    return ServoSet(kp=float(match[1]), kv=float(match[2]), armature=float(match[3]))


GRAVITY = (0.0, 0.0, -9.81)
FLOOR_HALF_SIZE = 25.0
SPAWN_HEIGHT = 0.075
SPIDER_YAW_DEG = 45.0
