"""The answer a report leads with (cpgmlp.analysis.answer), what of Table 2 is comparable
(cpgmlp.analysis.comparable) and the servo identification's screen (cpgmlp.analysis.screen), on
tables made by hand with known outcomes."""

from __future__ import annotations

import pandas as pd
import pytest

from cpgmlp.analysis.answer import (
    ANSWER_COLUMNS,
    answer_table,
    budgets_text,
    claims_text,
    floors_text,
    run_text,
    table2_text,
    verdicts_text,
)
from cpgmlp.analysis.calibration import Outcome
from cpgmlp.analysis.claims import CLAIMS, paper_champions
from cpgmlp.analysis.comparable import impact_cells, matches, with_choices
from cpgmlp.analysis.needed_runs import needing_runs
from cpgmlp.analysis.needed_runs import tested_here as claims_tested_here
from cpgmlp.analysis.screen import SCREEN_COLUMNS, brief, screen_table
from cpgmlp.analysis.untrained import LEARNED, NOT_SHOWN_TO_LEARN, TOO_FEW

TRAINER = {"CMA/CPG": "cma", "CMA/MLP": "cma", "PPO/MLP": "ppo"}
R_OF = {"R_s": "speed", "R_g": "gym", "R_k": "kernels"}


def nine_cells(seeds: int = 10, hours: float = 0.5) -> pd.DataFrame:
    """The runs of the paper's nine champion cells on one robot, ``hours`` of training each."""
    champions = paper_champions()
    return pd.DataFrame([
        {"reward": reward, "trainer": TRAINER[group], "arch": champions[name, group],
         "group": group, "seed": seed, "servo": "s1", "quirk_set": "paper",
         "wall_time_s": hours * 3600, "flags": "timestep" if seed == 1 else ""}
        for name, reward in R_OF.items() for group in TRAINER
        for seed in range(1, seeds + 1)])


def test_budgets_are_written_with_each_trainers_unit_and_an_unknown_trainer_is_named() -> None:
    assert budgets_text({"cma": 10000, "ppocpg": 2000000}) == (
        "cma 10,000 evaluations, ppocpg 2,000,000 timesteps")
    with pytest.raises(ValueError, match="'nes'"):
        budgets_text({"nes": 5})


def test_what_was_run_names_the_champion_cells_seeds_robot_budgets_and_hours() -> None:
    text = run_text(nine_cells(), {"cma": 10000, "ppo": 2000000})
    assert text.startswith("90 training runs: the paper's 9 champion cells of Table 2 (CMA/CPG "
                           "c6 R_s, c4 R_g, c6 R_k; CMA/MLP m2_8 R_s")
    assert "10 seeds each, as the paper" in text and "servo setting s1" in text
    assert "cma 10,000 evaluations, ppo 2,000,000 timesteps; 45 core-hours" in text
    few = run_text(nine_cells(seeds=3), {"cma": 30})
    assert "3 seeds each (the paper: 10)" in few
    other = nine_cells().assign(arch=lambda runs: runs["arch"].where(
        runs["group"] != "CMA/CPG", "cpg-0"))
    assert "the paper's 9 champion" not in run_text(other, {"cma": 30})
    assert "(CMA/CPG c0 R_s, c0 R_g, c0 R_k;" in run_text(other, {"cma": 30})


def floors(cells: dict[tuple[str, str], tuple[str, float]]) -> pd.DataFrame:
    """A floors table, robust and recorded, every cell learned but ``cells``: (group,
    column) -> (verdict, median); standing still at 5 with p 0.9 where a cell is not shown to
    learn."""
    rows = []
    for number in ("recorded", "robust"):
        for name in R_OF:
            for group in TRAINER:
                verdict, median = cells.get((group, name), (LEARNED, 10.0))
                rows.append({"group": group, "column": name, "median": median, "still": 5.02,
                             "random": -132.98,
                             "p_still": 0.9 if verdict == NOT_SHOWN_TO_LEARN else 0.001,
                             "p_random": 0.001, "verdict": verdict, "number": number})
    return pd.DataFrame(rows)


def test_the_floors_finding_names_each_cell_not_shown_to_learn_with_the_floor_it_misses() -> None:
    text = floors_text(floors({("PPO/MLP", "R_k"): (NOT_SHOWN_TO_LEARN, 5.18),
                               ("PPO/MLP", "R_g"): (NOT_SHOWN_TO_LEARN, -1.6)}))
    assert text.startswith("PPO/MLP not shown to learn here (R_g median -1.60, standing still "
                           "5.02; R_k median 5.18, standing still 5.02)")
    assert "random actions" not in text
    missed = floors({("CMA/CPG", "R_g"): (NOT_SHOWN_TO_LEARN, 97.2)}).assign(p_random=0.5)
    assert "(R_g median 97.2, standing still 5.02, random actions -133)" in floors_text(missed)
    assert floors_text(floors({})).startswith("Every group learned on every R cell")


