"""Two-sample statistics: Mann–Whitney U, Vargha–Delaney Â12, Bonferroni, significance stars."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.stats import mannwhitneyu, rankdata
from statsmodels.stats.multitest import multipletests

ASYMPTOTIC, EXACT, EXACT_IF_NO_TIES = "asymptotic", "exact", "exact-if-no-ties"
METHODS = (ASYMPTOTIC, EXACT, EXACT_IF_NO_TIES)
"""Mann–Whitney p-value methods; "asymptotic" (normal approximation with continuity correction)
is what the paper's tooling used for 10 vs 10 (docs/methods.md §7); "exact-if-no-ties" is the
exact test where the two samples pooled have no ties and the asymptotic one otherwise (the
exact distribution of U assumes no ties)."""
STAR_THRESHOLDS = ((1e-4, "****"), (1e-3, "***"), (1e-2, "**"), (5e-2, "*"))
"""p ≤ threshold earns the stars; above .05 is "ns"."""
METHOD_NAMES = {"asymptotic": "asymptotic p with continuity correction", "exact": "exact p"}
TEST_METHOD = (
    "two-sided Mann–Whitney U on the runs of each group's best architecture of the column, "
    "asymptotic with continuity correction (scipy method='asymptotic', use_continuity=True, what "
    "the paper's tooling used), Bonferroni over the 3 pairs (p × 3, capped at 1); stars ns > .05 "
    "≥ * > .01 ≥ ** > .001 ≥ *** > 1e-4 ≥ ****"
)
"""The statistical method, as every table and figure caption states it."""


def applied_method(a: Sequence[float], b: Sequence[float], method: str = ASYMPTOTIC) -> str:
    """The method :func:`mann_whitney` applies to ``a`` and ``b`` ("exact" or "asymptotic"):
    ``method`` itself, or for :data:`EXACT_IF_NO_TIES` "exact" if the pooled values have no
    ties, else "asymptotic"."""
    if method not in METHODS:
        raise ValueError(f"unknown Mann–Whitney method {method!r}; valid: {', '.join(METHODS)}")
    if method != EXACT_IF_NO_TIES:
        return method
    pooled = np.concatenate([np.asarray(a, dtype=float), np.asarray(b, dtype=float)])
    return EXACT if len(np.unique(pooled)) == len(pooled) else ASYMPTOTIC


def mann_whitney(a: Sequence[float], b: Sequence[float],
                 method: str = ASYMPTOTIC) -> tuple[float, float]:
    """Two-sided Mann–Whitney U test by :func:`applied_method`: (U of ``a``, p)."""
    result = mannwhitneyu(a, b, alternative="two-sided", method=applied_method(a, b, method),
                          use_continuity=True)
    return float(result.statistic), float(result.pvalue)


def vargha_delaney(a: Sequence[float], b: Sequence[float]) -> float:
    """Â12: the probability that a random value of ``a`` beats one of ``b``, ties counting half."""
    n_a, n_b = len(a), len(b)
    ranks = rankdata(np.concatenate([a, b]))
    return float((ranks[:n_a].sum() / n_a - (n_a + 1) / 2) / n_b)


def bonferroni(pvalues: Sequence[float]) -> np.ndarray:
    """Bonferroni-corrected p-values: p × m, capped at 1."""
    return multipletests(pvalues, method="bonferroni")[1]


def stars(p: float) -> str:
    """ns > .05 ≥ * > .01 ≥ ** > .001 ≥ *** > 1e-4 ≥ ****."""
    return next((mark for threshold, mark in STAR_THRESHOLDS if p <= threshold), "ns")
