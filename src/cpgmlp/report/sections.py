"""The sections of the report page, each a :class:`~cpgmlp.report.page.Section` made from the
workflow's tables, figures and runs, which it reads and never computes.

``report.ipynb`` displays them in order (:func:`page`); :mod:`cpgmlp.report.page` holds the HTML
helpers and the check of a rendered report.
"""

from __future__ import annotations

import platform
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import replace
from html import escape
from importlib import metadata
from pathlib import Path
from typing import Any, NamedTuple

import pandas as pd

from cpgmlp.analysis import paper_numbers
from cpgmlp.analysis.aggregate import fresh
from cpgmlp.analysis.answer import CITATION, budgets_text
from cpgmlp.analysis.comparable import IMPACT_NAMES, matches
from cpgmlp.analysis.diversity import KEPT_STILL, STILL_SWING
from cpgmlp.analysis.formats import number, p_value, percent
from cpgmlp.analysis.impact import is_whole_grid
from cpgmlp.analysis.labels import GROUPS, REWARD_SUFFIX, display_label
from cpgmlp.analysis.needed_runs import tested_here
from cpgmlp.analysis.screen import Identification, brief, read_identification
from cpgmlp.analysis.stats import TEST_METHOD
from cpgmlp.report import artefacts
from cpgmlp.report import page as report
from cpgmlp.report.page import Section
from cpgmlp.simulation.quirks import DESCRIPTIONS, NOT_REPLICATED, QUIRKS
from cpgmlp.simulation.quirks import quirk_set as named_quirk_set
from cpgmlp.training import run_list
from cpgmlp.training.provenance import git_commit, versions

REPORT_PACKAGES = ("pandas", "statsmodels", "scikit-learn", "matplotlib", "seaborn", "snakemake",
                   "papermill", "nbconvert")
"""The analysis and workflow libraries the report's provenance lists beside the runs' own."""


def page_title(config: Mapping[str, Any]) -> str:
    """The page's title: the paper reproduced, then the report's (:func:`cpgmlp.report.page.
    report_title`: the config, and for a smoke config that its numbers are not results)."""
    return f"Reproducing “{CITATION.title}” ({CITATION.year}): {report.report_title(config)}"


SMOKE_BANNER = ('<p style="background:#fdd;padding:0.5em;font-weight:bold">Smoke test: tiny '
                "budgets and few seeds exercise every step of the workflow; its numbers are not "
                "results.</p>")


def answer(table: pd.DataFrame, config: Mapping[str, Any]) -> Section:
    """The answer box the page opens with, before its contents: the title, the paper, what was
    run, the verdicts and the findings, each linked to the section that shows its numbers (the
    ``answer`` table, :func:`cpgmlp.analysis.answer.answer_table`)."""
    rows = table.fillna("").set_index("item")
    findings = rows.drop(index=[item for item in ("paper", "run", "verdicts")
                                if item in rows.index])
    items = "".join(f"<li>{escape(row.text, quote=False)}{_see(row.section)}</li>"
                    for row in findings.itertuples())
    lines = "".join(f"<p><b>{label}.</b> {escape(rows.loc[item, 'text'], quote=False)}"
                    f"{_see(rows.loc[item, 'section'])}</p>"
                    for item, label in (("paper", "The paper"), ("run", "What was run"),
                                        ("verdicts", "Verdicts")) if item in rows.index)
    return Section("answer", f"Reproducing “{escape(CITATION.title, quote=False)}”",
                   f"<p>{escape(report.report_title(config), quote=False)}</p>"
                   f"{SMOKE_BANNER if report.is_smoke(config) else ''}{lines}"
                   f"<p><b>What to leave with:</b></p><ul>{items}</ul>", level=1)


PAGE_TITLES = {"config": "Settings", "claims-untested": artefacts.title("claims_needing_runs"),
               "robots": "Which verdicts depend on the robot"}
"""The titles of the page's own sections and subsections an answer line links to."""


def _see(section: str) -> str:
    """A link to the section that shows a line's numbers, named by its title (none for "")."""
    if not section:
        return ""
    title = PAGE_TITLES.get(section) or next(
        (a.title for a in artefacts.ARTEFACTS if a.section == section), section)
    return f' <a href="#{section}">({escape(title)})</a>'


def settings(config: Mapping[str, Any], config_files: Sequence[str], runs: pd.DataFrame,
             expected: Sequence[run_list.Run]) -> Section:
    """What the config is for, a link to docs/methods.md and the settings."""
    rows = {"config": config["name"], "config files": ", ".join(config_files),
            "quirk set": config["quirk_set"],
            "quirks on": ", ".join(named_quirk_set(config["quirk_set"]).quirks) or "none",
            "servo set": run_list.servo_text(config["servo"]),
            "rewards": ", ".join(config["rewards"]),
            "conditions": run_list.conditions_text(config),
            "seeds": ", ".join(map(str, config["seeds"])),
            "budgets": budgets_text(config["budgets"]),
            "runs": f"{len(runs)} of {len(expected)} expected" + _not_run(expected, config)}
    table = pd.DataFrame({"setting": list(rows), "value": list(rows.values())})
    return Section("config", PAGE_TITLES["config"],
                   f'<p>{config["description"]}</p><p>How each number is computed: '
                   "docs/methods.md, shipped with this report.</p>"
                   f"{mixed_physics(config['servo'])}{table.to_html(index=False, border=0)}",
                   shows=True)


def mixed_physics(servo: run_list.ServoSetting) -> str:
    """The plain statement a per-group servo setting needs: its groups ran on other physics."""
    if len(run_list.servo_sets(servo)) < 2:
        return ""
    return ('<p style="background:#ffd;padding:0.5em"><b>Mixed physics.</b> The groups of this '
            f"report ran on different servo settings ({run_list.servo_text(servo)}): a "
            "sensitivity config, not a study (docs/methods.md §11.4). A comparison between "
            "groups here compares controllers on different robots, and no verdict of it "
            "speaks for the paper's claims.</p>")


