"""The paper's claims against evidence (cpgmlp.analysis.claims), on run tables made by hand with
known outcomes, and the smallest Mann–Whitney p against scipy."""

from __future__ import annotations

from collections.abc import Sequence
from math import comb

import numpy as np
import pandas as pd
import pytest
from scipy.stats import mannwhitneyu

from cpgmlp.analysis import (
    CROSS_COLUMNS,
    SUMMARY_COLUMNS,
    GaitPCA,
    add_impact,
    group_tests,
    paper_numbers,
)
from cpgmlp.analysis import claims as claims_module
from cpgmlp.analysis.claims import (
    CLAIM_COLUMNS,
    CLAIMS,
    EQUIVALENCE,
    FAILS,
    HOLDS,
    NOT_COMPARABLE,
    NOT_SHOWN,
    ROBUST_EVIDENCE,
    ROBUST_REASON,
    ROBUST_VERDICT,
    UNDECIDABLE,
    VERDICTS,
    _too_few,
    claim_table,
    claims,
    gain_interval,
    identical_interval,
    min_p,
    paper_champions,
    verdict_counts,
)
from cpgmlp.analysis.formats import p_value, percent
from cpgmlp.analysis.labels import RANDOM, STILL
from cpgmlp.analysis.paper import paper_table2
from cpgmlp.analysis.stats import EXACT_IF_NO_TIES
from cpgmlp.analysis.untrained import FLOOR_COLUMNS, LEARNED, NOT_SHOWN_TO_LEARN
from cpgmlp.training.conditions import GRID

NBSP = "\u00a0"
TRAINER = {"CMA/CPG": "cma", "CMA/MLP": "cma", "PPO/MLP": "ppo"}
GROUPS = tuple(TRAINER)
SEEDS = 10


def runs_of(group: str, arch: str, values: Sequence[float], reward: str,
            params: int = 10) -> list[dict]:
    """One run per value (seeds 1, 2, …), the value in the trained reward, on servo set "a"."""
    return [{"reward": reward, "trainer": TRAINER[group], "arch": arch, "group": group,
             "seed": seed, "params": params, "speed": 0.0, "gym": 0.0, "kernels": 0.0,
             reward: float(value), "servo": "a", "run": f"{reward}/{group}/{arch}/{seed}"}
            for seed, value in enumerate(values, start=1)]


def separated(reward: str, n: int = SEEDS, order: Sequence[str] = GROUPS) -> list[dict]:
    """Per group one architecture, ``order[0]`` lowest, the groups' values not overlapping."""
    arch = {"CMA/CPG": "cpg-4", "CMA/MLP": "mlp-0-0", "PPO/MLP": "mlp-0-0"}
    return [row for rank, group in enumerate(order)
            for row in runs_of(group, arch[group], 100 * rank + np.arange(n), reward)]


def verdicts(*rows: list[dict], pca: GaitPCA | None = None, method: str = EXACT_IF_NO_TIES,
             floors: pd.DataFrame | None = None) -> pd.DataFrame:
    runs = add_impact(pd.DataFrame([row for part in rows for row in part]))
    tests = group_tests(runs, (*SUMMARY_COLUMNS, *CROSS_COLUMNS), method)
    return claims(runs, tests, pca, floors, method).set_index("id")


@pytest.mark.parametrize("method", ["asymptotic", "exact"])
@pytest.mark.parametrize(("n_a", "n_b"), [(2, 2), (3, 5), (5, 5), (10, 10), (4, 17)])
def test_min_p_is_scipy_on_the_extreme_arrangement(method: str, n_a: int, n_b: int) -> None:
    p = mannwhitneyu(np.arange(n_a), np.arange(n_b) + n_a, method=method,
                     use_continuity=True).pvalue
    assert min_p(n_a, n_b, method) == pytest.approx(p, rel=1e-9)
    assert min_p(n_a, n_b, method, pairs=3) == pytest.approx(min(1.0, 3 * p), rel=1e-9)


def test_min_p_of_the_paper_seeds_allows_three_but_not_four_stars() -> None:
    assert min_p(10, 10, "asymptotic", 3) == pytest.approx(5.5e-4, rel=0.01)
    assert min_p(10, 10, "exact", 3) == pytest.approx(3 * 2 / 184756)
    assert min_p(2, 2, "exact", 3) == 1.0


def test_min_p_if_no_ties_is_the_exact_one_the_extreme_arrangement_has_no_ties() -> None:
    assert min_p(7, 10, EXACT_IF_NO_TIES, 3) == min_p(7, 10, "exact", 3)
    assert min_p(7, 10, "exact", 3) == pytest.approx(3 * 2 / comb(17, 7))  # 3.1e-4
    assert min_p(7, 10, "asymptotic", 3) == pytest.approx(0.00228, rel=0.01)


def test_every_claim_is_one_row_with_a_known_verdict() -> None:
    table = verdicts(separated("gym", n=2))
    assert list(table.reset_index().columns) == list(CLAIM_COLUMNS)
    assert list(table.index) == [claim.id for claim in CLAIMS]
    assert set(table["verdict"]) <= set(VERDICTS)
    assert (table.loc[table["verdict"] != HOLDS, "reason"] != "").all()


