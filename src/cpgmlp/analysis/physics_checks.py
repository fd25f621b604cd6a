"""The physics checks and robust marks of every champion, per group (docs/methods.md §10,
§10.4), as the report's physics-checks section shows them."""

from __future__ import annotations

import pandas as pd

from cpgmlp.analysis.aggregate import UNCHECKED, flagged, marked

LISTED_COLUMNS = ("reward", "group", "arch", "seed", "speed", "gym", "kernels", "robust_speed",
                  "robust_gym", "robust_kernels", "flags", "marks")
"""The columns of a flagged or marked run in :func:`flagged_runs`."""


def physics_check_counts(runs: pd.DataFrame) -> pd.DataFrame:
    """Per group, how many runs' champions raise a physics flag (or were never checked) and how
    many carry each robust evaluation's mark."""
    marks = runs["marks"].fillna("").str.split(";")
    names = sorted({mark for found in marks for mark in found if mark})
    return runs.assign(flagged=flagged(runs), unchecked=runs["flags"].eq(UNCHECKED),
                       **{mark: marks.map(lambda found, m=mark: m in found) for mark in names}
                       ).groupby("group", sort=False).agg(
        runs=("run", "size"), flagged=("flagged", "sum"), unchecked=("unchecked", "sum"),
        **{mark: (mark, "sum") for mark in names}).reset_index()


def flagged_runs(runs: pd.DataFrame) -> pd.DataFrame:
    """The runs whose champion raises a physics flag or carries a robust mark, with their
    recorded and robust values."""
    listed = flagged(runs) | marked(runs)
    return runs.loc[listed, list(LISTED_COLUMNS)].reset_index(drop=True)
