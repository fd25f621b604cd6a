"""Pictures of a run's gait: the replayed champion, its video, filmstrip and foot heights."""

import os
import shutil

import imageio.v3 as iio
import numpy as np
import pandas as pd
import pytest

from cpgmlp import train
from cpgmlp.analysis.diversity import fit_foot
from cpgmlp.analysis.gait_files import GAIT_COLUMNS, REPORT_MEDIA
from cpgmlp.cli import main
from cpgmlp.evaluation import gait_media
from cpgmlp.simulation.episode import EpisodeRecord
from cpgmlp.simulation.gl import RenderingUnavailable, require_rendering
from cpgmlp.simulation.physics import SpiderSim
from cpgmlp.training import run_folder

T = 0.05 * np.arange(1, 201)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = run_folder.run_dir(tmp_path_factory.mktemp("runs"), "speed", "cma", "cpg-0", 2)
    train.train_run(train.make_spec("speed", "cma", "cpg-0", seed=2, budget=10), out)
    return out


@pytest.fixture(scope="module")
def replay(run):
    return gait_media.replay_gait(run)


def rendering_or_skip():
    try:
        require_rendering()
    except RenderingUnavailable as error:
        if os.environ.get("CI"):
            raise
        pytest.skip(str(error))


def test_each_state_is_the_recorded_row(run, replay):
    recorded = run_folder.read_episode(run)
    assert len(replay.states) == len(recorded.time) == 201
    sim = SpiderSim()
    for row in (0, 1, 100, 200):
        state = replay.states[row]
        np.testing.assert_array_equal(state.xpos[sim.core], recorded.core_pos[row])
        np.testing.assert_array_equal(state.site_xpos[sim.feet], recorded.feet[row])


def test_a_replay_that_differs_from_the_record_is_refused(run, tmp_path):
    copy = shutil.copytree(run, tmp_path / "run")
    episode = pd.read_csv(copy / run_folder.FINAL_EPISODE)
    episode.loc[50, "core_x"] += 1e-9
    episode.to_csv(copy / run_folder.FINAL_EPISODE, index=False, float_format="%.17g")
    with pytest.raises(ValueError, match="core_pos differs"):
        gait_media.replay_gait(copy)


def test_video_has_one_frame_per_row(replay, tmp_path):
    rendering_or_skip()
    path = gait_media.write_video(replay, tmp_path / "gait.mp4", width=64, height=48)
    video = iio.imread(path, plugin="FFMPEG")
    assert video.shape == (201, 48, 64, 3)


def test_a_video_is_the_same_bytes_whatever_the_cpu_and_its_cores(replay, tmp_path,
                                                                     monkeypatch):
    rendering_or_skip()
    size = {"width": 320, "height": 240, "every": 4}  # the report's (threads matter there)
    video = gait_media.write_video(replay, tmp_path / "this-cpu.mp4", **size)
    # x264 told to use only SSE2, as on an older CPU than this one, and (where this machine has
    # several cores) given one core, as on a smaller machine: its default threads follow it.
    monkeypatch.setattr(gait_media, "X264_PARAMS", gait_media.X264_PARAMS + ":asm=SSE2")
    cores = os.sched_getaffinity(0)
    os.sched_setaffinity(0, {min(cores)})
    try:
        older = gait_media.write_video(replay, tmp_path / "sse2.mp4", **size)
    finally:
        os.sched_setaffinity(0, cores)
    assert video.read_bytes() == older.read_bytes()


def test_filmstrip_size_and_times(replay, tmp_path):
    rendering_or_skip()
    figure = gait_media.filmstrip_figure(replay, count=3, width=80, height=60)
    assert [ax.get_title() for ax in figure.axes] == ["t = 0.0 s", "t = 5.0 s", "t = 10.0 s"]
    path = gait_media.save_filmstrip(replay, tmp_path / "strip.png", count=3, width=80, height=60)
    assert iio.imread(path).shape[:2] == (60 + gait_media.TITLE_PIXELS, 240)


def test_feet_figure_size(run, tmp_path):
    path = gait_media.save_feet_figure(run, tmp_path / "feet.png")
    assert iio.imread(path).shape[:2] == (700, 800)