def claims_of(robust: dict[str, str], recorded: dict[str, str]) -> pd.DataFrame:
    """Every claim, those of ``robust`` with their verdicts, the others not comparable."""
    return pd.DataFrame([{"id": c.id, "robust verdict": robust.get(c.id, "not comparable"),
                          "verdict": recorded.get(c.id, "not comparable")} for c in CLAIMS])


def needing_all_but(*tested: str) -> pd.DataFrame:
    """A claims-needing-runs table naming every claim but ``tested``, in one row."""
    return pd.DataFrame({"id": ["; ".join(c.id for c in CLAIMS if c.id not in tested)]})


def test_the_claims_finding_lists_the_tested_claims_by_robust_verdict() -> None:
    table = claims_of({"rg-ppo-below": "holds", "rs-no-difference": "not shown"},
                      {"rg-ppo-below": "holds", "rs-no-difference": "does not hold"})
    text = claims_text(table, needing_all_but("rg-ppo-below", "rs-no-difference"))
    assert text == ("Tested here, on the robust values: holds: rg-ppo-below; not shown: "
                    "rs-no-difference (recorded: does not hold).")
    assert claims_text(table, needing_all_but()) == "No claim is tested on these runs."
    assert verdicts_text(table, needing_all_but()) == (
        "Of the paper's 26 quantitative claims, none is tested on these runs; 26 need runs not "
        "made here (holds: 1, not shown: 1, not comparable: 24).")


def comparison() -> pd.DataFrame:
    """Table 2 beside the paper's: two R cells (a ratio and a difference) and a cross one."""
    rows = [("summary", "CMA/CPG", "R_s", "ratio", 0.84, "not shown", "reproduces"),
            ("summary", "PPO/MLP", "R_g", "difference", -1.37, "below", "below"),
            ("cross", "CMA/CPG", "Rs/Rg", "ratio", 0.7, "below", "below"),
            ("summary", "CMA/CPG", "I_s", None, None, None, None)]
    return pd.DataFrame([{"table": t, "group": g, "column": c, "scale_robust": s,
                          "estimate_robust": e, "fit_robust": fr, "fit_ours": fo,
                          "arch_ours": "c6", "arch_robust": "c6", "arch_paper": "c4",
                          "same_arch": False, "value_ours": 0.4, "value_robust": 0.3,
                          "value_paper": 0.38, "n_ours": 10, "bold_ours": True,
                          "star_ours": True, "bold_robust": True, "star_robust": False,
                          "bold_paper": False, "star_paper": True}
                         for t, g, c, s, e, fr, fo in rows])


def test_the_table_2_finding_gives_each_r_cell_and_tallies_the_fits_on_both_numbers() -> None:
    text = table2_text(comparison(), nine_cells())
    assert "CMA/CPG R_s ×0.84; PPO/MLP R_g -1.37." in text
    assert "Of the 3 R and cross-performance cells, robust: below: 2, not shown: 1 (recorded: " \
           "reproduces: 1, below: 2)" in text
    assert "9 of the 90 runs behind them have a champion flagged" in text