def test_verdict_counts_follow_the_verdict_order_and_leave_out_absent_ones() -> None:
    verdicts = pd.Series([UNDECIDABLE, HOLDS, FAILS, UNDECIDABLE, HOLDS, HOLDS])
    assert verdict_counts(verdicts) == "holds: 3, does not hold: 1, not decidable: 2"


def test_rg_ppo_below_holds_on_separated_groups() -> None:
    table = verdicts(separated("gym", order=("PPO/MLP", "CMA/MLP", "CMA/CPG")))
    assert table.loc["rg-ppo-below", "verdict"] == HOLDS
    assert table.loc["rg-ppo-below", "reason"] == ""
    # Â12 of the group named first (PPO/MLP, the lower) over the other, whichever is group A;
    # p to two significant digits (3.2 × 10⁻⁵), a measured value to three (4.50)
    assert table.loc["rg-ppo-below", "evidence"] == (
        f"PPO/MLP m0_0 4.50 (n=10) < CMA/CPG c4 204 (n=10): p_corr = 3.2{NBSP}×{NBSP}10⁻⁵, "
        f"Â12 = 0; PPO/MLP m0_0 4.50 (n=10) < CMA/MLP m0_0 104 (n=10): "
        f"p_corr = 3.2{NBSP}×{NBSP}10⁻⁵, Â12 = 0")


def test_rg_ppo_below_is_not_shown_on_identical_groups_and_fails_when_reversed() -> None:
    same = [row for group, arch in zip(GROUPS, ("cpg-4", "mlp-0-0", "mlp-0-0"), strict=True)
            for row in runs_of(group, arch, np.arange(SEEDS), "gym")]
    assert verdicts(same).loc["rg-ppo-below", "verdict"] == NOT_SHOWN
    reversed_ = verdicts(separated("gym", order=("CMA/MLP", "CMA/CPG", "PPO/MLP")))
    assert reversed_.loc["rg-ppo-below", "verdict"] == FAILS


def test_rg_ppo_below_with_two_seeds_is_not_decidable_and_says_the_smallest_p() -> None:
    row = verdicts(separated("gym", n=2, order=("PPO/MLP", "CMA/MLP", "CMA/CPG"))).loc[
        "rg-ppo-below"]
    assert row["verdict"] == UNDECIDABLE
    assert "the smallest p possible (exact, ×3 Bonferroni) is 1," in row["reason"]
    assert row["evidence"].count("p_corr") == 2  # both relations, not only the first


def test_rg_ppo_below_names_each_short_pair_once_with_its_own_bound() -> None:
    rows = [*runs_of("PPO/MLP", "mlp-0-0", range(2), "gym"),
            *runs_of("CMA/MLP", "mlp-0-0", 100 + np.arange(3), "gym"),
            *runs_of("CMA/CPG", "cpg-4", 200 + np.arange(4), "gym")]
    reason = verdicts(rows).loc["rg-ppo-below", "reason"]
    assert reason.count("too few seeds") == 1
    bounds = " and ".join(p_value(min_p(*pair, 'exact', 3)) for pair in ((4, 2), (3, 2)))
    assert reason.startswith("too few seeds: with n = 4 vs 2 and 3 vs 2 the smallest p "
                             "possible (exact, ×3 Bonferroni)")
    assert f"is {bounds}, not below 0.001" in reason and bounds == "0.40 and 0.60"


def seven_against_ten(ppo: Sequence[float]) -> list[dict]:
    """R_g: PPO/MLP's runs ``ppo``, both CMA groups' 10 runs wholly above them."""
    return [*runs_of("PPO/MLP", "mlp-0-0", ppo, "gym"),
            *runs_of("CMA/MLP", "mlp-0-0", 100 + np.arange(SEEDS), "gym"),
            *runs_of("CMA/CPG", "cpg-4", 200 + np.arange(SEEDS), "gym")]


def test_seven_against_ten_seeds_decide_p_below_0001_on_the_exact_test_only() -> None:
    rows = seven_against_ten(np.arange(7))
    exact = verdicts(rows).loc["rg-ppo-below"]
    assert exact["verdict"] == HOLDS
    assert exact["evidence"].count(f"p_corr = {p_value(3 * 2 / comb(17, 7))}") == 2
    assert f"p_corr = 3.1{NBSP}×{NBSP}10⁻⁴" in exact["evidence"]  # 0.000309
    asymptotic = verdicts(rows, method="asymptotic").loc["rg-ppo-below"]
    assert asymptotic["verdict"] == UNDECIDABLE
    assert asymptotic["reason"] == ("too few seeds: with n = 10 vs 7 the smallest p possible "
                                    "(asymptotic, ×3 Bonferroni) is 0.0023, not below 0.001")