def swaying_feet(amplitudes: tuple[float, ...], frequency: float) -> EpisodeRecord:
    """An episode whose four feet sway at ``frequency`` with the given amplitudes."""
    rows = 201
    time = 0.05 * np.arange(rows)
    feet = np.zeros((rows, 4, 3))
    for foot, amplitude in enumerate(amplitudes):
        feet[:, foot, 2] = amplitude * np.sin(2 * np.pi * frequency * time) + 0.04
    return EpisodeRecord(time, np.zeros((rows, 3)), np.zeros((rows, 8)), np.zeros(rows), feet)


def foot_titles(record: EpisodeRecord) -> list[str]:
    return [ax.get_title(loc="left") for ax in gait_media.feet_figure(record).axes]


def test_a_rejected_foot_is_labelled_with_its_rule():
    record = swaying_feet((0.05, 0.6, 0.05, 0.05), 1.2)
    titles = foot_titles(record)
    assert titles[0].startswith("front: A = 0.0500 m, f = 1.20 Hz")  # three significant digits
    assert titles[1] == "left: fit rejected (|A| ≥ 0.5)"
    assert len(gait_media.feet_figure(record).axes[1].lines) == 2  # no fitted curve


@pytest.mark.parametrize(
    ("amplitude", "frequency", "offset", "reason"),
    [(0.05, 1.2, 0.04, None), (0.6, 1.2, 0.0, "|A| ≥ 0.5"), (0.05, 1.2, -0.7, "|c| ≥ 0.5"),
     (0.05, 0.1, 0.0, "f < 0.25 Hz")],
)
def test_fit_foot_names_the_rule(amplitude, frequency, offset, reason):
    z = amplitude * np.sin(2 * np.pi * frequency * T) + offset
    assert fit_foot(T, z).rejection == reason


def test_fit_foot_without_a_fit():
    z = np.sin(T)
    z[100] = np.nan
    foot = fit_foot(T, z)
    assert (foot.fit, foot.rejection, np.isnan(foot.swing)) == (None, "non-finite heights", True)


def test_a_foot_that_does_not_move_is_labelled_so():
    titles = foot_titles(swaying_feet((0.0001, 0.05, 0.05, 0.05), 0.8))
    assert titles[0].startswith("front: A = 1.00\u00a0×\u00a010⁻⁴ m, f = 0.800 Hz")
    assert titles[0].endswith("(does not move: swing 0.0994 mm)")  # 7.2 cycles kept: not A
    assert "does not move" not in titles[1]


def test_render_command_makes_a_runs_pictures(run, tmp_path, capsys):
    rendering_or_skip()
    assert main(["render", str(run), "--video", str(tmp_path / "v.mp4"), "--filmstrip",
                 str(tmp_path / "s.png"), "--feet", str(tmp_path / "f.png"), "--width", "64",
                 "--height", "48"]) == 0
    assert iio.imread(tmp_path / "v.mp4", plugin="FFMPEG").shape == (201, 48, 64, 3)
    assert (tmp_path / "s.png").stat().st_size > 1000 and (tmp_path / "f.png").is_file()
    assert capsys.readouterr().out.count("wrote") == 3


def test_render_command_refuses_a_folder_without_a_run(tmp_path, capsys):
    assert main(["render", str(tmp_path), "--feet", str(tmp_path / "f.png")]) == 2
    error = capsys.readouterr().err
    assert error.count("\n") == 1 and "no finished run" in error and "summary.json" in error
    assert not (tmp_path / "f.png").exists()


@pytest.mark.parametrize("argv", [["render"], ["render", "--video", "v.mp4"],
                                  ["render", "RUN"], ["render", "RUN", "--out", "r.png"]])
def test_render_command_needs_one_kind_of_output(argv, capsys):
    assert main(argv) == 2
    assert capsys.readouterr().err.count("\n") == 1


def test_render_command_without_rendering_says_so(run, tmp_path, monkeypatch, capsys):
    def unavailable() -> None:
        raise RenderingUnavailable("rendering needs a display or libosmesa6")

    monkeypatch.setattr("cpgmlp.simulation.gl.require_rendering", unavailable)
    assert main(["render", str(run), "--video", str(tmp_path / "v.mp4")]) == 1
    assert capsys.readouterr().err == "cpgmlp render: error: rendering needs a display or " \
                                      "libosmesa6\n"
    assert not (tmp_path / "v.mp4").exists()


