"""Every physical constant of the modules and of the world (docs/methods.md §1), in one place.

Lengths are metres along a module's outward axis ``x`` (its attachment face at ``x = 0``); box
sizes are half-extents (along ``x``, tangential, vertical), as in MJCF.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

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


SERVO_SETS: dict[str, ServoSet] = {
    "legacy": ServoSet(kp=4.0, kv=0.5, armature=0.1),
    "optuna": ServoSet(kp=1.36051, kv=0.35555, armature=0.0811705),
    "early": ServoSet(kp=5.0, kv=0.05, armature=0.002),
}
DEFAULT_SERVO = "legacy"


def servo_set(name: str) -> ServoSet:
    """The named servo set, or a ``ValueError`` naming the bad name."""
    try:
        return SERVO_SETS[name]
    except KeyError:
        raise ValueError(
            f"unknown servo set {name!r}; expected one of {', '.join(SERVO_SETS)}"
        ) from None


GRAVITY = (0.0, 0.0, -9.81)
FLOOR_HALF_SIZE = 25.0
SPAWN_HEIGHT = 0.075
SPIDER_YAW_DEG = 45.0
