"""Two-sample statistics of cpgmlp.analysis.stats, and the method each test of
cpgmlp.analysis.significance applies, against cases worked out by hand."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from cpgmlp.analysis.columns import SUMMARY_COLUMNS
from cpgmlp.analysis.significance import group_tests
from cpgmlp.analysis.stats import (
    EXACT_IF_NO_TIES,
    applied_method,
    bonferroni,
    mann_whitney,
    stars,
    vargha_delaney,
)


def pair_count(a: list[float], b: list[float]) -> float:
    """U of ``a`` by counting: pairs where a beats b, ties counting half."""
    return sum(1.0 if x > y else 0.5 if x == y else 0.0 for x in a for y in b)


@pytest.mark.parametrize(
    ("a", "b"),
    [([1, 3, 5], [2, 4]), ([1, 2, 2], [2, 3]), ([0.1, 0.7, 0.4, 0.9], [0.5, 0.2, 0.8])],
)
def test_u_counts_the_pairs_a_wins(a: list[float], b: list[float]) -> None:
    u, _ = mann_whitney(a, b)
    assert u == pair_count(a, b)


def test_u_of_tiny_samples_by_hand() -> None:
    # 3 beats 2; 5 beats 2 and 4: U = 3. With ties, 2 vs 2 counts 1/2 twice: U = 1.
    assert mann_whitney([1, 3, 5], [2, 4])[0] == 3
    assert mann_whitney([1, 2, 2], [2, 3])[0] == 1


def test_exact_p_of_3_vs_3_fully_separated() -> None:
    # 20 equally likely splits of 6 ranks into 3 + 3; the two extreme ones are as extreme: 2/20.
    _, p = mann_whitney([4, 5, 6], [1, 2, 3], method="exact")
    assert p == pytest.approx(0.1)


def test_asymptotic_p_of_10_vs_10_fully_separated_has_continuity_correction() -> None:
    u, p = mann_whitney(np.arange(10) + 10.0, np.arange(10.0))
    assert u == 100
    # mean n²/2 = 50, sd = sqrt(10·10·21/12); continuity correction 0.5.
    z = (100 - 50 - 0.5) / math.sqrt(10 * 10 * 21 / 12)
    assert p == pytest.approx(math.erfc(z / math.sqrt(2)), rel=1e-9)
    assert p == pytest.approx(1.83e-4, rel=0.01)
    assert bonferroni([p, p, p])[0] == pytest.approx(3 * p)


def test_exact_p_of_10_vs_10_fully_separated() -> None:
    _, p = mann_whitney(np.arange(10.0), np.arange(10) + 10.0, method="exact")
    assert p == pytest.approx(2 / math.comb(20, 10))
    assert p == pytest.approx(1.08e-5, rel=0.01)


def test_unknown_method_is_refused() -> None:
    with pytest.raises(ValueError, match="'auto'"):
        mann_whitney([1, 2], [3, 4], method="auto")


def test_bonferroni_multiplies_by_the_number_of_tests_and_caps_at_one() -> None:
    np.testing.assert_allclose(bonferroni([0.01, 0.2, 0.5]), [0.03, 0.6, 1.0])


def test_vargha_delaney() -> None:
    assert vargha_delaney([4, 5, 6], [1, 2, 3]) == 1.0
    assert vargha_delaney([1, 2, 3], [4, 5, 6]) == 0.0
    assert vargha_delaney([1, 2, 3], [1, 2, 3]) == 0.5
    a, b = [1, 2, 2, 7], [2, 3, 0]
    assert vargha_delaney(a, b) == pytest.approx(pair_count(a, b) / (len(a) * len(b)))


@pytest.mark.parametrize(
    ("p", "mark"),
    [(0.2, "ns"), (0.0501, "ns"), (0.05, "*"), (0.011, "*"), (0.01, "**"), (0.0011, "**"),
     (0.001, "***"), (0.00011, "***"), (1e-4, "****"), (1e-9, "****"), (1.0, "ns")],
)
def test_stars(p: float, mark: str) -> None:
    assert stars(p) == mark


def test_exact_if_no_ties_is_exact_without_ties_and_asymptotic_with_them() -> None:
    assert applied_method([4, 5, 6], [1, 2, 3], EXACT_IF_NO_TIES) == "exact"
    assert mann_whitney([4, 5, 6], [1, 2, 3], EXACT_IF_NO_TIES)[1] == pytest.approx(0.1)
    tied = ([1, 2, 2], [2, 3])  # a tie across the samples
    assert applied_method(*tied, EXACT_IF_NO_TIES) == "asymptotic"
    assert mann_whitney(*tied, EXACT_IF_NO_TIES) == mann_whitney(*tied, "asymptotic")
    within = ([1, 1, 5], [2, 3])  # a tie inside one sample: the pooled sample has it
    assert applied_method(*within, EXACT_IF_NO_TIES) == "asymptotic"
    assert [applied_method([1], [2], method) for method in ("asymptotic", "exact")] == [
        "asymptotic", "exact"]


def test_seven_against_ten_separated_reach_p_below_0001_exactly_not_asymptotically() -> None:
    a, b = np.arange(7.0), np.arange(10) + 7.0
    assert 3 * mann_whitney(a, b, EXACT_IF_NO_TIES)[1] == pytest.approx(3 * 2 / math.comb(17, 7))
    assert 3 * mann_whitney(a, b)[1] == pytest.approx(0.00228, rel=0.01)


def column_tests_of(values: dict[str, list[float]], method: str) -> pd.DataFrame:
    """The tests of R_s between groups of one architecture each, with ``values``."""
    runs = pd.DataFrame([{"reward": "speed", "group": group, "arch": arch, "params": 10,
                          "speed": value}
                         for (group, samples), arch in zip(values.items(),
                                                           ("cpg-4", "mlp-0-0", "mlp-1-1"),
                                                           strict=True)
                         for value in samples])
    return group_tests(runs, SUMMARY_COLUMNS[:1], method).set_index(["group_a", "group_b"])


def test_each_test_row_names_the_method_it_applied() -> None:
    values = {"CMA/CPG": [1.0, 2.0, 3.0], "CMA/MLP": [4.0, 5.0, 6.0], "PPO/MLP": [6.0, 7.0, 8.0]}
    tests = column_tests_of(values, EXACT_IF_NO_TIES)
    assert tests["method"].to_dict() == {("CMA/CPG", "CMA/MLP"): "exact",
                                         ("CMA/CPG", "PPO/MLP"): "exact",
                                         ("CMA/MLP", "PPO/MLP"): "asymptotic"}  # 6 in both
    assert tests.loc[("CMA/CPG", "CMA/MLP"), "p_raw"] == pytest.approx(0.1)
    assert set(column_tests_of(values, "asymptotic")["method"]) == {"asymptotic"}
    assert set(column_tests_of(values, "exact")["method"]) == {"exact"}
