"""Offscreen pictures of the robot (the paper's Figure 1), rendered by MuJoCo on the CPU.

Without a display this needs Debian's ``libosmesa6`` (see :mod:`cpgmlp.gl`).
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from cpgmlp.gl import require_rendering
from cpgmlp.robot import DEFAULT_SERVO, build_model


def robot_image(width: int = 800, height: int = 600, servo: str = DEFAULT_SERVO) -> np.ndarray:
    """An RGB picture ``(height, width, 3)`` of the spider45 at spawn, seen from above-front."""
    require_rendering()
    model = build_model(servo)
    model.vis.global_.offwidth = max(width, model.vis.global_.offwidth)
    model.vis.global_.offheight = max(height, model.vis.global_.offheight)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    camera = mujoco.MjvCamera()
    camera.lookat[:] = [0.0, 0.0, 0.05]
    camera.distance = 1.1
    camera.azimuth = -115.0
    camera.elevation = -30.0
    with mujoco.Renderer(model, height=height, width=width) as renderer:
        renderer.update_scene(data, camera)
        return renderer.render().copy()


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
