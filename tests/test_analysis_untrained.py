"""Table 2's champions against the untrained robot (cpgmlp.analysis.untrained), on run and
baseline tables made by hand."""

from __future__ import annotations

import pandas as pd
import pytest

from cpgmlp.analysis.labels import RANDOM, STILL
from cpgmlp.analysis.untrained import COLUMNS, against_untrained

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
