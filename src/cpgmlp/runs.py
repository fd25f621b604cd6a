"""The run folder: layout, ``summary.json`` schema, provenance and atomic completion.

A run folder is complete or absent. Training works in ``<run>.partial/`` (checkpoints live
there, so a killed run resumes); the finished files are written there and the folder is then
renamed to ``<run>/`` in one step. A folder with ``summary.json`` is a finished run.
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
import time
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from cpgmlp import trainers
from cpgmlp.atomic import write_json_atomic
from cpgmlp.conditions import parse_condition
from cpgmlp.episode import FEET, NUM_HINGES, EpisodeRecord
from cpgmlp.quirks import quirk_set as named_quirk_set
from cpgmlp.rewards import check_reward, episodic_all
from cpgmlp.robot import DEFAULT_SERVO, ServoLike, ServoSet, hinge_names, servo_set
from cpgmlp.trainers.base import RunSpec, TrainingResult, check_seed

SUMMARY = "summary.json"
CURVE = "curve.csv"
FINAL_EPISODE = "final_episode.csv"
PACKAGES = ("cpgmlp", "numpy", "scipy", "mujoco", "gymnasium", "cma", "stable-baselines3", "torch")


class RunExistsError(ValueError):
    """The output folder already holds a finished run."""


def run_dir(root: Path, reward: str, trainer: str, arch: str, seed: int) -> Path:
    """``<root>/<reward>/<trainer>-<arch>/seed-<seed>``."""
    return Path(root) / reward / f"{trainer}-{arch}" / f"seed-{seed}"


def partial_dir(out: Path) -> Path:
    """Where an unfinished run of ``out`` works."""
    return out.with_name(out.name + ".partial")


def is_finished(out: Path) -> bool:
    return (Path(out) / SUMMARY).is_file()


def ensure_not_finished(out: Path) -> None:
    """Refuse to train into a folder that holds a finished run (nothing is touched)."""
    out = Path(out)
    if is_finished(out):
        raise RunExistsError(f"output folder {str(out)!r} already holds a finished run")
    if out.exists() and any(out.iterdir()):
        raise RunExistsError(f"output folder {str(out)!r} exists and is not a run folder")


def finish(partial: Path, out: Path) -> Path:
    """Make the run visible: rename ``partial`` to ``out`` (after the summary is written)."""
    if not (partial / SUMMARY).is_file():
        raise RuntimeError(f"{partial} has no {SUMMARY}; refusing to publish it")
    if out.exists():
        out.rmdir()  # an empty folder made by a workflow engine
    os.replace(partial, out)
    return out


def read_summary(out: Path) -> dict[str, Any]:
    """The run's summary; ``ValueError`` naming the path if missing or corrupt."""
    path = Path(out) / SUMMARY
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        raise ValueError(f"no finished run at {str(out)!r}: {SUMMARY} is missing") from None
    except json.JSONDecodeError as error:
        raise ValueError(f"corrupt {str(path)!r}: {error}") from None


def episode_columns() -> list[str]:
    """Column names of ``final_episode.csv``."""
    actions = [f"action_{name}" for name in hinge_names()]
    feet = [f"foot_{leg}_{axis}" for leg in FEET for axis in "xyz"]
    return ["step", "time", "core_x", "core_y", "core_z", *actions, "contact", *feet]


def episode_frame(record: EpisodeRecord) -> pd.DataFrame:
    """The record as a table, one row per control step (row 0 the reset state)."""
    if record.contact is None:
        raise ValueError("an episode recorded without the contact term cannot be written")
    rows = record.steps + 1
    values = np.column_stack([
        np.arange(rows), record.time, record.core_pos, record.action, record.contact,
        record.feet.reshape(rows, -1),
    ])
    frame = pd.DataFrame(values, columns=episode_columns())
    frame["step"] = frame["step"].astype(int)
    return frame


def read_episode(path: Path) -> EpisodeRecord:
    """An episode record from ``final_episode.csv`` (or a run folder holding one)."""
    path = Path(path)
    if path.is_dir():
        path = path / FINAL_EPISODE
    frame = pd.read_csv(path)
    missing = set(episode_columns()) - set(frame.columns)
    if missing:
        raise ValueError(f"{str(path)!r} lacks columns {sorted(missing)}")
    actions = [f"action_{name}" for name in hinge_names()]
    feet = [f"foot_{leg}_{axis}" for leg in FEET for axis in "xyz"]
    return EpisodeRecord(
        time=frame["time"].to_numpy(),
        core_pos=frame[["core_x", "core_y", "core_z"]].to_numpy(),
        action=frame[actions].to_numpy().reshape(-1, NUM_HINGES),
        contact=frame["contact"].to_numpy(),
        feet=frame[feet].to_numpy().reshape(-1, len(FEET), 3),
    )


