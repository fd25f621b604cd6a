"""Does a Table 2 cell reproduce the paper's? Our median over the paper's, with an interval that
counts both medians as estimates (docs/methods.md §7.9).

The paper reports one median per cell, over 10 seeds, without its spread. Its sampling error is
modelled by ours: the cell's runs are resampled once at our number of runs (our median's error)
and once, independently, at the paper's 10 (the paper's median's error), and the ratio

    r* = m* / m'* · m / paper

of the two resampled medians m*, m'* around our median m gives a 95 % percentile interval of
our median over the paper's. Where a median is not positive a ratio means nothing, and the same
is done for the difference m* − m'* + m − paper. The verdict: *reproduces* when the interval
lies inside :data:`BAND` (within a quarter either way), *below* or *above* when it lies wholly
below or above 1 (for a difference: 0), and *not shown* otherwise.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from cpgmlp.analysis.aggregate import robust_view
from cpgmlp.analysis.champions import champion_runs
from cpgmlp.analysis.columns import CROSS_COLUMNS, PERFORMANCE_COLUMNS
from cpgmlp.analysis.paper import KEYS, compare_with_paper, paper_table2
from cpgmlp.analysis.table2 import table2
from cpgmlp.analysis.uncertainty import CONFIDENCE, N_RESAMPLES, SEED

PAPER_SEEDS = 10
"""The seeds behind each of the paper's medians."""
BAND = (0.8, 1.25)
"""The ratios that count as the paper's value: a quarter either way, symmetric on a log scale."""
REPRODUCES, BELOW, ABOVE, NOT_SHOWN = "reproduces", "below", "above", "not shown"
FIT_VERDICTS = (REPRODUCES, BELOW, ABOVE, NOT_SHOWN)
MIN_RUNS = 3
"""Fewest runs of a cell for an interval (a resample of fewer is mostly one value)."""


def _resampled_medians(values: np.ndarray, size: int, rng: np.random.Generator) -> np.ndarray:
    draws = rng.choice(values, size=(N_RESAMPLES, size), replace=True)
    return np.median(draws, axis=1)


def against_paper(values: Sequence[float], paper: float) -> dict[str, float | str]:
    """Our ``values`` (a cell's runs) against the paper's median ``paper``: ``scale`` ("ratio"
    or "difference"), our median over (or minus) the paper's ``estimate``, its interval
    ``low``–``high`` and the ``fit`` verdict; NaN and "not shown" below :data:`MIN_RUNS` runs
    or without a paper value."""
    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values)]
    if len(values) < MIN_RUNS or not np.isfinite(paper):
        return {"scale": "", "estimate": float("nan"), "low": float("nan"),
                "high": float("nan"), "fit": NOT_SHOWN}
    rng = np.random.default_rng(SEED)
    median = float(np.median(values))
    ours = _resampled_medians(values, len(values), rng)
    theirs = _resampled_medians(values, PAPER_SEEDS, rng)
    tail = (1 - CONFIDENCE) / 2 * 100
    if median > 0 and paper > 0 and (theirs > 0).all():
        estimate, draws, neutral, band = median / paper, ours / theirs * median / paper, 1.0, BAND
        scale = "ratio"
    else:
        estimate, draws, neutral, band = median - paper, ours - theirs + median - paper, 0.0, None
        scale = "difference"
    low, high = (float(bound) for bound in np.percentile(draws, [tail, 100 - tail]))
    return {"scale": scale, "estimate": float(estimate), "low": low, "high": high,
            "fit": fit_verdict(low, high, neutral, band)}


def fit_verdict(low: float, high: float, neutral: float = 1.0,
                band: tuple[float, float] | None = BAND) -> str:
    """:data:`REPRODUCES` if [low, high] lies inside ``band``; :data:`BELOW` / :data:`ABOVE`
    if it lies wholly below / above ``neutral``; else :data:`NOT_SHOWN`."""
    if band is not None and band[0] <= low and high <= band[1]:
        return REPRODUCES
    if high < neutral:
        return BELOW
    if low > neutral:
        return ABOVE
    return NOT_SHOWN


FIT_FIELDS = ("scale", "estimate", "low", "high", "fit")
"""The fields :func:`against_paper` gives, suffixed ``_ours`` (recorded) and ``_robust`` in
:func:`comparison_table`."""
ROBUST_FIELDS = ("value", "arch", "bold", "star", "n", "flagged")


def fits(runs: pd.DataFrame, paper: pd.DataFrame | None = None) -> pd.DataFrame:
    """Per performance cell of Table 2 (the R and cross columns; Parameter Impact's scale is
    the whole grid's) with a paper value: :func:`against_paper` of the champion's runs."""
    paper = (paper_table2() if paper is None else paper).set_index(KEYS)["value"]
    rows = []
    for column in (*PERFORMANCE_COLUMNS, *CROSS_COLUMNS):
        for group, cell in champion_runs(runs, column).groupby("group"):
            key = (column.table, group, column.name)
            if key in paper.index:
                rows.append({**dict(zip(KEYS, key, strict=True)),
                             **against_paper(cell["value"], float(paper[key]))})
    return pd.DataFrame(rows, columns=[*KEYS, *FIT_FIELDS])


def checkpoint_medians(runs: pd.DataFrame) -> pd.DataFrame:
    """Per R cell whose champion's runs have checkpoint evaluations (PPO), the median over
    its runs of each run's ``checkpoint_median``: how much of the final model's number is
    evaluation noise."""
    rows = []
    for column in PERFORMANCE_COLUMNS:
        for group, cell in champion_runs(runs, column).groupby("group"):
            median = cell["checkpoint_median"].median()
            if np.isfinite(median):
                rows.append({"table": column.table, "group": group, "column": column.name,
                             "checkpoint_median": float(median)})
    return pd.DataFrame(rows, columns=[*KEYS, "checkpoint_median"])


def comparison_table(runs: pd.DataFrame, method: str = "asymptotic") -> pd.DataFrame:
    """Every cell of Table 2 beside the paper's (:func:`compare_with_paper`) on the recorded
    metrics, with the cell again on the robust values (``*_robust``: champion, median, bold,
    star, runs), each number's fit to the paper's (:data:`FIT_FIELDS`, suffixed ``_ours`` and
    ``_robust``) and, for PPO's cells, the median of the last checkpoint evaluations."""
    comparison = compare_with_paper(table2(runs, method))
    robust_runs = robust_view(runs)
    robust = compare_with_paper(table2(robust_runs, method))
    robust = robust[[*KEYS, "value_ours", "arch_ours", "bold_ours", "star_ours", "n_ours",
                     "flagged_ours"]].rename(columns={f"{field}_ours": f"{field}_robust"
                                                       for field in ROBUST_FIELDS})
    recorded_fit = fits(runs).rename(columns={f: f"{f}_ours" for f in FIT_FIELDS})
    robust_fit = fits(robust_runs).rename(columns={f: f"{f}_robust" for f in FIT_FIELDS})
    joined = (comparison.merge(robust, on=KEYS, how="left")
              .merge(recorded_fit, on=KEYS, how="left").merge(robust_fit, on=KEYS, how="left")
              .merge(checkpoint_medians(runs), on=KEYS, how="left"))
    joined["n_robust"] = joined["n_robust"].fillna(0).astype(int)
    joined["flagged_robust"] = joined["flagged_robust"].fillna(0).astype(int)
    return joined
