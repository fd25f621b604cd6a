"""Each Table 2 performance cell against the untrained robot: how many of the champion's seeds
score below a robot that holds its spawn pose and below one under random actions, and by how
much the champion's seeds beat the robot that holds its spawn pose (:func:`against_untrained`);
and whether the champion's seeds lie above both floors at all (:func:`floors`)."""

from __future__ import annotations

from collections.abc import Iterable, Iterator

import numpy as np
import pandas as pd
from scipy.stats import wilcoxon

from cpgmlp.analysis.aggregate import flagged
from cpgmlp.analysis.champions import champion_runs
from cpgmlp.analysis.columns import CROSS_COLUMNS, PERFORMANCE_COLUMNS, Column
from cpgmlp.analysis.labels import GROUPS, RANDOM, STILL
from cpgmlp.simulation.rewards import tolerance

COLUMNS = ("group", "column", "arch", "n", "flagged", "below_still", "below_random", "median",
           "margin_over_still")
LEGEND = ("n: the champion's runs; flagged: how many of them fail a physics check; below_still, "
          "below_random: how many score below the robot that holds its spawn pose and below "
          "random actions, each run on its own servo set; median: the champion's median; "
          "margin_over_still: the median over its runs of how far each scores above the robot "
          "that holds its spawn pose")
"""What the columns of :data:`COLUMNS` after ``arch`` mean, for every caption of the table."""
FLOOR_COLUMNS = ("group", "column", "arch", "n", "median", "still", "random", "p_still",
                 "p_random", "verdict")
"""One row per performance cell (R_s, R_g, R_k and the six cross columns) and group: the
champion's ``n`` runs and their ``median``, the median over its runs of each run's ``still``
and ``random`` baseline, the one-sided p that the runs lie above each, and the ``verdict``."""
LEARNED, NOT_SHOWN_TO_LEARN, TOO_FEW = "learned", "not shown to learn here", "too few runs"
"""A cell's verdict: above both floors at p ≤ :data:`FLOOR_LEVEL`, or not; or too few runs for
the test to reach that level (below 5: its smallest p is 1/2ⁿ)."""
FLOOR_LEVEL = 0.05
FLOOR_LEGEND = ("n: the champion's runs; median: their median; still, random: the median over "
                "them of each run's baseline (its own servo set's) holding the spawn pose and "
                "under random actions; p_still, p_random: one-sided Wilcoxon signed-rank p of "
                "each run's value lying above its baseline by more than the margin of a "
                "meaningful difference (20 % of the baseline's size, or of 0.1 m/s, 20 and 1 for "
                "R_s, R_g and R_k if larger); verdict: learned when both "
                f"p ≤ {FLOOR_LEVEL:g}, else not shown to learn here (too few runs: fewer than "
                "the test needs to reach that level)")
"""What the columns of :data:`FLOOR_COLUMNS` after ``arch`` mean, for every caption."""


def _untrained(runs: pd.DataFrame, baselines: pd.DataFrame) -> pd.DataFrame:
    """``baselines`` indexed by baseline and servo set; ``ValueError`` naming a servo set of
    ``runs`` that it lacks."""
    untrained = baselines.set_index(["baseline", "servo"])
    missing = sorted(set(runs["servo"]) - set(untrained.index.get_level_values("servo")))
    if missing:
        raise ValueError(f"the baselines lack servo set(s) {missing}")
    return untrained


def _cells(runs: pd.DataFrame, columns: Iterable[Column]
           ) -> Iterator[tuple[Column, str, pd.DataFrame]]:
    """Per column and group of the paper present, the runs of the group's champion of the
    column (:func:`~cpgmlp.analysis.champions.champion_runs`, the value as ``value``)."""
    for column in columns:
        cells = champion_runs(runs, column)
        for group in GROUPS:
            cell = cells[cells["group"] == group]
            if not cell.empty:
                yield column, group, cell


def _baseline(cell: pd.DataFrame, untrained: pd.DataFrame, baseline: str,
              metric: str) -> pd.Series:
    """Each run's ``baseline`` on ``metric``, that of its own servo set."""
    return cell["servo"].map(untrained.loc[baseline, metric])


