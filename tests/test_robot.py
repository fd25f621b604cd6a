"""The spider45 model against docs/methods.md §1."""

import itertools
import math
import re

import mujoco
import numpy as np
import pytest

from cpgmlp.robot import (
    SERVO_SETS,
    Brick,
    Core,
    Hinge,
    build_model,
    hinge_distances,
    hinge_names,
    servo_set,
    write_xml,
)
from cpgmlp.simulation.physics import SpiderSim
from cpgmlp.simulation.rollout import rollout

HINGE_ORDER = [
    "front_hip", "front_knee", "left_hip", "left_knee",
    "back_hip", "back_knee", "right_hip", "right_knee",
]
D = 0.3 * math.cos(math.pi / 4)  # foot point at r = 0.300 on the diagonals


@pytest.fixture(scope="module")
def model() -> mujoco.MjModel:
    return build_model()


def spawn(model: mujoco.MjModel) -> mujoco.MjData:
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return data


def test_counts_mass_and_options(model):
    assert model.nbody == 36
    assert model.ngeom == 26
    assert model.nu == 8
    assert model.body_mass.sum() == pytest.approx(2.643, abs=1e-3)
    assert model.opt.timestep == 0.002
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    np.testing.assert_array_equal(model.opt.gravity, [0, 0, -9.81])


def test_masses_per_part(model):
    assert model.body("core").mass[0] == pytest.approx(1.363)
    for leg in ("front", "left", "back", "right"):
        for hinge in ("hip", "knee"):
            assert model.body(f"{leg}_{hinge}_wrapper").mass[0] == 0
            assert model.body(f"{leg}_{hinge}_stator").mass[0] == pytest.approx(0.065)
            assert model.body(f"{leg}_{hinge}_rotor").mass[0] == pytest.approx(0.040)
        assert model.body(f"{leg}_thigh").mass[0] == pytest.approx(0.055)
        assert model.body(f"{leg}_foot").mass[0] == pytest.approx(0.055)


def test_stable_names(model):
    assert [model.joint(i).name for i in range(1, model.njnt)] == HINGE_ORDER
    assert [model.actuator(i).name for i in range(model.nu)] == HINGE_ORDER
    assert hinge_names() == HINGE_ORDER
    assert [model.site(i).name for i in range(model.nsite)] == [
        "foot_front", "foot_left", "foot_back", "foot_right",
    ]
    assert model.body("floor").parentid[0] == 0
    assert model.body("root").jntnum[0] == 1
    assert model.body("root").geomnum[0] == 0


def test_spawn_pose(model):
    data = spawn(model)
    np.testing.assert_allclose(data.body("core").xpos, [0, 0, 0.075], atol=1e-12)
    np.testing.assert_allclose(model.body("core").quat, [0.92388, 0, 0, 0.382683], atol=1e-5)
    expected_feet = [(D, D), (-D, D), (-D, -D), (D, -D)]
    for leg, (x, y) in zip(("front", "left", "back", "right"), expected_feet, strict=True):
        np.testing.assert_allclose(data.site(f"foot_{leg}").xpos, [x, y, 0.0375], atol=1e-4)


def test_bottoms_of_core_and_bricks_on_floor(model):
    data = spawn(model)
    names = ["core"] + [f"{leg}_{b}" for leg in ("front", "left", "back", "right")
                        for b in ("thigh", "foot")]
    for name in names:
        geom = model.geom(name).id
        corners = np.array(list(itertools.product((-1, 1), repeat=3))) * model.geom_size[geom]
        world = data.geom_xpos[geom] + corners @ data.geom_xmat[geom].reshape(3, 3).T
        assert world[:, 2].min() == pytest.approx(0.0, abs=1e-12), name


def test_element_positions_along_leg(model):
    data = spawn(model)
    # Front leg lies along the 45° diagonal: distance from the core centre in the xy-plane.
    core = data.body("core").xpos
    def radius(point):
        return np.linalg.norm(point[:2] - core[:2])
    assert radius(data.geom("front_hip_stator").xpos) == pytest.approx(0.097)
    assert radius(data.geom("front_hip_rotor").xpos) == pytest.approx(0.1345)
    assert radius(data.geom("front_thigh").xpos) == pytest.approx(0.1875)
    assert radius(data.geom("front_knee_stator").xpos) == pytest.approx(0.247)
    assert radius(data.geom("front_knee_rotor").xpos) == pytest.approx(0.2845)
    assert radius(data.geom("front_foot").xpos) == pytest.approx(0.3375)
    assert radius(data.xanchor[model.joint("front_hip").id]) == pytest.approx(0.119)
    assert radius(data.xanchor[model.joint("front_knee").id]) == pytest.approx(0.269)
    np.testing.assert_allclose(model.geom("front_hip_stator").size,
                               [0.02178, 0.02574, 0.02574])
    np.testing.assert_allclose(model.geom("front_hip_rotor").size, [0.0155, 0.026, 0.026])


