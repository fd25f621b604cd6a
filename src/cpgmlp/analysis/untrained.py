"""Each Table 2 performance cell against the untrained robot: how many of the champion's seeds
score below a robot that holds its spawn pose and below one under random actions, and by how
much the champion's seeds beat the robot that holds its spawn pose."""

from __future__ import annotations

import pandas as pd

from cpgmlp.analysis.aggregate import flagged
from cpgmlp.analysis.champions import champion_runs
from cpgmlp.analysis.columns import PERFORMANCE_COLUMNS
from cpgmlp.analysis.labels import GROUPS, RANDOM, STILL

COLUMNS = ("group", "column", "arch", "n", "flagged", "below_still", "below_random", "median",
           "margin_over_still")
LEGEND = ("n: the champion's runs; flagged: how many of them fail a physics check; below_still, "
          "below_random: how many score below the robot that holds its spawn pose and below "
          "random actions, each run on its own servo set; median: the champion's median; "
          "margin_over_still: the median over its runs of how far each scores above the robot "
          "that holds its spawn pose")
"""What the columns of :data:`COLUMNS` after ``arch`` mean, for every caption of the table."""


def against_untrained(runs: pd.DataFrame, baselines: pd.DataFrame) -> pd.DataFrame:
    """Per column R_s, R_g, R_k and group of the paper, the champion of Table 2 (as
    :func:`~cpgmlp.analysis.champions.champions` picks it) against ``baselines`` (the
    ``baselines`` table: one row per baseline and servo set), each run read against its own
    servo set's baseline; ``ValueError`` naming a servo set of ``runs`` that ``baselines``
    lacks."""
    untrained = baselines.set_index(["baseline", "servo"])
    missing = sorted(set(runs["servo"]) - set(untrained.index.get_level_values("servo")))
    if missing:
        raise ValueError(f"the baselines lack servo set(s) {missing}")
    rows = []
    for column in PERFORMANCE_COLUMNS:
        cells = champion_runs(runs, column)
        for group in GROUPS:
            cell = cells[cells["group"] == group]
            if cell.empty:
                continue
            still = cell["servo"].map(untrained.loc[STILL, column.metric])
            random = cell["servo"].map(untrained.loc[RANDOM, column.metric])
            rows.append({"group": group, "column": column.name, "arch": cell["arch"].iat[0],
                         "n": len(cell), "flagged": int(flagged(cell).sum()),
                         "below_still": int((cell["value"] < still).sum()),
                         "below_random": int((cell["value"] < random).sum()),
                         "median": cell["value"].median(),
                         "margin_over_still": (cell["value"] - still).median()})
    return pd.DataFrame(rows, columns=list(COLUMNS))
