"""The spider45 modular robot: module tree, physical constants and MuJoCo model
(docs/methods.md §1).

The model's compilation (:mod:`cpgmlp.robot.build`, MuJoCo's MjSpec) loads on first use of one
of its names, so that the module tree and the servo constants import without MuJoCo.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from cpgmlp.robot.modules import (
    LEGS,
    Brick,
    Core,
    Hinge,
    Module,
    hinge_distances,
    hinge_names,
    spider45,
)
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

_BUILD = ("build_model", "build_spec", "mjcf", "write_xml")

if TYPE_CHECKING:
    from cpgmlp.robot.build import build_model, build_spec, mjcf, write_xml


def __getattr__(name: str) -> Any:
    """The names of :mod:`cpgmlp.robot.build`, imported when first asked for."""
    if name in _BUILD:
        return getattr(importlib.import_module("cpgmlp.robot.build"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

