"""Normalisation and Parameter Impact (docs/methods.md §7).

For each reward r, ``norm_<r>`` is metric r min–max scaled over the runs of the paper's groups
trained on r, and ``impact_<r>`` = ``norm_<r>`` / log10(params). Both are defined only on runs
trained on r (NaN elsewhere). Runs of a group beyond the paper are scaled with the paper's groups'
minimum and maximum and never shift them (their values may fall outside [0, 1]). A reward whose
runs all share one value cannot be scaled: its columns stay NaN.

The scale is the paper's only over the paper's whole grid: over a subset of it (a results config
with some cells) the minimum and maximum are others, and so is every I (:func:`is_whole_grid`).
"""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd

from cpgmlp.analysis.labels import GROUPS
from cpgmlp.simulation.rewards import REWARDS
from cpgmlp.training.conditions import GRID


def add_impact(runs: pd.DataFrame) -> pd.DataFrame:
    """A copy of ``runs`` with ``norm_<r>`` and ``impact_<r>`` for every reward r."""
    if (runs["params"] < 2).any():
        raise ValueError("params must be >= 2: Parameter Impact divides by log10(params)")
    out = runs.copy()
    paper = out["group"].isin(GROUPS)
    for reward in REWARDS:
        trained = out["reward"] == reward
        values = out.loc[trained, reward]
        low, high = values[paper].min(), values[paper].max()
        norm = pd.Series(np.nan, index=out.index)
        if high > low:
            norm[trained] = (values - low) / (high - low)
        elif trained.any():
            warnings.warn(f"every run trained on {reward!r} has {reward} = {low}: not normalised",
                          stacklevel=2)
        out[f"norm_{reward}"] = norm
        out[f"impact_{reward}"] = norm / np.log10(out["params"])
    return out


def is_whole_grid(runs: pd.DataFrame, seeds: int = 10) -> bool:
    """Whether the paper's groups in ``runs`` are the paper's whole grid (its 105 conditions,
    each with ``seeds`` seeds): the only case where Parameter Impact and the gait PCA are on
    the paper's scale."""
    paper = runs[runs["group"].isin(GROUPS)]
    condition = paper["trainer"] + "-" + paper["arch"]
    counts = paper.groupby([paper["reward"], condition])["seed"].nunique()
    wanted = {(reward, condition.name) for reward in REWARDS for condition in GRID}
    return set(counts.index) == wanted and bool((counts >= seeds).all())
