"""Uncertainty beside every median of Table 2 (docs/methods.md §7.7).

Per Table 2 cell (the group's champion architecture of a column, as :mod:`champions` chooses
it): the median with its distribution-free interval (two order statistics, with the coverage
they have: a small sample cannot reach 95 %, and the table says what it reaches) and, from 4
runs on, the interquartile mean (below 4 it is the plain mean). Per column and pair of groups:
the probability of improvement P(A > B) (ties half, i.e. Vargha–Delaney Â12) with a bootstrap
interval, from :data:`MIN_BOOTSTRAP` runs per group on (below, a resample takes a handful of
values and the interval is degenerate). And the paper's champion selection beside a held-out
one, where both groups have several architectures to choose from: choosing the best of 4, 14
or 17 architectures by median and reporting that median on the same seeds is biased upwards;
the held-out variant chooses on the odd seeds and reports on the even.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence

import numpy as np
import pandas as pd
from scipy.stats import binom, bootstrap, mannwhitneyu, trim_mean

from cpgmlp.analysis.aggregate import flagged
from cpgmlp.analysis.champions import champion_runs, champions
from cpgmlp.analysis.columns import CROSS_COLUMNS, SUMMARY_COLUMNS, Column, column_values
from cpgmlp.analysis.labels import GROUPS
from cpgmlp.analysis.significance import TEST_COLUMNS, column_tests
from cpgmlp.analysis.stats import vargha_delaney

CONFIDENCE = 0.95
N_RESAMPLES = 9999
CI_METHOD = "percentile"
SEED = 0
"""The bootstrap: 95 % percentile intervals from 9,999 resamples, numpy generator seeded 0."""
TRIM = 0.25
"""Proportion cut from each end for the interquartile mean."""
MIN_IQM = 4
"""Fewest runs whose interquartile mean differs from their mean (0.25 x 4 cuts one each end)."""
MIN_BOOTSTRAP = 5
"""Fewest runs per group for a bootstrap interval: of P(A > B) here, and of every verdict
of :mod:`cpgmlp.analysis.claims` that rests on one."""
TABLE2_COLUMNS = (*SUMMARY_COLUMNS, *CROSS_COLUMNS)

CELL_COLUMNS = ("table", "column", "group", "arch", "n", "flagged", "median", "ci_low",
                "ci_high", "coverage", "iqm")
"""One row per Table 2 cell: its champion's ``n`` runs (``flagged`` of them fail a physics
check, docs/methods.md §10), their median with its order-statistic
interval [``ci_low``, ``ci_high``] and the interval's ``coverage``, and their interquartile mean
``iqm`` (NaN below :data:`MIN_IQM` runs)."""
PAIR_COLUMNS = ("column", "group_a", "group_b", "arch_a", "arch_b", "n_a", "n_b",
                "p_improvement", "ci_low", "ci_high")
"""One row per column and pair of groups: P(a run of A beats one of B), ties half, with its
bootstrap interval."""
HELD_OUT_COLUMNS = ("selection", *TEST_COLUMNS, "median_a", "median_b")
"""One row per column, pair and ``selection`` (:data:`SAME_SEEDS` or :data:`HELD_OUT`): the test
of :mod:`significance` and each group's champion median, on the seeds the row reports."""
SAME_SEEDS = "same seeds (paper)"
HELD_OUT = "chosen on odd seeds, reported on even seeds"


def can_resample(sample: np.ndarray) -> bool:
    """Whether ``sample`` has the :data:`MIN_BOOTSTRAP` values a bootstrap interval needs."""
    return len(sample) >= MIN_BOOTSTRAP


def interval(samples: Sequence[np.ndarray], statistic: Callable[..., np.ndarray],
             confidence: float = CONFIDENCE) -> tuple[float, float]:
    """The bootstrap interval of a vectorised ``statistic(*samples, axis)`` at ``confidence``;
    NaN bounds if a sample cannot be resampled (:func:`can_resample`), if every value is the
    same (no spread to resample) or if every resample gives the same statistic (no interval to
    speak of)."""
    pooled = np.concatenate(samples)
    if not all(can_resample(s) for s in samples) or np.ptp(pooled) == 0:
        return float("nan"), float("nan")
    with np.errstate(all="ignore"):  # a ratio's resample may divide by zero: a NaN bound
        result = bootstrap(tuple(samples), statistic, confidence_level=confidence,
                           n_resamples=N_RESAMPLES, method=CI_METHOD,
                           rng=np.random.default_rng(SEED))
    low, high = float(result.confidence_interval.low), float(result.confidence_interval.high)
    return (float("nan"), float("nan")) if low == high else (low, high)


