"""The run folder: its layout and the files in it (``summary.json``, read as one typed
:class:`RunRecord`; ``curve.csv``; ``final_episode.csv``) and its atomic completion.

A run folder is complete or absent. Training works in ``<run>.partial/`` (its checkpoint lives
there, so a killed run resumes); the finished files are written there, the summary last, then the
checkpoint is removed and the folder renamed to ``<run>/`` in one step (:func:`finish`). A folder
with ``summary.json`` is a finished run, also a ``.partial`` one, which the next attempt publishes
as it is. The one process training it holds its claim (:mod:`cpgmlp.training.claim`).

A file of a run folder that cannot be read is named, with what to do about it
(:class:`RunFolderError`); one that training can do without (a checkpoint, the record of the
attempts) is set aside instead (:func:`set_aside`), so that a damaged or outdated folder never
stops a study.
"""

from __future__ import annotations

import io
import json
import os
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from cpgmlp.robot import ServoSet, hinge_names, servo_set
from cpgmlp.simulation.episode import FEET, NUM_HINGES, EpisodeRecord

SUMMARY = "summary.json"

CURVE = "curve.csv"

FINAL_EPISODE = "final_episode.csv"

CHECKPOINT = "checkpoint.pkl"
"""A trainer's checkpoint in ``<run>.partial``: only for resuming, so a published run has none."""


class RunExistsError(ValueError):
    """The output folder already holds a finished run."""


class RunFolderError(ValueError):
    """A file of a run folder that cannot be used; the message names it and what to do."""


REPAIR = ("copy the run folder again from where it was trained, or move it away and train the "
          "run again")
"""What to do about a damaged file of a finished run."""


def damaged(path: Path, problem: object) -> RunFolderError:
    """The error of the finished run's file ``path`` that cannot be read for ``problem``."""
    return RunFolderError(f"cannot read {str(path)!r}: {_one_line(problem)}; {REPAIR}")


def _one_line(text: object) -> str:
    return " ".join(str(text).split())


def set_aside(path: Path, what: str, why: str, reason: str, then: str) -> Path:
    """Move the unreadable ``what`` (a checkpoint, ...) at ``path`` aside in its folder, as
    ``<stem>.<why><suffix>`` (``checkpoint.damaged.pkl``; numbered if that is taken), and say so
    in one line on stderr naming the file, the ``reason`` and what happens ``then``. Nothing is
    deleted: a later look can still tell what it was."""
    path = Path(path)
    target = path.with_name(f"{path.stem}.{why}{path.suffix}")
    number = 2
    while target.exists():
        target = path.with_name(f"{path.stem}.{why}-{number}{path.suffix}")
        number += 1
    os.replace(path, target)
    print(f"cpgmlp: set aside the {what} {path}: {_one_line(reason)}; kept as {target.name}, "
          f"{then}", file=sys.stderr, flush=True)
    return target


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
    """Make the run visible: remove its checkpoint, then rename ``partial`` to ``out``. Only a
    ``partial`` holding its summary is published, so a process ended anywhere in here leaves a
    finished ``.partial`` folder, which the next attempt publishes (:func:`is_finished`)."""
    if not is_finished(partial):
        raise RuntimeError(f"{partial} has no {SUMMARY}; refusing to publish it")
    (partial / CHECKPOINT).unlink(missing_ok=True)
    if out.exists():
        out.rmdir()  # an empty folder made by a workflow engine
    os.replace(partial, out)
    return out


_NOT_GIVEN = object()

_KINDS: dict[type, str] = {str: "a string", int: "an integer", float: "a number",
                           dict: "a JSON object"}


