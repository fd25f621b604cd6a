"""The servo calibration rule on hand-made run tables."""

import math

import pandas as pd
import pytest

from cpgmlp.analysis.calibration import (
    calibration_cells,
    decide,
    off_cells,
    scores,
    servo_per_group,
)

PAPER = {("speed", "cma-cpg-6"): 0.63, ("gym", "cma-cpg-4"): 117.34,
         ("kernels", "cma-cpg-6"): 11.22, ("speed", "cma-mlp-2-8"): 0.90,
         ("gym", "cma-mlp-0-0"): 80.78}


def runs(servo: str, factors: dict[int, float]) -> list[dict]:
    """Runs of the five champion cells whose trained-on metric is the paper's times the seed's
    factor (other metrics 0)."""
    rows = []
    for (reward, condition), value in PAPER.items():
        trainer, arch = condition.split("-", 1)
        group = "CMA/CPG" if arch.startswith("cpg") else "CMA/MLP"
        for seed, factor in factors.items():
            row = {"servo": servo, "reward": reward, "trainer": trainer, "arch": arch,
                   "group": group, "seed": seed, "speed": 0.0, "gym": 0.0, "kernels": 0.0}
            row[reward] = value * factor
            rows.append(row)
    return rows


def test_cells_are_the_papers_champions_and_the_free_cross_cells():
    cells = calibration_cells(pd.DataFrame(runs("legacy", {1: 1.0})))
    named = set(zip(cells["group"], cells["column"], strict=True))
    assert named == {("CMA/CPG", c) for c in ("R_s", "R_g", "R_k", "Rs/Rg", "Rs/Rk", "Rg/Rs",
                                               "Rg/Rk")} | {("CMA/MLP", c) for c in
                                                            ("R_s", "R_g", "Rs/Rg")}
    own = cells[cells["table"] == "summary"]
    assert (own["log_ratio"] == 0).all()
    # The cross cells read the metric the runs did not train on: 0 here, infinitely far.
    assert (cells[cells["table"] == "cross"]["log_ratio"] == math.inf).all()


def test_the_lower_score_wins_unless_the_seed_spreads_overlap():
    table = pd.DataFrame(runs("legacy", {1: 0.8, 2: 0.7}) + runs("early", {1: 0.95, 2: 1.05}))
    cells = calibration_cells(table)
    summary = scores(cells[cells["table"] == "summary"])
    decision = decide(summary)
    assert decision.chosen == "early" and "closer" in decision.reason
    legacy = summary.set_index(["servo", "family"]).loc[("legacy", "all")]
    assert legacy["score"] == pytest.approx(abs(math.log(0.75)))
    assert legacy["within_factor"] == 0  # 0.75 of the paper is 1/1.33: farther than 1.3
    assert summary.set_index(["servo", "family"]).loc[("early", "all"), "within_factor"] == 5
    overlapping = pd.DataFrame(runs("legacy", {1: 0.9, 2: 1.3}) + runs("early", {1: 1.0, 2: 1.2}))
    cells = calibration_cells(overlapping)
    decision = decide(scores(cells[cells["table"] == "summary"]))
    assert decision.chosen == "legacy" and "seed spread" in decision.reason


def test_off_cells_name_the_factor():
    cells = calibration_cells(pd.DataFrame(runs("early", {1: 2.0})))
    far = off_cells(cells[cells["table"] == "summary"], "early")
    assert len(far) == 5 and far["factor"].tolist() == pytest.approx([2.0] * 5)


def test_candidates_are_compared_on_the_cells_both_have():
    legacy = [row for row in runs("legacy", {1: 1.0}) if row["arch"] == "cpg-6"]
    early = [row for row in runs("early", {1: 2.0})
             if (row["reward"], row["arch"]) == ("speed", "cpg-6")]
    cells = calibration_cells(pd.DataFrame(legacy + early))
    table = scores(cells[cells["table"] == "summary"]).set_index(["servo", "family"])
    assert table.loc[("legacy", "all"), "cells"] == 1 == table.loc[("early", "all"), "cells"]
    assert table.loc[("early", "all"), "score"] == pytest.approx(math.log(2.0))
    assert decide(scores(cells.iloc[:0])).chosen == "legacy"


def test_each_group_gets_its_familys_set_and_beyond_groups_their_controllers():
    # CPG cells: legacy exact, early off by 2; MLP cells: the reverse.
    table = pd.DataFrame(
        [row for row in runs("legacy", {1: 1.0, 2: 1.02}) if row["group"] == "CMA/CPG"]
        + [row for row in runs("early", {1: 2.0, 2: 2.1}) if row["group"] == "CMA/CPG"]
        + [row for row in runs("legacy", {1: 0.2, 2: 0.25}) if row["group"] == "CMA/MLP"]
        + [row for row in runs("early", {1: 0.98, 2: 1.0}) if row["group"] == "CMA/MLP"])
    cells = calibration_cells(table)
    chosen = servo_per_group(scores(cells[cells["table"] == "summary"]))
    assert chosen == {"CMA/CPG": "legacy", "CMA/MLP": "early", "PPO/MLP": "legacy",
                      "sepCMA/CPG": "legacy", "sepCMA/MLP": "early", "VkD/CPG": "legacy",
                      "VkD/MLP": "early", "PPO/CPG": "legacy"}
    reason = decide(scores(cells), "PPO/MLP").reason
    assert reason == "no PPO/MLP cell is run with both legacy and early: legacy stays"