def test_a_tie_in_the_pooled_sample_makes_the_test_and_its_bound_asymptotic() -> None:
    tied = verdicts(seven_against_ten([0, 1, 2, 3, 4, 5, 5])).loc["rg-ppo-below"]
    assert tied["verdict"] == UNDECIDABLE
    assert "(asymptotic, ×3 Bonferroni) is 0.0023," in tied["reason"]
    # a tie inside CMA/CPG only: its test with PPO/MLP is asymptotic, CMA/MLP's stays exact
    rows = [{**row, "gym": 200.0} if row["group"] == "CMA/CPG" and row["seed"] == 2 else row
            for row in seven_against_ten(np.arange(7))]
    tests = group_tests(pd.DataFrame(rows), SUMMARY_COLUMNS[1:2], EXACT_IF_NO_TIES)
    assert tests.set_index(["group_a", "group_b"])["method"].to_dict() == {
        ("CMA/CPG", "CMA/MLP"): "asymptotic", ("CMA/CPG", "PPO/MLP"): "asymptotic",
        ("CMA/MLP", "PPO/MLP"): "exact"}
    assert verdicts(rows).loc["rg-ppo-below", "reason"] == (
        "too few seeds: with n = 10 vs 7 the smallest p possible (asymptotic, ×3 Bonferroni) "
        "is 0.0023, not below 0.001")


def same(n: int, shifts: Sequence[float] = (0, 0, 0)) -> list[dict]:
    """R_s: every group's runs 0, 1, …, n − 1, each group's shifted by its ``shifts``."""
    return [row for group, shift in zip(GROUPS, shifts, strict=True)
            for row in runs_of(group, "cpg-4" if group == "CMA/CPG" else "mlp-0-0",
                               np.arange(n) + shift, "speed")]


def test_two_identical_samples_of_ten_seeds_cannot_show_an_equivalence() -> None:
    low, high = identical_interval(10, 10)
    assert (low, high) == pytest.approx((0.28, 0.715))
    assert low < EQUIVALENCE[0]
    assert EQUIVALENCE[0] <= identical_interval(60, 60)[0] <= identical_interval(60, 60)[1] \
        <= EQUIVALENCE[1]


def test_no_difference_is_not_shown_where_the_seeds_cannot_reach_the_margin() -> None:
    ten = verdicts(same(SEEDS)).loc["rs-no-difference"]
    assert ten["verdict"] == NOT_SHOWN
    assert ten["reason"] == ("no difference found; equivalence cannot be shown with n = 10 vs "
                             "10 seeds (two identical samples give an Â12 interval of [0.280, "
                             "0.715], the margin is [0.29, 0.71])")
    assert ten["evidence"].count("Â12 = 0.500") == 3


def test_no_difference_holds_only_inside_the_equivalence_margin() -> None:
    assert verdicts(same(60)).loc["rs-no-difference", "verdict"] == HOLDS
    # 30 seeds could show it, but PPO/MLP 4 above CMA/CPG is not significant and not small
    apart = verdicts(same(30, (0, 2, 4))).loc["rs-no-difference"]
    assert apart["verdict"] == NOT_SHOWN
    assert apart["reason"] == ("no pair differs significantly, but Â12 intervals reach beyond "
                               "the equivalence margin (0.29, 0.71): CMA/CPG vs PPO/MLP "
                               "[0.260, 0.497]")


def test_no_difference_does_not_hold_where_a_pair_differs() -> None:
    apart = verdicts(separated("speed")).loc["rs-no-difference"]
    assert apart["verdict"] == FAILS
    assert apart["reason"] == ("differ at corrected p ≤ 0.05: CMA/CPG vs CMA/MLP, CMA/CPG vs "
                               "PPO/MLP, CMA/MLP vs PPO/MLP")
    assert f"CMA/CPG vs CMA/MLP: p_corr = {p_value(3 * 2 / comb(20, 10))}, Â12 = 0;" \
        in apart["evidence"]
    assert verdicts(separated("speed", n=2)).loc["rs-no-difference", "verdict"] == UNDECIDABLE


def test_missing_groups_are_not_decidable() -> None:
    only_cpg = runs_of("CMA/CPG", "cpg-4", np.arange(SEEDS), "speed")
    row = verdicts(only_cpg).loc["rs-no-difference"]
    assert row["verdict"] == UNDECIDABLE and "CMA/MLP" in row["reason"]


def cpgs(slope: float) -> list[dict]:
    return [row for k in (0, 2, 4, 6)
            for row in runs_of("CMA/CPG", f"cpg-{k}", slope * k + np.arange(SEEDS) / 100,
                               "speed", params=8 + 5 * k)]


def test_cpg_trend_holds_when_bigger_cpgs_do_better() -> None:
    assert verdicts(cpgs(1.0)).loc["cpg-bigger-better-speed", "verdict"] == HOLDS
    assert verdicts(cpgs(-1.0)).loc["cpg-bigger-better-speed", "verdict"] == FAILS
    flat = [row for k in (0, 2, 4, 6)
            for row in runs_of("CMA/CPG", f"cpg-{k}", np.random.default_rng(k).permutation(SEEDS),
                               "speed", params=8 + 5 * k)]
    assert verdicts(flat).loc["cpg-bigger-better-speed", "verdict"] == NOT_SHOWN
    assert verdicts(cpgs(1.0)).loc["cpg-bigger-better-gym", "verdict"] == UNDECIDABLE


