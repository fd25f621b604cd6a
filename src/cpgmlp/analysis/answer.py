"""The answer a report leads with (docs/methods.md §7.10): the paper, what was run, the claims'
verdicts and the findings a reader should leave with, each with its numbers and the report
section that shows them, computed from the analysis tables.

:func:`answer_table` makes one row per item (:data:`ANSWER_COLUMNS`); an item whose tables a
config does not make (the servo settings' without ``other_settings``) is left out.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import pandas as pd

from cpgmlp.analysis.aggregate import flagged
from cpgmlp.analysis.claims import (
    PAPER_SEEDS,
    ROBUST_VERDICT,
    VERDICTS,
    paper_champions,
    verdict_counts,
)
from cpgmlp.analysis.columns import PERFORMANCE_COLUMNS
from cpgmlp.analysis.formats import number, ratio, signed, span
from cpgmlp.analysis.labels import GROUPS, REWARD_SUFFIX, paper_label
from cpgmlp.analysis.needed_runs import TOGETHER, class_hours, tested_here
from cpgmlp.analysis.reproduction import FIT_VERDICTS
from cpgmlp.analysis.robots import DEPENDS, SAME, reading_counts, split_readings
from cpgmlp.analysis.untrained import FLOOR_LEVEL, NOT_SHOWN_TO_LEARN, TOO_FEW
from cpgmlp.training import trainers


@dataclass(frozen=True)
class Citation:
    """A paper as its title page gives it."""

    title: str
    authors: tuple[str, ...]
    affiliations: str
    venue: str
    year: int

    def text(self) -> str:
        """``A, B and C (affiliations): “Title”, venue, year.``"""
        names = f"{', '.join(self.authors[:-1])} and {self.authors[-1]}"
        return f"{names} ({self.affiliations}): “{self.title}”, {self.venue}, {self.year}."


CITATION = Citation(
    title="Benefits of Low-Cost Bio-Inspiration in the Age of Overparametrization",
    authors=("Kevin Godin-Dubois", "Anil Yaman", "Anna V. Kononova"),
    affiliations="Vrije Universiteit Amsterdam; LIACS, Leiden Universiteit",
    venue="typeset for Springer LNCS (the text names no venue)",
    year=2026)
"""The paper reproduced. Its text gives no venue or date: the year is that of the companion data
it cites and of its latest references."""

ANSWER_COLUMNS = ("item", "text", "section")
"""One row per item of the answer: its name, its text and the ``id`` of the report section
that shows its numbers ("" for none)."""
CLASS_NAMES = {"cma-cpg": "CMA-ES CPG", "cma-mlp": "CMA-ES MLP", "ppo-mlp": "PPO MLP"}


def budgets_text(budgets: Mapping[str, int]) -> str:
    """Each trainer's budget with its unit from the trainer registry:
    ``cma 10,000 evaluations, ppo 2,000,000 timesteps``."""
    return ", ".join(f"{name} {budget:,} {trainers.get(name).unit}"
                     for name, budget in budgets.items())


def _cells(runs: pd.DataFrame) -> pd.DataFrame:
    """The paper groups' trained cells: ``group, reward, arch, seeds`` (how many)."""
    paper = runs[runs["group"].isin(GROUPS)]
    cells = paper.groupby(["group", "reward", "arch"], sort=False)["seed"].nunique()
    return cells.rename("seeds").reset_index()


def _is_champions(cells: pd.DataFrame) -> bool:
    """Whether ``cells`` are the paper's champion cells of Table 2's R columns, each once."""
    champions = paper_champions()
    wanted = {(group, column.trained_on, champions[column.name, group])
              for column in PERFORMANCE_COLUMNS for group in GROUPS}
    return set(zip(cells["group"], cells["reward"], cells["arch"], strict=True)) == wanted


def _cell_list(cells: pd.DataFrame) -> str:
    """``CMA/CPG c6 R_s, c4 R_g; CMA/MLP m2_8 R_s``, per group."""
    return "; ".join(
        f"{group} " + ", ".join(f"{paper_label(arch)} R_{REWARD_SUFFIX[reward]}"
                                for reward, arch in zip(part["reward"], part["arch"],
                                                        strict=True))
        for group, part in cells.groupby("group", sort=False))


