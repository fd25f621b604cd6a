"""Sections of the report page that state what a config holds."""

from pathlib import Path

import pandas as pd

from cpgmlp.report import page as report
from cpgmlp.report.sections import beyond_paper
from cpgmlp.training import run_list

NBSP = "\u00a0"
NO_CHAMPIONS = pd.DataFrame(columns=["group", "column", "median", "arch", "n", "beyond_paper"])


def html(sections) -> str:
    """The page's HTML of a section or of several."""
    if isinstance(sections, report.Section):
        return sections.html
    return "".join(section.html for section in sections)


def test_beyond_paper_names_the_planned_conditions_that_have_no_finished_run():
    expected = run_list.expand_runs(["speed"], {"speed": ["cma-cpg-6", "sepcma-mlp-2-64"]}, [1])
    section = html(beyond_paper(NO_CHAMPIONS, expected))
    assert "sepcma-mlp-2-64 on speed" in section and "not run" in section
    assert "cma-cpg-6" not in section


def test_beyond_paper_says_when_a_config_has_no_condition_beyond_the_paper():
    expected = run_list.expand_runs(["speed"], {"speed": ["cma-cpg-6"]}, [1])
    assert "trains no condition beyond the paper" in html(beyond_paper(NO_CHAMPIONS, expected))


def test_a_flagged_gait_says_its_group_has_no_unflagged_run(tmp_path):
    from cpgmlp.report.sections import gaits

    png = tmp_path / "a.png"
    png.write_bytes(b"\x89PNG\r\n")
    rows = [{"reward": "speed", "group": "CMA/MLP", "arch": "mlp-2-8", "seed": seed,
             "value": 0.7, "robust": robust, "flags": flags, "marks": marks, "run": f"r{seed}",
             "video": "a.mp4", "filmstrip": "a.png", "feet": "a.png", "poster": "a.png"}
            for seed, robust, flags, marks in ((1, 0.5, "timestep;tilt", "fragile"),
                                               (2, 0.6, "", ""), (3, None, "", ""))]
    pd.DataFrame(rows).to_csv(tmp_path / "gaits.csv", index=False)
    headings = [entry.split("</h3>")[0] for entry in html(gaits(tmp_path)).split("<h3>")[1:]]
    assert "seed 1, robust 0.500 (recorded 0.700)" in headings[0]  # three significant digits
    assert ("no run of this group is free of physics flags and robust marks; its best is "
            "flagged by the physics checks: timestep, tilt and marked fragile") in headings[0]
    assert headings[1] == "CMA/MLP m2_8 on R_s: seed 2, robust 0.600 (recorded 0.700)"
    assert headings[2] == "CMA/MLP m2_8 on R_s: seed 3, recorded 0.700, not evaluated robustly"


def test_table_2_names_the_fitted_runs_from_the_data_and_shows_the_fresh_ones_alone():
    import pandas as pd

    from cpgmlp.analysis import add_impact, compare_with_paper, table2
    from cpgmlp.analysis.comparable import with_choices
    from cpgmlp.report.sections import fitted_runs_text
    from cpgmlp.report.sections import table2 as table2_html

    runs = pd.DataFrame([{"reward": "speed", "trainer": "cma", "arch": "cpg-6",
                          "condition": "cma-cpg-6", "group": "CMA/CPG", "subgroup": "CC",
                          "seed": seed, "params": 6, "speed": 0.4 + seed / 100, "gym": 1.0,
                          "kernels": 1.0, "flags": "", "fitted": seed <= 3, "run": f"r{seed}"}
                         for seed in range(1, 6)])
    runs = add_impact(runs)
    assert fitted_runs_text(runs) == "CMA/CPG c6 on R_s seeds 1, 2, 3"
    assert fitted_runs_text(runs.assign(fitted=runs["seed"] == 1)) == "CMA/CPG c6 on R_s seed 1"
    comparison = with_choices(compare_with_paper(table2(runs)), runs)
    fresh = compare_with_paper(table2(runs[~runs["fitted"]]))
    page = html(table2_html(comparison, fresh, runs))
    assert 'id="table-2-fresh"' in page and "seeds 1, 2, 3" in page
    again = page[page.index('id="table-2-fresh"'):]
    # the page's table: a cell without runs as a badge, our numbers as the page writes them
    assert report.badge("not run") in again and "<td>not run</td>" not in again
    assert "<td><b>0.445</b></td>" in again and ">R_<wbr>s</th>" in again
    assert "every run is fresh" in html(table2_html(comparison, comparison,
                                                   runs.assign(fitted=False)))