def write_episode(record: EpisodeRecord, path: Path) -> None:
    # 17 significant digits: a float64 read back is the same float64.
    episode_frame(record).to_csv(path, index=False, float_format="%.17g")


def versions() -> dict[str, str]:
    """Installed versions of the packages a result depends on, and Python's."""
    found = {"python": platform.python_version()}
    for package in PACKAGES:
        try:
            found[package] = metadata.version(package)
        except metadata.PackageNotFoundError:
            found[package] = "not installed"
    return found


SOURCE_PATHS = ("src", "notebooks", "rules", "Snakefile", "config", "pyproject.toml",
                "environment.lock")
"""What a result depends on in the checkout; a change there, untracked files included, makes
the commit ``-dirty``."""


def git_commit() -> str | None:
    """The source tree's commit, with ``-dirty`` if a file of :data:`SOURCE_PATHS` is modified
    or untracked; None outside a checkout."""
    here = Path(__file__).resolve().parent
    try:
        top = subprocess.run(["git", "rev-parse", "--show-toplevel"], cwd=here,
                             capture_output=True, text=True, check=True).stdout.strip()
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=top, capture_output=True,
                                text=True, check=True).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=all", "--", *SOURCE_PATHS],
            cwd=top, capture_output=True, text=True, check=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return None
    return commit + ("-dirty" if dirty else "")


def cpu_model() -> str:
    """The CPU's model name (from /proc/cpuinfo on Linux), else what ``platform`` knows."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def blas() -> str:
    """numpy's BLAS library and version."""
    info = np.show_config(mode="dicts")["Build Dependencies"]["blas"]
    return f"{info.get('name', '?')} {info.get('version', '?')}"


def provenance(wall_time: float, attempts: int = 1, command: str | None = None) -> dict[str, Any]:
    """Where, when and with what a run was made; ``wall_time`` sums its ``attempts``."""
    return {
        "wall_time_s": wall_time,
        "attempts": attempts,
        "versions": versions(),
        "git_commit": git_commit(),
        "host": platform.node(),
        "cpu": cpu_model(),
        "blas": blas(),
        "command": command or " ".join([Path(sys.argv[0]).name, *sys.argv[1:]]),
    }


def default_budget(trainer: str) -> int:
    """The paper's budget: 10,000 evaluations (cma) or 2,000,000 timesteps (ppo)."""
    return trainers.get(trainer).default_budget


def make_spec(
    reward: str,
    trainer: str,
    arch: str,
    seed: int,
    budget: int | None = None,
    quirk_set: str = "paper",
    servo: str = DEFAULT_SERVO,
    workers: int = 1,
    checkpoint_every: int = 10,
) -> RunSpec:
    """A validated :class:`RunSpec`; ``ValueError`` naming the first bad value, before any work."""
    check_reward(reward)
    parse_condition(f"{trainer}-{arch}")  # a trainer that cannot train this architecture
    check_seed(seed)
    trainer_ = trainers.get(trainer)
    budget = trainer_.check_budget(trainer_.default_budget if budget is None else budget, arch)
    return RunSpec(reward=reward, trainer=trainer, arch=arch, seed=int(seed), budget=budget,
                   quirk_set=named_quirk_set(quirk_set), servo=servo, workers=workers,
                   checkpoint_every=checkpoint_every)


def summary(spec: RunSpec, result: TrainingResult, seconds: list[float],
            checks: dict[str, Any], command: str | None = None) -> dict[str, Any]:
    """The ``summary.json`` payload of a finished run: ``seconds`` of each attempt, ``checks``
    the final episode's physics checks (:func:`cpgmlp.diagnostics.inspect`)."""
    condition = parse_condition(f"{spec.trainer}-{spec.arch}")
    unit = trainers.get(spec.trainer).unit
    return {
        "reward": spec.reward,
        "trainer": spec.trainer,
        "arch": spec.arch,
        "condition": condition.name,
        "group": condition.group,
        "depth": condition.depth,
        "width": condition.width,
        "neighbourhood": condition.neighbourhood,
        "seed": spec.seed,
        "params": condition.num_params,
        "budget": spec.budget,
        "budget_unit": unit,
        "used": result.used,
        "stop_reason": result.stop_reason,
        "quirk_set": spec.quirk_set.name,
        "quirks": list(spec.quirk_set.quirks),
        "servo": spec.servo,
        "servo_constants": servo_set(spec.servo).as_dict(),
        "trainer_options": as_json(result.options),
        "metrics": episodic_all(result.final_episode),
        "physics_checks": checks,
        **{key: value for key, value in result.extra.items() if _is_json(value)},
        **provenance(sum(seconds), len(seconds), command),
    }