def test_champion_claims_need_the_architectures_named() -> None:
    row = verdicts(cpgs(1.0)).loc["cpg-fully-connected"]
    assert row["verdict"] == UNDECIDABLE
    assert row["reason"] == "CMA/CPG lacks c6 for R_k"


def pca(ratios: Sequence[float], spread: dict[str, float], runs: pd.DataFrame) -> GaitPCA:
    rng = np.random.default_rng(0)
    points = np.vstack([rng.normal(size=2) * spread[group] for group in runs["group"]])
    names = ["PC1", "PC2"]
    return GaitPCA(components=pd.DataFrame(), coordinates=pd.DataFrame(
        points, index=runs.index, columns=names),
        explained_variance_ratio=pd.Series(ratios, index=names))


def whole_grid(values: dict[str, float] | None = None) -> list[dict]:
    """The paper's whole grid, 105 conditions x 10 seeds; a group's runs get its ``values``."""
    group_of = {"cma": {True: "CMA/CPG", False: "CMA/MLP"}, "ppo": {False: "PPO/MLP"}}
    rows = []
    for reward in ("speed", "gym", "kernels"):
        for condition in GRID:
            group = group_of[condition.trainer][condition.arch.startswith("cpg")]
            base = (values or {}).get(group, 1.0)
            rows += runs_of(group, condition.arch, base + np.arange(SEEDS) / 100, reward,
                            params=condition.num_params)
    return rows


def test_pca_claims_are_comparable_only_on_the_whole_grid() -> None:
    rows = whole_grid()
    runs = pd.DataFrame(rows)
    paper = paper_numbers()["gait_pca_explained_variance_ratio"]
    wide = pca(paper, {"CMA/CPG": 0.1, "CMA/MLP": 1.0, "PPO/MLP": 1.0}, runs)
    table = verdicts(rows, pca=wide)
    assert table.loc["pca-variance", "verdict"] == HOLDS
    assert table.loc["pca-mlp-area", "verdict"] == HOLDS
    narrow = pca([0.6, 0.2], {"CMA/CPG": 1.0, "CMA/MLP": 0.1, "PPO/MLP": 1.0}, runs)
    table = verdicts(rows, pca=narrow)
    assert table.loc["pca-variance", "verdict"] == FAILS
    assert table.loc["pca-mlp-area", "verdict"] == FAILS
    assert verdicts(rows).loc["pca-variance", "verdict"] == UNDECIDABLE
    partial = [row for row in rows if row["seed"] <= 5]
    part = pd.DataFrame(partial)
    row = verdicts(partial, pca=pca(paper, {"CMA/CPG": 0.1, "CMA/MLP": 1, "PPO/MLP": 1}, part)
                   ).loc["pca-variance"]
    assert row["verdict"] == NOT_COMPARABLE and "whole grid" in row["reason"]


def test_parameter_impact_claims_are_not_comparable_off_the_whole_grid() -> None:
    table = verdicts(separated("speed"), separated("gym"), separated("kernels"))
    for claim in ("is-no-difference", "ig-order", "ik-order", "is-half"):
        assert table.loc[claim, "verdict"] == NOT_COMPARABLE, claim


def test_the_gain_claims_count_each_trainers_own_parameters() -> None:
    rows = (runs_of("CMA/CPG", "cpg-6", 0.60 + np.arange(SEEDS) / 1000, "speed", params=36)
            + runs_of("CMA/MLP", "mlp-2-8", 0.90 + np.arange(SEEDS) / 1000, "speed", params=216)
            + runs_of("PPO/MLP", "mlp-2-8", 0.10 + np.arange(SEEDS) / 1000, "speed", params=377)
            + runs_of("PPO/MLP", "mlp-2-64", 0.927 + np.arange(SEEDS) / 1000, "speed",
                      params=10065))
    row = verdicts(rows).loc["rs-gain-3pct"]
    assert "46.6× the parameters" in row["evidence"]
    assert row["verdict"] == HOLDS  # +3 % with a tight interval


def test_bootstrap_verdicts_need_five_runs_a_group() -> None:
    far = (runs_of("CMA/CPG", "cpg-6", 0.60 + np.arange(SEEDS) / 1000, "speed", params=36)
           + runs_of("CMA/MLP", "mlp-2-8", 0.90 + np.arange(SEEDS) / 1000, "speed", params=216)
           + runs_of("PPO/MLP", "mlp-2-64", 0.10 + np.arange(4) / 1000, "speed", params=10065))
    row = verdicts(far).loc["rs-gain-3pct"]  # −89 %: outside the band, but on 4 runs
    assert row["verdict"] == UNDECIDABLE
    assert row["reason"] == ("too few seeds for a bootstrap interval: PPO/MLP 4 runs, fewer "
                             "than 5")
    five = verdicts(far[:-4] + runs_of("PPO/MLP", "mlp-2-64", 0.10 + np.arange(5) / 1000,
                                       "speed", params=10065)).loc["rs-gain-3pct"]
    assert five["verdict"] == FAILS
    assert five["reason"] == ("the 95% interval of our gain less the paper's sampling error "
                              "(its 10-seed medians, modelled by resampling ours) lies outside "
                              "the paper's +3% ± 10 points (-7% to +13%)")
    alike = (runs_of("CMA/CPG", "cpg-6", np.arange(SEEDS), "kernels")
             + runs_of("CMA/MLP", "mlp-1-16", np.arange(SEEDS), "kernels")
             + runs_of("PPO/MLP", "mlp-2-8", [0, 3, 6, 9], "kernels"))
    row = verdicts(alike).loc["rk-no-difference"]  # 10 vs 4 can reach p 0.05, but no interval
    assert row["verdict"] == UNDECIDABLE
    assert row["reason"] == ("too few seeds for a bootstrap interval: PPO/MLP 4 runs, fewer "
                             "than 5")


