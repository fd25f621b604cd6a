"""Which verdicts depend on the robot (cpgmlp.analysis.robots, docs/methods.md §11.5): the nine
cells against the paper's per setting, the outcome's name, and claims side by side."""

import numpy as np
import pandas as pd
import pytest

from cpgmlp.analysis.labels import RANDOM, STILL
from cpgmlp.analysis.robots import (
    CONSISTENT,
    DEPENDS,
    INCOMPLETE,
    INCONSISTENT,
    OPEN,
    SAME,
    UNLEARNED,
    across_settings,
    cell_fits,
    claims_by_setting,
    nine_cells,
    outcome,
    paired_outcomes,
    reading_counts,
    setting_floors,
    setting_outcomes,
    split_readings,
)
from cpgmlp.analysis.untrained import FLOOR_COLUMNS, LEARNED, NOT_SHOWN_TO_LEARN, TOO_FEW
from test_analysis_tables import runs_of, table

ARCH = {"c6": "cpg-6", "c4": "cpg-4", "m2_8": "mlp-2-8", "m0_0": "mlp-0-0", "m1_16": "mlp-1-16",
        "m2_64": "mlp-2-64"}


def nine_cell_runs(servo: str, scale: dict[str, float]) -> pd.DataFrame:
    """Ten runs of each of the paper's nine cells on ``servo``, around the paper's median times
    the group's ``scale`` (robust values equal to the recorded ones)."""
    rows = []
    for cell in nine_cells().itertuples():
        centre = cell.paper * scale[cell.group]
        values = centre + np.linspace(-0.02, 0.02, 10) * abs(centre)
        rows += runs_of(cell.group, ARCH[cell.arch], values, reward=cell.metric)
    runs = table(rows).assign(servo=servo)
    for metric in ("speed", "gym", "kernels"):
        runs[f"robust_{metric}"] = runs[metric]
    return runs


def test_the_nine_cells_are_the_paper_s_champions_of_the_r_columns():
    cells = nine_cells()
    assert len(cells) == 9
    assert set(zip(cells["group"], cells["arch"], strict=True)) >= {
        ("CMA/CPG", "c6"), ("CMA/CPG", "c4"), ("CMA/MLP", "m0_0"), ("PPO/MLP", "m2_64")}


def test_a_setting_that_fits_only_the_cpg_cells_is_named_a_stand_in():
    runs = nine_cell_runs("legacy", {"CMA/CPG": 1.0, "CMA/MLP": 0.3, "PPO/MLP": 0.4})
    fits = cell_fits(runs)
    assert set(fits["number"]) == {"recorded", "robust"} and len(fits) == 18
    (row,) = setting_outcomes(fits[fits["number"] == "recorded"]).to_dict("records")
    assert (row["CMA/CPG"], row["CMA/MLP"]) == (CONSISTENT, INCONSISTENT)
    assert row["outcome"] == ("consistent with the paper's CMA/CPG cells only: a stand-in, not "
                              "the paper's robot")


def test_a_setting_that_fits_every_cell_says_so_and_one_without_runs_is_incomplete():
    runs = nine_cell_runs("early", {"CMA/CPG": 1.0, "CMA/MLP": 1.0, "PPO/MLP": 1.0})
    outcomes = setting_outcomes(cell_fits(runs))
    assert (outcomes["outcome"] == "consistent with every group's cells of the paper").all()
    short = runs[~((runs["group"] == "PPO/MLP") & (runs["seed"] > 2))]
    (row, _) = setting_outcomes(cell_fits(short)).to_dict("records")
    assert row["PPO/MLP"] == INCOMPLETE


def test_settings_are_paired_on_the_seeds_both_have_run_without_the_study_s_fitted_runs():
    study = nine_cell_runs("s1", {"CMA/CPG": 1.0, "CMA/MLP": 1.0, "PPO/MLP": 1.0})
    study.loc[(study["group"] == "CMA/CPG") & (study["seed"] == 3), "fitted"] = True
    other = nine_cell_runs("s2", {"CMA/CPG": 1.0, "CMA/MLP": 0.3, "PPO/MLP": 1.0})
    shared = other[other["seed"].between(3, 8)]  # around each cell's median
    paired = paired_outcomes(pd.concat([study, shared], ignore_index=True), "s1")
    assert list(paired.columns[:4]) == ["versus", "servo", "number", "runs a cell"]
    assert list(paired["versus"]) == ["s2"] * 4
    assert list(paired["servo"]) == ["s1", "s1", "s2", "s2"]
    assert set(paired["runs a cell"]) == {"5–6"}  # seeds 3-8, seed 3 of CMA/CPG fitted
    robust = paired[paired["number"] == "robust"].set_index("servo")
    assert robust.loc["s1", "cells holding ×1"] == 9
    assert robust.loc["s2", "CMA/MLP"] == INCONSISTENT
    assert robust.loc["s2", "cells holding ×1"] == 6