def _is_json(value: Any) -> bool:
    return isinstance(value, str | int | float | bool | type(None))


def as_json(value: Any) -> Any:
    """``value`` as JSON can hold it: mappings and sequences element by element, numbers and
    strings as they are, a class or function by its qualified name, anything else by ``repr``."""
    if isinstance(value, dict):
        return {str(key): as_json(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [as_json(item) for item in value]
    if isinstance(value, np.generic):
        return value.item()
    if _is_json(value):
        return value
    if isinstance(value, type) or callable(value):
        return f"{value.__module__}.{value.__qualname__}"
    return repr(value)


def used(summary: Mapping[str, Any]) -> int:
    """What a run used of its budget (``budget_unit``): under ``used``, or, in summaries made
    before that key, under the unit's name."""
    return int(summary["used"] if "used" in summary else summary[summary["budget_unit"]])


ATTEMPTS = "attempts.json"
"""Wall seconds of each attempt at a run, kept in ``<run>.partial`` until it finishes; the
attempt under way is kept as ``{"started": <epoch seconds>}``."""


def _killed_attempt_seconds(started: float, partial: Path) -> float:
    """Seconds from ``started`` to the last file an attempt killed without notice (SIGTERM,
    SIGKILL, a cancelled cluster job) wrote into ``partial``: its work up to its last checkpoint."""
    written = [path.stat().st_mtime for path in partial.rglob("*")
               if path.is_file() and path.name != ATTEMPTS]
    return max(0.0, max(written, default=started) - started)


@contextmanager
def _timed_attempt(partial: Path) -> Iterator[list[float]]:
    """Time one attempt at a run into ``partial``'s ledger, also when it fails, is interrupted
    or is killed; yield the seconds of every attempt, this one last."""
    ledger = partial / ATTEMPTS
    entries = json.loads(ledger.read_text()) if ledger.is_file() else []
    seconds = [entry if isinstance(entry, float | int)
               else _killed_attempt_seconds(entry["started"], partial) for entry in entries]
    write_json_atomic(ledger, [*seconds, {"started": time.time()}])
    seconds.append(0.0)
    start = time.perf_counter()
    try:
        yield seconds
    finally:
        seconds[-1] = time.perf_counter() - start
        write_json_atomic(ledger, seconds)


def train_run(spec: RunSpec, out: Path, progress: bool = False,
              command: str | None = None) -> Path:
    """Train ``spec`` into the run folder ``out``, resuming an interrupted attempt.

    ``command`` is what made the run, for its summary (default: this process's command line).
    The summary's wall time sums every attempt. A failure to write (read-only folder, full
    disk) raises ``OSError`` naming the folder; the run is then not published, and its
    checkpoints stay for a later attempt.
    """
    out = Path(out)
    ensure_not_finished(out)
    trainer = trainers.get(spec.trainer)
    partial = partial_dir(out)
    try:
        partial.mkdir(parents=True, exist_ok=True)
        with _timed_attempt(partial) as seconds:
            result = trainer.train(spec, partial, progress=progress)
        _write_results(spec, result, partial, seconds, command)
    except OSError as error:
        raise OSError(error.errno, f"cannot write the run folder {partial}: "
                                   f"{error.strerror or error}") from error
    return finish(partial, out)


def _write_results(spec: RunSpec, result: TrainingResult, partial: Path, seconds: list[float],
                   command: str | None) -> None:
    """The finished files, the summary last (its presence marks the run complete). The physics
    checks replay the saved champion, so they describe exactly what a reader replays."""
    trainer = trainers.get(spec.trainer)
    pd.DataFrame(result.curve).to_csv(partial / CURVE, index=False)
    write_episode(result.final_episode, partial / FINAL_EPISODE)
    trainer.save_champion(result.champion, partial)
    checks = _inspect_champion(partial, spec.trainer, spec.arch, spec.servo,
                               episodic_all(result.final_episode))
    (partial / ATTEMPTS).unlink()
    write_json_atomic(partial / SUMMARY, summary(spec, result, seconds, checks, command))


def recorded_servo(summary: dict[str, Any]) -> ServoSet:
    """The servo constants a run was trained on: the three numbers its summary records, or,
    for a run that records only its setting's name, that setting's constants."""
    if "servo_constants" in summary:
        return ServoSet(**summary["servo_constants"])
    return servo_set(summary["servo"])


def verify_replay(replayed: EpisodeRecord, folder: Path,
                  metrics: Mapping[str, float] | None = None) -> EpisodeRecord:
    """``replayed`` if it is the run's recorded final episode bit for bit: the same core
    positions, actions and feet as ``folder``'s :data:`FINAL_EPISODE`, and the same metrics
    as the run's summary (or ``metrics``). The contact term is not compared row by row: its
    last bits follow the summation order of the code that recorded it (up to 4e-15 apart in
    runs of older versions), and R_g, the metric that reads it, is compared. The one notion
    of "replays bit for bit" of the package; ``ValueError`` naming the run and what differs."""
    metrics = read_summary(folder)["metrics"] if metrics is None else metrics
    if episodic_all(replayed) != dict(metrics):
        raise ValueError(f"the champion of {str(folder)!r} replays to {episodic_all(replayed)}, "
                         f"not to the recorded {dict(metrics)}")
    recorded = read_episode(folder)
    for name in ("core_pos", "action", "feet"):
        if not np.array_equal(getattr(replayed, name), getattr(recorded, name)):
            raise ValueError(f"the champion of {str(folder)!r} replays to another episode than "
                             f"its {FINAL_EPISODE} ({name} differs)")
    return replayed


def _inspect_champion(folder: Path, trainer: str, arch: str, servo: ServoLike,
                      metrics: Mapping[str, float]) -> dict[str, Any]:
    """The physics checks of the champion saved in ``folder`` (:func:`cpgmlp.diagnostics.
    inspect`), after checking that it replays to its final episode and ``metrics`` bit for bit
    (:func:`verify_replay`)."""
    replayed, checks = _replay_champion(folder, trainer, arch, servo)
    try:
        verify_replay(replayed, folder, metrics)
    except ValueError as error:
        raise ValueError(f"{error}; physics checks not written") from None
    return checks


def _replay_champion(folder: Path, trainer: str, arch: str,
                     servo: ServoLike) -> tuple[EpisodeRecord, dict[str, Any]]:
    """The episode of the champion saved in ``folder`` and its physics checks
    (:func:`cpgmlp.diagnostics.inspect`)."""
    from cpgmlp.diagnostics import inspect
    from cpgmlp.physics import SpiderSim

    policy = trainers.get(trainer).champion_policy(folder, arch)
    return inspect(policy, SpiderSim(servo=servo))


def replay(out: Path, servo: ServoLike | None = None) -> EpisodeRecord:
    """The final episode of a finished run's champion, replayed on its recorded servo constants
    (:func:`recorded_servo`; or on ``servo``)
    by its trainer's engine (CMA-ES: the batch engine; PPO: the env's simulation)."""
    from cpgmlp.robot import build_model

    record = read_summary(out)
    return trainers.get(record["trainer"]).champion_episode(
        Path(out), record["arch"], build_model(servo or recorded_servo(record)))


def verified_replay(out: Path) -> EpisodeRecord:
    """:func:`replay` on the run's own servo constants, checked by :func:`verify_replay`."""
    return verify_replay(replay(out), Path(out))


def add_physics_checks(out: Path) -> dict[str, Any]:
    """Replay a finished run's champion, check that it gives the recorded metrics bit for bit,
    and write this version's physics checks into ``summary.json`` (for runs made before the
    checks, or some of them, existed). ``ValueError`` if the replay differs; the summary is
    then left untouched."""
    out = Path(out)
    record = read_summary(out)
    checks = _inspect_champion(out, record["trainer"], record["arch"], recorded_servo(record),
                               record["metrics"])
    updated: dict[str, Any] = {}
    for key, value in record.items():
        if key != "physics_checks":
            updated[key] = value
        if key == "metrics":
            updated["physics_checks"] = checks
    write_json_atomic(out / SUMMARY, updated)
    return checks


def reevaluate(out: Path) -> dict[str, float]:
    """Evaluate a finished run's champion again with this version's evaluator, and rewrite its
    final episode, metrics and physics checks (for runs whose evaluation changed after they
    trained, docs/methods.md §6.1). ``summary.json`` keeps what it replaced under
    ``reevaluated``, with the commit and CPU of the re-evaluation; the curve stays as trained."""
    out = Path(out)
    record = read_summary(out)
    episode, checks = _replay_champion(out, record["trainer"], record["arch"],
                                       recorded_servo(record))
    write_episode(episode, out / FINAL_EPISODE)
    metrics = episodic_all(episode)
    reevaluated = {"previous_metrics": record["metrics"], "git_commit": git_commit(),
                   "cpu": cpu_model()}
    write_json_atomic(out / SUMMARY, {**record, "metrics": metrics, "physics_checks": checks,
                                      "reevaluated": reevaluated})
    return metrics