def test_cross_cpg_rg_holds_with_each_test_in_its_evidence() -> None:
    def gym_on(trained: str) -> list[dict]:  # CMA/CPG's gym metric far above the others'
        return [{**row, "gym": row[trained]}
                for row in separated(trained, order=("PPO/MLP", "CMA/MLP", "CMA/CPG"))]

    row = verdicts(gym_on("speed"), gym_on("kernels"), separated("gym")).loc["cross-cpg-rg"]
    assert row["verdict"] == HOLDS
    assert row["reason"] == "significant for CMA/CPG best in 2 of 2 columns, 2 needed"
    assert row["evidence"].count("CMA/CPG vs") == 4 and "p_corr = " in row["evidence"]


def gains(spread: float) -> list[dict]:
    """R_s: CMA/MLP m2_8 0.90 + spread·(0…9), PPO/MLP m2_64 0.927 + the same: a gain of about
    +3 %."""
    return (runs_of("CMA/CPG", "cpg-6", 0.60 + np.arange(SEEDS) / 1000, "speed", params=36)
            + runs_of("CMA/MLP", "mlp-2-8", 0.90 + spread * np.arange(SEEDS), "speed",
                      params=216)
            + runs_of("PPO/MLP", "mlp-2-64", 0.927 + spread * np.arange(SEEDS), "speed",
                      params=10065))


def test_a_gain_counts_the_paper_own_sampling_error() -> None:
    # our interval alone (-5.1 % to +11.2 %) lies inside the paper's band (-7 % to +13 %);
    # less the sampling error of the paper's 10-seed medians it reaches beyond both bounds
    rows = pd.DataFrame(gains(0.02))
    low = rows.loc[rows["group"] == "CMA/MLP", "speed"].to_numpy()
    high = rows.loc[rows["group"] == "PPO/MLP", "speed"].to_numpy()
    ours = [bound - 1 for bound in claims_module.interval(
        [high, low], claims_module._ratio_of_medians)]
    assert -0.07 < ours[0] < ours[1] < 0.13
    lo, hi = gain_interval(high, low)
    assert lo < -0.07 and hi > 0.13
    assert gain_interval(high, low) == (lo, hi)  # seeded: the same every time
    row = verdicts(gains(0.02)).loc["rs-gain-3pct"]
    assert row["verdict"] == NOT_SHOWN
    assert row["reason"] == ("the 95% interval of our gain less the paper's sampling error (its "
                             "10-seed medians, modelled by resampling ours) reaches beyond the "
                             "paper's +3% ± 10 points (-7% to +13%)")
    assert f"{percent(lo, sign=True)} to {percent(hi, sign=True)}" in row["evidence"]
    assert "+2.73% (" in row["evidence"] and "-8.00% to +14.6%" in row["evidence"]
    assert verdicts(gains(0.004)).loc["rs-gain-3pct", "verdict"] == HOLDS


def test_a_resample_of_non_positive_median_counts_as_a_gain_of_minus_100_percent() -> None:
    rows = gains(0.001)
    far = [{**row, "speed": (-0.5 if row["seed"] == 1 else 0.05 + row["seed"] / 100)}
           if row["group"] == "PPO/MLP" else row for row in rows]  # one run below 0: −91 %
    high = np.array([row["speed"] for row in far if row["group"] == "PPO/MLP"])
    low = np.array([row["speed"] for row in far if row["group"] == "CMA/MLP"])
    lo, hi = gain_interval(high, low)
    assert -1 < lo < hi < -0.8  # a few resamples have a median ≤ 0, fewer than the tail
    assert verdicts(far).loc["rs-gain-3pct", "verdict"] == FAILS
    below = [{**row, "speed": -row["speed"]} if row["group"] == "PPO/MLP" else row for row in rows]
    row = verdicts(below).loc["rs-gain-3pct"]
    assert row["verdict"] == NOT_SHOWN
    assert row["reason"] == "PPO/MLP's median is not positive: no ratio of medians to compare"


def width(bounds: Sequence[float]) -> float:
    return bounds[1] - bounds[0]


def test_the_paper_sampling_error_is_that_of_ten_seeds_whatever_ours() -> None:
    # 40 seeds a group narrow our own error, not the paper's: counting both, the interval is
    # twice as wide as ours alone (at most √2 times if the paper's had our 40 seeds)
    for n, factor in ((SEEDS, 1.3), (40, 1.9)):
        x = np.linspace(0.9, 1.1, n)
        ours = claims_module.interval([1.03 * x, x], claims_module._ratio_of_medians)
        assert width(gain_interval(1.03 * x, x)) > factor * width(ours), n