def table1(table: pd.DataFrame) -> Section:
    return report.table_html(
        table, "table-1", artefacts.title("table1"),
        "Computed from the implementations (cpgmlp.training.conditions.table1). CMA-ES trains "
        "the genome; the PPO count includes the critic and the log-std. –: not trained with "
        "that trainer.")


def fitted_runs_text(runs: pd.DataFrame) -> str:
    """Which runs of the run table are the servo identification's, per cell and seeds, in words."""
    fitted = runs[~fresh(runs)]
    cells = [f"{group} {display_label(arch)} on R_{REWARD_SUFFIX[reward]} "
             f"{'seed' if len(cell) == 1 else 'seeds'} "
             f"{', '.join(str(seed) for seed in sorted(cell['seed']))}"
             for (group, reward, arch), cell in fitted.groupby(["group", "reward", "arch"])]
    return "; ".join(cells)


def table2(comparison: pd.DataFrame, fresh_only: pd.DataFrame,
           runs: pd.DataFrame) -> list[Section]:
    """Both halves of Table 2, the robust and the recorded numbers beside the paper's with each
    cell's fit to it, and again on the fresh runs only (without the servo identification's)."""
    from cpgmlp.analysis.reproduction import BAND

    performance = comparison[~comparison["column"].isin(IMPACT_NAMES)]
    fitted = fitted_runs_text(runs)
    provenance = (f" Fitted, not fresh: {fitted} (and the cross cells of the same runs) were "
                  "used to choose the servo setting (docs/methods.md §11), so how well they "
                  "match the paper is no independent evidence; every other run is fresh "
                  "(Table 2 on the fresh runs only is below)." if fitted
                  else " No run here was used to choose the servo setting: every run is fresh.")
    fits = performance.get("fit_robust", pd.Series(dtype=object)).dropna()
    tally = ", ".join(f"{count} {verdict}" for verdict, count in
                      fits.value_counts().items()) or "none"
    legend = ("Each cell: robust, the median over seeds of each champion's robust value (its "
              "median over 12 imperceptibly perturbed replays, what the controller does, "
              "docs/methods.md §10.4); recorded, the median of the metrics each champion scored "
              "in its one final episode (the paper's protocol); the paper's; with the group's "
              "best architecture and n, its runs. Bold: the best group of the column; *: better "
              f"than both other groups, {TEST_METHOD}, corrected p ≤ 0.05; {report.FLAG_MARK}: "
              "the cell's runs include champions flagged by the physics checks "
              "(docs/methods.md §10), counted beside n. vs paper: our median over the paper's, "
              "with a 95 % interval that counts the paper's median as a 10-seed estimate, and "
              f"whether the cell reproduces (interval inside ×{BAND[0]}–×{BAND[1]}), lies below "
              "or above the paper, or neither is shown (docs/methods.md §7.9); a difference "
              "where a median is not positive. last checkpoints: for PPO, the median over the "
              "cell's runs of each run's median over its last 5 checkpoint evaluations (float32, "
              "as trained), beside its final model's number: how much of that number is "
              "evaluation noise.")
    left = report.table_html(
        report.side_by_side(performance, "summary"), "table-2-left",
        artefacts.title("table2_summary"),
        f"{legend} Robust cells against the paper: {tally} (R and cross columns). "
        f"{same_architecture(comparison, 'summary')} Parameter Impact, Table 2's other "
        f"columns, has a section of its own (below).{provenance}", index=True, escape=False)
    right = report.table_html(
        report.side_by_side(performance, "cross"), "table-2-right",
        artefacts.title("table2_cross"),
        "The paper's caption says the reverse; its numbers are this way. Bold: the highest "
        f"median of the column. {same_architecture(comparison, 'cross')}", index=True,
        escape=False)
    if fitted:
        fresh_caption = (f"Table 2 (recorded metrics) computed again on the fresh runs only, "
                         f"without the servo identification's ({fitted}): how well these cells "
                         "match the paper is independent evidence, a replication of the paper's "
                         f"values on runs that chose nothing. {report.FLAG_MARK} as above.")
    else:
        fresh_caption = "Every run is fresh: the table is the same."
    fresh_performance = fresh_only[~fresh_only["column"].isin(IMPACT_NAMES)]
    return [left, right,
            _table2_again("table-2-fresh", artefacts.title("paper_comparison_fresh"),
                          fresh_performance if fitted else None, fresh_caption)]


def same_architecture(comparison: pd.DataFrame, table: str) -> str:
    """How many cells of a half of Table 2 chose the paper's architecture, counting only those
    whose group trained more than one on the column's reward (with one, the match is by
    construction)."""
    counted = matches(comparison, table)
    if not counted.chosen:
        return ("Same architecture as the paper: not tested here, every group trained one "
                "architecture per reward, so each cell's champion is that one by construction.")
    left = counted.cells - counted.chosen
    return (f"Same architecture as the paper in {counted.same} of the {counted.chosen} cells "
            "whose group trained more than one architecture on the column's reward"
            + (f" (in the other {left} the champion is the one trained, by construction)."
               if left else "."))


