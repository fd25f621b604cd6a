"""Mann–Whitney tests between the groups' champion architectures, one tidy row per test
(docs/methods.md §7.4).

For each column, every pair of groups present is tested on the runs of each group's champion
architecture; the p-values of a column are Bonferroni-corrected over its pairs (the three pairs of
the full grid).
"""

from __future__ import annotations

from collections.abc import Iterable
from itertools import combinations

import pandas as pd

from cpgmlp.analysis.champions import champion_runs
from cpgmlp.analysis.columns import SUMMARY_COLUMNS, Column
from cpgmlp.analysis.labels import GROUPS
from cpgmlp.analysis.stats import (
    ASYMPTOTIC,
    applied_method,
    bonferroni,
    mann_whitney,
    stars,
    vargha_delaney,
)

TEST_COLUMNS = ("column", "group_a", "group_b", "arch_a", "arch_b", "n_a", "n_b", "u", "p_raw",
                "p_corrected", "stars", "a12", "method")
"""One row per test; ``u`` and ``a12`` are those of group A; ``method`` is the one the test
applied ("exact" or "asymptotic", :func:`~cpgmlp.analysis.stats.applied_method`)."""


def column_tests(runs: pd.DataFrame, column: Column, method: str = ASYMPTOTIC) -> pd.DataFrame:
    """The tests of one column between every pair of groups present, each by ``method``
    (:data:`~cpgmlp.analysis.stats.METHODS`)."""
    samples = {group: frame for group, frame in champion_runs(runs, column).groupby("group")}
    rows = []
    for group_a, group_b in combinations([g for g in GROUPS if g in samples], 2):
        a, b = samples[group_a]["value"].to_numpy(), samples[group_b]["value"].to_numpy()
        u, p = mann_whitney(a, b, method)
        rows.append({"column": column.name, "group_a": group_a, "group_b": group_b,
                     "arch_a": samples[group_a]["arch"].iloc[0],
                     "arch_b": samples[group_b]["arch"].iloc[0], "n_a": len(a), "n_b": len(b),
                     "u": u, "p_raw": p, "a12": vargha_delaney(a, b),
                     "method": applied_method(a, b, method)})
    tests = pd.DataFrame(rows, columns=list(TEST_COLUMNS))
    if rows:
        tests["p_corrected"] = bonferroni(tests["p_raw"].to_numpy())
        tests["stars"] = tests["p_corrected"].map(stars)
    return tests


def group_tests(runs: pd.DataFrame, columns: Iterable[Column] = SUMMARY_COLUMNS,
                method: str = ASYMPTOTIC) -> pd.DataFrame:
    """Every test of every column (by default Table 2's left columns), as one tidy table."""
    return pd.concat([column_tests(runs, column, method) for column in columns],
                     ignore_index=True)


TEST_KEYS = ["column", "group_a", "group_b"]
COMPARED_COLUMNS = ["column", "group_a", "arch_a", "group_b", "arch_b", "n_a", "n_b", "u", "p_raw",
                    "p_corrected", "stars", "a12", "p_corrected_verdicts", "method_verdicts",
                    "p_corrected_robust", "a12_robust", "method_robust"]
"""The columns of :func:`tests_compared`."""


def tests_compared(asymptotic: pd.DataFrame, verdicts: pd.DataFrame,
                   robust: pd.DataFrame) -> pd.DataFrame:
    """Every test of :func:`group_tests` by the paper's method (``asymptotic``) beside the same
    pair's test as the verdicts make it (``verdicts``: ``_verdicts`` columns) and on the robust
    values (``robust``: ``_robust`` columns; missing where the pair has none)."""
    merged = asymptotic.merge(verdicts[[*TEST_KEYS, "p_corrected", "method"]], on=TEST_KEYS,
                              suffixes=("", "_verdicts"))
    merged = merged.merge(robust[[*TEST_KEYS, "p_corrected", "a12", "method"]].rename(
        columns={"p_corrected": "p_corrected_robust", "a12": "a12_robust",
                 "method": "method_robust"}), on=TEST_KEYS, how="left")
    return merged[COMPARED_COLUMNS]