def median_interval(values: np.ndarray, confidence: float = CONFIDENCE
                    ) -> tuple[float, float, float]:
    """The distribution-free interval of the median: the k-th smallest and k-th largest value,
    k the largest whose coverage ``1 - 2 P(Binomial(n, 1/2) < k)`` is at least ``confidence``
    (k = 1, the sample's range, if none is); returns (low, high, coverage)."""
    ordered = np.sort(np.asarray(values, dtype=float))
    n = len(ordered)
    if n < 2:
        return float("nan"), float("nan"), float("nan")
    coverage = [1 - 2 * binom.cdf(k - 1, n, 0.5) for k in range(1, n // 2 + 1)]
    k = max([k for k, c in enumerate(coverage, start=1) if c >= confidence], default=1)
    return float(ordered[k - 1]), float(ordered[n - k]), float(coverage[k - 1])


def probability_of_improvement(a: np.ndarray, b: np.ndarray, axis: int = -1) -> np.ndarray:
    """P(A > B) + P(A = B) / 2 along ``axis`` (U / (n_a n_b), vectorised for the bootstrap);
    equal to :func:`~cpgmlp.analysis.stats.vargha_delaney`."""
    u = mannwhitneyu(a, b, axis=axis, method="asymptotic").statistic
    return u / (np.shape(a)[axis] * np.shape(b)[axis])


def champion_samples(runs: pd.DataFrame, column: Column) -> dict[str, pd.DataFrame]:
    """The runs of each group's champion of ``column`` (values as ``value``), in group order."""
    samples = dict(tuple(champion_runs(runs, column).groupby("group")))
    return {group: samples[group] for group in GROUPS if group in samples}


def cell_uncertainty(runs: pd.DataFrame, columns: Iterable[Column] = TABLE2_COLUMNS
                     ) -> pd.DataFrame:
    """Every Table 2 cell with its bootstrap interval of the median and its interquartile mean
    (``runs`` needs the columns of :func:`add_impact` for the I columns)."""
    rows = []
    for column in columns:
        for group, frame in champion_samples(runs, column).items():
            values = frame["value"].to_numpy()
            low, high, coverage = median_interval(values)
            rows.append({"table": column.table, "column": column.name, "group": group,
                         "arch": frame["arch"].iloc[0], "n": len(values),
                         "flagged": int(flagged(frame).sum()),
                         "median": float(np.median(values)), "ci_low": low, "ci_high": high,
                         "coverage": coverage,
                         "iqm": float(trim_mean(values, TRIM)) if len(values) >= MIN_IQM
                         else float("nan")})
    return pd.DataFrame(rows, columns=list(CELL_COLUMNS))


def improvement(runs: pd.DataFrame, columns: Iterable[Column] = TABLE2_COLUMNS) -> pd.DataFrame:
    """P(A > B) between every pair of groups' champions of each column, with its interval."""
    rows = []
    for column in columns:
        samples = champion_samples(runs, column)
        present = list(samples)
        for i, group_a in enumerate(present):
            for group_b in present[i + 1:]:
                a = samples[group_a]["value"].to_numpy()
                b = samples[group_b]["value"].to_numpy()
                low, high = interval([a, b], probability_of_improvement)
                rows.append({"column": column.name, "group_a": group_a, "group_b": group_b,
                             "arch_a": samples[group_a]["arch"].iloc[0],
                             "arch_b": samples[group_b]["arch"].iloc[0], "n_a": len(a),
                             "n_b": len(b), "p_improvement": vargha_delaney(a, b),
                             "ci_low": low, "ci_high": high})
    return pd.DataFrame(rows, columns=list(PAIR_COLUMNS))


def split_seeds(runs: pd.DataFrame) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The runs of odd seed numbers (where champions are chosen) and of even ones (where they
    are reported): disjoint halves, 5 and 5 of the paper's seeds 1–10."""
    odd = runs["seed"] % 2 == 1
    return runs[odd], runs[~odd]


def held_out_runs(runs: pd.DataFrame, column: Column) -> pd.DataFrame:
    """The even-seed runs of each group's champion of ``column`` chosen on the odd seeds."""
    selection, evaluation = split_seeds(runs)
    chosen = champions(selection, column)[["group", "arch"]]
    return evaluation.merge(chosen, on=["group", "arch"])


def held_out(runs: pd.DataFrame, columns: Iterable[Column] = SUMMARY_COLUMNS,
             method: str = "asymptotic") -> pd.DataFrame:
    """Per column and pair of groups, the tests and champion medians of the paper's selection
    (champions chosen and reported on all seeds) beside the held-out one; only the pairs whose
    two groups have at least two architectures in the column (else there is no choice to hold
    out)."""
    parts = []
    for column in columns:
        choices = column_values(runs, column).groupby("group")["arch"].nunique()
        several = set(choices[choices >= 2].index)
        for selection, sample in ((SAME_SEEDS, runs), (HELD_OUT, held_out_runs(runs, column))):
            tests = column_tests(sample, column, method)
            tests = tests[tests["group_a"].isin(several) & tests["group_b"].isin(several)]
            medians = champions(sample, column).set_index("group")["median"]
            parts.append(tests.assign(selection=selection,
                                      median_a=tests["group_a"].map(medians),
                                      median_b=tests["group_b"].map(medians)))
    frame = pd.concat(parts, ignore_index=True) if parts else pd.DataFrame()
    return frame.reindex(columns=list(HELD_OUT_COLUMNS))
