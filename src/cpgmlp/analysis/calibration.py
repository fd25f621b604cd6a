"""Which servo set reproduces the paper: our medians on the paper's champion cells of Table 2.

The servo constants that produced the paper's data are not recorded (``docs/methods.md``, "Servo
sets"). The calibration runs CMA-ES at the paper's budget on the paper's CMA champions (Table 2,
left: ``c6`` on R_s, ``c4`` on R_g, ``c6`` on R_k, ``m2_8`` on R_s, ``m0_0`` on R_g) with each
set; every run's final episode also fills the cross-performance cells (Table 2, right) whose
champion is the same architecture trained on the same reward.

The rule, computed by :func:`decide`: a set's score is the median over the cells of
``|log(our median / the paper's median)|`` (cells whose paper value is positive and that both
candidates have; a cell of ours that is not positive counts as infinitely far). The set with the
lowest score becomes the default, unless the two candidates' per-seed scores overlap (they are
within each other's seed spread): then ``legacy`` stays. A set is close on a cell when it is
within a factor of :data:`FACTOR` of the paper's value.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from cpgmlp.analysis.columns import CROSS_COLUMNS, SUMMARY_COLUMNS
from cpgmlp.analysis.labels import ALL_GROUPS, GROUPS, paper_label
from cpgmlp.analysis.paper import paper_table2
from cpgmlp.robot import SERVO_SETS

FACTOR = 1.3
"""A set is close to the paper on a cell within this factor of its value."""
CANDIDATES = ("legacy", "early")
"""The sets the rule chooses between (``optuna`` is run once, to confirm it is far off)."""
KEEP = "legacy"
"""The default kept when the candidates are within each other's seed spread."""
FAMILIES = ("CMA/CPG", "CMA/MLP", "all")
SCORE_COLUMNS = ("servo", "family", "score", "seed_min", "seed_max", "seeds", "cells",
                 "within_factor")

_COLUMNS = {column.name: column for column in (*SUMMARY_COLUMNS, *CROSS_COLUMNS)
            if not column.metric.startswith("impact_")}


def calibration_cells(runs: pd.DataFrame) -> pd.DataFrame:
    """One row per (servo set, Table 2 cell) that ``runs`` fill: the paper's champion cell of a
    CMA group whose architecture was trained on the cell's reward.

    Columns: ``servo, table, group, column, arch`` (paper label), ``trained_on, metric, paper``
    (its value), ``n``, ``seeds`` and ``values`` (ours, per seed), ``median`` and ``log_ratio``
    (``log(median / paper)``; infinite where either is not positive).
    """
    paper = paper_table2()
    labels = runs["arch"].map(paper_label)
    rows = []
    for servo in sorted(runs["servo"].unique(), key=_servo_order):
        for cell in paper.itertuples(index=False):
            column = _COLUMNS.get(cell.column)
            if column is None or not cell.group.startswith("CMA/"):
                continue
            chosen = runs[(runs["servo"] == servo) & (runs["reward"] == column.trained_on)
                          & (runs["group"] == cell.group) & (labels == cell.arch)]
            if chosen.empty:
                continue
            chosen = chosen.sort_values("seed")
            values = chosen[column.metric].to_numpy(dtype=float)
            median = float(np.median(values))
            rows.append({
                "servo": servo, "table": cell.table, "group": cell.group, "column": cell.column,
                "arch": cell.arch, "trained_on": column.trained_on, "metric": column.metric,
                "paper": float(cell.value), "n": len(values),
                "seeds": chosen["seed"].astype(int).tolist(), "values": values.tolist(),
                "median": median, "log_ratio": _log_ratio(median, float(cell.value)),
            })
    return pd.DataFrame(rows)


def _servo_order(servo: str) -> tuple[int, str]:
    order = (*CANDIDATES, "optuna")
    return (order.index(servo) if servo in order else len(order), servo)