def floors_of(*cells: tuple[str, str, float, float, float, float, float]) -> pd.DataFrame:
    """A floors table: per (group, column, median, still, random, p_still, p_random) a row,
    its verdict by the rule."""
    return pd.DataFrame([{"group": group, "column": column, "arch": "mlp-0-0", "n": SEEDS,
                          "median": median, "still": still, "random": random,
                          "p_still": p_still, "p_random": p_random,
                          "verdict": (LEARNED if max(p_still, p_random) <= 0.05
                                      else NOT_SHOWN_TO_LEARN)}
                         for group, column, median, still, random, p_still, p_random in cells],
                        columns=list(FLOOR_COLUMNS))


def test_a_claim_says_which_of_its_cells_are_not_shown_to_learn_whatever_its_verdict() -> None:
    rows = separated("gym", order=("PPO/MLP", "CMA/MLP", "CMA/CPG"))
    floors = floors_of(("PPO/MLP", "R_g", 4.5, 4.0, 5.0, 0.01, 0.98),
                       ("PPO/MLP", "R_k", 5.15, 5.02, 3.0, 0.13, 0.001),
                       ("CMA/CPG", "R_g", 200.0, 4.0, 5.0, 0.001, 0.04))
    table = verdicts(rows, floors=floors)
    note = "PPO/MLP not shown to learn here on R_g: median 4.50, random actions 5, p = 0.98"
    assert table.loc["rg-ppo-below", "verdict"] == HOLDS  # the verdict stays
    assert table.loc["rg-ppo-below", "reason"] == note
    assert table.loc["ppo-below-cma", "reason"].endswith(
        f"{note}; PPO/MLP not shown to learn here on R_k: median 5.15, standing still 5.02, "
        "p = 0.13")
    assert "not shown to learn" not in table.loc["rs-no-difference", "reason"]  # not its cell
    assert "not shown to learn" not in table.loc["cpg-bigger-better-gym", "reason"]  # learned
    both = verdicts(rows, floors=floors_of(("PPO/MLP", "R_g", 4.5, 4.6, 5.0, 0.7, 0.98)))
    assert both.loc["rg-ppo-below", "reason"] == (
        "PPO/MLP not shown to learn here on R_g: median 4.50, standing still 4.60, p = 0.70 and "
        "random actions 5, p = 0.98")
    assert verdicts(rows).loc["rg-ppo-below", "reason"] == ""  # no floors table


def test_paper_tables_apply_the_champion_rules_to_the_paper_own_table() -> None:
    table = verdicts(separated("gym", n=2))
    assert table.loc["mlp-shallow", "paper_tables"] == (
        "in the paper's own Table 2, the PPO/MLP R_s champion is m2_64 (128 hidden neurons), "
        "not at most 16 hidden neurons")
    small = table.loc["cma-small-mlps", "paper_tables"]
    assert small.startswith("in the paper's own Table 2, the CMA/MLP R_s champion m2_8 has 216 "
                            "parameters, more than the median 120 of the group's 14 "
                            "architectures; the CMA/MLP R_k champion m1_16 has 280")
    assert small.endswith("; the statement quotes m1_2 for CMA/MLP R_k, the paper's Table 2 has "
                          "m1_16")
    for claim in ("cpg-fully-connected", "cpg-c4-c6", "rg-perceptrons", "cma-mlp-bell",
                  "rs-gain-3pct", "rs-no-difference"):
        assert table.loc[claim, "paper_tables"] == "", claim


def test_paper_tables_are_computed_from_the_paper_table(monkeypatch: pytest.MonkeyPatch
                                                        ) -> None:
    paper = paper_table2()
    cell = (paper["group"] == "PPO/MLP") & (paper["column"] == "R_s")
    monkeypatch.setattr(claims_module, "paper_table2",
                        lambda: paper.assign(arch=paper["arch"].mask(cell, "m2_8")))
    assert paper_champions()["R_s", "PPO/MLP"] == "mlp-2-8"
    table = verdicts(separated("gym", n=2))
    assert table.loc["mlp-shallow", "paper_tables"] == ""
    assert table.loc["rs-gain-3pct", "paper_tables"] == ("the statement quotes m2_64 for PPO/MLP "
                                                         "R_s, the paper's Table 2 has m2_8")


def robust(rows: list[dict], shifts: dict[str, float] | None = None) -> pd.DataFrame:
    """``rows`` with robust values: the recorded ones, or seed − 1 + the group's ``shifts``."""
    runs = pd.DataFrame(rows)
    for reward in ("speed", "gym", "kernels"):
        runs[f"robust_{reward}"] = (runs["seed"] - 1 + runs["group"].map(shifts) if shifts
                                    else runs[reward])
    return add_impact(runs)


