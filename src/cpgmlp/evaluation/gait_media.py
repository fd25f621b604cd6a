"""Pictures of a run's gait: its champion's final episode filmed by a camera following the core
(an MP4 video and a filmstrip), and its feet's heights with the sinusoids the gait-diversity
analysis fits to them (docs/methods.md §7.6).

The episode is replayed on the simulated model by :func:`cpgmlp.simulation.rollout.rollout` (the
engine PPO
evaluates with, bit for bit the batch engine of CMA-ES) and checked against the run's recorded
``final_episode.csv``; each frame draws the very state a row of that record was read from.
"""

from __future__ import annotations

import copy
import functools
import multiprocessing
from collections.abc import Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from cpgmlp.analysis.aggregate import ROBUST_COLUMNS
from cpgmlp.analysis.diversity import best_runs as watched_runs
from cpgmlp.analysis.diversity import canonical, fit_foot, kept_samples, sinusoid
from cpgmlp.analysis.formats import number
from cpgmlp.analysis.gait_files import GAIT_COLUMNS
from cpgmlp.analysis.labels import REWARD_SUFFIX, paper_label
from cpgmlp.evaluation.champion import verify_replay
from cpgmlp.simulation.episode import CONTROL_PERIOD, FEET, SUBSTEPS, EpisodeRecord
from cpgmlp.simulation.gl import require_rendering
from cpgmlp.simulation.physics import SpiderSim
from cpgmlp.simulation.render import camera, draw, render_model, sized
from cpgmlp.simulation.rollout import rollout
from cpgmlp.training import trainers
from cpgmlp.training.run_folder import RunRecord, read_episode

VIDEO_FPS = round(1 / CONTROL_PERIOD)
"""One video frame per control step: 20 frames per second, so the video plays in real time."""
CAMERA_HEIGHT = 0.05
"""Metres: the height the camera looks at, above the core's (x, y)."""
TITLE_PIXELS = 40
"""Pixels above a filmstrip's frames for its title and the frames' times."""
X264_PARAMS = "cpu-independent=1:threads=1"
"""x264's options for every video: the same bytes from the same frames on any machine. By
default x264 picks algorithms by the CPU's instruction sets and runs 1.5 threads per core, and
both change the bytes, so re-rendering elsewhere would change every committed video. One thread
costs nothing measurable at 320 x 240."""


@dataclass(frozen=True)
class GaitReplay:
    """A run's final episode replayed: the run's record, the episode and, per row, the state
    read."""

    run: RunRecord
    record: EpisodeRecord
    states: list[mujoco.MjData]

    @property
    def title(self) -> str:
        return f"{run_title(self.run)} ({self.run.servo} servos)"


def run_title(run: RunRecord) -> str:
    """A run in the paper's names: ``CMA/CPG c6 on R_s, seed 1``."""
    return (f"{run.group} {paper_label(run.arch)} on R_{REWARD_SUFFIX[run.reward]}, "
            f"seed {run.seed}")


class _RowStates:
    """An ``each_substep`` hook keeping a copy of the data after each control step's last
    physics step: the state the record's row is read from."""

    def __init__(self, model: mujoco.MjModel) -> None:
        reset = mujoco.MjData(model)
        mujoco.mj_forward(model, reset)
        self.states = [reset]
        self.substeps = 0

    def __call__(self, data: mujoco.MjData) -> None:
        self.substeps += 1
        if self.substeps % SUBSTEPS == 0:
            self.states.append(copy.copy(data))


def replay_gait(run: Path) -> GaitReplay:
    """Replay the champion of the finished run ``run`` on its recorded servo constants, keeping
    every row's state; ``ValueError`` if the replay is not its ``final_episode.csv`` exactly."""
    recorded = RunRecord.load(run)
    policy = trainers.get(recorded.trainer).champion_policy(recorded.folder, recorded.arch)
    sim = SpiderSim(servo=recorded.servo_constants)
    hook = _RowStates(sim.model)
    record = verify_replay(rollout(policy, sim, each_substep=hook), recorded.folder,
                           recorded.metrics)
    return GaitReplay(recorded, record, hook.states)