def run_text(runs: pd.DataFrame, budgets: Mapping[str, int]) -> str:
    """What was run: the cells and seeds, the groups beyond the paper, the robot, the budgets and
    the training's core-hours."""
    cells = _cells(runs)
    what = (f"the paper's {len(cells)} champion cells of Table 2" if _is_champions(cells)
            else f"{len(cells)} cells of the paper's grid")
    beyond = runs[~runs["group"].isin(GROUPS)]
    extra = "; ".join(f"{group} {paper_label(arch)} on R_{REWARD_SUFFIX[reward]} "
                      f"({part['seed'].nunique()} seeds)"
                      for (group, arch, reward), part in beyond.groupby(
                          ["group", "arch", "reward"], sort=False))
    servo = ", ".join(dict.fromkeys(runs["servo"]))
    seeds = span(cells["seeds"])
    return (f"{len(runs)} training runs: {what} ({_cell_list(cells)}), {seeds} seeds each"
            + (", as the paper" if seeds == str(PAPER_SEEDS) else f" (the paper: {PAPER_SEEDS})")
            + (f"; beyond the paper, {extra}" if extra else "")
            + f". One robot: servo setting {servo}; quirk set "
            f"{', '.join(dict.fromkeys(runs['quirk_set']))}; budgets {budgets_text(budgets)}; "
            f"{number(runs['wall_time_s'].sum() / 3600)} core-hours of training.")


def verdicts_text(claims: pd.DataFrame, needing: pd.DataFrame) -> str:
    """The tally of the claims' verdicts, those tested here apart from those needing runs."""
    tested = claims[tested_here(claims, needing)]
    untested = claims[~tested_here(claims, needing)]
    counts = (f"{len(tested)} are tested on these runs, on the robust values "
              f"{verdict_counts(tested[ROBUST_VERDICT])} (recorded metrics: "
              f"{verdict_counts(tested['verdict'])})" if len(tested)
              else "none is tested on these runs")
    rest = (f"; {len(untested)} need runs not made here "
            f"({verdict_counts(untested[ROBUST_VERDICT])})" if len(untested) else "")
    return f"Of the paper's {len(claims)} quantitative claims, {counts}{rest}."


def _estimate(scale: str, estimate: float) -> str:
    return ratio(estimate) if scale == "ratio" else signed(estimate)


def _fit_tally(fits: pd.Series) -> str:
    counts = fits.value_counts()
    return ", ".join(f"{fit}: {counts[fit]}" for fit in FIT_VERDICTS if fit in counts)


def table2_text(comparison: pd.DataFrame, runs: pd.DataFrame) -> str:
    """Our robust medians over the paper's on Table 2's R cells, the fits of every performance
    cell on both numbers, and how many runs are flagged."""
    r_names = [column.name for column in PERFORMANCE_COLUMNS]
    cells = comparison[comparison["column"].isin(r_names) & comparison["fit_robust"].notna()]
    per_group = "; ".join(
        f"{group} " + ", ".join(f"{cell.column} "
                                f"{_estimate(cell.scale_robust, cell.estimate_robust)}"
                                for cell in part.itertuples())
        for group, part in cells.groupby("group", sort=False))
    fitted = comparison.dropna(subset=["fit_robust"])
    paper = runs[runs["group"].isin(GROUPS)]
    return ("Our robust medians over the paper's (a difference where the median or one of its "
            f"resamples is not positive): "
            f"{per_group}. Of the {len(fitted)} R and cross-performance cells, robust: "
            f"{_fit_tally(fitted['fit_robust'])} (recorded: {_fit_tally(fitted['fit_ours'])}); "
            f"{int(flagged(paper).sum())} of the {len(paper)} runs behind them have a champion "
            "flagged by the physics checks.")


def floors_text(floors: pd.DataFrame) -> str:
    """Which of Table 2's R cells are not shown to learn here on the robust values, with their
    medians and the floors they do not clear."""
    r_names = [column.name for column in PERFORMANCE_COLUMNS]
    robust = floors[(floors["number"] == "robust") & floors["column"].isin(r_names)]
    unlearned = robust[robust["verdict"] == NOT_SHOWN_TO_LEARN]
    if unlearned.empty:
        return (f"Every group learned on every R cell of Table 2: each champion's runs lie above "
                f"the robot standing still and under random actions (p ≤ {FLOOR_LEVEL:g}).")
    parts = []
    for group, part in unlearned.groupby("group", sort=False):
        cells = "; ".join(
            f"{row.column} median {number(row.median)}, "
            + ", ".join(f"{name} {number(getattr(row, key))}"
                        for key, name in (("still", "standing still"),
                                          ("random", "random actions"))
                        if getattr(row, f"p_{key}") > FLOOR_LEVEL)
            for row in part.itertuples())
        parts.append(f"{group} not shown to learn here ({cells})")
    return (f"{'; '.join(parts)}, on the robust values: every claim resting on such a cell says "
            "so in its reason.")