def test_claim_table_decides_on_the_recorded_and_on_the_robust_values() -> None:
    rows = separated("gym", order=("PPO/MLP", "CMA/MLP", "CMA/CPG"))
    table = claim_table(robust(rows)).set_index("id")
    assert list(table.reset_index().columns) == [*CLAIM_COLUMNS, ROBUST_VERDICT, ROBUST_REASON,
                                                   ROBUST_EVIDENCE]
    assert table.loc["rg-ppo-below", "verdict"] == HOLDS
    assert table.loc["rg-ppo-below", ROBUST_VERDICT] == HOLDS
    # robust values alike in every group: the recorded verdict stays, the robust one is not
    # shown
    table = claim_table(robust(rows, dict.fromkeys(GROUPS, 0.0))).set_index("id")
    assert table.loc["rg-ppo-below", "verdict"] == HOLDS
    assert table.loc["rg-ppo-below", ROBUST_VERDICT] == NOT_SHOWN
    assert "not significant" in table.loc["rg-ppo-below", ROBUST_REASON]
    # flagged runs are dropped from neither
    flags = np.where((np.array([row["group"] for row in rows]) == "PPO/MLP")
                     & (np.array([row["seed"] for row in rows]) > 2), "timestep", "")
    table = claim_table(robust(rows).assign(flags=flags)).set_index("id")
    assert table.loc["rg-ppo-below", ["verdict", ROBUST_VERDICT]].tolist() == [HOLDS, HOLDS]


def test_claim_table_reads_floors_from_the_baselines_for_each_view() -> None:
    # PPO/MLP 0…9 on R_g, robustly 50…59
    rows = separated("gym", order=("PPO/MLP", "CMA/MLP", "CMA/CPG"))
    baselines = pd.DataFrame([{"baseline": name, "servo": "a", "speed": -1.0, "gym": gym,
                               "kernels": -1.0} for name, gym in ((STILL, 4.0), (RANDOM, -1.0))])
    table = claim_table(robust(rows), baselines=baselines).set_index("id")
    assert table.loc["rg-ppo-below", "verdict"] == HOLDS
    assert table.loc["rg-ppo-below", "reason"].startswith(
        "PPO/MLP not shown to learn here on R_g: median 4.50, standing still 4, p = ")
    assert table.loc["rg-ppo-below", ROBUST_REASON] == table.loc["rg-ppo-below", "reason"]
    lifted = robust(rows, {"PPO/MLP": 50.0, "CMA/MLP": 100.0, "CMA/CPG": 200.0})
    table = claim_table(lifted, baselines=baselines).set_index("id")
    assert "not shown to learn" in table.loc["rg-ppo-below", "reason"]
    assert "not shown to learn" not in table.loc["rg-ppo-below", ROBUST_REASON]


def test_too_few_seeds_names_only_the_pairs_that_cannot_reach_the_level() -> None:
    asymptotic = [(7, 5, "asymptotic"), (3, 4, "asymptotic"), (3, 3, "asymptotic")]
    assert _too_few([asymptotic[0], (7, 7, "asymptotic")], 3, 0.05) == ""
    reason = _too_few(asymptotic, 3, 0.05)
    assert reason.startswith("too few seeds: with n = 3 vs 4 and 3 vs 3 the smallest p")
    assert "7 vs 5" not in reason
    assert f"is {p_value(min_p(3, 4, 'asymptotic', 3))} and " \
        f"{p_value(min_p(3, 3, 'asymptotic', 3))}," in reason


def test_too_few_seeds_gives_each_test_its_own_method_where_they_differ() -> None:
    reason = _too_few([(7, 10, "asymptotic"), (7, 10, "exact"), (3, 3, "exact")], 3, 0.001)
    assert reason == ("too few seeds: with n = 7 vs 10 (asymptotic) and 3 vs 3 (exact) the "
                      "smallest p possible (×3 Bonferroni) is 0.0023 and 0.30, not below 0.001")


def test_cpg_often_significant_lists_each_significant_test_and_counts_what_it_needs() -> None:
    row = verdicts(separated("gym", order=("PPO/MLP", "CMA/MLP", "CMA/CPG"))).loc[
        "cpg-often-significant"]
    # R_g separates CMA/CPG from both MLP groups; its cross columns (all runs 0) separate none
    assert row["verdict"] == HOLDS
    assert row["reason"] == "significant in 2 of 6 comparisons, 2 needed"
    assert row["evidence"].endswith(f": R_g vs CMA/MLP (p_corr = 3.2{NBSP}×{NBSP}10⁻⁵, Â12 = 1); "
                                    f"R_g vs PPO/MLP (p_corr = 3.2{NBSP}×{NBSP}10⁻⁵, Â12 = 1)")


def by_id(claim_id: str):
    return next(claim for claim in CLAIMS if claim.id == claim_id)


