"""Learning curves: from every run's ``curve.csv``, the trained reward's value against the budget
spent, per condition the median and interquartile band over seeds."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from cpgmlp.training import trainers
from cpgmlp.training.run_folder import CURVE

CURVE_COLUMNS = ("reward", "trainer", "group", "condition", "seed", "spent", "value")


def _trained_value(curve: pd.DataFrame, reward: str) -> pd.Series:
    """The trained reward's value in each curve row: the best so far where the trainer records
    a ``champion`` (CMA-ES and its variants), else the evaluation of the current policy (PPO)."""
    return curve["champion"] if "champion" in curve.columns else curve[reward]


def learning_curves(runs: pd.DataFrame) -> pd.DataFrame:
    """One row per curve point of every run of ``runs`` (column ``run`` is its folder):
    :data:`CURVE_COLUMNS`, ``spent`` in the trainer's budget unit."""
    frames = []
    for run in runs.itertuples(index=False):
        curve = pd.read_csv(Path(run.run) / CURVE)
        unit = trainers.get(run.trainer).unit
        frames.append(pd.DataFrame({
            "reward": run.reward, "trainer": run.trainer, "group": run.group,
            "condition": run.condition, "seed": run.seed, "spent": curve[unit],
            "value": _trained_value(curve, run.reward)}))
    return pd.concat(frames, ignore_index=True)[list(CURVE_COLUMNS)] if frames else \
        pd.DataFrame(columns=list(CURVE_COLUMNS))


def curve_bands(curves: pd.DataFrame) -> pd.DataFrame:
    """Per (reward, group, condition) and budget point, the median and quartiles over seeds; a
    run that stopped early (pycma's stop criteria) keeps its last value."""
    rows = []
    for (reward, group, condition), frame in curves.groupby(["reward", "group", "condition"],
                                                           sort=False):
        wide = frame.pivot_table(index="spent", columns="seed", values="value").ffill()
        rows.append(pd.DataFrame({
            "reward": reward, "group": group, "condition": condition, "spent": wide.index,
            "median": wide.median(axis=1).to_numpy(), "q1": wide.quantile(0.25, axis=1).to_numpy(),
            "q3": wide.quantile(0.75, axis=1).to_numpy()}))
    return pd.concat(rows, ignore_index=True) if rows else pd.DataFrame()
