"""The servo identification rule (docs/methods.md §11) on hand-made run tables."""

import math

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from cpgmlp.analysis.calibration import (
    MEDIAN_VARIANCE,
    calibration_cells,
    cell_tests,
    identification,
    paper_cells,
    pooled_log_spread,
)

PAPER = {("speed", "cma-cpg-6"): 0.63, ("gym", "cma-cpg-4"): 117.34,
         ("kernels", "cma-cpg-6"): 11.22, ("speed", "cma-mlp-2-8"): 0.90,
         ("gym", "cma-mlp-0-0"): 80.78}
SPREAD = {1: 0.9, 2: 1.0, 3: 1.1}


def runs(servo: str, factors: dict[int, float], cells=PAPER, flags: str = "") -> list[dict]:
    """Runs of the champion ``cells`` whose trained-on metric is the paper's times the seed's
    factor (other metrics 0)."""
    rows = []
    for (reward, condition), value in PAPER.items():
        if (reward, condition) not in cells:
            continue
        trainer, arch = condition.split("-", 1)
        group = "CMA/CPG" if arch.startswith("cpg") else "CMA/MLP"
        for seed, factor in factors.items():
            row = {"servo": servo, "reward": reward, "trainer": trainer, "arch": arch,
                   "group": group, "seed": seed, "speed": 0.0, "gym": 0.0, "kernels": 0.0,
                   "flags": flags}
            row[reward] = value * factor
            rows.append(row)
    return rows


def only(group: str) -> dict:
    return {key: value for key, value in PAPER.items()
            if (key[1].split("-")[1] == "cpg") == (group == "CMA/CPG")}


def test_only_the_five_trained_cells_are_evidence_not_the_cross_cells():
    cells = calibration_cells(pd.DataFrame(runs("legacy", {1: 1.0})))
    assert set(zip(cells["group"], cells["column"], strict=True)) == set(paper_cells())
    assert len(paper_cells()) == 5
    assert (cells["values"].map(len) == 1).all()


def test_the_signed_log_ratio_keeps_its_sign_and_its_error_counts_the_papers_median():
    table = pd.DataFrame(runs("legacy", {1: 0.5 * 0.9, 2: 0.5 * 1.1})
                         + runs("early", {1: 2 * 0.9, 2: 2 * 1.1}))
    tested = cell_tests(calibration_cells(table)).set_index(["servo", "column", "group"])
    below = tested.loc[("legacy", "R_s", "CMA/CPG")]
    above = tested.loc[("early", "R_s", "CMA/CPG")]
    assert below["log_ratio"] < 0 < above["log_ratio"]
    assert below["log_ratio"] == pytest.approx(math.log(0.5) + np.log([0.9, 1.1]).mean())
    sigma, df = pooled_log_spread(calibration_cells(table))
    assert df == 10  # 10 (setting, cell) pairs of 2 seeds
    assert sigma == pytest.approx(np.std(np.log([0.9, 1.1]), ddof=1))
    assert below["se"] == pytest.approx(sigma * math.sqrt(1 / 2 + MEDIAN_VARIANCE / 10))
    assert below["p"] == pytest.approx(2 * stats.t.sf(abs(below["t"]), df))
    assert below["level"] == pytest.approx(0.05 / 10)  # Bonferroni over settings x cells


def test_a_setting_within_the_noise_is_consistent_and_one_far_off_is_rejected():
    table = pd.DataFrame(runs("legacy", SPREAD) + runs("early", {s: 3 * f for s, f in
                                                                 SPREAD.items()}))
    _, settings, outcome = identification(table, screen=())
    verdicts = settings.set_index("servo")["verdict"]
    assert verdicts["legacy"] == "consistent" and verdicts["early"] == "rejected"
    assert outcome.status == "identified" and outcome.study_servo == "legacy"