def frames(replay: GaitReplay, rows: Sequence[int], width: int,
           height: int) -> Iterator[np.ndarray]:
    """RGB pictures ``(height, width, 3)`` of the given rows, the camera following the core."""
    require_rendering()
    model = sized(render_model(replay.run.servo_constants), width, height)
    data = mujoco.MjData(model)
    with mujoco.Renderer(model, height=height, width=width) as renderer:
        for row in rows:
            mujoco.mj_copyData(data, model, replay.states[row])
            x, y, _ = replay.record.core_pos[row]
            yield draw(renderer, data, camera(np.array([x, y, CAMERA_HEIGHT])))


def write_video(replay: GaitReplay, path: Path, width: int = 640, height: int = 480,
                every: int = 1) -> Path:
    """The whole episode as H.264 MP4 in real time: every ``every``-th row (all 201 by default,
    the reset state first) at :data:`VIDEO_FPS` / ``every`` frames per second. Odd sizes are
    rounded up to even ones, as H.264 needs. Encoded with :data:`X264_PARAMS`."""
    import imageio.v2 as imageio

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with imageio.get_writer(path, format="FFMPEG", fps=VIDEO_FPS / every, codec="libx264",
                            macro_block_size=2, ffmpeg_log_level="error",
                            output_params=["-x264-params", X264_PARAMS]) as writer:
        for frame in frames(replay, range(0, len(replay.states), every), width, height):
            writer.append_data(frame)
    return path


def save_poster(replay: GaitReplay, path: Path, width: int = 640, height: int = 480) -> Path:
    """The frame at :data:`POSTER_TIME` as a PNG, the video's poster."""
    import imageio.v2 as imageio

    row = min(len(replay.states) - 1, round(POSTER_TIME / CONTROL_PERIOD))
    (frame,) = frames(replay, [row], width, height)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    imageio.imwrite(path, frame)
    return path


def filmstrip_rows(record: EpisodeRecord, count: int) -> np.ndarray:
    """``count`` rows evenly spaced from the reset state to the last step."""
    return np.linspace(0, record.steps, count).round().astype(int)


def filmstrip_figure(replay: GaitReplay, count: int = 6, width: int = 320,
                     height: int = 240) -> Figure:
    """``count`` frames side by side, each titled with its time: ``count · width`` ×
    ``height + TITLE_PIXELS`` pixels at 100 dpi."""
    rows = filmstrip_rows(replay.record, count)
    figure = Figure(figsize=(count * width / 100, (height + TITLE_PIXELS) / 100), dpi=100)
    figure.subplots_adjust(left=0, right=1, bottom=0, top=height / (height + TITLE_PIXELS),
                           wspace=0)
    figure.suptitle(replay.title, fontsize=9, y=0.995, va="top")
    axes = np.atleast_1d(figure.subplots(1, count))
    for ax, row, image in zip(axes, rows, frames(replay, rows, width, height), strict=True):
        ax.imshow(image)
        ax.set_axis_off()
        ax.set_title(f"t = {replay.record.time[row]:.1f} s", fontsize=8, pad=2)
    return figure


def save_filmstrip(replay: GaitReplay, path: Path, count: int = 6, width: int = 320,
                   height: int = 240) -> Path:
    """Write :func:`filmstrip_figure` as PNG."""
    return _save(filmstrip_figure(replay, count, width, height), path)


def feet_figure(record: EpisodeRecord, title: str = "") -> Figure:
    """Each foot's height z(t) (rows 1…n) with the sinusoid fitted to its kept samples, or why
    the fit is rejected (:func:`cpgmlp.analysis.diversity.fit_foot`)."""
    figure = Figure(figsize=(8, 7), dpi=100, layout="constrained")
    axes = figure.subplots(len(FEET), 1, sharex=True)
    time, heights = record.time[1:], record.feet[1:, :, 2]
    for ax, foot, z in zip(axes, FEET, heights.T, strict=True):
        kept_t, kept_z = kept_samples(time, z)
        ax.plot(time, z, color="0.75", lw=1, label="z(t)")
        ax.plot(kept_t, kept_z, ".", ms=3, color="C0", label="fitted samples (transient dropped)")
        ax.set_title(_foot_label(foot, time, z, ax), fontsize=9, loc="left")
        ax.set_ylabel("z (m)")
    axes[0].legend(fontsize=7, loc="upper right", ncols=3)
    axes[-1].set_xlabel("time (s)")
    if title:
        figure.suptitle(title, fontsize=10)
    return figure


