"""Champion architecture per group: the architecture with the highest median over seeds."""

from __future__ import annotations

from collections.abc import Sequence

import pandas as pd

from cpgmlp.analysis.aggregate import flagged
from cpgmlp.analysis.columns import Column, column_values
from cpgmlp.analysis.labels import GROUPS, arch_key


def champions(runs: pd.DataFrame, column: Column,
              groups: Sequence[str] = GROUPS) -> pd.DataFrame:
    """Per group of ``groups`` present (by default the paper's), the champion of ``column``:
    ``group, arch, median, n`` (n = its runs) and ``flagged`` (how many of them fail a physics
    check, docs/methods.md §10).

    Ties between medians go to the first architecture in the stable order of
    :func:`~cpgmlp.analysis.labels.arch_key` (CPGs by neighbourhood, then MLPs by depth and width,
    i.e. the smaller architecture). Groups come in the order of ``groups``.
    """
    values = column_values(runs, column)
    values = values.assign(flagged=flagged(values))
    rows = []
    for group in groups:
        per_arch = values[values["group"] == group].groupby("arch")["value"]
        if not len(per_arch):
            continue
        medians = per_arch.median()
        medians = medians.reindex(sorted(medians.index, key=arch_key))
        arch = medians.idxmax()
        mine = values[(values["group"] == group) & (values["arch"] == arch)]
        rows.append({"group": group, "arch": arch, "median": medians[arch],
                     "n": per_arch.size()[arch], "flagged": int(mine["flagged"].sum())})
    return pd.DataFrame(rows, columns=["group", "arch", "median", "n", "flagged"])


def champion_runs(runs: pd.DataFrame, column: Column) -> pd.DataFrame:
    """The runs of each group's champion architecture, their value of ``column`` as ``value``."""
    champs = champions(runs, column)[["group", "arch"]]
    return column_values(runs, column).merge(champs, on=["group", "arch"])