def run_row(run, **changes):
    """The run table's row of ``run`` with the columns the gait choice reads."""
    record = run_folder.RunRecord.load(run)
    return {**{key: getattr(record, key) for key in ("reward", "group", "arch", "seed")},
            "speed": record.metrics["speed"],
            "robust_speed": record.robust["metrics"]["speed"], "flags": "", "marks": "",
            "run": str(run), **changes}


def test_each_group_leads_with_its_best_robust_gait_among_its_runs_without_flags_or_marks():
    rows = [  # seed: recorded, robust, flags, marks
        (1, 0.9, 0.2, "", ""), (2, 0.5, 0.6, "", ""), (3, 0.8, 0.7, "", "fragile"),
        (4, 0.9, 0.9, "tilt", ""), (5, 0.4, float("nan"), "", "")]
    table = pd.DataFrame(
        [{"reward": "speed", "group": group, "seed": seed, "speed": speed, "robust_speed": robust,
          "flags": flags, "marks": marks}
         for seed, speed, robust, flags, marks in rows for group in ("CMA/CPG", "CMA/MLP")]
        + [{"reward": "speed", "group": "PPO/MLP", "seed": seed, "speed": speed,
            "robust_speed": robust, "flags": flags, "marks": marks}
           for seed, speed, robust, flags, marks in rows[2:4]]
        + [{"reward": "gym", "group": "CMA/CPG", "seed": 1, "speed": 0.0, "robust_speed": 0.0,
            "gym": 50.0, "robust_gym": float("nan"), "flags": float("nan"), "marks": ""}])
    watched = gait_media.watched_runs(table)
    assert watched[["reward", "group", "seed"]].values.tolist() == [
        ["speed", "CMA/CPG", 2], ["speed", "CMA/MLP", 2], ["speed", "PPO/MLP", 4],
        ["gym", "CMA/CPG", 1]]


def test_gaits_filmed_side_by_side_are_the_same_files(run, tmp_path):
    rendering_or_skip()
    table = pd.DataFrame([run_row(run, group=group) for group in ("CMA/CPG", "PPO/CPG")])
    one = gait_media.best_run_gaits(table, tmp_path / "one", width=64, height=48)
    two = gait_media.best_run_gaits(table, tmp_path / "two", width=64, height=48, workers=2)
    assert one.equals(two) and len(two) == 2
    for name in one[list(REPORT_MEDIA)].to_numpy().ravel():
        assert (tmp_path / "one" / name).read_bytes() == (tmp_path / "two" / name).read_bytes()
    with pytest.raises(ValueError, match="workers must be at least 1, not 0"):
        gait_media.best_run_gaits(table, tmp_path / "none", workers=0)


def test_the_best_run_of_each_group_and_reward_is_filmed(run, tmp_path):
    rendering_or_skip()
    record = run_folder.RunRecord.load(run)
    table = pd.DataFrame([run_row(run, marks="fragile")])
    gaits = gait_media.best_run_gaits(table, tmp_path / "gaits", width=64, height=48)
    assert list(gaits.columns) == list(GAIT_COLUMNS)
    assert gaits.loc[0, ["value", "robust", "flags", "marks"]].tolist() == [
        record.metrics["speed"], record.robust["metrics"]["speed"], "", "fragile"]
    assert gaits[["reward", "group", "video"]].values.tolist() == [
        ["speed", "CMA/CPG", "speed-cma-cpg.mp4"]]
    assert pd.read_csv(tmp_path / "gaits" / "gaits.csv", keep_default_na=False).equals(gaits)
    for column in REPORT_MEDIA:
        assert (tmp_path / "gaits" / gaits.loc[0, column]).stat().st_size > 0
    poster = iio.imread(tmp_path / "gaits" / gaits.loc[0, "poster"])
    assert poster.shape[:2] == (48, 64)
    video = iio.imread(tmp_path / "gaits" / gaits.loc[0, "video"], plugin="FFMPEG")
    assert video.shape[0] == 201  # every row: 20 frames per second, the control rate
    fps = iio.immeta(tmp_path / "gaits" / gaits.loc[0, "video"], plugin="FFMPEG")["fps"]
    assert fps == 20