def test_each_setting_s_cells_are_read_against_its_own_untrained_robot():
    runs = pd.concat([nine_cell_runs("s1", {"CMA/CPG": 1.0, "CMA/MLP": 1.0, "PPO/MLP": 1.0}),
                      nine_cell_runs("s2", {"CMA/CPG": 1.0, "CMA/MLP": 1.0, "PPO/MLP": 1.0})
                      .query("seed <= 3")], ignore_index=True)
    untrained = pd.DataFrame([{"baseline": baseline, "servo": servo, "speed": 0.0,
                               "gym": gym, "kernels": 5.0}
                              for servo in ("s1", "s2")
                              for baseline, gym in ((STILL, -1.0), (RANDOM, -130.0))])
    floors = setting_floors(runs, untrained)
    assert list(floors.columns) == ["servo", "number", *FLOOR_COLUMNS]
    assert len(floors) == 2 * 2 * 9  # settings × numbers × the R cells, no cross column
    s1 = floors[(floors["servo"] == "s1") & (floors["number"] == "robust")].set_index(
        ["group", "column"])["verdict"]
    assert s1["CMA/CPG", "R_g"] == LEARNED
    # -0.23 does not clear -1 by R_g's margin of 4
    assert s1["PPO/MLP", "R_g"] == NOT_SHOWN_TO_LEARN
    assert set(floors.loc[floors["servo"] == "s2", "verdict"]) == {TOO_FEW}
    claims = pd.DataFrame({"id": ["rg-ppo-below", "rs-no-difference"], "statement": ["", ""],
                           "verdict": ["holds", "holds"]})
    by_setting = claims_by_setting({"s1": claims, "s2": claims}, [("recorded", "verdict")],
                                   floors).set_index("id")[UNLEARNED]
    assert by_setting["rg-ppo-below"] == "s1: PPO/MLP R_g"  # s2's cells: too few runs
    assert by_setting["rs-no-difference"] == ""


@pytest.mark.parametrize(("families", "named"), [
    ({"CMA/CPG": INCONSISTENT, "CMA/MLP": INCONSISTENT, "PPO/MLP": INCONSISTENT},
     "consistent with none of the paper's groups"),
    ({"CMA/CPG": INCONSISTENT, "CMA/MLP": INCONSISTENT, "PPO/MLP": INCOMPLETE},
     "consistent with no group's cells so far; PPO/MLP needs more runs"),
    ({"CMA/CPG": CONSISTENT, "CMA/MLP": CONSISTENT, "PPO/MLP": INCONSISTENT},
     "consistent with the paper's CMA/CPG and CMA/MLP cells only: a stand-in, not the paper's "
     "robot")])
def test_outcome_names(families, named):
    assert outcome(families) == named


def test_claims_side_by_side_say_whether_a_verdict_depends_on_the_robot():
    def claims(*verdicts):
        return pd.DataFrame({"id": ["a", "b", "c"], "statement": ["A", "B", "C"],
                             "verdict": list(verdicts), "robust verdict": list(verdicts)})

    tables = {"s1": claims("holds", "holds", "holds"),
              "s2": claims("holds", "not shown", "does not hold"),
              "s3": claims("holds", "holds", "not decidable")}
    frame = claims_by_setting(tables, [("recorded", "verdict"), ("robust", "robust verdict")])
    assert list(frame["on every setting (recorded)"]) == [
        f"{SAME}: holds", f"{OPEN}: holds on s1, s3; not shown on s2",
        f"{DEPENDS}: holds on s1; does not hold on s2; not decidable on s3"]
    assert list(frame["s2 robust"]) == ["holds", "not shown", "does not hold"]


@pytest.mark.parametrize(("verdicts", "read"), [
    ({"s1": "not decidable", "s2": "not decidable"}, f"{SAME}: not decidable"),
    ({"s1": "holds", "s2": "not decidable"}, f"{OPEN}: holds on s1; not decidable on s2"),
    ({"s1": "not shown", "s2": "not decidable"}, f"{OPEN}: not shown on s1; not decidable on s2"),
    ({"s1": "does not hold", "s2": "holds"}, f"{DEPENDS}: does not hold on s1; holds on s2")])
def test_only_opposite_decided_verdicts_make_a_claim_depend_on_the_robot(verdicts, read):
    assert across_settings(verdicts) == read


def test_readings_split_into_their_label_and_verdicts_and_are_counted_by_label():
    read = pd.Series([across_settings({"s1": "holds", "s2": "holds"}),
                      across_settings({"s1": "holds", "s2": "does not hold"}),
                      across_settings({"s1": "holds", "s2": "not shown"}),
                      across_settings({"s1": "not shown", "s2": "not decidable"})],
                     index=[3, 5, 7, 9])
    split = split_readings(read)
    assert list(split.index) == [3, 5, 7, 9]
    assert list(split["reading"]) == [SAME, DEPENDS, OPEN, OPEN]
    assert split.loc[5, "verdicts"] == "holds on s1; does not hold on s2"
    assert reading_counts(read) == {SAME: 1, DEPENDS: 1, OPEN: 2}
    assert reading_counts(read.iloc[:0]) == {SAME: 0, DEPENDS: 0, OPEN: 0}