def parameter_impact(table: pd.DataFrame, runs: pd.DataFrame) -> Section:
    """Table 2's Parameter Impact columns beside the paper's (the ``parameter_impact`` table),
    and why they are not comparable unless the runs are the paper's whole grid (which the
    section says itself: :data:`IMPACT_SCALE` does not close it)."""
    comparable = is_whole_grid(runs)
    paper = runs[runs["group"].isin(GROUPS)]
    conditions = len(paper.groupby(["reward", "trainer", "arch"]))
    why = ("The runs are the paper's whole grid: the scale is the paper's, and the best group's "
           "mark and the tests' star stand beside the paper's." if comparable else
           "Not comparable with the paper's: I_r = normalised R_r / log10(parameters) is scaled "
           "by the lowest and highest R_r of the runs trained on r, over the paper's whole grid "
           f"(105 conditions × 10 seeds) there and over {len(paper)} runs of {conditions} of its "
           "conditions here, so every value and even the ordering of the groups may differ "
           "(docs/methods.md §7.2). The claims on it are not comparable, and it is shown apart "
           "from Table 2 without the best group's mark or the tests' stars, ours or the "
           "paper's.")
    return replace(
        report.table_html(table, "parameter-impact", artefacts.title("parameter_impact"),
                          f"{why} robust, recorded: our champions' medians; n: their runs."),
        states_impact_scale=True)


def _table2_again(anchor: str, title: str, comparison: pd.DataFrame | None,
                  caption: str) -> Section:
    """A section with both halves of a Table 2 computed again on a subset of the runs (none
    when ``comparison`` is None: the subset is every run)."""
    halves = "" if comparison is None else "".join(
        report.plain_table(report.side_by_side(comparison, table), index=True, escape=False)
        for table in ("summary", "cross"))
    return Section(anchor, title, f"{halves}<p>{caption}</p>", shows=comparison is not None)


def claims(table: pd.DataFrame, needing: pd.DataFrame, answers: pd.DataFrame,
           seeds: int) -> Section:
    """The paper's claims against our evidence in two parts: those tested on these runs,
    decided on the robust values and on the recorded metrics with the smallest p this config's
    seeds allow, and those needing runs not made here (``needing``,
    :func:`cpgmlp.analysis.needed_runs.needing_runs`), with the conditions, seeds and cost of
    those runs; the sentences from the ``answers`` table."""
    from cpgmlp.analysis.claims import (
        ALPHA,
        EQUIVALENCE,
        LEVELS,
        ROBUST_EVIDENCE,
        ROBUST_REASON,
        ROBUST_VERDICT,
        min_p,
    )

    smallest = {m: min_p(seeds, seeds, m, pairs=3) for m in ("asymptotic", "exact")}
    reachable = [level for level in LEVELS if smallest["exact"] < level]
    reach = f"can reach p < {reachable[-1]:g}" if reachable else f"cannot reach p < {ALPHA:g}"
    leading = ["id", "section", "statement", ROBUST_VERDICT, ROBUST_REASON, ROBUST_EVIDENCE,
               "verdict", "reason", "evidence"]
    tested = table[tested_here(table, needing)]
    ordered = tested[[*leading, *(c for c in table.columns if c not in leading)]]
    said = answers.set_index("item")["text"]
    caption = (
        "Every quantitative claim of the paper's results (§4) and discussion (§5) that these "
        "runs test, what we compute and a verdict computed from this config's tables "
        "(docs/methods.md §7.8), twice: on the robust values, what each champion's controller "
        "does over imperceptibly perturbed replays (docs/methods.md §10.4), and on the "
        "recorded metrics, the paper's protocol of one final episode; every run counts in "
        "both, flagged ones marked in the tables. The verdicts use the exact two-sided "
        "Mann–Whitney test where a test's samples have no ties, the asymptotic test with "
        "continuity correction (the paper's method) where they have, each test naming its "
        f"method. With all {seeds} seeds of the config in both cells the smallest p possible, "
        f"Bonferroni-corrected over 3 pairs, is {p_value(smallest['exact'])} (exact; "
        f"asymptotic {p_value(smallest['asymptotic'])}): a difference {reach}, of the "
        f"paper's levels {', '.join(f'{level:g}' for level in LEVELS)}; a cell with fewer "
        "finished seeds allows less, and a claim's reason gives the bound its cells' seeds "
        "allow. Beside "
        "each test's corrected p, Â12 is the effect size (Vargha–Delaney): the probability "
        "that a run of the group named first beats one of the other, ties counting half. "
        "Holds: the test shows the claim (a claim of no difference only with every Â12 "
        f"interval inside the equivalence margin {EQUIVALENCE[0]}–{EQUIVALENCE[1]}, which "
        "the reason says when the seeds cannot reach it even for identical samples); does not "
        "hold: the test shows the contrary; not shown: neither (p > 0.05 is absence of "
        "evidence, not evidence of absence); not decidable: no arrangement of the seeds could "
        "reach the claim's level. A stated gain is compared with the paper's counting the "
        "paper's medians as 10-seed estimates. A reason names every cell the claim rests on "
        "whose group was not shown to beat the robot standing still or under random actions "
        "there (not shown to learn here, docs/methods.md §7.8), and paper_tables says where the "
        "paper's own Table 2 contradicts the claim. Each verdict's level is per claim (Bonferroni "
        "over its column's 3 pairs, as the paper), not corrected across the claims.")
    untested = (
        "Conditions missing: per group and reward, the architectures of the paper's grid not "
        "run here (for Parameter Impact and the gait PCA, whose scale is the whole grid's, the "
        "paper's whole grid); seeds: those missing of the paper's 10; runs: how many; "
        "core-hours: their cost at the median training time of a run made here of the same "
        "trainer and controller, one core a run (docs/methods.md §7.10); all of the above: "
        "every run these claims need, each once. Their verdicts (not decidable: a group's "
        "other architectures are not run; not comparable: the runs are not the paper's whole "
        "grid) are those of the claims table (claims.csv), whose reasons say the same per "
        "claim.")
    parts = [f"<p>{escape(said['verdicts'], quote=False)}</p>" if "verdicts" in said else "",
             "<h3>Tested on these runs</h3>", report.plain_table(ordered),
             f"<p>{escape(caption, quote=False)}</p>"]
    if len(needing):
        parts += [f'<h3 id="claims-untested">{artefacts.title("claims_needing_runs")}</h3>',
                  f"<p>{escape(said.get('untested', ''), quote=False)}</p>",
                  report.plain_table(needing), f"<p>{escape(untested, quote=False)}</p>"]
    return Section("claims", artefacts.title("claims"), "".join(parts), shows=True)


