"""Normalisation and Parameter Impact (docs/methods.md §7).

For each reward r, ``norm_<r>`` is metric r min–max scaled over the runs trained on r, and
``impact_<r>`` = ``norm_<r>`` / log10(params). Both are defined only on runs trained on r (NaN
elsewhere). A reward whose runs all share one value cannot be scaled: its columns stay NaN.
"""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd

from cpgmlp.rewards import REWARDS


def add_impact(runs: pd.DataFrame) -> pd.DataFrame:
    """A copy of ``runs`` with ``norm_<r>`` and ``impact_<r>`` for every reward r."""
    if (runs["params"] < 2).any():
        raise ValueError("params must be >= 2: Parameter Impact divides by log10(params)")
    out = runs.copy()
    for reward in REWARDS:
        trained = out["reward"] == reward
        values = out.loc[trained, reward]
        low, high = values.min(), values.max()
        norm = pd.Series(np.nan, index=out.index)
        if high > low:
            norm[trained] = (values - low) / (high - low)
        elif trained.any():
            warnings.warn(f"every run trained on {reward!r} has {reward} = {low}: not normalised",
                          stacklevel=2)
        out[f"norm_{reward}"] = norm
        out[f"impact_{reward}"] = norm / np.log10(out["params"])
    return out