def _foot_label(foot: str, time: np.ndarray, z: np.ndarray, ax: Any) -> str:
    """Draw the foot's accepted fit on ``ax``; its title: the fitted values or the rejection."""
    fitted = fit_foot(time, z)
    if fitted.rejection is not None:
        return f"{foot}: fit rejected ({fitted.rejection})"
    amplitude, frequency, phase, offset = canonical(fitted.fit)  # A ≥ 0, the same curve
    kept_t, _ = kept_samples(time, z)
    ax.plot(kept_t, sinusoid(kept_t, amplitude, 2 * np.pi * frequency, phase, offset),
            color="C3", lw=1.2, label="A·sin(2πft + φ) + c")
    still = f" (does not move: swing {number(fitted.swing * 1000)} mm)" if fitted.still else ""
    return (f"{foot}: A = {number(amplitude)} m, f = {number(frequency)} Hz, "
            f"φ = {number(phase)}, c = {number(offset)} m{still}")


def save_feet_figure(run: Path, path: Path) -> Path:
    """Write the feet figure of the run folder's ``final_episode.csv`` as PNG."""
    title = f"{run_title(RunRecord.load(run))}: foot heights"
    return _save(feet_figure(read_episode(run), title), path)


def _save(figure: Figure, path: Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path)
    return path


REPORT_VIDEO_EVERY = 1
"""The report's videos keep every row: 20 frames per second, the control rate, in real time
(every second row would undersample CPG feet at 2–3.4 Hz)."""
POSTER_TIME = 5.0
"""Seconds into the episode of the frame a video shows before it plays (and in print)."""


def _text(cell: Any) -> str:
    """A run table's ``flags`` or ``marks`` cell as text ("" for none, also when read back as
    NaN)."""
    return cell if isinstance(cell, str) else ""


def best_run_gaits(runs: pd.DataFrame, folder: Path, root: str | Path = ".",
                   width: int = 320, height: int = 240, workers: int = 1) -> pd.DataFrame:
    """The video, filmstrip and feet figure of each group's run on each reward chosen by
    :func:`watched_runs` (the run table's ``run`` folders under ``root``) in ``folder``, listed
    in ``folder/gaits.csv`` (:data:`~cpgmlp.analysis.gait_files.GAIT_COLUMNS` columns: ``value`` the
    recorded metric, ``robust`` the robust value). ``workers`` processes film the runs side by
    side (the files are the same)."""
    if workers < 1:
        raise ValueError(f"workers must be at least 1, not {workers}")
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    best = list(watched_runs(runs).itertuples())
    runs_filmed = [Path(root) / row.run for row in best]
    stems = [f"{row.reward}-{row.group.replace('/', '-').lower()}" for row in best]
    film = functools.partial(film_gait, folder=folder, width=width, height=height)
    if workers == 1 or len(best) < 2:
        files = list(map(film, runs_filmed, stems))
    else:
        with ProcessPoolExecutor(min(workers, len(best)),
                                 mp_context=multiprocessing.get_context("spawn")) as pool:
            files = list(pool.map(film, runs_filmed, stems))
    rows = [{"reward": row.reward, "group": row.group, "arch": row.arch, "seed": row.seed,
             "value": getattr(row, row.reward),
             "robust": getattr(row, ROBUST_COLUMNS[row.reward]),
             "flags": _text(row.flags), "marks": _text(row.marks), "run": row.run, **names}
            for row, names in zip(best, files, strict=True)]
    table = pd.DataFrame(rows, columns=list(GAIT_COLUMNS))
    table.to_csv(folder / "gaits.csv", index=False)
    return table


def film_gait(run: Path, stem: str, folder: Path, width: int, height: int) -> dict[str, str]:
    """The video, poster, filmstrip and feet figure of ``run`` as ``folder/<stem>*`` files; their
    names by :data:`~cpgmlp.analysis.gait_files.REPORT_MEDIA` column."""
    replay = replay_gait(run)
    files = {"video": f"{stem}.mp4", "filmstrip": f"{stem}-filmstrip.png",
             "feet": f"{stem}-feet.png", "poster": f"{stem}-poster.png"}
    write_video(replay, folder / files["video"], width, height, every=REPORT_VIDEO_EVERY)
    save_poster(replay, folder / files["poster"], width, height)
    save_filmstrip(replay, folder / files["filmstrip"], width=width // 2, height=height // 2)
    save_feet_figure(run, folder / files["feet"])
    return files