def test_the_wall_time_table_says_which_jobs_timed_only_the_last_attempt_of_a_run():
    from cpgmlp.analysis.wall_time import wall_time_by_group
    from cpgmlp.report.sections import wall_time

    # the third job has no benchmark file: it is not in the table
    jobs = pd.DataFrame({"reward": "speed", "condition": "cma-cpg-0", "group": "CMA/CPG",
                         "seed": [1, 2, 3], "attempts": [1, 2, 3],
                         "benchmarked": [True, True, False], "s": [60.0, 60.0, None],
                         "cpu_time": [30.0, 30.0, None]})
    section = html(wall_time(wall_time_by_group(jobs), jobs))
    assert "1 finished training job has no benchmark file (made outside the workflow)" in section
    assert "1 job resumed a run from the checkpoint of an earlier, killed attempt" in section
    assert "resumed" not in html(wall_time(wall_time_by_group(jobs[:1]), jobs[:1]))


NO_ANSWER = pd.DataFrame(columns=["item", "text", "section"])


def claim_row(claim_id: str, verdict: str) -> dict:
    return {"id": claim_id, "section": "§4", "statement": f"statement {claim_id}",
            "verdict": verdict, "reason": "", "evidence": "", "robust verdict": verdict,
            "robust reason": "", "robust evidence": ""}


def test_the_claims_caption_states_the_bound_of_the_configs_seeds_as_a_ceiling():
    from cpgmlp.analysis.needed_runs import NEEDED_COLUMNS
    from cpgmlp.report.sections import claims

    table = pd.DataFrame([claim_row("x", "not decidable")])
    none = pd.DataFrame(columns=list(NEEDED_COLUMNS))
    caption = html(claims(table, none, NO_ANSWER, 10))
    assert "With all 10 seeds of the config in both cells" in caption
    assert f"is 3.2{NBSP}×{NBSP}10⁻⁵ (exact; asymptotic 5.5{NBSP}×{NBSP}10⁻⁴)" in caption
    assert "on the robust values" in caption and "fewer finished seeds allows less" in caption
    assert "a difference can reach p &lt; 0.001, of the paper's levels 0.05, 0.01, 0.001" in caption
    assert "a difference can reach p &lt; 0.05," in html(claims(table, none, NO_ANSWER, 5))
    assert "a difference cannot reach p &lt; 0.05" in html(claims(table, none, NO_ANSWER, 3))
    assert 'id="claims-untested"' not in caption  # every claim is tested


def test_the_claims_come_in_two_parts_and_each_claim_in_one_of_them():
    import re

    from cpgmlp.analysis.needed_runs import NEEDED_COLUMNS, TOGETHER
    from cpgmlp.report.sections import claims

    table = pd.DataFrame([claim_row("tested-one", "holds"), claim_row("needs-a", "not decidable"),
                          claim_row("needs-b", "not comparable")])
    needing = pd.DataFrame([["needs-a; needs-b", "s", "not decidable", "not decidable",
                             "CMA/CPG on R_s: c0", "1–10", 10, 4.0],
                            [TOGETHER, "", "", "", "the grid", "1–10", 10, 4.0]],
                           columns=list(NEEDED_COLUMNS))
    answers = pd.DataFrame([{"item": "verdicts", "text": "Of the paper's 3 claims, 1 is tested.",
                             "section": "claims"},
                            {"item": "untested", "text": "Only the champion cells were trained.",
                             "section": "claims-untested"}])
    page = html(claims(table, needing, answers, 10))
    tested, untested = page.split('id="claims-untested"')
    assert "Of the paper's 3 claims, 1 is tested." in tested
    assert "statement tested-one" in tested and "needs-a" not in tested
    assert "Only the champion cells were trained." in untested
    assert "needs-a; needs-b" in untested and "tested-one" not in untested
    assert len(re.findall(r"<table", page)) == 2


