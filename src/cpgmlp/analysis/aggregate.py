"""The run table ``runs.csv``, one row per finished run: made from the run folders
(:func:`collect_runs`, which checks each against what its config expects) and read back with
checks (:func:`load_runs`)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from cpgmlp.analysis.impact import add_impact
from cpgmlp.analysis.labels import ALL_GROUPS, ALL_SUBGROUPS, arch_key
from cpgmlp.simulation.rewards import REWARDS
from cpgmlp.training.conditions import parse_condition
from cpgmlp.training.run_folder import CURVE, SUMMARY, RunRecord
from cpgmlp.training.trainers import TRAINERS

ROBUST_COLUMNS = {reward: f"robust_{reward}" for reward in REWARDS}
"""The robust value of each metric (docs/methods.md §10.4): the median over the champion's
perturbation ensemble at the recorded timestep."""
TEXT_COLUMNS = ("reward", "trainer", "arch", "condition", "group", "subgroup", "quirk_set",
                "servo", "flags", "marks", "run")
INTEGER_COLUMNS = ("seed", "params")
FLOAT_COLUMNS = (*REWARDS, *ROBUST_COLUMNS.values(), "checkpoint_median", "wall_time_s",
                 "max_tilt_deg")
BOOL_COLUMNS = ("fitted",)

_ALLOWED = {"reward": REWARDS, "trainer": TRAINERS, "group": ALL_GROUPS, "subgroup": ALL_SUBGROUPS}


def check_runs(runs: pd.DataFrame, source: str = "runs table") -> pd.DataFrame:
    """``runs`` if it has every run column with the right type and known names, else ValueError."""
    missing = [name for name in RUN_COLUMNS if name not in runs.columns]
    if missing:
        raise ValueError(f"{source} lacks column {missing[0]!r} (columns needed: {RUN_COLUMNS})")
    for name in INTEGER_COLUMNS:
        if not pd.api.types.is_integer_dtype(runs[name]):
            raise ValueError(
                f"{source}: column {name!r} must hold integers, not {runs[name].dtype}"
            )
    for name in BOOL_COLUMNS:
        if not pd.api.types.is_bool_dtype(runs[name]):
            raise ValueError(
                f"{source}: column {name!r} must hold booleans, not {runs[name].dtype}"
            )
    for name in FLOAT_COLUMNS:
        if not pd.api.types.is_numeric_dtype(runs[name]):
            raise ValueError(f"{source}: column {name!r} must be numeric, not {runs[name].dtype}")
    for name, allowed in _ALLOWED.items():
        unknown = sorted(set(runs[name]) - set(allowed))
        if unknown:
            raise ValueError(
                f"{source}: unknown {name} {unknown[0]!r}; valid: {', '.join(allowed)}"
            )
    for arch in runs["arch"].unique():
        arch_key(arch)
    return runs


def load_runs(csv: str | Path) -> pd.DataFrame:
    """The run table of ``csv``, checked by :func:`check_runs`."""
    frame = pd.read_csv(csv, dtype={name: str for name in TEXT_COLUMNS},
                        keep_default_na=False, na_values={name: [""] for name in FLOAT_COLUMNS})
    return check_runs(frame, source=str(csv))


RUN_COLUMNS = ("reward", "trainer", "arch", "condition", "group", "subgroup", "seed", "params",
               "speed", "gym", "kernels", *ROBUST_COLUMNS.values(), "checkpoint_median",
               "wall_time_s", "quirk_set", "servo", "flags", "max_tilt_deg", "marks", "fitted",
               "run")
"""Columns of ``runs.csv``: one row per finished run. ``speed, gym, kernels``: the recorded
metrics (the paper's protocol); ``robust_*``: the robust values (NaN for a run not evaluated
robustly); ``checkpoint_median``: for a run with checkpoint evaluations (PPO), the median of
the trained reward over its last :data:`LAST_CHECKPOINTS`; ``flags``: the physics checks'
flags (``;``-joined); ``max_tilt_deg``: the champion's largest tilt of the core, one of those
checks (NaN for a run checked before it existed); ``marks``: the robust evaluation's
marks (``;``-joined); ``fitted``: the run is one of the servo identification's
(docs/methods.md §11), so its match with the paper is no fresh evidence."""
LAST_CHECKPOINTS = 5
"""The checkpoint evaluations of a PPO run whose median stands beside its final model's."""


