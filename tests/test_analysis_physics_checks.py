"""The physics checks and robust marks of every champion per group (cpgmlp.analysis.
physics_checks), as the report's physics-checks section shows them."""

import pandas as pd

from cpgmlp.analysis.aggregate import UNCHECKED
from cpgmlp.analysis.physics_checks import LISTED_COLUMNS, flagged_runs, physics_check_counts


def champions() -> pd.DataFrame:
    rows = [("CMA/CPG", "", ""), ("CMA/CPG", "timestep;tilt", ""), ("CMA/MLP", "", "fragile"),
            ("CMA/MLP", UNCHECKED, "fragile;integrator"), ("PPO/MLP", "", None)]
    return pd.DataFrame([{"reward": "speed", "group": group, "arch": "cpg-6", "seed": seed,
                          "speed": 0.5, "gym": 1.0, "kernels": 2.0, "robust_speed": 0.4,
                          "robust_gym": 1.0, "robust_kernels": 2.0, "flags": flags,
                          "marks": marks, "run": f"r{seed}"}
                         for seed, (group, flags, marks) in enumerate(rows, start=1)])


def test_each_group_counts_its_flagged_unchecked_and_marked_champions():
    counts = physics_check_counts(champions()).set_index("group")
    assert counts.index.tolist() == ["CMA/CPG", "CMA/MLP", "PPO/MLP"]
    assert counts["runs"].tolist() == [2, 2, 1]
    assert counts["unchecked"].tolist() == [0, 1, 0]
    assert counts["fragile"].tolist() == [0, 2, 0]
    assert counts["integrator"].tolist() == [0, 1, 0]
    assert counts.loc["CMA/CPG", "flagged"] == 1


def test_only_the_flagged_or_marked_champions_are_listed():
    listed = flagged_runs(champions())
    assert listed["seed"].tolist() == [2, 3, 4] and list(listed.columns) == list(LISTED_COLUMNS)