NOTHING_HELD_OUT = ("<p>No column of this config has two groups with two architectures or "
                    "more each: there is no choice of champion to hold out.</p>")


def uncertainty(cells: pd.DataFrame, pairs: pd.DataFrame, held_out: pd.DataFrame) -> Section:
    """Table 2's medians with bootstrap intervals, the probabilities of improvement and the
    champions chosen on held-out seeds, in one section."""
    from cpgmlp.analysis import uncertainty as rule

    bootstrap = (f"{rule.CONFIDENCE:.0%} {rule.CI_METHOD} bootstrap intervals from "
                 f"{rule.N_RESAMPLES} resamples (seed {rule.SEED}; none for fewer than "
                 f"{rule.MIN_BOOTSTRAP} runs per group, or where every resample gives the same "
                 "value)")
    held = held_out[["selection", "column", "group_a", "arch_a", "median_a", "n_a", "group_b",
                     "arch_b", "median_b", "n_b", "p_corrected", "stars"]]
    return report.table_html(
        cells, "uncertainty", artefacts.title("uncertainty"),
        "Per cell, the champion's median with its distribution-free interval: the k-th "
        "smallest and k-th largest run, k the largest whose coverage (the probability that the "
        f"interval holds the true median) is at least {rule.CONFIDENCE:.0%}; with few runs no "
        "k reaches it, the interval is the runs' range and coverage says what it reaches (75 % "
        "for 3 runs); an end of the interval is a run's value, so a flagged run (flagged: "
        "how many of the n fail a physics check, docs/methods.md §10) can be one. iqm: the "
        "interquartile mean (the mean of the middle half of the runs), from "
        f"{rule.MIN_IQM} runs on (not shown below: there it is their mean).", more=(
        f"<h3>{artefacts.title('improvement')}</h3>"
        f"{_plain(pairs)}<p>p_improvement: the probability that a run of group A beats one of "
        f"group B, ties counting half (Vargha–Delaney Â12), with {bootstrap}.</p>"
        f"<h3>{artefacts.title('held_out')}</h3>"
        f"{_plain(held) if len(held) else NOTHING_HELD_OUT}"
        "<p>The paper picks each group's best of 4, 14 or 17 architectures by median and "
        "reports that median and its tests on the same seeds, which favours architectures "
        "that were lucky on them. Held out: the champion is chosen on the odd seeds, its "
        "median and tests are computed on the even seeds only (half the runs, so larger p); "
        f"{TEST_METHOD}. Shown only for pairs whose groups both have at least two "
        "architectures in the column (with one, there is no choice to hold out).</p>"))


def _plain(frame: pd.DataFrame) -> str:
    return report.plain_table(frame)


def beyond_paper(table: pd.DataFrame, expected: Sequence[run_list.Run] = ()) -> Section:
    """Each group's champion per column, the groups beyond the paper marked (or that this
    config's ``expected`` runs have none, or none finished)."""
    extra = table[table["beyond_paper"].astype(bool)]
    if extra.empty:
        planned = list(dict.fromkeys(f"{run.condition.name} on {run.reward}"
                                     for run in expected if run.condition.beyond_paper))
        text = (f"No run of this config's conditions beyond the paper ({', '.join(planned)}) "
                "is finished: not run." if planned else
                "This config trains no condition beyond the paper's grid (config/extended.yaml "
                "adds sep-CMA-ES, VkD-CMA-ES and PPO-trained CPGs).")
        return Section("beyond-paper", artefacts.title("beyond_paper"), f"<p>{text}</p>")
    wide = table.assign(group=[f"{g} (beyond the paper)" if b else g for g, b in
                               zip(table["group"], table["beyond_paper"].astype(bool),
                                   strict=True)])
    cells = wide.assign(cell=[f"{number(m)} {display_label(a)} (n={n})" for m, a, n in
                              zip(wide["median"], wide["arch"], wide["n"], strict=True)])
    return report.table_html(
        cells.pivot(index="group", columns="column", values="cell")
        .reindex(index=list(dict.fromkeys(wide["group"])), columns=list(dict.fromkeys(
            table["column"]))),
        "beyond-paper", artefacts.title("beyond_paper"),
        "Per group and Table 2 column (left), the champion's median over seeds, its "
        "architecture and its runs; the groups marked beyond the paper are not in the paper "
        "(sep-CMA-ES and VkD-CMA-ES, docs/methods.md §5.5; PPO-trained CPGs, §5.4) and never in "
        "its tests, bold or stars above.", index=True)


def baselines(table: pd.DataFrame, champions: pd.DataFrame, floors: pd.DataFrame) -> Section:
    """The untrained baselines, Table 2's champions against them and whether each cell beats
    them at all (its floors)."""
    from cpgmlp.analysis.untrained import FLOOR_LEGEND, LEGEND, NOT_SHOWN_TO_LEARN

    unlearned = floors[floors["verdict"] == NOT_SHOWN_TO_LEARN]
    named = "; ".join(f"{row.group} on {row.column} ({row.number})"
                      for row in unlearned.itertuples()) or "none"

    return report.table_html(
        table, "baselines", artefacts.title("baselines"),
        "The three metrics of a robot that holds its spawn pose (zero actions) and of one driven "
        "by uniformly random actions, on each servo set of this config: a trained value below "
        "them is no gait at all (a PPO policy that stands still scores the first row's R_k).",
        more=(f"<h3>{artefacts.title('against_untrained')}</h3>"
              f"{report.plain_table(champions)}<p>Per performance cell of Table 2, the "
              f"champion of each group. {LEGEND} (physics checks: docs/methods.md §10).</p>"
              + _subtable(artefacts.title("floors"), floors,
                          f"{FLOOR_LEGEND}. Cells whose group is not shown to learn here: "
                          f"{named}. A claim resting on such a cell says so in its reason.")))


