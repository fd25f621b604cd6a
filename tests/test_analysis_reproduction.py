"""Does a cell reproduce the paper's (cpgmlp.analysis.reproduction, docs/methods.md §7.9): the
interval counts the paper's median as a 10-seed estimate, and the verdicts on synthetic cells."""

import numpy as np
import pandas as pd
import pytest

from cpgmlp.analysis.reproduction import (
    ABOVE,
    BAND,
    BELOW,
    NOT_SHOWN,
    REPRODUCES,
    against_paper,
    fit_verdict,
)
from cpgmlp.analysis.uncertainty import N_RESAMPLES, SEED


def test_a_cell_on_the_paper_s_value_with_little_spread_reproduces():
    values = np.linspace(0.95, 1.05, 10)
    result = against_paper(values, 1.0)
    assert result["scale"] == "ratio" and result["estimate"] == pytest.approx(1.0)
    assert BAND[0] <= result["low"] < 1 < result["high"] <= BAND[1]
    assert result["fit"] == REPRODUCES


def test_a_cell_far_below_the_paper_is_below_and_far_above_is_above():
    values = np.linspace(0.15, 0.25, 10)
    assert against_paper(values, 1.0)["fit"] == BELOW
    assert against_paper(values * 10, 1.0)["fit"] == ABOVE


def test_the_interval_counts_the_paper_s_noise_as_well_as_ours():
    values = np.geomspace(0.5, 2.0, 10)
    result = against_paper(values, float(np.median(values)))
    rng = np.random.default_rng(SEED)
    ours_only = np.median(rng.choice(values, (N_RESAMPLES, 10)), axis=1) / np.median(values)
    low, high = np.percentile(ours_only, [2.5, 97.5])
    assert result["low"] < low and result["high"] > high  # wider than our noise alone
    assert result["fit"] == NOT_SHOWN  # spread too wide to say either way


def test_a_negative_median_is_compared_by_its_difference():
    values = np.linspace(-1.8, -1.4, 10)
    result = against_paper(values, -0.23)
    assert result["scale"] == "difference" and result["estimate"] == pytest.approx(-1.6 + 0.23)
    assert result["fit"] == BELOW


def test_too_few_runs_give_no_interval():
    result = against_paper([1.0, 1.1], 1.0)
    assert result["fit"] == NOT_SHOWN and np.isnan(result["low"])


@pytest.mark.parametrize(("low", "high", "verdict"), [
    (0.85, 1.2, REPRODUCES), (0.5, 0.9, BELOW), (1.3, 2.0, ABOVE), (0.7, 1.1, NOT_SHOWN)])
def test_fit_verdicts(low, high, verdict):
    assert fit_verdict(low, high) == verdict


def test_the_comparison_table_carries_both_numbers_and_their_fits():
    from cpgmlp.analysis import add_impact
    from cpgmlp.analysis.reproduction import comparison_table
    from test_analysis_tables import runs_of, table

    runs = table(runs_of("CMA/CPG", "cpg-6", [0.6, 0.62, 0.64, 0.66]),
                 runs_of("CMA/MLP", "mlp-2-8", [0.8, 0.9, 1.0, 1.1]))
    runs["robust_speed"] = runs["speed"] / 2
    runs["robust_gym"], runs["robust_kernels"] = 0.0, 0.0
    comparison = comparison_table(add_impact(runs))
    cell = comparison[(comparison["column"] == "R_s") & (comparison["group"] == "CMA/MLP")].iloc[0]
    assert cell["value_ours"] == pytest.approx(0.95)
    assert cell["value_robust"] == pytest.approx(0.475)
    assert cell["fit_ours"] in (REPRODUCES, NOT_SHOWN) and cell["fit_robust"] == BELOW
    assert isinstance(comparison, pd.DataFrame)
