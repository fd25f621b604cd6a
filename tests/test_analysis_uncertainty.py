"""Bootstrap intervals, interquartile mean, probability of improvement and the held-out champion
selection of cpgmlp.analysis.uncertainty, on run tables made by hand."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd
import pytest
from scipy.stats import trim_mean

from cpgmlp.analysis import SUMMARY_COLUMNS, add_impact, vargha_delaney
from cpgmlp.analysis.uncertainty import (
    HELD_OUT,
    SAME_SEEDS,
    cell_uncertainty,
    held_out,
    held_out_runs,
    improvement,
    interval,
    probability_of_improvement,
    split_seeds,
)

R_S = SUMMARY_COLUMNS[0]
TRAINER = {"CMA/CPG": "cma", "CMA/MLP": "cma", "PPO/MLP": "ppo"}


def runs_of(group: str, arch: str, values: Sequence[float], reward: str = "speed",
            seeds: Sequence[int] | None = None) -> list[dict]:
    """One run per value (seeds 1, 2, … unless given), the value in the trained reward."""
    return [{"reward": reward, "trainer": TRAINER[group], "arch": arch, "group": group,
             "seed": seed, "params": 10, "speed": 0.0, "gym": 0.0, "kernels": 0.0,
             reward: float(value), "run": f"{reward}/{arch}/{group}/{seed}"}
            for seed, value in zip(seeds or range(1, len(values) + 1), values, strict=True)]


def table(*groups: list[dict]) -> pd.DataFrame:
    return add_impact(pd.DataFrame([row for rows in groups for row in rows]))


SPREAD = [0.3, 0.9, 0.1, 0.5, 0.7, 0.2, 0.8, 0.4, 0.6, 1.0]


def test_interval_holds_the_median_and_is_reproducible() -> None:
    values = np.array(SPREAD)
    low, high = interval([values], np.median)
    assert low <= np.median(values) <= high
    assert low < high
    assert interval([values], np.median) == (low, high)


@pytest.mark.parametrize("values", [[0.5], [0.2, 0.2, 0.2]])
def test_interval_of_one_value_or_equal_values_is_nan(values: list[float]) -> None:
    assert all(np.isnan(bound) for bound in interval([np.array(values)], np.median))


def test_interval_needs_five_values_in_every_sample() -> None:
    # The rule lives in interval itself, so every caller (the pairs here, the claims' verdicts)
    # inherits it: 4 distinct values give no interval, 5 do.
    assert all(np.isnan(bound) for bound in interval([np.array(SPREAD[:4])], np.median))
    assert all(np.isnan(bound) for bound in interval(
        [np.array(SPREAD), np.array(SPREAD[:4])], probability_of_improvement))
    assert np.isfinite(interval([np.array(SPREAD[:5])], np.median)).all()


def test_interval_is_nan_when_every_resample_gives_the_same_statistic() -> None:
    def constant(values: np.ndarray, axis: int = -1) -> np.ndarray:
        return np.sum(values * 0, axis=axis)

    assert all(np.isnan(bound) for bound in interval([np.array(SPREAD)], constant))


def test_cells_give_median_interval_and_interquartile_mean() -> None:
    runs = table(runs_of("CMA/CPG", "cpg-4", SPREAD), runs_of("CMA/CPG", "cpg-0", [0.0] * 10),
                 runs_of("PPO/MLP", "mlp-1-2", [0.4]))
    cells = cell_uncertainty(runs, [R_S]).set_index("group")
    assert list(cells.index) == ["CMA/CPG", "PPO/MLP"]
    cpg = cells.loc["CMA/CPG"]
    assert cpg["arch"] == "cpg-4" and cpg["n"] == 10
    assert cpg["median"] == pytest.approx(np.median(SPREAD))
    assert cpg["ci_low"] <= cpg["median"] <= cpg["ci_high"]
    assert cpg["iqm"] == pytest.approx(trim_mean(SPREAD, 0.25))
    # 10 runs: the 2nd smallest and 2nd largest hold the median with probability 1 - 22/1024.
    assert (cpg["ci_low"], cpg["ci_high"]) == (0.2, 0.9)
    assert cpg["coverage"] == pytest.approx(1 - 2 * 11 / 1024)
    assert np.isnan(cells.loc["PPO/MLP", "ci_low"])


def test_three_runs_give_their_range_named_by_its_coverage_and_no_interquartile_mean() -> None:
    from cpgmlp.analysis.uncertainty import median_interval

    assert median_interval(np.array([0.5, 0.1, 0.3])) == (0.1, 0.5, 0.75)
    cells = cell_uncertainty(table(runs_of("CMA/CPG", "cpg-4", [0.5, 0.1, 0.3])), [R_S])
    assert cells.loc[0, "coverage"] == 0.75 and np.isnan(cells.loc[0, "iqm"])


def test_cells_count_their_flagged_runs() -> None:
    runs = table(runs_of("CMA/CPG", "cpg-4", [0.5, 0.1, 0.3])).assign(flags=["", "timestep", ""])
    assert cell_uncertainty(runs, [R_S]).loc[0, "flagged"] == 1
    assert cell_uncertainty(runs.drop(columns="flags"), [R_S]).loc[0, "flagged"] == 0


@pytest.mark.parametrize(("a", "b"), [([1, 2, 3], [2, 2, 5, 0]), (SPREAD, SPREAD[::-1]),
                                      ([0.1] * 4, [0.1, 0.2])])
def test_probability_of_improvement_is_vargha_delaney(a: list[float], b: list[float]) -> None:
    assert probability_of_improvement(np.array(a), np.array(b)) == \
        pytest.approx(vargha_delaney(a, b))


def test_improvement_rows_per_pair_with_interval() -> None:
    runs = table(runs_of("CMA/CPG", "cpg-4", np.array(SPREAD) + 1),
                 runs_of("CMA/MLP", "mlp-1-2", SPREAD), runs_of("PPO/MLP", "mlp-1-2", SPREAD))
    pairs = improvement(runs, [R_S]).set_index(["group_a", "group_b"])
    assert len(pairs) == 3
    separated = pairs.loc[("CMA/CPG", "CMA/MLP")]
    assert separated["p_improvement"] == 1.0
    # Every resample of separated groups gives 1: a degenerate interval is not shown.
    assert np.isnan(separated["ci_low"]) and np.isnan(separated["ci_high"])
    same = pairs.loc[("CMA/MLP", "PPO/MLP")]
    assert same["p_improvement"] == 0.5
    assert same["ci_low"] < 0.5 < same["ci_high"]
    few = improvement(table(runs_of("CMA/MLP", "mlp-1-2", SPREAD[:4]),
                            runs_of("PPO/MLP", "mlp-1-2", SPREAD[4:8])), [R_S]).iloc[0]
    assert np.isnan(few["ci_low"])  # fewer than 5 runs a group: no bootstrap


def test_held_out_split_uses_disjoint_seeds() -> None:
    runs = table(runs_of("CMA/CPG", "cpg-4", SPREAD))
    odd, even = split_seeds(runs)
    assert set(odd["seed"]) == {1, 3, 5, 7, 9} and set(even["seed"]) == {2, 4, 6, 8, 10}
    assert set(odd["run"]).isdisjoint(even["run"])


def test_held_out_chooses_on_odd_seeds_and_reports_on_even() -> None:
    seeds = list(range(1, 11))
    # cpg-4 wins on odd seeds, cpg-6 on even ones; on all seeds cpg-6 has the higher median.
    lucky = [0.9 if seed % 2 else 0.1 for seed in seeds]
    steady = [0.5 if seed % 2 else 0.95 for seed in seeds]
    runs = table(runs_of("CMA/CPG", "cpg-4", lucky), runs_of("CMA/CPG", "cpg-6", steady),
                 runs_of("PPO/MLP", "mlp-1-2", [0.3] * 10),
                 runs_of("PPO/MLP", "mlp-1-4", [0.2] * 10))
    chosen = held_out_runs(runs, R_S)
    assert set(chosen["seed"]) <= {2, 4, 6, 8, 10}
    assert set(chosen.loc[chosen["group"] == "CMA/CPG", "arch"]) == {"cpg-4"}
    rows = held_out(runs, [R_S]).set_index("selection")
    assert rows.loc[SAME_SEEDS, "arch_a"] == "cpg-6"
    assert rows.loc[SAME_SEEDS, "median_a"] == pytest.approx(0.725)
    assert rows.loc[HELD_OUT, "arch_a"] == "cpg-4"
    assert rows.loc[HELD_OUT, "median_a"] == pytest.approx(0.1)
    assert rows.loc[HELD_OUT, "n_a"] == 5


def test_held_out_is_shown_only_where_both_groups_have_a_choice() -> None:
    runs = table(runs_of("CMA/CPG", "cpg-4", SPREAD), runs_of("CMA/CPG", "cpg-6", SPREAD),
                 runs_of("PPO/MLP", "mlp-1-2", SPREAD))
    assert held_out(runs, [R_S]).empty
