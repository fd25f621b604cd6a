"""Offscreen pictures of the robot (the paper's Figure 1), rendered by MuJoCo on the CPU.

Without a display this needs Debian's ``libosmesa6`` (see :mod:`cpgmlp.simulation.gl`).
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from cpgmlp.robot import DEFAULT_SERVO, ServoLike
from cpgmlp.robot.build import mjcf
from cpgmlp.simulation.gl import require_rendering

FLOOR_SQUARE = 0.25
"""Metres per square of the floor's checker, drawn in pictures only (the simulated floor is plain),
so that a camera following the robot shows it move."""
DRAWN_FLOOR_HALF_SIZE = 100.0
"""Metres of floor drawn each side of the origin in pictures. The simulated plane collides
everywhere but is drawn only over its 25 m; a fast gait leaves that in one 10 s episode (about
26 m), and the picture behind it would be black."""
SHADOW_EXTENT = 1.0
SHADOW_CLIP = 0.5
"""The model scale (``stat.extent``, metres) and ``shadowclip`` pictures are drawn with. MuJoCo's
map of the sun's shadow spans ``shadowclip · extent`` around the light; at the simulated model's
5 m (and the default 1), its depth precision is too coarse and the floor shadows itself in dark
patches (shadow acne). 0.5 m still holds the robot's own shadow, the light moved above it."""


def render_model(servo: ServoLike = DEFAULT_SERVO) -> mujoco.MjModel:
    """The simulated model's MJCF (:func:`cpgmlp.robot.build.mjcf`) with visual changes only: a
    checker floor drawn over :data:`DRAWN_FLOOR_HALF_SIZE` and the sun's shadow map of
    :data:`SHADOW_CLIP`. Its data have the simulated model's layout, so a simulated state
    copies into them."""
    spec = mujoco.MjSpec.from_string(mjcf(servo))
    spec.add_texture(name="floor", type=mujoco.mjtTexture.mjTEXTURE_2D,
                     builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER, width=512, height=512,
                     rgb1=[0.82, 0.82, 0.82], rgb2=[0.7, 0.7, 0.7])
    material = spec.add_material(name="floor", texuniform=True,
                                 texrepeat=[1 / (2 * FLOOR_SQUARE)] * 2)
    material.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "floor"
    floor = spec.geom("floor")
    floor.material = "floor"
    floor.size[:2] = DRAWN_FLOOR_HALF_SIZE
    spec.stat.extent = SHADOW_EXTENT
    spec.visual.map.shadowclip = SHADOW_CLIP
    return spec.compile()


def camera(lookat: np.ndarray) -> mujoco.MjvCamera:
    """The pictures' camera: above-front of ``lookat``, 1.1 m away."""
    view = mujoco.MjvCamera()
    view.lookat[:] = lookat
    view.distance = 1.1
    view.azimuth = -115.0
    view.elevation = -30.0
    return view


def draw(renderer: mujoco.Renderer, data: mujoco.MjData, view: mujoco.MjvCamera) -> np.ndarray:
    """One RGB picture of ``data``, the shadow-casting light moved above the camera's target
    (its shadow map covers only :data:`SHADOW_CLIP` around the light)."""
    renderer.update_scene(data, view)
    scene = renderer.scene
    for light in scene.lights[:scene.nlight]:
        if light.castshadow:
            light.pos[:2] = view.lookat[:2]
    return renderer.render().copy()


def robot_image(width: int = 800, height: int = 600,
                servo: ServoLike = DEFAULT_SERVO) -> np.ndarray:
    """An RGB picture ``(height, width, 3)`` of the spider45 at spawn, seen from above-front."""
    require_rendering()
    model = sized(render_model(servo), width, height)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    with mujoco.Renderer(model, height=height, width=width) as renderer:
        return draw(renderer, data, camera(np.array([0.0, 0.0, 0.05])))


SHADOW_TEXELS_PER_PIXEL = 3
"""The shadow map's side per pixel of the picture's longer side, rounded up to a power of two and
at most MuJoCo's default 4096: 1024 for the report's 320 × 240 videos, which then render about four
times faster on the CPU than with 4096 and look the same; 4096 for the 800 × 600 robot figure."""


def sized(model: mujoco.MjModel, width: int, height: int) -> mujoco.MjModel:
    """``model`` with an offscreen buffer of at least ``width`` × ``height`` and a shadow map
    sized for pictures of that size (:data:`SHADOW_TEXELS_PER_PIXEL`)."""
    model.vis.global_.offwidth = max(width, model.vis.global_.offwidth)
    model.vis.global_.offheight = max(height, model.vis.global_.offheight)
    side = SHADOW_TEXELS_PER_PIXEL * max(width, height)
    model.vis.quality.shadowsize = min(4096, 1 << (side - 1).bit_length())
    return model


def save_robot_figure(out: Path, width: int = 800, height: int = 600) -> list[Path]:
    """Write the robot picture as PNG and PDF (``out`` with both suffixes)."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    image = robot_image(width, height)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    figure = Figure(figsize=(width / 100, height / 100), dpi=100)
    axes = figure.add_axes((0, 0, 1, 1))
    axes.imshow(image)
    axes.set_axis_off()
    written = []
    for suffix in (".png", ".pdf"):
        path = out.with_suffix(suffix)
        figure.savefig(path)
        written.append(path)
    return written
