"""Reading the aggregated run table ``data/aggregate/runs.csv`` (one row per run), with checks."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from cpgmlp.analysis.labels import GROUPS, SUBGROUPS, arch_key
from cpgmlp.rewards import REWARDS
from cpgmlp.runs import RUN_COLUMNS
from cpgmlp.trainers import TRAINERS

TEXT_COLUMNS = ("reward", "trainer", "arch", "condition", "group", "subgroup", "profile",
                "servo", "flags", "run")
INTEGER_COLUMNS = ("seed", "params")
FLOAT_COLUMNS = (*REWARDS, "wall_time_s")

_ALLOWED = {"reward": REWARDS, "trainer": TRAINERS, "group": GROUPS, "subgroup": SUBGROUPS}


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