def test_the_answer_box_leads_with_the_paper_and_links_each_line_to_its_section():

    from cpgmlp.analysis.answer import CITATION
    from cpgmlp.report.sections import answer, page_title
    from cpgmlp.training.configs import load_config

    root = Path(__file__).resolve().parents[1]
    config = load_config(root / "config" / "results.yaml")
    rows = pd.DataFrame([("paper", CITATION.text(), ""), ("run", "90 runs.", "config"),
                         ("verdicts", "26 claims.", "claims"),
                         ("Table 2", "×0.84 & below.", "table-2-left"),
                         ("untested", "960 runs.", "claims-untested")],
                        columns=["item", "text", "section"])
    lead = answer(rows, config)
    box = lead.html
    assert box.startswith('<section id="answer"')
    assert f"<h1>Reproducing “{CITATION.title}”</h1>" in box
    assert CITATION.title in page_title(config) and "config 'results'" in page_title(config)
    assert "config 'results'" in box
    assert "<b>What was run.</b> 90 runs." in box
    assert ('<li>×0.84 &amp; below. <a href="#table-2-left">(Table 2, left: performance R of '
            "the runs trained on each reward)</a></li>") in box
    assert '<a href="#claims-untested">(Claims needing runs not made here)</a>' in box
    assert '<a href="#config">(Settings)</a>' in box and "Smoke test" not in box
    assert "Smoke test" in answer(rows, config | {"smoke": True}).html
    page = report.page_html("t", [report.Section("claims", "Claims")], lead=lead)
    assert page.index('id="answer"') < page.index('id="contents"') < page.index('id="claims"')
    assert '<li><a href="#answer">' in page and '<li><a href="#claims">Claims</a></li>' in page


def test_table_2_counts_an_architecture_match_only_where_a_group_had_a_choice():
    from cpgmlp.report.sections import same_architecture

    cells = pd.DataFrame({"table": ["summary"] * 3, "column": ["R_s", "R_g", "I_s"],
                          "choices": [1, 1, 3], "same_arch": [True, True, False]})
    assert same_architecture(cells, "summary").startswith(
        "Same architecture as the paper: not tested here")
    chosen = cells.assign(choices=[4, 1, 3])
    assert same_architecture(chosen, "summary") == (
        "Same architecture as the paper in 1 of the 1 cells whose group trained more than one "
        "architecture on the column's reward (in the other 1 the champion is the one trained, "
        "by construction).")


def test_parameter_impact_has_its_own_section_without_bold_or_stars_off_the_whole_grid():
    from cpgmlp.analysis.comparable import impact_cells
    from cpgmlp.report.sections import parameter_impact

    comparison = pd.DataFrame([{"table": "summary", "group": "CMA/CPG", "column": "I_s",
                                "value_robust": 0.3, "arch_robust": "c6", "value_ours": 0.4,
                                "arch_ours": "c6", "n_ours": 10, "value_paper": 0.38,
                                "arch_paper": "c4", "bold_ours": True, "star_ours": True,
                                "bold_robust": True, "star_robust": True, "bold_paper": True,
                                "star_paper": True}])
    runs = pd.DataFrame({"group": ["CMA/CPG"] * 3, "reward": ["speed"] * 3,
                         "trainer": ["cma"] * 3, "arch": ["cpg-6"] * 3, "seed": [1, 2, 3]})
    page = html(parameter_impact(impact_cells(comparison, runs), runs))
    assert 'id="parameter-impact"' in page and "Not comparable with the paper's" in page
    assert "over 3 runs of 1 of its conditions here" in page
    table = page.split("<table")[1].split("</table>")[0]
    assert "<b>" not in table and "*" not in table and "0.38" in table


