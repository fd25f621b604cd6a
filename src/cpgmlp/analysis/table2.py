"""Table 2 of the paper: the summary (left) and the cross-performance (right), cell by cell.

One row per (table, group, column), as the paper's table2.csv: the champion architecture's median
``value``, its ``arch`` (project name), its number of runs ``n``, ``bold`` for the highest median of
the column (every group tied at the top is bold), ``flagged`` (how many of its runs fail a physics
check, docs/methods.md §10) and ``star`` for a bold summary cell whose group is
significantly better than every other group present: corrected p ≤ 0.05 in each of its tests
(docs/methods.md §7). The cross table has no stars, as in the paper.
"""

from __future__ import annotations

import pandas as pd

from cpgmlp.analysis.champions import champions
from cpgmlp.analysis.columns import CROSS_COLUMNS, SUMMARY, SUMMARY_COLUMNS, Column
from cpgmlp.analysis.significance import column_tests

TABLE2_COLUMNS = ("table", "group", "column", "value", "arch", "n", "flagged", "bold", "star")
ALPHA = 0.05
"""Corrected p at or below which a difference is significant."""


def column_cells(runs: pd.DataFrame, column: Column, method: str = "asymptotic") -> pd.DataFrame:
    """The cells of one column, one row per group present."""
    cells = champions(runs, column).rename(columns={"median": "value"})
    cells.insert(0, "table", column.table)
    cells.insert(2, "column", column.name)
    cells["bold"] = cells["value"] == cells["value"].max()
    cells["star"] = False
    if column.table == SUMMARY:
        tests = column_tests(runs, column, method)
        for index, group in cells.loc[cells["bold"], "group"].items():
            mine = tests[(tests["group_a"] == group) | (tests["group_b"] == group)]
            cells.loc[index, "star"] = len(mine) > 0 and bool((mine["p_corrected"] <= ALPHA).all())
    return cells[list(TABLE2_COLUMNS)]


def table2(runs: pd.DataFrame, method: str = "asymptotic") -> pd.DataFrame:
    """Both halves of Table 2 (``runs`` needs the columns of :func:`add_impact`). For Table 2
    without the flagged runs, pass ``runs[~flagged(runs)]`` (:func:`cpgmlp.analysis.aggregate.
    flagged`)."""
    columns = (*SUMMARY_COLUMNS, *CROSS_COLUMNS)
    return pd.concat([column_cells(runs, column, method) for column in columns],
                     ignore_index=True)