def tests(compared: pd.DataFrame) -> Section:
    """Every Mann–Whitney test: the paper's method, beside the test the verdicts use (exact where
    the samples have no ties), on the recorded and on the robust values (the
    ``tests_compared`` table)."""
    return report.table_html(
        compared, "table-tests", artefacts.title("tests_compared"),
        f"{TEST_METHOD[0].upper()}{TEST_METHOD[1:]}; p_raw, p_corrected: that test; a12: "
        "Vargha–Delaney Â12 of group A over B; p_corrected_verdicts, method_verdicts: the test "
        "the claims' verdicts use, exact where the two samples have no tied value (the exact "
        "null distribution assumes none), else asymptotic with continuity correction, "
        "Bonferroni-corrected, and which of the two it was; p_corrected_robust, a12_robust, "
        "method_robust: that test on the robust values (docs/methods.md §10.4) of the same "
        "groups' champions.")


def physics_checks(counts: pd.DataFrame, flagged: pd.DataFrame) -> Section:
    """How many champions per group raise a physics flag or carry a robust evaluation's mark
    (the ``physics_checks`` table), and which (``physics_flagged``, whose empty flags and marks
    read back from the CSV as missing are shown empty, as in the run table)."""
    return report.table_html(
        counts, "physics-checks", artefacts.title("physics_checks"),
        "Each champion's final episode is replayed one physics step at a time, and again with "
        "the physics timestep halved and quartered (cpgmlp.evaluation.diagnostics): MuJoCo's "
        "warnings, the deepest contact penetration, the robot's self-contacts, the core's "
        "highest point and largest tilt, its fastest and mean horizontal speed, and the share "
        "of its speed it keeps at a finer timestep, against bounds derived from the robot's "
        "geometry (docs/methods.md §10). A flagged champion moves in a way the robot cannot "
        "without exploiting the simulation, or, flagged tilt, does not move on its feet (its "
        "core turns past 90°, onto its side or its back); its numbers count in every table, as "
        "in the paper, marked, and are listed here. "
        "Beside the flags, the robust evaluation's marks (docs/methods.md §10.4): fragile, the "
        "median over 12 imperceptibly perturbed replays lies more than 20 % from the recorded "
        "value (the number belongs to one trajectory, not to the controller); integrator, a "
        "finer timestep moves the replays further than the perturbations do. A mark is not an "
        "exploit, and a flag is not fragility: the listed runs show both, with the recorded "
        "and robust values.",
        more=report.plain_table(flagged.fillna({"flags": "", "marks": ""})) if len(flagged) else "")


def robot_choice(identified: Identification | None, config: Mapping[str, Any]) -> Section:
    """Before Table 2, the robot its numbers come from: the servo identification in three
    sentences (why, what was tried, the outcome), or the config's setting without one."""
    if identified is None:
        text = (f"This config's robot: servo setting {run_list.servo_text(config['servo'])}; "
                "the paper does not record its servo constants (docs/methods.md §1.5, §11).")
    else:
        text = escape(" ".join(brief(identified.screen, identified.outcome)), quote=False)
        text += ' <a href="#calibration">(the screen)</a>'
    return Section("robot-choice", "The robot behind these numbers", f"<p>{text}</p>")


def calibration(identified: Identification, transfer: pd.DataFrame) -> Section:
    """The servo identification: the screen of settings with one verdict each, the outcome, each
    setting's cells tested against the paper's and each champion on the other settings
    (docs/methods.md §11)."""
    outcome = identified.outcome
    verdict = (f"<p><b>Outcome: {escape(outcome.status)}.</b> "
               f"{escape(outcome.reason[0].upper() + outcome.reason[1:])}. The study's one "
               f"robot: servo setting <b>{escape(outcome.study_servo)}</b>.</p>")
    cells = _subtable(
        artefacts.title("calibration_cells"), identified.cells,
        "n: our seeds of the cell; × paper: the geometric mean of our seeds over the paper's "
        "median; interval: its range at the Bonferroni-corrected level, with our seeds' spread "
        "and the noise of the paper's median of 10 seeds; p: two-sided t test of a ratio of 1; "
        "verdict: consistent, rejected below the corrected level, flagged where a champion "
        "fails the physics checks (docs/methods.md §10), which cannot count as a match.")
    transfer = _subtable(
        artefacts.title("calibration_transfer"), transfer,
        "The final episode of each calibration champion replayed on each documented set: the "
        "median over seeds of the reward it was trained on. A gait that scores only on the "
        "setting it was trained with is fitted to that physics (docs/methods.md §11.4).")
    return report.table_html(
        identified.screen, "calibration", artefacts.title("calibration_screen"),
        "CMA-ES at the paper's budget with each servo setting (docs/methods.md §11). Per "
        "setting: its constants, the cells run and the seeds of each, each family's word "
        "(consistent, or rejected by which cells: below or above the paper's median, flagged "
        "by the physics checks), how many champions the physics checks flag, the "
        "log-likelihood of our runs under the paper's medians (per family and in all) and the "
        "setting's verdict: consistent when every cell is, rejected when one is not, "
        "incomplete while cells are missing. A verdict rests on the seeds given: one seed a "
        "cell tests a setting more weakly than three. These cells are fitted here: they are "
        "not fresh evidence that the study matches the paper.",
        more=verdict + cells + transfer)