def _log_ratio(ours: float, paper: float) -> float:
    if paper <= 0:
        return math.nan
    return math.log(ours / paper) if ours > 0 else math.inf


def _score(log_ratios: Sequence[float]) -> float:
    distances = [abs(value) for value in log_ratios if not math.isnan(value)]
    return float(np.median(distances)) if distances else math.nan


def scores(cells: pd.DataFrame) -> pd.DataFrame:
    """Per servo set and family (CMA/CPG cells, CMA/MLP cells, all): the score, its range over
    seeds (each seed's score over the cells it has), the cells scored and how many of them are
    within :data:`FACTOR` of the paper. The candidates are scored on the cells they all have,
    so that they are compared on the same cells."""
    keys = ["group", "column"]
    candidates = cells[cells["servo"].isin(CANDIDATES)]
    present = candidates["servo"].nunique()
    shared = candidates.groupby(keys)["servo"].nunique()
    shared = set(shared[shared == present].index)
    in_shared = [tuple(key) in shared for key in cells[keys].itertuples(index=False)]
    cells = cells[~cells["servo"].isin(CANDIDATES) | pd.Series(in_shared, index=cells.index)]
    rows = []
    for servo, by_servo in cells.groupby("servo", sort=False):
        for family in FAMILIES:
            chosen = by_servo if family == "all" else by_servo[by_servo["group"] == family]
            scored = chosen[chosen["paper"] > 0]
            if scored.empty:
                continue
            per_seed = _per_seed_scores(scored)
            close = int((scored["log_ratio"].abs() <= math.log(FACTOR)).sum())
            rows.append({
                "servo": servo, "family": family, "score": _score(scored["log_ratio"]),
                "seed_min": min(per_seed.values()), "seed_max": max(per_seed.values()),
                "seeds": len(per_seed), "cells": len(scored), "within_factor": close,
            })
    return pd.DataFrame(rows, columns=SCORE_COLUMNS)


def _per_seed_scores(cells: pd.DataFrame) -> dict[int, float]:
    by_seed: dict[int, list[float]] = {}
    for cell in cells.itertuples(index=False):
        for seed, value in zip(cell.seeds, cell.values, strict=True):
            by_seed.setdefault(seed, []).append(_log_ratio(value, cell.paper))
    return {seed: _score(ratios) for seed, ratios in sorted(by_seed.items())}


@dataclass(frozen=True)
class Decision:
    """The outcome of the rule for one family of cells."""

    family: str
    chosen: str
    reason: str


def decide(table: pd.DataFrame, family: str = "all") -> Decision:
    """Apply the rule (see the module docstring) to the candidates' scores of ``family``."""
    rows = table[(table["family"] == family) & table["servo"].isin(CANDIDATES)].set_index("servo")
    missing = [servo for servo in CANDIDATES if servo not in rows.index]
    if missing:
        return Decision(family, KEEP, f"no {family} cell is run with both "
                                      f"{' and '.join(CANDIDATES)}: {KEEP} stays")
    best, other = sorted(CANDIDATES, key=lambda servo: rows.loc[servo, "score"])
    a, b = rows.loc[best], rows.loc[other]
    text = (f"{best} scores {a['score']:.3f} (seeds {a['seed_min']:.3f}–{a['seed_max']:.3f}, "
            f"{a['seeds']} seed(s)), {other} {b['score']:.3f} ({b['seed_min']:.3f}–"
            f"{b['seed_max']:.3f})")
    if a["seed_min"] <= b["seed_max"] and b["seed_min"] <= a["seed_max"]:
        return Decision(family, KEEP, f"{text}: within each other's seed spread, so {KEEP} stays")
    return Decision(family, best, f"{text}: {best} is closer to the paper")


