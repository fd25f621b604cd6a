"""Table 2's champions against the untrained robot (cpgmlp.analysis.untrained): counts below
the baselines and the one-sided tests against them, on run and baseline tables made by hand."""

from __future__ import annotations

import pandas as pd
import pytest

from cpgmlp.analysis.labels import RANDOM, STILL
from cpgmlp.analysis.untrained import (
    COLUMNS,
    FLOOR_COLUMNS,
    LEARNED,
    NOT_SHOWN_TO_LEARN,
    TOO_FEW,
    against_untrained,
    floors,
    not_shown_to_learn,
)

TRAINER = {"CMA/CPG": "cma", "PPO/MLP": "ppo"}


def run(group: str, arch: str, seed: int, gym: float, servo: str = "a", flags: str = "") -> dict:
    """A run trained on R_g scoring ``gym``."""
    return {"reward": "gym", "trainer": TRAINER[group], "arch": arch, "group": group,
            "seed": seed, "params": 10, "speed": 0.0, "gym": gym, "kernels": 0.0,
            "servo": servo, "flags": flags, "run": f"gym/{group}/{arch}/{seed}"}


def baselines(**still_random: tuple[float, float]) -> pd.DataFrame:
    """Per servo set, the still robot's and random actions' R_g (0 on the other rewards)."""
    return pd.DataFrame([{"baseline": name, "servo": servo, "speed": 0.0, "gym": gym,
                          "kernels": 0.0}
                         for servo, pair in still_random.items()
                         for name, gym in zip((STILL, RANDOM), pair, strict=True)])


def test_champion_runs_are_counted_against_each_baseline_with_their_median_margin() -> None:
    runs = pd.DataFrame([
        run("CMA/CPG", "cpg-4", 1, 50.0), run("CMA/CPG", "cpg-4", 2, 70.0),
        run("CMA/CPG", "cpg-6", 1, 1.0),  # not the champion: never counted
        run("PPO/MLP", "mlp-0-0", 1, -2.0), run("PPO/MLP", "mlp-0-0", 2, -0.5),
        run("PPO/MLP", "mlp-0-0", 3, -1.5, flags="timestep"),
    ])
    table = against_untrained(runs, baselines(a=(-1.0, -100.0)))
    assert list(table.columns) == list(COLUMNS)
    gym = table[table["column"] == "R_g"].set_index("group")
    assert list(gym.index) == ["CMA/CPG", "PPO/MLP"]
    assert gym.loc["CMA/CPG", ["arch", "n", "below_still", "below_random"]].tolist() == [
        "cpg-4", 2, 0, 0]
    assert gym.loc["CMA/CPG", "margin_over_still"] == pytest.approx(61.0)
    assert gym.loc["PPO/MLP", ["n", "flagged", "below_still", "below_random"]].tolist() == [
        3, 1, 2, 0]
    assert gym.loc["PPO/MLP", "median"] == pytest.approx(-1.5)
    assert gym.loc["PPO/MLP", "margin_over_still"] == pytest.approx(-0.5)


def test_each_run_is_read_against_its_own_servo_sets_baseline() -> None:
    runs = pd.DataFrame([run("PPO/MLP", "mlp-0-0", 1, -2.0, servo="a"),
                         run("PPO/MLP", "mlp-0-0", 2, -2.0, servo="b")])
    gym = against_untrained(runs, baselines(a=(-1.0, -3.0), b=(-3.0, -4.0))).set_index("column")
    assert gym.loc["R_g", ["below_still", "below_random"]].tolist() == [1, 0]
    assert gym.loc["R_g", "margin_over_still"] == pytest.approx(0.0)  # median of −1 and +1


def test_a_servo_set_without_baselines_is_named() -> None:
    runs = pd.DataFrame([run("PPO/MLP", "mlp-0-0", 1, -2.0, servo="kp9")])
    with pytest.raises(ValueError, match="kp9"):
        against_untrained(runs, baselines(a=(-1.0, -3.0)))


def test_floors_test_each_cell_one_sided_against_both_baselines() -> None:
    runs = pd.DataFrame([run("CMA/CPG", "cpg-4", seed, 10.0 + seed) for seed in range(1, 11)]
                        + [run("PPO/MLP", "mlp-0-0", seed, gym)
                           for seed, gym in enumerate((-0.5, -1.6, -0.8, -1.2, -0.9), start=1)])
    table = floors(runs, baselines(a=(-1.0, -3.0)))
    assert list(table.columns) == list(FLOOR_COLUMNS)
    gym = table[table["column"] == "R_g"].set_index("group")
    # ten runs all above both floors: exact signed-rank p = 1 / 2¹⁰
    assert gym.loc["CMA/CPG", ["n", "median", "still", "random"]].tolist() == [
        10, 15.5, -1.0, -3.0]
    assert gym.loc["CMA/CPG", ["p_still", "p_random"]].tolist() == pytest.approx(
        [1 / 1024, 1 / 1024])
    assert gym.loc["CMA/CPG", "verdict"] == LEARNED
    # each floor raised by R_g's margin of 4 (20 % of 20): all five below both, p = 1
    assert gym.loc["PPO/MLP", ["p_still", "p_random"]].tolist() == pytest.approx([1.0, 1.0])
    assert gym.loc["PPO/MLP", "verdict"] == NOT_SHOWN_TO_LEARN