def run_row(out: Path, expected: Mapping[str, Any] | None = None,
            identification_root: str | Path | None = None) -> dict[str, Any]:
    """The ``runs.csv`` row of a finished run; ``ValueError`` naming the path if unusable or if
    its summary differs from ``expected`` (summary keys and the values they must hold). The run
    is ``fitted`` if its folder is (or links to) one under ``identification_root``."""
    record = RunRecord.load(out)
    mismatched = [f"{key} {getattr(record, key)!r} instead of {value!r}"
                  for key, value in (expected or {}).items() if getattr(record, key) != value]
    if mismatched:
        raise ValueError(f"{str(Path(out) / SUMMARY)!r} has {', '.join(mismatched)}")
    try:
        condition = parse_condition(record.condition)
        return {
            "reward": record.reward, "trainer": record.trainer, "arch": record.arch,
            "condition": condition.name, "group": condition.group,
            "subgroup": condition.subgroup, "seed": record.seed, "params": record.params,
            **{k: float(record.metrics[k]) for k in REWARDS},
            **robust_values(record),
            "checkpoint_median": checkpoint_median(record),
            "wall_time_s": record.wall_time_s, "quirk_set": record.quirk_set,
            "servo": record.servo_constants.name, "flags": physics_flags(record),
            "max_tilt_deg": float((record.physics_checks or {}).get("max_tilt_deg",
                                                                    float("nan"))),
            "marks": ";".join((record.robust or {}).get("marks", [])),
            "fitted": is_within(out, identification_root), "run": str(out),
        }
    except (KeyError, TypeError, ValueError) as error:
        raise ValueError(f"corrupt {str(Path(out) / SUMMARY)!r}: {error!r}") from None


def robust_values(record: RunRecord) -> dict[str, float]:
    """The robust value of each metric of a run, NaN if it has no robust block."""
    robust = record.robust
    return {column: float(robust["metrics"][reward]) if robust else float("nan")
            for reward, column in ROBUST_COLUMNS.items()}


def checkpoint_median(record: RunRecord) -> float:
    """The median of the trained reward over the last :data:`LAST_CHECKPOINTS` rows of a
    run's ``curve.csv`` whose rows are checkpoint evaluations (PPO: one per tenth of its
    budget, with a column per metric); NaN for a curve of another kind (CMA-ES: best so far)."""
    curve = record.folder / CURVE
    if not curve.is_file():
        return float("nan")
    rows = pd.read_csv(curve)
    if record.reward not in rows.columns or "timesteps" not in rows.columns:
        return float("nan")
    return float(rows[record.reward].tail(LAST_CHECKPOINTS).median())


def robust_view(runs: pd.DataFrame) -> pd.DataFrame:
    """``runs`` with each metric replaced by its robust value, so that every table computed
    from it (Table 2, the tests, the claims) is computed on what the controllers do; its
    Parameter Impact, if it has any, is made again from the robust values."""
    robust = runs.assign(**{reward: runs[column] for reward, column in ROBUST_COLUMNS.items()})
    has_impact = any(name.startswith("impact_") for name in runs.columns)
    return add_impact(robust) if has_impact else robust


def marked(runs: pd.DataFrame) -> pd.Series:
    """Which runs of a run table carry a robust evaluation's mark (fragile, integrator)."""
    marks = (runs["marks"].astype(object).fillna("") if "marks" in runs
             else pd.Series("", index=runs.index))
    return marks.ne("")


def is_within(folder: str | Path, root: str | Path | None) -> bool:
    """Whether ``folder``, links resolved, lies under ``root`` (False if there is no root)."""
    return root is not None and Path(folder).resolve().is_relative_to(Path(root).resolve())


def collect_runs(folders: Sequence[Path], expected: Sequence[Mapping[str, Any]] | None = None,
                 identification_root: str | Path | None = None) -> pd.DataFrame:
    """One row per run folder; ``expected`` holds, per folder, the summary values it must
    have; the runs under ``identification_root`` are ``fitted``. Every missing, corrupt or
    mismatched run is named in one ``ValueError``."""
    rows, problems = [], []
    for i, folder in enumerate(folders):
        try:
            rows.append(run_row(Path(folder), None if expected is None else expected[i],
                                identification_root))
        except ValueError as error:
            problems.append(str(error))
    if problems:
        raise ValueError(f"{len(problems)} unusable run(s): " + "; ".join(problems))
    return pd.DataFrame(rows, columns=list(RUN_COLUMNS))


UNCHECKED = "unchecked"
"""The ``flags`` of a run whose summary has no physics checks."""


def physics_flags(record: RunRecord) -> str:
    """The physics flags of a run, joined by ``;`` ("" if none; :data:`UNCHECKED` if it has no
    physics checks)."""
    checks = record.physics_checks
    return UNCHECKED if checks is None else ";".join(checks["flags"])


def fresh(runs: pd.DataFrame) -> pd.Series:
    """Which runs of a run table are fresh evidence: not one of the servo identification's."""
    return ~runs["fitted"] if "fitted" in runs else pd.Series(True, index=runs.index)


def flagged(runs: pd.DataFrame) -> pd.Series:
    """Which runs of a run table have a champion that fails a physics check
    (docs/methods.md §10); a run never checked is not counted as flagged."""
    flags = (runs["flags"].astype(object).fillna("") if "flags" in runs
             else pd.Series("", index=runs.index))
    return flags.ne("") & flags.ne(UNCHECKED)