def servo_per_group(table: pd.DataFrame,
                    groups: Sequence[str] = ALL_GROUPS) -> dict[str, str]:
    """The rule's servo set for each of ``groups`` from the scores ``table``: a paper group's
    from its own cells (:func:`decide`; PPO/MLP has none, so ``legacy`` stays), a group beyond
    the paper the set of the paper's CMA-ES group with its controller (CPG or MLP)."""
    own = {group: decide(table, group).chosen for group in GROUPS}
    return {group: own.get(group) or own[f"CMA/{group.split('/')[1]}"] for group in groups}


def off_cells(cells: pd.DataFrame, servo: str) -> pd.DataFrame:
    """The cells of ``servo`` farther than :data:`FACTOR` from the paper, with the factor."""
    chosen = cells[(cells["servo"] == servo) & (cells["paper"] > 0)]
    far = chosen[chosen["log_ratio"].abs() > math.log(FACTOR)]
    return far.assign(factor=np.exp(far["log_ratio"]))[
        ["group", "column", "arch", "paper", "median", "factor"]]


def load_calibration_runs(root: str | Path) -> pd.DataFrame:
    """The run table of every servo set's calibration runs under ``root``
    (``<root>/<servo>/runs/...``), one row per finished run."""
    from cpgmlp.analysis.aggregate import collect_runs
    from cpgmlp.runs import SUMMARY

    folders = sorted(path.parent for path in Path(root).glob(f"*/runs/*/*/seed-*/{SUMMARY}"))
    if not folders:
        raise ValueError(f"no finished calibration runs under {str(root)!r}")
    return collect_runs(folders)


def cell_table(cells: pd.DataFrame, runs: pd.DataFrame | None = None) -> pd.DataFrame:
    """Per cell, each set's per-seed values, median and ratio to the paper, for the report;
    with ``runs``, also how many of the cell's runs raise a physics flag."""
    rows = []
    for cell in cells.itertuples(index=False):
        row = {"group": cell.group, "column": cell.column, "arch": cell.arch,
               "servo": cell.servo, "paper": cell.paper,
               "ours (per seed)": ", ".join(f"{value:.3g}" for value in cell.values),
               "median": cell.median,
               "× paper": cell.median / cell.paper if cell.paper > 0 else math.nan}
        if runs is not None:
            chosen = runs[(runs["servo"] == cell.servo) & (runs["reward"] == cell.trained_on)
                          & (runs["group"] == cell.group)
                          & (runs["arch"].map(paper_label) == cell.arch)]
            flagged = chosen["flags"].fillna("").ne("") & chosen["flags"].ne("unchecked")
            row["flagged runs"] = f"{int(flagged.sum())} of {len(chosen)}"
        rows.append(row)
    return pd.DataFrame(rows)


TRANSFER_SETS = tuple(sorted(SERVO_SETS, key=_servo_order))
"""Every servo set (:data:`cpgmlp.robot.SERVO_SETS`), in the calibration's order: the sets each
calibration champion is replayed on by :func:`transfer`."""


def transfer(runs: pd.DataFrame, servos: Sequence[str] = TRANSFER_SETS) -> pd.DataFrame:
    """Each calibration champion's final episode replayed on every set of ``servos``: per
    (servo set trained on, group, architecture, reward trained on), the median over seeds of
    the trained reward's value on each set (column ``on <set>``). A gait that holds only on the
    physics it was trained on points to that physics, not to the controller."""
    from cpgmlp.rewards import episodic
    from cpgmlp.runs import replay

    rows = []
    keys = ["servo", "group", "arch", "reward"]
    for (servo, group, arch, reward), chosen in runs.groupby(keys, sort=False):
        row = {"trained with": servo, "group": group, "arch": paper_label(arch),
               "trained on": reward, "n": len(chosen)}
        for other in servos:
            values = [episodic(reward, replay(Path(run), other)) for run in chosen["run"]]
            row[f"on {other}"] = float(np.median(values))
        rows.append(row)
    table = pd.DataFrame(rows)
    order = table["trained with"].map(_servo_order)
    return table.assign(_order=order).sort_values(["_order", "group", "trained on"]).drop(
        columns="_order").reset_index(drop=True)