def claims_text(claims: pd.DataFrame, needing: pd.DataFrame) -> str:
    """The claims tested here by robust verdict, each whose recorded verdict differs noted."""
    tested = claims[tested_here(claims, needing)]
    parts = []
    for verdict in VERDICTS:
        rows = tested[tested[ROBUST_VERDICT] == verdict]
        if len(rows):
            ids = ", ".join(row.id + ("" if row.verdict == verdict
                                      else f" (recorded: {row.verdict})")
                            for row in rows.itertuples())
            parts.append(f"{verdict}: {ids}")
    if not parts:
        return "No claim is tested on these runs."
    return f"Tested here, on the robust values: {'; '.join(parts)}."


def untested_text(runs: pd.DataFrame, claims: pd.DataFrame, needing: pd.DataFrame) -> str:
    """Why the claims needing runs are not tested here and what testing them would take."""
    cells = _cells(runs)
    what = (f"only the paper's {len(cells)} champion cells of Table 2"
            if _is_champions(cells) else f"only {len(cells)} cells of the paper's grid")
    together = needing[needing["id"] == TOGETHER]
    if together.empty:
        return "Every claim is tested on these runs."
    hours = class_hours(runs)
    rates = ", ".join(f"{CLASS_NAMES.get(cls, cls)} {number(row.hours)} h"
                      + ("" if row.runs else " (planning rate, none run)")
                      for cls, row in hours.iterrows())
    untested = int((~tested_here(claims, needing)).sum())
    needs = ["a group's other architectures",
             *([f"the paper's {PAPER_SEEDS} seeds"] if (cells["seeds"] < PAPER_SEEDS).any()
               else []),
             "the paper's whole grid (Parameter Impact's scale, the gait PCA)"]
    return (f"{untested} claims need runs not made here: {what} were trained "
            f"({span(cells['seeds'])} seeds each), while these need "
            f"{', '.join(needs[:-1])} or {needs[-1]}. Testing all of them takes "
            f"{int(together['runs'].iloc[0])} more runs, "
            f"≈ {number(together['core-hours'].iloc[0])} core-hours at the median training time "
            f"of a run made here, per trainer and controller ({rates}; one core a run).")


def _unlearned(floors: pd.DataFrame) -> str:
    """The robust cells of ``floors`` (:func:`~cpgmlp.analysis.robots.setting_floors`) that did
    not learn, per setting: ``legacy: PPO/MLP R_g, R_k (too few runs: ...)``."""
    def named(rows: pd.DataFrame) -> str:
        return ", ".join(f"{row.group} {row.column}" for row in rows.itertuples()) or "none"

    robust = floors[floors["number"] == "robust"]
    return "; ".join(
        f"{servo}: {named(part[part['verdict'] == NOT_SHOWN_TO_LEARN])}"
        + (f" (too few runs: {named(part[part['verdict'] == TOO_FEW])})"
           if (part["verdict"] == TOO_FEW).any() else "")
        for servo, part in robust.groupby("servo", sort=False))


