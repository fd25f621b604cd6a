"""The spider45 modular robot: module tree, physical constants and MuJoCo model
(docs/methods.md §1)."""

from cpgmlp.robot.build import build_model, build_spec, hinge_names, mjcf, write_xml
from cpgmlp.robot.modules import LEGS, Brick, Core, Hinge, Module, hinge_distances, spider45
from cpgmlp.robot.parts import (
    DEFAULT_SERVO,
    SERVO_PATTERN,
    SERVO_SETS,
    ServoLike,
    ServoSet,
    servo_set,
)

__all__ = [
    "DEFAULT_SERVO",
    "LEGS",
    "SERVO_PATTERN",
    "SERVO_SETS",
    "Brick",
    "Core",
    "Hinge",
    "Module",
    "ServoLike",
    "ServoSet",
    "build_model",
    "build_spec",
    "hinge_distances",
    "hinge_names",
    "mjcf",
    "servo_set",
    "spider45",
    "write_xml",
]