def test_the_robot_behind_table_2_is_stated_in_the_identifications_three_sentences():
    from cpgmlp.analysis.calibration import Outcome
    from cpgmlp.analysis.screen import Identification
    from cpgmlp.report.sections import robot_choice

    screen = pd.DataFrame([{"servo": "legacy", "cells": "5 of 5", "seeds a cell": "3",
                            "CMA/CPG": "consistent", "CMA/MLP": "rejected: R_g below",
                            "flagged champions": "0 of 15", "verdict": "rejected"}])
    identified = Identification(screen, pd.DataFrame(), pd.DataFrame(),
                                Outcome("no setting fits both families", "legacy", "…"))
    page = html(robot_choice(identified, {"servo": "legacy"}))
    assert page.startswith('<section id="robot-choice">')
    assert "The paper does not record the servo constants" in page
    assert "3 seeds a cell on legacy" in page and "on 3 seeds a cell" in page
    assert '<a href="#calibration">' in page
    assert "servo setting early" in html(robot_choice(None, {"servo": "early"}))


def test_table_2_leads_with_the_robust_values_and_tallies_their_fit_to_the_paper():
    from cpgmlp.analysis import add_impact
    from cpgmlp.analysis.comparable import with_choices
    from cpgmlp.analysis.reproduction import comparison_table
    from cpgmlp.report.sections import table2 as table2_html

    runs = pd.DataFrame([{"reward": reward, "trainer": "cma", "arch": "cpg-6",
                          "condition": "cma-cpg-6", "group": "CMA/CPG", "subgroup": "CC",
                          "seed": seed, "params": 6, "speed": 0.6 + seed / 100, "gym": 1.0 + seed,
                          "kernels": 11.0 + seed / 10, "robust_speed": 0.3 + seed / 100,
                          "robust_gym": 1.0 + seed, "robust_kernels": 11.0 + seed / 10,
                          "checkpoint_median": float("nan"), "flags": "", "marks": "",
                          "fitted": False, "run": f"{reward}{seed}"}
                         for reward in ("speed", "kernels") for seed in range(1, 6)])
    comparison = with_choices(comparison_table(add_impact(runs)), runs)
    page = html(table2_html(comparison, comparison, runs))
    assert "robust</th>" in page and "vs paper" in page
    assert "Robust cells against the paper: " in page and "below" in page


def test_the_gait_pca_says_its_ratios_are_not_the_papers_over_a_partial_grid():
    from cpgmlp.analysis.diversity import KEPT_STILL
    from cpgmlp.report.sections import gait_and_cross_performance

    pca = pd.DataFrame({"component": ["PC1", "PC2"], "explained_variance_ratio": [0.4, 0.3]})
    fits = pd.DataFrame({"group": ["CMA/CPG", "sepCMA/CPG"], "runs": [3, 2],
                         KEPT_STILL: [2, 0], "runs with every fit rejected": [0, 1]})
    runs = pd.DataFrame({"group": ["CMA/CPG"] * 3, "reward": ["speed"] * 3,
                         "trainer": ["cma"] * 3, "arch": ["cpg-6"] * 3, "seed": [1, 2, 3]})
    section = html(gait_and_cross_performance(pca, fits, pd.DataFrame(), runs))
    assert "Fitted on the 3 runs of the paper's groups" in section and "not comparable" in section
    assert "1 of 5 runs have every fit rejected" in section
    assert "2 kept feet do not move (they swing less than 2 mm)" in section