def robots_text(outcomes: pd.DataFrame, cells: pd.DataFrame, paired: pd.DataFrame,
                floors: pd.DataFrame, by_setting: pd.DataFrame, claims: pd.DataFrame,
                needing: pd.DataFrame, study_servo: str) -> str:
    """The robust outcome of each servo setting against the paper's nine cells, whether another
    setting holds ×1 in more cells than the study's on the same seeds (``paired``,
    :func:`~cpgmlp.analysis.robots.paired_outcomes`), which cells are not shown to learn on each
    setting (``floors``, :func:`~cpgmlp.analysis.robots.setting_floors`), and how the robust
    verdicts of the claims tested here read across the settings (kept on every setting, decided
    both ways, or not decided on every setting)."""
    robust = outcomes[outcomes["number"] == "robust"].set_index("servo")
    runs_a_cell = cells[cells["number"] == "robust"].groupby("servo", sort=False)["n"]
    holding = robust["cells holding ×1"].astype(int)
    study = robust.loc[study_servo]
    others = [servo for servo in robust.index if servo != study_servo]
    settings = "; ".join(f"{servo}: {robust.loc[servo, 'outcome']} ({holding[servo]} of 9, "
                         f"{span(runs_a_cell.get_group(servo))} runs a cell)"
                         for servo in others)
    pairs, ahead = [], []
    for other, pair in paired[paired["number"] == "robust"].groupby("versus", sort=False):
        pair = pair.set_index("servo")
        held = pair["cells holding ×1"].astype(int)
        pairs.append(f"{held[study_servo]} of 9 cells against {other}'s {held[other]} "
                     f"({pair.loc[other, 'runs a cell']} runs a cell)")
        if held[other] > held[study_servo]:
            ahead.append(other)
    kept = (f"{' and '.join(ahead)} {'holds' if len(ahead) == 1 else 'hold'} ×1 in more of "
            "them: a reason to reconsider the study's setting, stated here rather than "
            "switched" if ahead else
            "no other setting holds ×1 in more of them: the study's setting is kept")
    same_seeds = (" On the seeds both have run, without the study's fitted runs, the study's "
                  f"robot holds ×1 in {', and in '.join(pairs)}; {kept} (docs/methods.md "
                  "§11.5).")
    tested = set(claims.loc[tested_here(claims, needing), "id"])
    read = by_setting.loc[by_setting["id"].isin(tested), "on every setting (robust)"]
    consistent, depends, open_ = reading_counts(read).values()
    readings = split_readings(read).assign(id=by_setting.loc[read.index, "id"])
    same = readings[readings["reading"] == SAME]
    kept = f" ({'; '.join(same['id'] + ': ' + same['verdicts'])})" if len(same) else ""
    depending = readings.loc[readings["reading"] == DEPENDS, "id"]
    split = f"{', '.join(depending)}: " if len(depending) else ""
    return (f"On the study's robot ({study_servo}) the nine champion cells are "
            f"{study['outcome']} (robust: {holding[study_servo]} of 9 cells hold ×1, "
            f"{span(runs_a_cell.get_group(study_servo))} runs a cell); {settings}.{same_seeds} "
            "Cells not shown to learn (robust: not shown above the robot standing still and under "
            f"random actions on their setting): {_unlearned(floors)}. "
            f"Of the {len(tested)} claims tested here, {consistent} keep their robust verdict "
            f"on every setting{kept}, {depends} depend on the robot ({split}holding on one "
            "setting, not on another) and "
            f"{open_} are not decided on every setting; a setting with fewer seeds decides less.")


ROBOTS_TABLES = ("robot_outcomes", "robot_cells", "robot_shared_seeds", "robot_floors",
                 "claims_by_setting")
"""The robots stage's tables the answer reads, in :func:`robots_text`'s order."""


def answer_table(runs: pd.DataFrame, claims: pd.DataFrame, needing: pd.DataFrame,
                 comparison: pd.DataFrame, floors: pd.DataFrame, budgets: Mapping[str, int],
                 robots: Mapping[str, pd.DataFrame] | None = None) -> pd.DataFrame:
    """The answer's rows (:data:`ANSWER_COLUMNS`) from the run table, the ``claims``
    (:func:`~cpgmlp.analysis.claims.claim_table`), the claims ``needing`` runs
    (:func:`~cpgmlp.analysis.needed_runs.needing_runs`), the ``comparison`` with the paper
    (:func:`~cpgmlp.analysis.reproduction.comparison_table`), the ``floors`` (recorded and
    robust), the config's ``budgets`` and, for a config with other servo settings, the
    ``robots`` tables by name (:data:`ROBOTS_TABLES`)."""
    rows = [("paper", CITATION.text(), ""), ("run", run_text(runs, budgets), "config"),
            ("verdicts", verdicts_text(claims, needing), "claims"),
            ("Table 2", table2_text(comparison, runs), "table-2-left"),
            ("floors", floors_text(floors), "baselines"),
            ("claims", claims_text(claims, needing), "claims"),
            ("untested", untested_text(runs, claims, needing), "claims-untested")]
    if robots is not None:
        servo = str(runs["servo"].iloc[0])
        robot = robots_text(*(robots[name] for name in ROBOTS_TABLES), claims, needing, servo)
        rows.append(("robot", robot, "robots"))
    return pd.DataFrame(rows, columns=list(ANSWER_COLUMNS))

