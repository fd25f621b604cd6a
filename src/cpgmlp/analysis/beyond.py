"""The groups beyond the paper beside the paper's (docs/methods.md §6.2): per Table 2 column,
each group's champion architecture and its median over seeds.

The paper's statistics (the tests, the bold and the stars of Table 2) compare its three groups
only; the groups beyond it get no test here, they are shown for what they are.
"""

from __future__ import annotations

import pandas as pd

from cpgmlp.analysis.champions import champions
from cpgmlp.analysis.columns import SUMMARY_COLUMNS
from cpgmlp.analysis.labels import ALL_GROUPS, BEYOND_GROUPS

BEYOND_COLUMNS = ("column", "group", "beyond_paper", "arch", "median", "n")


def beyond_paper_table(runs: pd.DataFrame) -> pd.DataFrame:
    """Per Table 2 column (left half) and group present, paper groups first: the champion
    architecture, its median and its number of runs, and whether the group is beyond the
    paper. Empty of rows beyond the paper when the runs hold none."""
    frames = [champions(runs, column, ALL_GROUPS).assign(column=column.name)
              for column in SUMMARY_COLUMNS]
    table = pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()
    table["beyond_paper"] = table["group"].isin(BEYOND_GROUPS)
    return table.reindex(columns=list(BEYOND_COLUMNS))
