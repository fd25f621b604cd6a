"""Two-sample statistics of cpgmlp.analysis.stats against cases worked out by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cpgmlp.analysis.stats import bonferroni, mann_whitney, stars, vargha_delaney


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
