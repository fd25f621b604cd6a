"""Compile a module tree into a MuJoCo model with the MjSpec API (docs/methods.md §1).

Body partition (the gym reward's contact term is summed per body): the floor is its own body; the
robot has a root body (free joint, no geom), the core, per hinge a massless ``<name>_wrapper`` at
the parent's face, a ``<name>_stator`` welded to it and a ``<name>_rotor`` carrying the joint at
its inner face, and one body per brick whose origin is its inner face.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import mujoco

from cpgmlp.robot import parts
from cpgmlp.robot.modules import HINGE_AXES, Brick, Core, Hinge, Module, spider45


def _yaw_quat(degrees: float) -> list[float]:
    half = math.radians(degrees) / 2
    return [math.cos(half), 0.0, 0.0, math.sin(half)]


def _add_box(body: mujoco.MjsBody, box: parts.Box, name: str) -> None:
    body.add_geom(
        name=name,
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=list(box.half),
        pos=[box.centre, 0.0, 0.0],
        mass=box.mass,
        rgba=list(box.rgba),
    )


class _Builder:
    """Adds bodies, joints and actuators for each module, depth first."""

    def __init__(self, spec: mujoco.MjSpec, servo: parts.ServoSet) -> None:
        self.spec = spec
        self.servo = servo

    def core(self, core: Core, parent: mujoco.MjsBody, yaw: float) -> None:
        body = parent.add_body(name=core.name, quat=_yaw_quat(yaw))
        _add_box(body, parts.CORE_BOX, core.name)
        self._children(core, body, origin=0.0)

    def _children(self, module: Module, body: mujoco.MjsBody, origin: float) -> None:
        """Attach ``module``'s children to ``body``, whose frame lies ``origin`` along x from
        the module's own frame (non-zero for a hinge, whose rotor frame sits at the joint)."""
        for face_name, child in module.children.items():
            face = module.FACES[face_name]
            x, y, z = face.offset
            pos = [x - origin, y, z]
            if isinstance(child, Hinge):
                self._hinge(child, body, pos, face.yaw)
            elif isinstance(child, Brick):
                self._brick(child, body, pos, face.yaw)
            else:
                raise TypeError(f"cannot attach a {type(child).__name__} to a face")

    def _brick(self, brick: Brick, parent: mujoco.MjsBody, pos: list[float], yaw: float) -> None:
        body = parent.add_body(name=brick.name, pos=pos, quat=_yaw_quat(yaw))
        _add_box(body, parts.BRICK_BOX, brick.name)
        if brick.site is not None:
            body.add_site(name=brick.site, size=[0.005, 0.005, 0.005])
        self._children(brick, body, origin=0.0)

    def _hinge(self, hinge: Hinge, parent: mujoco.MjsBody, pos: list[float], yaw: float) -> None:
        wrapper = parent.add_body(name=f"{hinge.name}_wrapper", pos=pos, quat=_yaw_quat(yaw))
        stator = wrapper.add_body(name=f"{hinge.name}_stator")
        _add_box(stator, parts.HINGE_STATOR_BOX, f"{hinge.name}_stator")
        joint_at = parts.HINGE_JOINT_OFFSET
        rotor = stator.add_body(name=f"{hinge.name}_rotor", pos=[joint_at, 0.0, 0.0])
        _add_box(rotor, replace(parts.HINGE_ROTOR_BOX,
                                centre=parts.HINGE_ROTOR_BOX.centre - joint_at),
                 f"{hinge.name}_rotor")
        rotor.add_joint(
            name=hinge.name,
            type=mujoco.mjtJoint.mjJNT_HINGE,
            axis=list(HINGE_AXES[hinge.axis]),
            range=list(parts.HINGE_RANGE),
            limited=mujoco.mjtLimited.mjLIMITED_TRUE,
            armature=self.servo.armature,
            damping=0.0,
            frictionloss=0.0,
        )
        actuator = self.spec.add_actuator(
            name=hinge.name,
            target=hinge.name,
            trntype=mujoco.mjtTrn.mjTRN_JOINT,
            ctrlrange=list(parts.HINGE_RANGE),
            ctrllimited=mujoco.mjtLimited.mjLIMITED_TRUE,
            forcelimited=mujoco.mjtLimited.mjLIMITED_FALSE,
        )
        actuator.set_to_position(kp=self.servo.kp, kv=self.servo.kv)
        self.spec.add_exclude(bodyname1=stator.name, bodyname2=rotor.name)
        self._children(hinge, rotor, origin=joint_at)


def build_spec(root: Core | None = None,
               servo: parts.ServoLike = parts.DEFAULT_SERVO) -> mujoco.MjSpec:
    """An MjSpec of the world with the robot ``root`` (spider45 by default) at spawn."""
    root = root if root is not None else spider45()
    spec = mujoco.MjSpec()
    spec.modelname = "spider45"
    spec.compiler.degree = False
    spec.option.timestep = parts.PHYSICS_TIMESTEP
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.gravity = list(parts.GRAVITY)
    spec.worldbody.add_light(
        name="sun", pos=[0, 0, 3], dir=[0, 0, -1], type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL
    )
    floor = spec.worldbody.add_body(name="floor")
    floor.add_geom(
        name="floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[parts.FLOOR_HALF_SIZE, parts.FLOOR_HALF_SIZE, 0.1],
        rgba=[0.8, 0.8, 0.8, 1.0],
    )
    robot = spec.worldbody.add_body(name="root", pos=[0.0, 0.0, parts.SPAWN_HEIGHT])
    robot.add_freejoint(name="root")
    _Builder(spec, parts.servo_set(servo)).core(root, robot, parts.SPIDER_YAW_DEG)
    return spec


def mjcf(servo: parts.ServoLike = parts.DEFAULT_SERVO, root: Core | None = None) -> str:
    """The MJCF text of the world with the spider45 (or ``root``), as MuJoCo's XML writer
    emits it (numbers rounded to six significant digits)."""
    spec = build_spec(root, servo)
    spec.compile()
    return spec.to_xml()


def build_model(servo: parts.ServoLike = parts.DEFAULT_SERVO,
                root: Core | None = None) -> mujoco.MjModel:
    """The simulated model: compiled from :func:`mjcf`'s text, as the authors' code compiles its
    robot (MjSpec, then XML, then MjModel), so that it simulates the rounded numbers (the core's
    quaternion (0.92388, 0, 0, 0.382683), joint ranges of 1.5708) and an exported MJCF file
    reloads to the identical model."""
    return mujoco.MjModel.from_xml_string(mjcf(servo, root))


def write_xml(path: str | Path, servo: parts.ServoLike = parts.DEFAULT_SERVO) -> Path:
    """Write the spider45 world as MJCF to ``path``: the text :func:`build_model` compiles."""
    path = Path(path)
    path.write_text(mjcf(servo))
    return path
