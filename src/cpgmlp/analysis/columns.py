"""The columns of the paper's Table 2: which metric, of the runs trained on which reward.

A summary column (left table) reads a reward's own metric or Parameter Impact on the runs trained on
that reward: ``R_s`` is ``speed`` of the runs trained on ``speed``, ``I_s`` is ``impact_speed``. A
cross column ``A/B`` reads metric A on the runs trained on B: ``Rs/Rg`` is ``speed`` of the runs
trained on ``gym`` (the paper's caption says the reverse; its numbers are this way).
"""

from __future__ import annotations

from dataclasses import dataclass

import pandas as pd

from cpgmlp.analysis.labels import REWARD_SUFFIX
from cpgmlp.simulation.rewards import REWARDS


@dataclass(frozen=True)
class Column:
    """One Table 2 column: ``name`` as in the paper's table2.csv, read from ``metric``."""

    table: str
    name: str
    metric: str
    trained_on: str


SUMMARY = "summary"
CROSS = "cross"

SUMMARY_COLUMNS: tuple[Column, ...] = (
    *(Column(SUMMARY, f"R_{REWARD_SUFFIX[r]}", r, r) for r in REWARDS),
    *(Column(SUMMARY, f"I_{REWARD_SUFFIX[r]}", f"impact_{r}", r) for r in REWARDS),
)
"""R_s, R_g, R_k, I_s, I_g, I_k."""
PERFORMANCE_COLUMNS = SUMMARY_COLUMNS[:3]
"""R_s, R_g, R_k: each reward of the runs trained on it (a run's own cell in Table 2)."""
IMPACT_COLUMNS = SUMMARY_COLUMNS[3:]
"""I_s, I_g, I_k."""

CROSS_COLUMNS: tuple[Column, ...] = tuple(
    Column(CROSS, f"R{REWARD_SUFFIX[metric]}/R{REWARD_SUFFIX[trained]}", metric, trained)
    for metric in REWARDS
    for trained in REWARDS
    if metric != trained
)
"""Rs/Rg, Rs/Rk, Rg/Rs, Rg/Rk, Rk/Rs, Rk/Rg."""


def column_values(runs: pd.DataFrame, column: Column) -> pd.DataFrame:
    """The runs a column reads, their value as ``value`` (rows with a missing value dropped)."""
    if column.metric not in runs.columns:
        impact = column.metric.startswith("impact_")
        hint = " (add it with cpgmlp.analysis.add_impact)" if impact else ""
        raise ValueError(f"the runs table lacks column {column.metric!r}{hint}")
    trained = runs[runs["reward"] == column.trained_on]
    values = trained.assign(value=trained[column.metric])
    return values.dropna(subset=["value"])