def test_colours(model):
    np.testing.assert_allclose(model.geom("core").rgba, [0.1, 0.1, 0.9, 1])
    np.testing.assert_allclose(model.geom("left_thigh").rgba, [0.1, 0.7, 0.1, 1])
    np.testing.assert_allclose(model.geom("left_knee_rotor").rgba, [0.9, 0.1, 0.1, 1])


@pytest.mark.parametrize("leg", ["front", "left", "back", "right"])
def test_joint_axes_and_signs(model, leg):
    data = spawn(model)
    hip, knee = model.joint(f"{leg}_hip"), model.joint(f"{leg}_knee")
    np.testing.assert_allclose(data.xaxis[hip.id], [0, 0, 1], atol=1e-12)
    assert abs(data.xaxis[knee.id][2]) < 1e-12
    foot0 = data.site(f"foot_{leg}").xpos.copy()
    # The knee axis is horizontal and across the leg.
    assert abs(np.dot(data.xaxis[knee.id], [*foot0[:2].tolist(), 0])) < 1e-12

    data.qpos[knee.qposadr[0]] = 0.3
    mujoco.mj_forward(model, data)
    assert data.site(f"foot_{leg}").xpos[2] > foot0[2] + 1e-3  # positive knee lifts the foot

    data.qpos[knee.qposadr[0]] = 0.0
    data.qpos[hip.qposadr[0]] = 0.3
    mujoco.mj_forward(model, data)
    foot1 = data.site(f"foot_{leg}").xpos
    turn = foot0[0] * foot1[1] - foot0[1] * foot1[0]
    assert turn > 0  # positive hip swings counter-clockwise seen from above


@pytest.mark.parametrize("name", sorted(SERVO_SETS))
def test_servo_constants(name):
    servo = servo_set(name)
    model = build_model(servo=name)
    for i in range(model.nu):
        assert model.actuator_gainprm[i, 0] == pytest.approx(servo.kp)
        np.testing.assert_allclose(model.actuator_biasprm[i, :3], [0, -servo.kp, -servo.kv])
        # ±pi/2 as the MJCF text holds it: six significant digits.
        np.testing.assert_array_equal(model.actuator_ctrlrange[i], [-1.5708, 1.5708])
        assert model.actuator_ctrllimited[i]
        assert not model.actuator_forcelimited[i]
    for j in range(1, model.njnt):
        assert model.jnt_limited[j]
        np.testing.assert_array_equal(model.jnt_range[j], [-1.5708, 1.5708])
        dof = model.jnt_dofadr[j]
        assert model.dof_armature[dof] == pytest.approx(servo.armature)
        assert model.dof_damping[dof] == 0
        assert model.dof_frictionloss[dof] == 0


def test_servo_sets_are_specs():
    assert (SERVO_SETS["legacy"].kp, SERVO_SETS["legacy"].kv, SERVO_SETS["legacy"].armature) \
        == (4.0, 0.5, 0.1)
    assert (SERVO_SETS["optuna"].kp, SERVO_SETS["optuna"].kv, SERVO_SETS["optuna"].armature) \
        == (1.36051, 0.35555, 0.0811705)
    assert (SERVO_SETS["early"].kp, SERVO_SETS["early"].kv, SERVO_SETS["early"].armature) \
        == (5.0, 0.05, 0.002)
    with pytest.raises(ValueError, match="'fast'"):
        servo_set("fast")


def test_a_servo_setting_is_any_constants_and_a_documented_one_keeps_its_name():
    corner = servo_set("kp5-kv0.5-arm0.1")
    assert (corner.kp, corner.kv, corner.armature) == (5.0, 0.5, 0.1)
    assert corner.name == "kp5-kv0.5-arm0.1"
    assert corner.as_dict() == {"kp": 5.0, "kv": 0.5, "armature": 0.1}
    assert servo_set("kp4-kv0.5-arm0.1") == SERVO_SETS["legacy"]
    assert servo_set("kp4-kv0.5-arm0.1").name == "legacy"
    assert servo_set(corner) is corner
    model = build_model(servo="kp5-kv0.5-arm0.1")
    np.testing.assert_allclose(model.actuator_biasprm[:, :3], np.tile([0, -5.0, -0.5], (8, 1)))
    np.testing.assert_allclose(model.dof_armature[6:], 0.1)
    for bad in ("kp0-kv0.5-arm0.1", "kp5-kv-0.5-arm0.1", "kp5-kv0.5", "kp1e3-kv0.5-arm0.1"):
        with pytest.raises(ValueError, match=re.escape(repr(bad))):
            servo_set(bad)


