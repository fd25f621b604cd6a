"""Cross-performance of every condition: each metric of the runs trained on each reward
(docs/methods.md §3.4, §7.3)."""

from __future__ import annotations

import pandas as pd

from cpgmlp.analysis.aggregate import flagged
from cpgmlp.analysis.labels import ALL_GROUPS, arch_key
from cpgmlp.simulation.rewards import REWARDS


def cross_performance_matrix(runs: pd.DataFrame) -> pd.DataFrame:
    """Every condition's median over seeds of each metric, per reward it was trained on.

    One row per (trained_on, condition): ``trained_on, group, subgroup, condition, arch, params,
    n`` (runs), ``flagged`` (of them, the runs whose champion fails a physics check,
    docs/methods.md §10) and the median ``speed``, ``gym``, ``kernels`` of its runs' final
    episodes. Column ``speed`` of the rows trained on ``gym`` is Table 2's cross-performance
    Rs/Rg of every condition, not only of each group's champion.
    """
    keys = ["reward", "group", "subgroup", "condition", "arch", "params"]
    grouped = runs.assign(flagged=flagged(runs)).groupby(keys, sort=False)
    table = grouped[list(REWARDS)].median()
    table.insert(0, "n", grouped.size())
    table.insert(1, "flagged", grouped["flagged"].sum())
    table = table.reset_index().rename(columns={"reward": "trained_on"})
    order = table.apply(lambda row: (list(REWARDS).index(row["trained_on"]),
                                     ALL_GROUPS.index(row["group"]), arch_key(row["arch"])), axis=1)
    return table.loc[order.sort_values().index].reset_index(drop=True)