def test_a_claim_needs_its_champion_cells_its_groups_architectures_or_the_whole_grid() -> None:
    # on champions only: the paper's champion of each cell it rests on, trained on its reward
    assert by_id("rg-ppo-below").needs() == (("gym", "cma-cpg-4"), ("gym", "cma-mlp-0-0"),
                                             ("gym", "ppo-mlp-0-0"))
    # a trend over a group's architectures: every CPG of the grid on that reward
    assert by_id("cpg-bigger-better-kernels").needs() == tuple(
        ("kernels", f"cma-cpg-{k}") for k in (0, 2, 4, 6))
    # a cross column's champion is the one of the reward trained on (Rs/Rk: trained on R_k)
    assert ("kernels", "cma-cpg-6") in by_id("cross-cpg-best").needs()
    ppo_rk = by_id("ppo-rk-larger-worse").needs()
    assert len(ppo_rk) == 17 and {reward for reward, _ in ppo_rk} == {"kernels"}
    assert len(by_id("is-half").needs()) == len(by_id("pca-variance").needs()) == 3 * len(GRID)


def champion_cells(wall: dict[str, float], seeds: int = SEEDS) -> pd.DataFrame:
    """The runs of the paper's nine champion cells of R_s, R_g, R_k, each of its class's wall
    time in seconds (``wall``: ``cma-cpg``, ``cma-mlp``, ``ppo-mlp``)."""
    champions = paper_champions()
    rows = [{"reward": reward, "trainer": TRAINER[group], "arch": champions[name, group],
             "group": group, "seed": seed,
             "wall_time_s": wall[f"{TRAINER[group]}-{champions[name, group][:3]}"]}
            for name, reward in (("R_s", "speed"), ("R_g", "gym"), ("R_k", "kernels"))
            for group in GROUPS for seed in range(1, seeds + 1)]
    return pd.DataFrame(rows)


def claim_rows(verdict: str = UNDECIDABLE, **robust: str) -> pd.DataFrame:
    """A claims table with every claim's recorded verdict ``verdict`` and robust verdict
    ``verdict`` unless ``robust`` names the claim (dashes as underscores)."""
    return pd.DataFrame([{"id": c.id, "verdict": verdict,
                          ROBUST_VERDICT: robust.get(c.id.replace("-", "_"), verdict)}
                         for c in CLAIMS])


def test_claims_needing_runs_count_the_missing_runs_and_cost_them_at_measured_times() -> None:
    from cpgmlp.analysis.needed_runs import TOGETHER, class_hours, needing_runs, tested_here

    runs = champion_cells({"cma-cpg": 3600.0, "cma-mlp": 1800.0, "ppo-mlp": 7200.0})
    assert class_hours(runs).loc[["cma-cpg", "cma-mlp", "ppo-mlp"], "hours"].tolist() == [
        1.0, 0.5, 2.0]
    table = claim_rows(HOLDS, cpg_bigger_better_kernels=UNDECIDABLE,
                       ppo_rk_larger_worse=UNDECIDABLE, cma_small_mlps=UNDECIDABLE,
                       cma_mlp_bell=UNDECIDABLE, is_half=NOT_COMPARABLE)
    needing = needing_runs(runs, table).set_index("id")
    # c0, c2, c4 on R_k, 10 seeds each, at 1 h a CMA-ES CPG run
    cpg = needing.loc["cpg-bigger-better-kernels"]
    assert (cpg["runs"], cpg["core-hours"]) == (30, 30.0)
    assert cpg["conditions missing"] == "CMA/CPG on R_k: c0, c2, c4" and cpg["seeds"] == "1–10"
    assert needing.loc["ppo-rk-larger-worse", "core-hours"] == 16 * 10 * 2.0
    # the same missing runs share one row, both claims named
    shared = needing.loc["cma-small-mlps; cma-mlp-bell"]
    assert shared["runs"] == 2 * 13 * 10 and "13 of 14 architectures (all but m2_8)" in \
        shared["conditions missing"]
    assert needing.loc["is-half", "runs"] == (3 * len(GRID) - 9) * SEEDS
    # all of them: the whole grid's missing runs, each once
    assert needing.loc[TOGETHER, "runs"] == needing.loc["is-half", "runs"]
    # a claim that holds is tested here, though its conditions are missing
    tested = table.loc[tested_here(table, needing.reset_index()), "id"]
    assert "rg-ppo-below" in set(tested) and "cma-mlp-bell" not in set(tested)
    assert "cpg-fully-connected" in set(tested)


def test_claims_needing_runs_name_the_missing_seeds_and_cost_an_unrun_class_by_its_rate() -> None:
    from cpgmlp.analysis.needed_runs import class_hours, needing_runs
    from cpgmlp.training import trainers

    runs = champion_cells({"cma-cpg": 3600.0, "cma-mlp": 1800.0, "ppo-mlp": 7200.0}, seeds=3)
    needing = needing_runs(runs, claim_rows(HOLDS, rg_ppo_below=UNDECIDABLE)).set_index("id")
    row = needing.loc["rg-ppo-below"]
    assert (row["runs"], row["seeds"]) == (3 * 7, "4–10")
    assert row["core-hours"] == 7 * (1.0 + 0.5 + 2.0)
    ppo = trainers.get("ppo")
    unrun = class_hours(runs[runs["trainer"] == "cma"]).loc["ppo-mlp"]
    assert unrun["runs"] == 0
    assert unrun["hours"] == pytest.approx(ppo.seconds_per_unit * ppo.default_budget / 3600)