@dataclass(frozen=True)
class RunRecord:
    """A finished run's ``summary.json``, typed: what the package reads of it, from one loader
    (:meth:`load`) that names the file and the entry it cannot use.

    Older summaries load too: ``used`` made before that key is kept under the budget's unit
    (``evaluations``, ``timesteps``); ``servo_constants`` made before that key are the named
    setting's; ``physics_checks`` and ``robust`` are None for a run made before they existed;
    ``attempts`` is 1 for a run made before attempts were counted. ``stored`` is the file's
    mapping as written (its keys in their order, trainer-specific entries such as ``popsize``
    included): what a rewrite of the summary starts from, so that a rewrite changes only what it
    means to.
    """

    folder: Path
    reward: str
    trainer: str
    arch: str
    condition: str
    group: str
    seed: int
    params: int
    budget: int
    budget_unit: str
    used: int
    stop_reason: str
    quirk_set: str
    servo: str
    servo_constants: ServoSet
    metrics: dict[str, float]
    physics_checks: dict[str, Any] | None = field(repr=False)
    robust: dict[str, Any] | None = field(repr=False)
    wall_time_s: float
    attempts: int
    versions: dict[str, str] = field(repr=False)
    git_commit: str
    host: str
    stored: dict[str, Any] = field(repr=False, compare=False)

    @classmethod
    def load(cls, folder: str | Path) -> RunRecord:
        """The record of the finished run in ``folder``: ``ValueError`` if it has none,
        :class:`RunFolderError` naming the file and the entry if it is corrupt, lacks an entry
        or holds one of another type."""
        folder = Path(folder)
        path = folder / SUMMARY
        try:
            stored = json.loads(path.read_text())
        except FileNotFoundError:
            raise ValueError(f"no finished run at {str(folder)!r}: {SUMMARY} is missing") from None
        except (json.JSONDecodeError, UnicodeDecodeError) as error:
            raise RunFolderError(f"corrupt {str(path)!r}: {_one_line(error)}; {REPAIR}") from None
        if not isinstance(stored, dict):
            raise RunFolderError(f"corrupt {str(path)!r}: it holds no JSON object; {REPAIR}")

        def entry(key: str, kind: type, default: Any = _NOT_GIVEN) -> Any:
            if key not in stored and default is not _NOT_GIVEN:
                return default
            if key not in stored:
                raise RunFolderError(f"corrupt {str(path)!r}: it lacks {key!r}; {REPAIR}")
            value = stored[key]
            number = kind is float and isinstance(value, int)
            if isinstance(value, bool) or not (isinstance(value, kind) or number):
                raise RunFolderError(f"corrupt {str(path)!r}: {key} is {value!r}, not "
                                     f"{_KINDS[kind]}; {REPAIR}")
            return value

        unit = entry("budget_unit", str)
        servo = entry("servo", str)
        constants = entry("servo_constants", dict, None)
        try:
            servo_constants = servo_set(servo) if constants is None else ServoSet(**constants)
        except (TypeError, ValueError) as error:
            raise RunFolderError(f"corrupt {str(path)!r}: servo_constants {constants!r} or "
                                 f"servo {servo!r}: {_one_line(error)}; {REPAIR}") from None
        return cls(
            folder=folder, reward=entry("reward", str), trainer=entry("trainer", str),
            arch=entry("arch", str), condition=entry("condition", str),
            group=entry("group", str), seed=entry("seed", int), params=entry("params", int),
            budget=entry("budget", int), budget_unit=unit,
            used=entry("used" if "used" in stored else unit, int),
            stop_reason=entry("stop_reason", str), quirk_set=entry("quirk_set", str),
            servo=servo, servo_constants=servo_constants, metrics=entry("metrics", dict),
            physics_checks=entry("physics_checks", dict, None),
            robust=entry("robust", dict, None), wall_time_s=float(entry("wall_time_s", float)),
            attempts=entry("attempts", int, 1), versions=entry("versions", dict),
            git_commit=entry("git_commit", str), host=entry("host", str), stored=stored)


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
    text = path.read_bytes()
    if not text.endswith(b"\n"):  # every line written ends with one
        raise damaged(path, "it is cut short in its last line")
    try:
        frame = pd.read_csv(io.BytesIO(text))
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as error:
        raise damaged(path, error) from None
    missing = set(episode_columns()) - set(frame.columns)
    if missing:
        raise damaged(path, f"it lacks the columns {sorted(missing)}")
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


def is_json(value: Any) -> bool:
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
    if is_json(value):
        return value
    if isinstance(value, type) or callable(value):
        return f"{value.__module__}.{value.__qualname__}"
    return repr(value)