def against_untrained(runs: pd.DataFrame, baselines: pd.DataFrame) -> pd.DataFrame:
    """Per column R_s, R_g, R_k and group of the paper, the champion of Table 2 (as
    :func:`~cpgmlp.analysis.champions.champions` picks it) against ``baselines`` (the
    ``baselines`` table: one row per baseline and servo set), each run read against its own
    servo set's baseline; ``ValueError`` naming a servo set of ``runs`` that ``baselines``
    lacks."""
    untrained = _untrained(runs, baselines)
    rows = []
    for column, group, cell in _cells(runs, PERFORMANCE_COLUMNS):
        still = _baseline(cell, untrained, STILL, column.metric)
        random = _baseline(cell, untrained, RANDOM, column.metric)
        rows.append({"group": group, "column": column.name, "arch": cell["arch"].iat[0],
                     "n": len(cell), "flagged": int(flagged(cell).sum()),
                     "below_still": int((cell["value"] < still).sum()),
                     "below_random": int((cell["value"] < random).sum()),
                     "median": cell["value"].median(),
                     "margin_over_still": (cell["value"] - still).median()})
    return pd.DataFrame(rows, columns=list(COLUMNS))


def not_shown_to_learn(floors: pd.DataFrame,
                       cells: Iterable[tuple[str, str]]) -> pd.DataFrame:
    """The rows of ``floors`` (:func:`floors`' columns, maybe more) whose (column, group) is
    one of ``cells`` and whose verdict is :data:`NOT_SHOWN_TO_LEARN`, in the table's order."""
    wanted = pd.MultiIndex.from_tuples(list(cells), names=["column", "group"])
    cell = pd.MultiIndex.from_frame(floors[["column", "group"]]).isin(wanted)
    return floors[cell & (floors["verdict"] == NOT_SHOWN_TO_LEARN)]


def _above(differences: np.ndarray) -> float:
    """One-sided Wilcoxon signed-rank p that ``differences`` lie above 0 (scipy's method
    "auto": exact up to 50 values without zeros or ties; zeros dropped); 1 if all are 0."""
    if not np.any(differences != 0):
        return 1.0
    return float(wilcoxon(differences, alternative="greater").pvalue)


def _floor_verdict(p: Iterable[float], n: int) -> str:
    """:data:`LEARNED` when every ``p`` is at most :data:`FLOOR_LEVEL`, :data:`TOO_FEW` when
    ``n`` runs cannot reach it (the one-sided signed-rank test's smallest p is 1/2ⁿ), else
    :data:`NOT_SHOWN_TO_LEARN`."""
    if max(p) <= FLOOR_LEVEL:
        return LEARNED
    return TOO_FEW if 0.5 ** n > FLOOR_LEVEL else NOT_SHOWN_TO_LEARN


def _raised(floor: pd.Series, metric: str) -> pd.Series:
    """Each run's floor raised by the margin of a meaningful difference on ``metric``
    (:func:`cpgmlp.simulation.rewards.tolerance`): a champion that beats a robot standing still by
    0.1 of R_k's 20 has not learned to walk."""
    return floor + floor.map(lambda value: tolerance(metric, value))


def floors(runs: pd.DataFrame, baselines: pd.DataFrame) -> pd.DataFrame:
    """Per performance cell of Table 2 (R_s, R_g, R_k and the six cross columns: the column's
    metric on the runs of each group's champion) and group of the paper, the runs against the
    robot standing still and under random actions on that metric, each run against its own
    servo set's ``baselines``: columns :data:`FLOOR_COLUMNS`; ``ValueError`` naming a servo set
    of ``runs`` that ``baselines`` lacks."""
    untrained = _untrained(runs, baselines)
    rows = []
    for column, group, cell in _cells(runs, (*PERFORMANCE_COLUMNS, *CROSS_COLUMNS)):
        still = _baseline(cell, untrained, STILL, column.metric)
        random = _baseline(cell, untrained, RANDOM, column.metric)
        p = [_above((cell["value"] - _raised(floor, column.metric)).to_numpy())
             for floor in (still, random)]
        rows.append({"group": group, "column": column.name, "arch": cell["arch"].iat[0],
                     "n": len(cell), "median": cell["value"].median(),
                     "still": still.median(), "random": random.median(),
                     "p_still": p[0], "p_random": p[1],
                     "verdict": _floor_verdict(p, len(cell))})
    return pd.DataFrame(rows, columns=list(FLOOR_COLUMNS))
