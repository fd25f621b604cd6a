"""The paper's claims against evidence (cpgmlp.analysis.claims), on run tables made by hand with
known outcomes, and the smallest Mann–Whitney p against scipy."""

from __future__ import annotations

from collections.abc import Sequence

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
from cpgmlp.analysis.claims import (
    CLAIM_COLUMNS,
    CLAIMS,
    FAILS,
    HOLDS,
    NOT_COMPARABLE,
    NOT_SHOWN,
    UNDECIDABLE,
    VERDICTS,
    claims,
    min_p,
    verdict_counts,
)
from cpgmlp.conditions import GRID

TRAINER = {"CMA/CPG": "cma", "CMA/MLP": "cma", "PPO/MLP": "ppo"}
GROUPS = tuple(TRAINER)
SEEDS = 10


def runs_of(group: str, arch: str, values: Sequence[float], reward: str,
            params: int = 10) -> list[dict]:
    """One run per value (seeds 1, 2, …), the value in the trained reward."""
    return [{"reward": reward, "trainer": TRAINER[group], "arch": arch, "group": group,
             "seed": seed, "params": params, "speed": 0.0, "gym": 0.0, "kernels": 0.0,
             reward: float(value), "run": f"{reward}/{group}/{arch}/{seed}"}
            for seed, value in enumerate(values, start=1)]


def separated(reward: str, n: int = SEEDS, order: Sequence[str] = GROUPS) -> list[dict]:
    """Per group one architecture, ``order[0]`` lowest, the groups' values not overlapping."""
    arch = {"CMA/CPG": "cpg-4", "CMA/MLP": "mlp-0-0", "PPO/MLP": "mlp-0-0"}
    return [row for rank, group in enumerate(order)
            for row in runs_of(group, arch[group], 100 * rank + np.arange(n), reward)]


def verdicts(*rows: list[dict], pca: GaitPCA | None = None) -> pd.DataFrame:
    runs = add_impact(pd.DataFrame([row for part in rows for row in part]))
    tests = group_tests(runs, (*SUMMARY_COLUMNS, *CROSS_COLUMNS))
    return claims(runs, tests, pca).set_index("id")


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
    # Â12 of the group named first (PPO/MLP, the lower) over the other, whichever is group A
    assert table.loc["rg-ppo-below", "evidence"].count("Â12 = 0.00") == 2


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
    assert f"{min_p(2, 2, 'asymptotic', 3):.3g}" in row["reason"]
    assert row["evidence"].count("p_corr") == 2  # both relations, not only the first


def test_rg_ppo_below_names_each_short_pair_once_with_its_own_bound() -> None:
    rows = [*runs_of("PPO/MLP", "mlp-0-0", range(2), "gym"),
            *runs_of("CMA/MLP", "mlp-0-0", 100 + np.arange(3), "gym"),
            *runs_of("CMA/CPG", "cpg-4", 200 + np.arange(4), "gym")]
    reason = verdicts(rows).loc["rg-ppo-below", "reason"]
    assert reason.count("too few seeds") == 1
    bounds = " and ".join(f"{min_p(*pair, 'asymptotic', 3):.3g}" for pair in ((4, 2), (3, 2)))
    assert reason.startswith("too few seeds: with n = 4 vs 2 and 3 vs 2 the smallest p")
    assert f"is {bounds}, not below 0.001" in reason


def test_no_difference_holds_only_inside_the_equivalence_margin() -> None:
    def same(n: int) -> list[dict]:
        return [row for group in GROUPS
                for row in runs_of(group, "cpg-4" if group == "CMA/CPG" else "mlp-0-0",
                                   np.arange(n), "speed")]
    # Identical groups of 10 seeds: no difference is significant, but Â12's interval is too
    # wide to exclude a large effect; with 60 seeds it is not.
    ten = verdicts(same(SEEDS)).loc["rs-no-difference"]
    assert ten["verdict"] == NOT_SHOWN and "equivalence margin" in ten["reason"]
    assert ten["reason"].count(" vs ") == 3  # each pair whose interval reaches beyond it
    assert ten["evidence"].count("Â12 = 0.50") == 3
    assert verdicts(same(60)).loc["rs-no-difference", "verdict"] == HOLDS
    apart = verdicts(separated("speed")).loc["rs-no-difference"]
    assert apart["verdict"] == FAILS
    assert apart["reason"] == ("differ at corrected p ≤ 0.05: CMA/CPG vs CMA/MLP, CMA/CPG vs "
                               "PPO/MLP, CMA/MLP vs PPO/MLP")
    assert "CMA/CPG vs CMA/MLP: p_corr = 0.000548, Â12 = 0.00" in apart["evidence"]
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
    assert five["reason"] == ("the interval lies outside the paper's +3% ± 10 points "
                              "(-7% to +13%)")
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


def test_claim_table_decides_again_without_the_flagged_runs_and_says_why() -> None:
    from cpgmlp.analysis.claims import WITHOUT_FLAGGED, WITHOUT_FLAGGED_REASON, claim_table

    runs = add_impact(pd.DataFrame(separated("gym", order=("PPO/MLP", "CMA/MLP", "CMA/CPG"))))
    table = claim_table(runs).set_index("id")
    assert table.loc["rg-ppo-below", "verdict"] == HOLDS
    assert table.loc["rg-ppo-below", WITHOUT_FLAGGED] == HOLDS  # nothing flagged: the same
    # eight of PPO/MLP's ten runs flagged: 2 seeds against 10 allow no p below 0.001
    flags = np.where((runs["group"] == "PPO/MLP") & (runs["seed"] > 2), "timestep", "")
    table = claim_table(runs.assign(flags=flags)).set_index("id")
    assert table.loc["rg-ppo-below", "verdict"] == HOLDS
    assert table.loc["rg-ppo-below", WITHOUT_FLAGGED] == UNDECIDABLE
    assert "with n = 10 vs 2" in table.loc["rg-ppo-below", WITHOUT_FLAGGED_REASON]
    assert table.loc["rg-ppo-below", "reason"] == ""


def test_too_few_seeds_names_only_the_pairs_that_cannot_reach_the_level() -> None:
    from cpgmlp.analysis.claims import _too_few

    assert _too_few([(7, 5), (7, 7)], "asymptotic", 3, 0.05) == ""
    reason = _too_few([(7, 5), (3, 4), (3, 3)], "asymptotic", 3, 0.05)
    assert reason.startswith("too few seeds: with n = 3 vs 4 and 3 vs 3 the smallest p")
    assert "7 vs 5" not in reason
    assert f"is {min_p(3, 4, 'asymptotic', 3):.3g} and {min_p(3, 3, 'asymptotic', 3):.3g}," \
        in reason


def test_cpg_often_significant_lists_each_significant_test_and_counts_what_it_needs() -> None:
    row = verdicts(separated("gym", order=("PPO/MLP", "CMA/MLP", "CMA/CPG"))).loc[
        "cpg-often-significant"]
    # R_g separates CMA/CPG from both MLP groups; its cross columns (all runs 0) separate none
    assert row["verdict"] == HOLDS
    assert row["reason"] == "significant in 2 of 6 comparisons, 2 needed"
    assert row["evidence"].endswith(": R_g vs CMA/MLP (p_corr = 0.000548, Â12 = 1.00); "
                                    "R_g vs PPO/MLP (p_corr = 0.000548, Â12 = 1.00)")