def test_contact_defaults_and_exclusions(model):
    assert (model.geom_condim == 3).all()
    np.testing.assert_allclose(model.geom_friction, np.tile([1, 0.005, 0.0001], (26, 1)))
    assert model.nexclude == 8
    assert model.geom("floor").size[:2].tolist() == [25, 25]


def test_rests_still_at_zero_control(model):
    data = spawn(model)
    start = data.body("core").xpos.copy()
    mujoco.mj_step(model, data, nstep=1000)
    assert np.linalg.norm(data.body("core").xpos - start) < 1e-3


def _leg(model, geom):
    return model.body(model.geom_bodyid[geom]).name.split("_")[0]


def test_legs_swung_into_each_other_collide(model):
    data = spawn(model)
    data.ctrl[model.actuator("front_hip").id] = math.pi / 2
    data.ctrl[model.actuator("left_hip").id] = -math.pi / 2
    touched = False
    for _ in range(500):
        mujoco.mj_step(model, data)
        for contact in data.contact[: data.ncon]:
            legs = {_leg(model, contact.geom1), _leg(model, contact.geom2)}
            touched |= legs == {"front", "left"}
    assert touched


def test_hinge_tree_distances():
    distances = hinge_distances()
    hips, knees = [0, 2, 4, 6], [1, 3, 5, 7]
    for leg in range(4):
        assert distances[hips[leg], knees[leg]] == 2
    for a, b in itertools.combinations(range(4), 2):
        assert distances[hips[a], hips[b]] == 2
        assert distances[hips[a], knees[b]] == 4
        assert distances[knees[a], knees[b]] == 6
    np.testing.assert_array_equal(distances, distances.T)
    assert (np.diag(distances) == 0).all()


def test_other_bodies_of_the_module_family_build():
    core = Core("core")
    hinge = core.attach("front", Hinge("neck", axis="horizontal"))
    brick = hinge.attach("front", Brick("head"))
    brick.attach("left", Hinge("ear", axis="vertical"))
    model = build_model(root=core)
    assert model.nu == 2
    assert model.body("head").mass[0] == pytest.approx(0.055)
    with pytest.raises(ValueError, match="'top'"):
        core.attach("top", Brick("x"))


def _array_fields(model: mujoco.MjModel) -> dict[str, np.ndarray]:
    fields = {}
    for name in dir(model):
        if name.startswith("_"):
            continue
        value = getattr(model, name)
        if isinstance(value, np.ndarray):
            fields[name] = value
    return fields


def test_exported_mjcf_is_the_simulated_model(tmp_path, model):
    path = write_xml(tmp_path / "spider.xml")
    loaded = mujoco.MjModel.from_xml_path(str(path))
    ours, theirs = _array_fields(model), _array_fields(loaded)
    assert len(ours) > 100 and ours.keys() == theirs.keys()
    different = [name for name in ours if not np.array_equal(ours[name], theirs[name])]
    assert different == []
    actions = np.random.default_rng(3).uniform(-1, 1, (60, 8))
    simulated = rollout(actions, SpiderSim(model), steps=60)
    reloaded = rollout(actions, SpiderSim(loaded), steps=60)
    for field in ("core_pos", "action", "contact", "feet"):
        np.testing.assert_array_equal(getattr(simulated, field), getattr(reloaded, field))


def test_simulated_numbers_are_the_rounded_mjcf_ones(model):
    """The core's yaw is simulated from the six digits the XML writer keeps, not cos/sin 22.5°."""
    rounded = np.array([0.92388, 0.0, 0.0, 0.382683])
    np.testing.assert_array_equal(model.body("core").quat, rounded / np.linalg.norm(rounded))
    assert not np.allclose(model.body("core").quat,
                           [math.cos(math.pi / 8), 0, 0, math.sin(math.pi / 8)], rtol=0, atol=1e-7)
    np.testing.assert_array_equal(model.jnt_range[1:], [[-1.5708, 1.5708]] * 8)


def test_the_models_timestep_is_the_episode_timing(model):
    from cpgmlp.simulation.episode import CONTROL_PERIOD, PHYSICS_TIMESTEP, SUBSTEPS

    assert model.opt.timestep == PHYSICS_TIMESTEP == 0.002
    assert model.opt.timestep * SUBSTEPS == CONTROL_PERIOD == 0.05
