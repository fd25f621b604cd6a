"""The robot picture (Figure 1), rendered offscreen on the CPU."""

import os

import numpy as np
import pytest

from cpgmlp.cli import main
from cpgmlp.simulation.gl import RenderingUnavailable


def render_or_skip():
    from cpgmlp.simulation.render import robot_image

    try:
        return robot_image(width=320, height=240)
    except RenderingUnavailable as error:
        if os.environ.get("CI"):
            raise
        pytest.skip(str(error))


def test_robot_image_shows_the_modules_colours():
    image = render_or_skip()
    assert image.shape == (240, 320, 3)
    pixels = image.reshape(-1, 3).astype(int)
    blue = (pixels[:, 2] > 150) & (pixels[:, 0] < 80) & (pixels[:, 1] < 80)
    green = (pixels[:, 1] > 120) & (pixels[:, 0] < 80) & (pixels[:, 2] < 80)
    red = (pixels[:, 0] > 150) & (pixels[:, 1] < 80) & (pixels[:, 2] < 80)
    assert blue.mean() > 0.005 and green.mean() > 0.005 and red.mean() > 0.005


def test_render_command_writes_png_and_pdf(tmp_path):
    render_or_skip()
    assert main(["render", "--out", str(tmp_path / "robot.png"), "--width", "160",
                 "--height", "120"]) == 0
    assert (tmp_path / "robot.png").stat().st_size > 1000
    assert (tmp_path / "robot.pdf").read_bytes().startswith(b"%PDF")
    assert np.asarray(bytearray((tmp_path / "robot.png").read_bytes()[:8])).tolist() == [
        137, 80, 78, 71, 13, 10, 26, 10,
    ]


@pytest.mark.parametrize(("width", "height", "texels"),
                         [(320, 240, 1024), (640, 480, 2048), (800, 600, 4096), (4000, 3000, 4096)])
def test_the_shadow_map_is_sized_for_the_picture(width, height, texels):
    from cpgmlp.simulation.render import render_model, sized

    model = sized(render_model(), width, height)
    assert model.vis.quality.shadowsize == texels
    assert model.vis.global_.offwidth >= width and model.vis.global_.offheight >= height


def test_the_floor_is_drawn_where_a_fast_gait_ends():
    import mujoco

    from cpgmlp.simulation.render import camera, draw, render_model, sized

    render_or_skip()
    model = sized(render_model(), 160, 120)
    data = mujoco.MjData(model)
    data.qpos[0] = 30.0  # past the simulated plane's drawn 25 m, as after 10 s at 3 m/s
    mujoco.mj_forward(model, data)
    with mujoco.Renderer(model, height=120, width=160) as renderer:
        image = draw(renderer, data, camera(data.qpos[:3].copy()))
    black = (image.astype(int).sum(axis=2) < 30).mean()
    assert black < 0.01, f"{black:.0%} of the picture is black"
