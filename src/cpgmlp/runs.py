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
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from cpgmlp.conditions import Condition, parse_condition
from cpgmlp.episode import FEET, NUM_HINGES, EpisodeRecord
from cpgmlp.profiles import profile
from cpgmlp.rewards import check_reward, episodic_all
from cpgmlp.robot import hinge_names
from cpgmlp.trainers.base import DEFAULT_BUDGETS, RunSpec, TrainingResult, seed_everything

SUMMARY = "summary.json"
CURVE = "curve.csv"
FINAL_EPISODE = "final_episode.csv"
GENOME = "champion.npy"
MODEL = "model.zip"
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


def write_json_atomic(path: Path, payload: dict[str, Any]) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(payload, indent=2, sort_keys=False) + "\n")
    os.replace(tmp, path)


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


def git_commit() -> str | None:
    """The source tree's commit (with ``-dirty`` if modified), or None outside a checkout."""
    here = Path(__file__).resolve().parent
    try:
        commit = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True, check=True
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=here, capture_output=True, text=True, check=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return None
    return commit + ("-dirty" if dirty else "")


def provenance(wall_time: float) -> dict[str, Any]:
    """Where, when and with what a run was made."""
    return {
        "wall_time_s": wall_time,
        "versions": versions(),
        "git_commit": git_commit(),
        "host": platform.node(),
        "command": " ".join([Path(sys.argv[0]).name, *sys.argv[1:]]),
    }


def _trainer(name: str):
    if name == "cma":
        from cpgmlp.trainers import cma

        return cma
    if name == "ppo":
        from cpgmlp.trainers import ppo

        return ppo
    raise ValueError(f"unknown trainer {name!r}; expected cma or ppo")


def default_budget(trainer: str) -> int:
    """The paper's budget: 10,000 evaluations (cma) or 2,000,000 timesteps (ppo)."""
    return DEFAULT_BUDGETS[trainer]


def minimum_budget(condition: Condition) -> int:
    """One CMA-ES generation, or one PPO rollout of its 8 environments."""
    if condition.trainer == "cma":
        from cpgmlp.trainers.cma import popsize

        return popsize(condition.num_params)
    from cpgmlp.trainers.ppo import HYPERPARAMETERS

    return HYPERPARAMETERS.rollout_size


def make_spec(
    reward: str,
    trainer: str,
    arch: str,
    seed: int,
    budget: int | None = None,
    profile_name: str = "paper",
    servo: str | None = None,
    workers: int = 1,
    checkpoint_every: int = 10,
) -> RunSpec:
    """A validated :class:`RunSpec`; ``ValueError`` naming the first bad value, before any work."""
    check_reward(reward)
    condition = parse_condition(f"{trainer}-{arch}")
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 1:
        raise ValueError(f"seed must be an integer >= 1, got {seed!r} "
                         "(pycma treats 0 as time-based)")
    for name, value in (("workers", workers), ("checkpoint_every", checkpoint_every)):
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
    budget = default_budget(trainer) if budget is None else budget
    minimum = minimum_budget(condition)
    if isinstance(budget, bool) or not isinstance(budget, int | np.integer) or budget < minimum:
        unit = "evaluations (one generation)" if trainer == "cma" else \
            "timesteps (one rollout of the 8 environments)"
        raise ValueError(f"budget {budget!r} is below {minimum} {unit} for {condition.name}")
    return RunSpec(reward=reward, trainer=trainer, arch=arch, seed=int(seed), budget=int(budget),
                   profile=profile(profile_name, servo), workers=workers,
                   checkpoint_every=checkpoint_every)


def summary(spec: RunSpec, result: TrainingResult, wall_time: float) -> dict[str, Any]:
    """The ``summary.json`` payload of a finished run."""
    condition = parse_condition(f"{spec.trainer}-{spec.arch}")
    unit = "evaluations" if spec.trainer == "cma" else "timesteps"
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
        unit: result.used,
        "stop_reason": result.stop_reason,
        "profile": spec.profile.name,
        "quirks": list(spec.profile.quirks),
        "servo": spec.profile.servo,
        "metrics": episodic_all(result.final_episode),
        **{key: value for key, value in result.extra.items() if _is_json(value)},
        **provenance(wall_time),
    }


def _is_json(value: Any) -> bool:
    return isinstance(value, str | int | float | bool | type(None))


def train_run(spec: RunSpec, out: Path, progress: bool = False) -> Path:
    """Train ``spec`` into the run folder ``out``, resuming an interrupted attempt.

    A failure to write (read-only folder, full disk) raises ``OSError`` naming the folder; the
    run is then not published, and its checkpoints stay for a later attempt.
    """
    out = Path(out)
    ensure_not_finished(out)
    trainer = _trainer(spec.trainer)
    partial = partial_dir(out)
    try:
        partial.mkdir(parents=True, exist_ok=True)
        start = time.perf_counter()
        seed_everything(spec.seed)
        result = trainer.train(spec, partial, progress=progress)
        _write_results(spec, result, partial, time.perf_counter() - start)
    except OSError as error:
        raise OSError(error.errno, f"cannot write the run folder {partial}: "
                                   f"{error.strerror or error}") from error
    return finish(partial, out)


def _write_results(spec: RunSpec, result: TrainingResult, partial: Path, wall_time: float) -> None:
    """The finished files, the summary last (its presence marks the run complete)."""
    pd.DataFrame(result.curve).to_csv(partial / CURVE, index=False)
    write_episode(result.final_episode, partial / FINAL_EPISODE)
    if spec.trainer == "cma":
        np.save(partial / GENOME, result.champion)
    else:
        result.champion.save(partial / MODEL)
    write_json_atomic(partial / SUMMARY, summary(spec, result, wall_time))


RUN_COLUMNS = ("reward", "trainer", "arch", "condition", "group", "subgroup", "seed", "params",
               "speed", "gym", "kernels", "wall_time_s", "profile", "servo", "run")
"""Columns of ``runs.csv``: one row per finished run."""


def run_row(out: Path) -> dict[str, Any]:
    """The ``runs.csv`` row of a finished run; ``ValueError`` naming the path if unusable."""
    record = read_summary(out)
    try:
        condition = parse_condition(record["condition"])
        return {
            "reward": record["reward"], "trainer": record["trainer"], "arch": record["arch"],
            "condition": condition.name, "group": condition.group,
            "subgroup": condition.subgroup, "seed": int(record["seed"]),
            "params": int(record["params"]), **{k: float(record["metrics"][k])
                                                 for k in ("speed", "gym", "kernels")},
            "wall_time_s": float(record["wall_time_s"]), "profile": record["profile"],
            "servo": record["servo"], "run": str(out),
        }
    except (KeyError, TypeError, ValueError) as error:
        raise ValueError(f"corrupt {str(Path(out) / SUMMARY)!r}: {error!r}") from None


def collect_runs(folders: list[Path]) -> pd.DataFrame:
    """One row per run folder; every missing or corrupt run is named in one ``ValueError``."""
    rows, problems = [], []
    for folder in folders:
        try:
            rows.append(run_row(Path(folder)))
        except ValueError as error:
            problems.append(str(error))
    if problems:
        raise ValueError(f"{len(problems)} unusable run(s): " + "; ".join(problems))
    return pd.DataFrame(rows, columns=list(RUN_COLUMNS))
