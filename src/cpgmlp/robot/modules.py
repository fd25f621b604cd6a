"""The robot as a tree of modules (core, brick, hinge) and the spider45 body built from it.

A module's children hang from named faces. Each face is a frame in the module's own frame: an
offset and a yaw (degrees about the module's vertical axis); a child's outward axis ``x`` points
away from the face. The tree knows nothing of MuJoCo; ``cpgmlp.robot.build`` compiles it.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from cpgmlp.robot import parts

LEGS = ("front", "left", "back", "right")


@dataclass(frozen=True)
class Face:
    """Where a child attaches: offset in the parent module's frame and yaw in degrees."""

    offset: tuple[float, float, float]
    yaw: float = 0.0


@dataclass(eq=False)
class Module:
    """A node of the module tree; ``children`` maps a face name to the module attached there."""

    name: str
    children: dict[str, Module] = field(default_factory=dict)
    FACES: ClassVar[dict[str, Face]] = {}

    def attach(self, face: str, child: Module) -> Module:
        """Attach ``child`` at ``face`` and return it."""
        if face not in self.FACES:
            raise ValueError(
                f"{type(self).__name__} {self.name!r} has no face {face!r}; "
                f"expected one of {', '.join(self.FACES)}"
            )
        if face in self.children:
            raise ValueError(f"face {face!r} of {self.name!r} is already taken")
        self.children[face] = child
        return child

    def walk(self) -> Iterator[Module]:
        """This module and its descendants, depth first, children in face order."""
        yield self
        for face in self.FACES:
            if face in self.children:
                yield from self.children[face].walk()


def _core_faces() -> dict[str, Face]:
    half, drop = parts.CORE_BOX.half[0], parts.CORE_FACE_DROP
    return {
        "front": Face((half, 0.0, -drop), 0.0),
        "left": Face((0.0, half, -drop), 90.0),
        "back": Face((-half, 0.0, -drop), 180.0),
        "right": Face((0.0, -half, -drop), 270.0),
    }


def _brick_faces() -> dict[str, Face]:
    half = parts.BRICK_BOX.half[0]
    return {
        "front": Face((parts.BRICK_LENGTH, 0.0, 0.0), 0.0),
        "left": Face((half, half, 0.0), 90.0),
        "right": Face((half, -half, 0.0), -90.0),
    }


@dataclass(eq=False)
class Core(Module):
    """The central block: the root of every body."""

    FACES: ClassVar[dict[str, Face]] = _core_faces()


@dataclass(eq=False)
class Brick(Module):
    """A passive block; ``site`` names a site placed at its attachment (inner) face."""

    site: str | None = None
    FACES: ClassVar[dict[str, Face]] = _brick_faces()


HINGE_AXES: dict[str, tuple[float, float, float]] = {
    # Positive angle turns the child counter-clockwise seen from above.
    "vertical": (0.0, 0.0, 1.0),
    # u x z for outward axis u = x: positive angle lifts the child.
    "horizontal": (0.0, -1.0, 0.0),
}


@dataclass(eq=False)
class Hinge(Module):
    """An actuated revolute joint between its stator (parent side) and rotor (child side)."""

    axis: str = "vertical"
    FACES: ClassVar[dict[str, Face]] = {"front": Face((parts.HINGE_LENGTH, 0.0, 0.0), 0.0)}

    def __post_init__(self) -> None:
        if self.axis not in HINGE_AXES:
            raise ValueError(
                f"unknown hinge axis {self.axis!r}; expected one of {list(HINGE_AXES)}"
            )


def spider45() -> Core:
    """The spider: four legs of hip hinge, brick, knee hinge, foot brick (docs/methods.md §1).

    The 45° yaw that puts the legs on the diagonals is applied by the builder to the core.
    """
    core = Core("core")
    for leg in LEGS:
        hip = core.attach(leg, Hinge(f"{leg}_hip", axis="vertical"))
        thigh = hip.attach("front", Brick(f"{leg}_thigh"))
        knee = thigh.attach("front", Hinge(f"{leg}_knee", axis="horizontal"))
        knee.attach("front", Brick(f"{leg}_foot", site=f"foot_{leg}"))
    return core


def hinges(root: Module) -> list[Hinge]:
    """The hinges of a tree in actuator order (depth first)."""
    return [module for module in root.walk() if isinstance(module, Hinge)]


def hinge_names(root: Core | None = None) -> list[str]:
    """Joint and actuator names in actuator order."""
    return [hinge.name for hinge in hinges(root if root is not None else spider45())]


def _ancestry(root: Module) -> dict[Module, list[Module]]:
    """Each module's path from the root (root first)."""
    paths: dict[Module, list[Module]] = {}

    def visit(module: Module, path: list[Module]) -> None:
        paths[module] = [*path, module]
        for child in module.children.values():
            visit(child, paths[module])

    visit(root, [])
    return paths


def tree_distance(root: Module, a: Module, b: Module) -> int:
    """Number of module-tree edges between ``a`` and ``b``."""
    paths = _ancestry(root)
    path_a, path_b = paths[a], paths[b]
    common = 0
    for x, y in zip(path_a, path_b, strict=False):
        if x is not y:
            break
        common += 1
    return len(path_a) + len(path_b) - 2 * common


def hinge_distances(root: Module | None = None) -> np.ndarray:
    """Module-tree distances between hinges, ``(n, n)`` in actuator order (spider45 by default)."""
    root = root if root is not None else spider45()
    joints = hinges(root)
    return np.array([[tree_distance(root, a, b) for b in joints] for a in joints], dtype=int)