def test_the_answer_has_a_row_per_item_and_the_robot_only_with_the_robots_tables() -> None:
    runs = nine_cells()
    table = claims_of({"rg-ppo-below": "holds"}, {"rg-ppo-below": "holds"})
    # every claim not comparable but rg-ppo-below: those on champion cells alone are tested,
    # the others need runs
    needing = needing_runs(runs, table)
    answer = answer_table(runs, table, needing, comparison(), floors({}), {"cma": 30})
    assert list(answer.columns) == list(ANSWER_COLUMNS)
    assert list(answer["item"]) == ["paper", "run", "verdicts", "Table 2", "floors", "claims",
                                    "untested"]
    said = answer.set_index("item")["text"]
    assert said["verdicts"] == (
        "Of the paper's 26 quantitative claims, 7 are tested on these runs, on the robust values "
        "holds: 1, not comparable: 6 (recorded metrics: holds: 1, not comparable: 6); 19 need "
        "runs not made here (not comparable: 19).")
    assert said["untested"].startswith("19 claims need runs not made here: only the paper's 9 "
                                       "champion cells of Table 2 were trained (10 seeds each)")
    assert "Testing all of them takes 960 more runs" in said["untested"]
    assert "the paper's 10 seeds" not in said["untested"]
    few = nine_cells(seeds=3)
    fewer = answer_table(few, table, needing_runs(few, table), comparison(), floors({}),
                         {"cma": 30}).set_index("item").loc["untested", "text"]
    assert ("while these need a group's other architectures, the paper's 10 seeds or the "
            "paper's whole grid") in fewer
    assert "CMA-ES CPG 0.500 h" in said["untested"]
    outcomes = pd.DataFrame([{"servo": servo, "number": "robust", "outcome": outcome,
                              "cells holding ×1": holding}
                             for servo, outcome, holding in (
                                 ("s1", "consistent with none", 3),
                                 ("s2", "consistent with CPGs only", 4),
                                 ("s3", "consistent with none", 2))])
    cells = pd.DataFrame({"servo": ["s1", "s2", "s2", "s3"], "number": ["robust"] * 4,
                          "n": [10, 2, 5, 3]})
    tested = list(table.loc[claims_tested_here(table, needing), "id"])
    by_setting = pd.DataFrame({"id": tested[:3], "on every setting (robust)": [
        "the same on every setting: holds", "depends on the robot: holds on s1; does not hold "
        "on s2", "not decided on every setting: holds on s1; not decidable on s2"]})

    floors_by_setting = pd.DataFrame(
        [{"servo": servo, "number": number, "group": group, "column": column,
          "verdict": verdict}
         for number in ("recorded", "robust")
         for servo, group, column, verdict in (
             ("s1", "PPO/MLP", "R_g", NOT_SHOWN_TO_LEARN),
             ("s1", "PPO/MLP", "R_k", NOT_SHOWN_TO_LEARN),
             ("s1", "CMA/CPG", "R_g", LEARNED), ("s2", "CMA/CPG", "R_g", LEARNED),
             ("s3", "PPO/MLP", "R_k", NOT_SHOWN_TO_LEARN), ("s3", "PPO/MLP", "R_s", TOO_FEW))])

    def robot_text(same_seeds: dict[str, tuple[int, int]]) -> str:
        """The answer's robot item with, per other setting, the cells holding ×1 of the
        study's robot and of that setting on their shared seeds."""
        paired = pd.DataFrame([{"versus": other, "servo": servo, "number": "robust",
                                "runs a cell": "4–5", "cells holding ×1": held}
                               for other, pair in same_seeds.items()
                               for servo, held in zip(("s1", other), pair, strict=True)])
        robots = {"robot_outcomes": outcomes, "robot_cells": cells,
                  "robot_shared_seeds": paired, "robot_floors": floors_by_setting,
                  "claims_by_setting": by_setting}
        answer = answer_table(runs, table, needing, comparison(), floors({}), {"cma": 30},
                              robots)
        return answer.set_index("item").loc["robot", "text"]

    assert robot_text({"s2": (6, 3), "s3": (5, 5)}) == (
        "On the study's robot (s1) the nine champion cells are consistent with none (robust: 3 "
        "of 9 cells hold ×1, 10 runs a cell); s2: consistent with CPGs only (4 of 9, 2–5 runs "
        "a cell); s3: consistent with none (2 of 9, 3 runs a cell). On the seeds both have "
        "run, without the study's fitted runs, the study's robot holds ×1 in 6 of 9 cells "
        "against s2's 3 (4–5 runs a cell), and in 5 of 9 cells against s3's 5 (4–5 runs a "
        "cell); no other setting holds ×1 in more of them: the study's setting is kept "
        "(docs/methods.md §11.5). Cells not shown to learn (robust: not shown above the robot "
        "standing still and under random actions on their setting): s1: PPO/MLP R_g, PPO/MLP "
        "R_k; s2: none; s3: PPO/MLP R_k (too few runs: PPO/MLP R_s). Of the 7 claims tested "
        "here, 1 keep their robust verdict on every setting (rs-no-difference: holds), 1 depend "
        "on the robot (rg-ppo-below: holding on one setting, not on another) and 1 are not "
        "decided on every setting; a setting with fewer seeds decides less.")
    assert ("s2 holds ×1 in more of them: a reason to reconsider the study's setting, stated "
            "here rather than switched (docs/methods.md §11.5).") in robot_text(
                {"s2": (4, 5), "s3": (5, 5)})