def test_every_section_showing_parameter_impact_says_it_is_off_the_papers_scale_once():
    from cpgmlp.report import artefacts
    from cpgmlp.report.sections import IMPACT_SCALE, parameter_impact, with_impact_scale
    from cpgmlp.simulation.rewards import REWARDS
    from cpgmlp.training.conditions import GRID

    sections = [report.Section(anchor, anchor, "<table></table>", shows=True)
                for anchor in artefacts.sections() if anchor != "parameter-impact"]
    sections.append(report.Section("beyond-paper", "Beyond", "<p>not run</p>"))  # no table
    # Every run in one of the paper's groups: the whole-grid check reads only that.
    grid = pd.DataFrame([{"group": "CMA/MLP", "trainer": c.trainer, "arch": c.arch,
                          "reward": reward, "seed": seed}
                         for reward in REWARDS for c in GRID for seed in range(1, 11)])
    sections.append(parameter_impact(pd.DataFrame({"I_s": [0.4]}), grid.head(30)))
    showing = set(artefacts.impact_sections())
    assert {"parameter-impact", "table-tests", "uncertainty", "fig-impact",
            "fig-violins"} <= showing
    assert not {"table-1", "table-2-left", "table-2-right", "claims"} & showing
    marked = with_impact_scale(sections, grid.head(30))  # a subset of the grid
    for section in marked:
        expected = (section.anchor in showing and section.shows
                    and section.anchor != "parameter-impact")  # which says so itself
        assert (IMPACT_SCALE in section.html) == expected, section.anchor
        assert section.html.count("not on the paper's scale") <= 1, section.anchor
    assert with_impact_scale(sections, grid) == sections  # the whole grid: the paper's scale


def test_uncertainty_says_when_no_champion_choice_can_be_held_out():
    from cpgmlp.report.sections import NOTHING_HELD_OUT, uncertainty

    columns = ["selection", "column", "group_a", "arch_a", "median_a", "n_a", "group_b",
               "arch_b", "median_b", "n_b", "p_corrected", "stars"]
    cells = pd.DataFrame([{"group": "CMA/CPG", "column": "R_s", "median": 0.5}])
    pairs = pd.DataFrame([{"group_a": "CMA/CPG", "group_b": "CMA/MLP", "p_improvement": 0.5}])
    empty = html(uncertainty(cells, pairs, pd.DataFrame(columns=columns)))
    assert NOTHING_HELD_OUT in empty
    row = dict(zip(columns, ["held out", "R_s", "CMA/CPG", "c6", 0.5, 5, "CMA/MLP", "m2_8",
                             0.9, 5, 0.04, "*"], strict=True))
    shown = html(uncertainty(cells, pairs, pd.DataFrame([row])))
    assert NOTHING_HELD_OUT not in shown and "m2_8" in shown


def test_the_settings_and_provenance_give_every_trainers_budget_with_its_unit(tmp_path):
    from cpgmlp.report.sections import provenance, settings
    from cpgmlp.training import trainers

    budgets = {name: trainers.get(name).default_budget for name in trainers.TRAINERS}
    config = {"name": "every trainer", "description": "d", "quirk_set": "paper",
              "servo": "legacy", "rewards": ["speed"], "seeds": [1],
              "conditions": [f"{name}-{'cpg-6' if 'cpg' in trainers.get(name).kinds else 'mlp-0-0'}"
                             for name in trainers.TRAINERS],
              "budgets": budgets, "data_root": str(tmp_path)}
    expected = run_list.expand_runs(config["rewards"], config["conditions"], config["seeds"])
    made_with = {key: {} for key in ("quirk_set", "servo", "budget", "used", "stop_reason",
                                     "git_commit", "host", "versions")} | {"wall_time_s": 0.0}
    for section in (settings(config, ["every.yaml"], pd.DataFrame(), expected),
                    provenance(config, ["every.yaml"], made_with)):
        for name, budget in budgets.items():
            assert f"{name} {budget:,} {trainers.get(name).unit}" in section.html, name