def test_a_flagged_champion_cannot_count_as_a_match():
    table = pd.DataFrame(runs("early", SPREAD, cells=only("CMA/MLP"), flags="core-height")
                         + runs("early", SPREAD, cells=only("CMA/CPG"))
                         + runs("legacy", {s: 3 * f for s, f in SPREAD.items()}))
    tested, settings, outcome = identification(table, screen=())
    mlp = tested[(tested["servo"] == "early") & (tested["group"] == "CMA/MLP")]
    assert set(mlp["verdict"]) == {"flagged"}
    assert settings.set_index("servo").loc["early", "verdict"] == "rejected"
    # Nothing fits both families: the study falls back to the most likely setting on the CPG
    # cells among those with no flagged CPG champion: early, whose CPGs match the paper.
    assert outcome.status == "no setting fits both families" and outcome.study_servo == "early"
    assert "matched only by champions that fail the physics checks: early on CMA/MLP R_s" \
        in outcome.reason


def test_a_value_that_is_not_positive_rejects_its_setting():
    table = pd.DataFrame(runs("legacy", SPREAD) + runs("early", {1: -0.1, 2: 1.0, 3: 1.0}))
    tested, settings, _ = identification(table, screen=())
    assert "not positive" in set(tested[tested["servo"] == "early"]["verdict"])
    assert settings.set_index("servo").loc["early", "verdict"] == "rejected"


def test_several_consistent_settings_are_not_identified_and_unrun_cells_are_named():
    both = pd.DataFrame(runs("legacy", SPREAD) + runs("early", {s: 1.05 * f for s, f in
                                                                SPREAD.items()}))
    _, _, outcome = identification(both, screen=())
    assert outcome.status == "not identified" and "add seeds" in outcome.reason
    partial = pd.DataFrame(runs("legacy", {s: 3 * f for s, f in SPREAD.items()})
                           + runs("kp5-kv0.5-arm0.1", {1: 1.0}, cells=only("CMA/CPG")))
    _, settings, outcome = identification(partial, screen=())
    assert settings.set_index("servo").loc["kp5-kv0.5-arm0.1", "verdict"] == "incomplete"
    assert outcome.status == "not identified" and "kp5-kv0.5-arm0.1" in outcome.reason
    assert outcome.study_servo == "kp5-kv0.5-arm0.1"  # most likely on the CPG cells


def test_every_corner_of_the_screen_is_listed_and_an_unrun_one_keeps_the_outcome_open():
    from cpgmlp.analysis.calibration import SCREEN

    assert len(SCREEN) == 8 and {"legacy", "early", "kp5-kv0.5-arm0.1"} <= set(SCREEN)
    table = pd.DataFrame(runs("legacy", SPREAD) + runs("early", {s: 3 * f for s, f in
                                                                 SPREAD.items()}))
    _, settings, outcome = identification(table)
    assert set(settings["servo"]) == set(SCREEN)
    unrun = settings.set_index("servo").loc["kp5-kv0.5-arm0.1"]
    assert (unrun["cells"], unrun["verdict"]) == ("0 of 5", "incomplete")
    assert outcome.status == "not identified" and outcome.study_servo == "legacy"
    assert "legacy is consistent" in outcome.reason and "kp5-kv0.5-arm0.1" in outcome.reason


def test_with_no_plausible_cpg_setting_the_study_falls_back_on_the_released_codes_set():
    flagged = pd.DataFrame(runs("early", SPREAD, cells=only("CMA/CPG"), flags="timestep")
                           + runs("kp5-kv0.5-arm0.002", SPREAD, cells=only("CMA/MLP")))
    _, _, outcome = identification(flagged, screen=())
    assert outcome.study_servo == "legacy"  # not the package's default, the outcome itself


def test_the_identification_reads_back_from_its_tables_as_it_was_computed(tmp_path):
    from cpgmlp.analysis import write_table
    from cpgmlp.analysis.screen import brief, identify_servo, markdown, read_identification

    # one seed a cell: "1" seed a cell and one value per seed, text that looks like a number
    identified = identify_servo(pd.DataFrame(runs("legacy", {1: 1.0})))
    for name, table in identified.tables().items():
        write_table(table, tmp_path, name)
    again = read_identification(tmp_path)
    assert again.outcome == identified.outcome
    assert again.screen["seeds a cell"].tolist() == identified.screen["seeds a cell"].tolist()
    assert again.cells["ours (per seed)"].tolist() == identified.cells["ours (per seed)"].tolist()
    assert brief(again.screen, again.outcome) == brief(identified.screen, identified.outcome)
    assert markdown(again) == markdown(identified)