def robots(outcomes: pd.DataFrame, cells: pd.DataFrame, paired: pd.DataFrame,
           floors: pd.DataFrame, by_setting: pd.DataFrame, study_servo: str) -> Section:
    """Which verdicts depend on the robot: each servo setting against the paper's nine cells,
    on all its runs and against the study's on the same seeds, each setting's cells against
    its untrained robot, every claim's verdict on each setting, and the cells themselves
    (docs/methods.md §11.5)."""
    from cpgmlp.analysis.robots import DEPENDS, OPEN, SAME, reading_counts
    from cpgmlp.analysis.untrained import FLOOR_LEGEND

    settings = list(dict.fromkeys(outcomes["servo"]))
    robust = outcomes[outcomes["number"] == "robust"].set_index("servo")["outcome"]
    named = "; ".join(f"{servo}{' (the study’s)' if servo == study_servo else ''}: "
                      f"{robust.get(servo, 'no robust values')}" for servo in settings)
    same, depends, open_ = reading_counts(by_setting["on every setting (robust)"]).values()
    claims = _subtable(
        artefacts.title("claims_by_setting"), by_setting,
        "Every claim decided on each setting's runs alone (as the claims section decides it on "
        "the study's, without the gait PCA), recorded and robust; the next columns read the "
        f"verdicts together: {SAME}; {DEPENDS} (the claim holds on one setting and does not "
        f"hold on another); {OPEN} (a setting's runs decide neither way, which neither "
        "confirms nor contradicts a setting that decides); the last names, per setting, the R "
        "cells the claim rests on not shown to learn there (robust, the floors above). "
        "Robust verdicts: the "
        f"same on all {len(settings)} settings {same}, depending on the robot {depends}, not "
        f"decided on every setting {open_}, of {len(by_setting)} claims. A setting with fewer "
        "seeds decides less: its verdicts are more often not decidable.")
    same_seeds = _subtable(
        artefacts.title("robot_shared_seeds"), paired,
        "Each other setting (versus) and the study's, each on the seeds of each cell that "
        "both have run, the study's fitted runs left out (they chose its setting, "
        "docs/methods.md §11.3): the outcome of the table above when neither setting has "
        "fewer runs, whose wider intervals would hold ×1 more easily. A count of cells whose "
        "interval holds ×1, not a test between settings.")
    untrained = _subtable(
        artefacts.title("robot_floors"), floors,
        "Per setting and number, each of the nine cells against the robot standing still and "
        "under random actions on that setting, as the floors of the study's cells are made "
        f"(docs/methods.md §7.8). {FLOOR_LEGEND}.")
    per_cell = _subtable(
        artefacts.title("robot_cells"), cells,
        "Per setting, number and cell: our runs of the paper's champion architecture (n, of "
        "which flagged have a champion flagged by the physics checks), their median, the "
        "paper's, the estimate with its 95 % interval counting both medians' "
        "sampling spread, and the fit (docs/methods.md §7.9). The estimate is our median over "
        "the paper's (scale: ratio, ×1 where they agree) or, where a median or one of its "
        "resamples is not positive, our median minus the paper's (scale: difference, 0 where "
        "they agree).")
    return report.table_html(
        outcomes, "robots", artefacts.title("robot_outcomes"),
        "The paper does not record its servo constants (docs/methods.md §1.5), so this study's "
        "robot is a stand-in, and the same nine champion cells were trained on other documented "
        "settings too, each setting's groups compared with each other only. Per setting and "
        "number (recorded, robust): each group's three cells against the paper's (consistent: "
        "every interval holds ×1; inconsistent: a cell lies below or above; incomplete: a cell "
        f"has too few runs) and the outcome, named for what it is. Robust outcomes: {named}.",
        more=same_seeds + untrained + claims + per_cell)


def _subtable(title: str, frame: pd.DataFrame, caption: str) -> str:
    """A further table of a section: its heading, the table and its plain-text caption."""
    return (f"<h3>{title}</h3>{report.plain_table(frame)}"
            f"<p>{escape(caption, quote=False)}</p>")


def figures(folder: str | Path, config: Mapping[str, Any] | None = None) -> list[Section]:
    """Every figure of a report on ``config``, in its declared order, with its declared
    caption."""
    return [report.figure_html(Path(folder) / f"{a.name}.png", a.section, a.title, a.about)
            for a in artefacts.of_kind("figure", None, config)]


def declared_tables(tables: Mapping[str, pd.DataFrame], shown: Iterable[str],
                    config: Mapping[str, Any] | None = None) -> list[Section]:
    """A section for each declared table of a report on ``config`` whose section is not among
    the ids ``shown`` (the page's sections so far): its title, the table and what it holds
    (:mod:`cpgmlp.report.artefacts`)."""
    present = set(shown)
    return [report.table_html(tables[a.name], a.section, a.title, a.about)
            for a in artefacts.of_kind("table", None, config) if a.section not in present]