def test_an_architecture_match_counts_only_where_the_group_had_a_choice() -> None:
    runs = pd.concat([nine_cells(seeds=2),
                      nine_cells(seeds=2).query("group == 'CMA/CPG'").assign(arch="cpg-0")])
    table = with_choices(comparison().assign(same_arch=[True, True, False, False]), runs)
    assert table["choices"].tolist() == [2, 1, 2, 2]  # CMA/CPG: c6 and c0 on R_s and R_g
    assert matches(table, "summary") == (2, 1, 1)  # I_s left out; PPO/MLP R_g had no choice
    assert matches(table, "cross") == (1, 1, 0)


def test_parameter_impact_is_marked_only_over_the_papers_whole_grid() -> None:
    cells = impact_cells(comparison(), nine_cells())
    assert cells["column"].tolist() == ["I_s"]
    assert not any(name.startswith("best") for name in cells.columns)
    from cpgmlp.training.conditions import GRID

    grid = pd.DataFrame([{"group": c.group, "trainer": c.trainer, "arch": c.arch,
                          "reward": reward, "seed": seed}
                         for reward in R_OF.values() for c in GRID for seed in range(1, 11)])
    marked = impact_cells(comparison(), grid).iloc[0]
    assert (marked["best (robust)"], marked["best (recorded)"], marked["best (paper)"]) == (
        "bold", "bold *", " *")


def cells_tested(rows: list[tuple[str, str, str, int, str, float, int]]) -> pd.DataFrame:
    """Per-cell tests: (servo, group, column, n, verdict, log ratio, flagged)."""
    return pd.DataFrame([{"servo": s, "group": g, "column": c, "n": n, "verdict": v,
                          "log_ratio": d, "flagged": f} for s, g, c, n, v, d, f in rows])


def settings_of(verdicts: dict[str, str]) -> pd.DataFrame:
    return pd.DataFrame([{"servo": servo, "kp": 5.0, "kv": 0.5, "armature": 0.002,
                          "cells": "5 of 5" if servo != "optuna" else "2 of 5",
                          "loglik CMA/CPG": -1.0, "loglik CMA/MLP": -2.0, "loglik": -3.0,
                          "verdict": verdict, "plausible": True}
                         for servo, verdict in verdicts.items()])


def test_the_screen_gives_one_verdict_per_setting_and_says_how_each_cell_rejects_it() -> None:
    cpg = [("CMA/CPG", column) for column in ("R_s", "R_g", "R_k")]
    rows = [("kp5-kv0.5-arm0.002", g, c, 1, "consistent", 0.1, 0) for g, c in cpg]
    rows += [("kp5-kv0.5-arm0.002", "CMA/MLP", "R_s", 1, "consistent", 0.2, 0),
             ("kp5-kv0.5-arm0.002", "CMA/MLP", "R_g", 1, "rejected", -1.6, 1),
             ("optuna", "CMA/CPG", "R_s", 1, "rejected", -1.0, 0),
             ("optuna", "CMA/CPG", "R_g", 1, "flagged", 0.1, 1)]
    tested = cells_tested(rows)
    settings = settings_of({"optuna": "rejected", "kp5-kv0.5-arm0.002": "rejected"})
    screen = screen_table(tested, settings).set_index("servo")
    assert list(screen.reset_index().columns) == list(SCREEN_COLUMNS)  # no "plausible"
    assert screen.loc["optuna", "CMA/CPG"] == "rejected: R_s below, R_g flagged"
    assert screen.loc["optuna", "CMA/MLP"] == "not run"
    assert screen.loc["optuna", "flagged champions"] == "1 of 2"
    assert screen.loc["kp5-kv0.5-arm0.002", "CMA/CPG"] == "consistent"
    assert screen.loc["kp5-kv0.5-arm0.002", "CMA/MLP"] == "rejected: R_g below"
    assert screen.loc["kp5-kv0.5-arm0.002", "seeds a cell"] == "1"
    assert screen["verdict"].tolist() == ["rejected", "rejected"]
    why, tried, outcome = brief(screen.reset_index(), Outcome(
        "no setting fits both families", "kp5-kv0.5-arm0.002", "every setting is rejected"))
    assert why.startswith("The paper does not record the servo constants")
    assert "on 2 servo settings, the 1 corners of the documented constants" in tried
    assert "1 seed a cell on kp5-kv0.5-arm0.002, 1 seed on 2 of 5 cells on optuna" in tried
    assert outcome == ("Outcome: no setting fits both families (of the 2 settings, 2 rejected); "
                       "the study runs on kp5-kv0.5-arm0.002, with its CMA/CPG cells consistent "
                       "and its CMA/MLP cells rejected (R_g below), on 1 seed a cell (1 of 5 "
                       "champions flagged).")