def test_a_cell_learned_only_above_both_floors() -> None:
    runs = pd.DataFrame([run("CMA/CPG", "cpg-4", seed, 10.0 + seed) for seed in range(1, 11)])
    gym = floors(runs, baselines(a=(0.0, 20.0))).set_index("column").loc["R_g"]
    assert gym["p_still"] == pytest.approx(1 / 1024)
    assert gym["p_random"] == pytest.approx(1.0)
    assert gym["verdict"] == NOT_SHOWN_TO_LEARN


def test_a_cell_just_above_standing_still_has_not_learned_to_walk() -> None:
    # R_k: standing still scores 5.02; a cell a hair above it (the margin is 20 % of 5.02)
    runs = pd.DataFrame([{**run("PPO/MLP", "mlp-2-8", seed, 0.0), "reward": "kernels",
                          "kernels": 5.05 + seed / 50} for seed in range(1, 11)])
    untrained = baselines(a=(0.0, 0.0)).assign(kernels=[5.02, 4.94])
    table = floors(runs, untrained).set_index("column")
    assert table.loc["R_k", "p_still"] == pytest.approx(1.0)
    assert table.loc["R_k", "verdict"] == NOT_SHOWN_TO_LEARN


def test_floors_cover_the_cross_columns_and_each_run_own_servo_set() -> None:
    runs = pd.DataFrame([run("PPO/MLP", "mlp-0-0", seed, -2.0, servo=servo)
                         for seed, servo in ((1, "a"), (2, "b"), (3, "b"))])
    table = floors(runs, baselines(a=(-3.0, -4.0), b=(-1.0, -4.0))).set_index("column")
    # the runs trained on R_g: R_g, and the speed and kernels they reach (Rs/Rg, Rk/Rg)
    assert list(table.index) == ["R_g", "Rs/Rg", "Rk/Rg"]
    assert table.loc["R_g", "still"] == -1.0  # median of -3, -1, -1
    # speed and kernels 0 like their baselines: no difference at all, p = 1
    # three runs: the test's smallest p is 1/8, so it cannot tell
    assert table.loc["Rs/Rg", ["p_still", "p_random", "verdict"]].tolist() == [
        1.0, 1.0, TOO_FEW]
    with pytest.raises(ValueError, match="'b'"):
        floors(runs, baselines(a=(-1.0, -3.0)))


@pytest.mark.parametrize(("seeds", "verdict"), [(4, TOO_FEW), (5, LEARNED)])
def test_a_cell_with_fewer_runs_than_the_test_needs_has_too_few(seeds, verdict) -> None:
    # all above both floors: p = 1/2ⁿ, 0.0625 at four runs, 0.03125 at five
    runs = pd.DataFrame([run("CMA/CPG", "cpg-4", seed, 10.0 + seed)
                         for seed in range(1, seeds + 1)])
    gym = floors(runs, baselines(a=(-1.0, -3.0))).set_index("column").loc["R_g"]
    assert gym["p_still"] == pytest.approx(0.5 ** seeds)
    assert gym["verdict"] == verdict


def test_not_shown_to_learn_selects_the_named_cells_of_that_verdict_only() -> None:
    table = pd.DataFrame({"column": ["R_s", "R_s", "R_k", "R_g"],
                          "group": ["CMA/CPG", "PPO/MLP", "PPO/MLP", "PPO/MLP"],
                          "verdict": [NOT_SHOWN_TO_LEARN, NOT_SHOWN_TO_LEARN,
                                      NOT_SHOWN_TO_LEARN, TOO_FEW]})
    chosen = not_shown_to_learn(table, [("R_s", "PPO/MLP"), ("R_k", "PPO/MLP"),
                                        ("R_g", "PPO/MLP"), ("R_k", "CMA/CPG")])
    # R_s of CMA/CPG is not asked for; R_g has too few runs; R_k of CMA/CPG has no row
    assert chosen[["column", "group"]].values.tolist() == [["R_s", "PPO/MLP"],
                                                           ["R_k", "PPO/MLP"]]
    assert not_shown_to_learn(table, []).empty