def gaits(folder: str | Path) -> Section:
    """Each group's best gait on each reward by its robust value among its runs without a
    physics flag or a robust mark, or, where it has none, its best run marked as such."""
    folder = Path(folder)
    table = pd.read_csv(folder / "gaits.csv", keep_default_na=False, na_values={"robust": [""]})
    entries = []
    for best in table.itertuples():
        title = gait_title(best)
        entries.append(
            f"<h3>{title}</h3>{report.image_html(folder / best.filmstrip, title)}"
            f'<video controls preload="none" width="320" poster="{folder.name}/{best.poster}" '
            f'src="{folder.name}/{best.video}"></video> '
            f'<a href="{folder.name}/{best.video}">{best.video}</a>'
            f"<p>Foot heights and fitted sinusoids:</p>"
            f"{report.image_html(folder / best.feet, title + ': foot heights')}")
    return Section("gaits", "Gaits to watch", (
            "<p>Each group's best gait on each reward it was trained on: its run with the "
            "highest robust value (the median over imperceptibly perturbed replays, "
            "docs/methods.md §10.4) among the runs without a physics flag or a robust mark "
            "(§10); where every run of a group has one, the heading says so and shows its best "
            "run, marked. Run folders: gaits/gaits.csv. Each "
            "is its champion's final episode replayed, filmed by a camera following the core "
            "(10 s at 20 frames/s, the control rate; the poster is the frame at 5 s), "
            "six frames of it, and its feet's heights with the sinusoids of the gait-diversity "
            "analysis. <code>cpgmlp render RUN --video gait.mp4</code> films any run.</p>"
            + "".join(entries)), shows=bool(entries))


def gait_title(best: Any) -> str:
    """The heading of a gait of ``gaits.csv``: the run, its robust and recorded values, and, for
    a run with a physics flag or a robust mark, that its group has no run without one."""
    values = (f"robust {number(best.robust)} (recorded {number(best.value)})"
              if pd.notna(best.robust)
              else f"recorded {number(best.value)}, not evaluated robustly")
    title = (f"{best.group} {display_label(best.arch)} on R_{REWARD_SUFFIX[best.reward]}: "
             f"seed {best.seed}, {values}")
    found = []
    if best.flags:
        found.append(f"flagged by the physics checks: {best.flags.replace(';', ', ')}")
    if best.marks:
        found.append(f"marked {best.marks.replace(';', ', ')}")
    if not found:
        return title
    return (f"{title} {report.FLAG_MARK} no run of this group is free of physics flags and "
            f"robust marks; its best is {' and '.join(found)} (docs/methods.md §10)")


def gait_and_cross_performance(gait_pca: pd.DataFrame, gait_fits: pd.DataFrame,
                               cross_performance: pd.DataFrame,
                               runs: pd.DataFrame) -> list[Section]:
    """The gait PCA (whether it is over the paper's whole grid), the fits and the
    cross-performance of every condition."""
    paper = paper_numbers()["gait_pca_explained_variance_ratio"]
    ratios = gait_pca.set_index("component")["explained_variance_ratio"]
    fits = gait_fits.set_index("group")
    failed, drawn = int(fits["runs with every fit rejected"].sum()), int(fits["runs"].sum())
    still = int(fits[KEPT_STILL].sum())
    fitted = int(fits.loc[fits.index.isin(GROUPS), "runs"].sum())  # the paper's groups
    scale = ("" if is_whole_grid(runs) else
             f" Fitted on the {fitted} runs of the paper's groups here, not on the paper's "
             "whole grid (105 conditions × 10 seeds): a different set of runs gives different "
             "components, so the ratios are not comparable with the paper's.")
    return [report.table_html(
        gait_pca, "table-gait-pca", artefacts.title("gait_pca"),
        f"Explained variance ratios: ours {percent(ratios.iloc[0])} and "
        f"{percent(ratios.iloc[1])}; the paper's {paper[0]:.1%} and {paper[1]:.1%}.{scale}"
    ), report.table_html(
        gait_fits, "table-gait-fits", artefacts.title("gait_fits"),
        f"Per group, the feet (four per run) whose sinusoid is kept, and why the others are "
        f"rejected (docs/methods.md §7.6: no convergence, |A| ≥ 0.5, |c| ≥ 0.5 or f < 0.25 "
        f"Hz); a rejected foot's four values are 0. {failed} of {drawn} runs "
        "have every fit rejected: they share one point of the PCA, drawn apart in the "
        f"figure. {still} kept feet do not move (they swing less than "
        f"{STILL_SWING * 1000:g} mm): the paper's rules keep a sinusoid fitted to a foot "
        "settling in place, and its frequency and phase count in the PCA as a gait's."
    ), report.table_html(
        cross_performance, "table-cross-performance", artefacts.title("cross_performance"),
        "Median over seeds of each metric in the final episode, per reward trained on; "
        "flagged: how many of the n runs have a champion flagged by the physics checks "
        "(docs/methods.md §10), counted in the medians.")]


def quirks_and_errata(quirk_set: str) -> list[Section]:
    """The quirks of the authors' code (on or off here), what is not replicated, the errata."""
    on = set(named_quirk_set(quirk_set).quirks)
    table = pd.DataFrame({"quirk": list(QUIRKS),
                          f"in this config ({quirk_set})": ["on" if q in on else "off"
                                                          for q in QUIRKS],
                          "what it does": [DESCRIPTIONS[q] for q in QUIRKS]})
    missing = "".join(f"<li>{text}</li>" for text in NOT_REPLICATED)
    errata = "".join(f"<li>{text}</li>" for text in report.ERRATA)
    return [Section("quirks", "Quirks of the authors’ released code",
                    "<p>Named switches, all on in the paper quirk set and all off in the "
                    f"corrected quirk set.</p>{table.to_html(index=False, border=0)}"
                    f"<h3>Known and not replicated</h3><ul>{missing}</ul>", shows=True),
            Section("errata", "Paper errata: where we follow the code", f"<ul>{errata}</ul>")]


def provenance(config: Mapping[str, Any], config_files: Sequence[str],
               made_with: Mapping[str, Any]) -> Section:
    """What the runs and the report were made with (``made_with``: the runs' provenance)."""
    builder = {**versions(), **{name: metadata.version(name) for name in REPORT_PACKAGES}}
    rows = [("config", config["name"]), ("config files", ", ".join(config_files)),
            ("quirk set", config["quirk_set"]),
            ("servo set", run_list.servo_text(config["servo"])),
            ("budgets", budgets_text(config["budgets"])),
            ("seeds", ", ".join(map(str, config["seeds"]))),
            *((f"runs: {key}", "; ".join(f"{value} ({count})" for value, count in
                                          made_with[key].items()))
              for key in ("quirk_set", "servo", "budget", "used", "stop_reason", "git_commit",
                          "host",
                          "versions")),
            ("runs: training wall time (sum)",
             f'{number(made_with["wall_time_s"] / 3600)} h, summed from summary.json: '
             "the training only, every attempt of a resumed run included (the wall-time "
             "section's benchmark files time each workflow job: notebook start-up and the final "
             "episode's checks too, and only a job's last attempt)"),
            ("report: git commit", str(git_commit())), ("report: host", platform.node()),
            ("report: versions", ", ".join(f"{k} {v}" for k, v in builder.items()))]
    return report.table_html(pd.DataFrame(rows, columns=["what", "value"]), "provenance",
                             "Provenance")


def _not_run(expected: Sequence[run_list.Run], config: Mapping[str, Any]) -> str:
    """"; not run: <run>, ..." naming the expected runs that have no finished folder."""
    done = set(run_list.finished_runs(expected, config["data_root"]))
    absent = [f"{run.reward} {run.condition.name} seed {run.seed}" for run in expected
              if run not in done]
    return f"; not run: {', '.join(absent)}" if absent else ""


def wall_time(wall: pd.DataFrame, jobs: pd.DataFrame) -> Section:
    """The wall time of the training jobs per group (the ``wall_time`` table), and which of the
    finished runs' jobs (``training_jobs``) it cannot time or times only in part."""
    benchmarked = jobs["benchmarked"].astype(bool)
    missing = int((~benchmarked).sum())
    jobs_have = "job has" if missing == 1 else "jobs have"
    note = (f"{missing} finished training {jobs_have} no benchmark file (made outside the "
            "workflow)." if missing else "")
    resumed = int((jobs.loc[benchmarked, "attempts"] > 1).sum())
    if resumed:
        note += (f" {resumed} job{'' if resumed == 1 else 's'} resumed a run from the "
                 "checkpoint of an earlier, killed attempt: such a row times the last attempt "
                 "only (the run's summary.json sums the wall time of every attempt).")
    return report.table_html(
        wall, "wall-time", artefacts.title("wall_time"),
        "From Snakemake's benchmark files: jobs, total wall and CPU hours, median and maximum "
        f"minutes per job. {note}")


IMPACT_SCALE = ("Parameter Impact (I) is min–max normalised over the runs present, a subset of "
                "the paper's grid: its values are not on the paper's scale (docs/methods.md "
                "§7.2).")
"""The note of every section that shows Parameter Impact, when the runs are not the paper's
whole grid."""


def with_impact_scale(sections: Sequence[Section], runs: pd.DataFrame,
                      config: Mapping[str, Any] | None = None) -> list[Section]:
    """``sections`` with :data:`IMPACT_SCALE` closing every one whose artefacts show Parameter
    Impact (:func:`cpgmlp.report.artefacts.impact_sections`), that shows a table or figure and does
    not
    state the scale itself, unless ``runs`` are the paper's whole grid."""
    if is_whole_grid(runs):
        return list(sections)
    showing = set(artefacts.impact_sections(config))
    return [section.noted(IMPACT_SCALE)
            if section.anchor in showing and section.shows and not section.states_impact_scale
            else section for section in sections]


class Page(NamedTuple):
    """A report page: its title, the answer it opens with (before its contents) and its
    sections in order."""

    title: str
    lead: Section
    sections: list[Section]


def page(config: Mapping[str, Any], config_files: Sequence[str], runs: pd.DataFrame,
         made_with: Mapping[str, Any], report_root: str | Path) -> Page:
    """The report page from the tables and figures under ``report_root``: its title, the
    answer box and every section, in order."""
    root = Path(report_root)
    table = {name: pd.read_csv(root / "tables" / f"{name}.csv")
             for name in artefacts.names("table", None, config)}
    expected = run_list.config_runs(config)
    identified = (read_identification(root / "tables") if config.get("calibration_root")
                  else None)
    lead = answer(table["answer"], config)
    sections = [settings(config, config_files, runs, expected),
                claims(table["claims"], table["claims_needing_runs"], table["answer"],
                       len(config["seeds"])),
                table1(table["table1"]), robot_choice(identified, config),
                *table2(table["paper_comparison"], table["paper_comparison_fresh"], runs),
                parameter_impact(table["parameter_impact"], runs),
                uncertainty(table["uncertainty"], table["improvement"], table["held_out"]),
                beyond_paper(table["beyond_paper"], expected),
                baselines(table["baselines"], table["against_untrained"], table["floors"]),
                tests(table["tests_compared"]),
                physics_checks(table["physics_checks"], table["physics_flagged"])]
    if identified is not None:
        sections.append(calibration(identified, table["calibration_transfer"]))
    if config.get("other_settings"):
        sections.append(robots(table["robot_outcomes"], table["robot_cells"],
                               table["robot_shared_seeds"], table["robot_floors"],
                               table["claims_by_setting"], config["servo"]))
    sections += [*figures(root / "figures", config), gaits(root / "gaits"),
                 *gait_and_cross_performance(table["gait_pca"], table["gait_fits"],
                                             table["cross_performance"], runs),
                 *quirks_and_errata(config["quirk_set"]),
                 provenance(config, config_files, made_with),
                 wall_time(table["wall_time"], table["training_jobs"])]
    sections += declared_tables(table, [lead.anchor, *(s.anchor for s in sections)], config)
    return Page(page_title(config), lead,
                [*with_impact_scale(sections, runs, config), report.files_html(config)])
