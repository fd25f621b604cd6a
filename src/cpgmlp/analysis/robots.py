"""Which verdicts depend on the robot: the paper's nine champion cells and its claims on each
servo setting (docs/methods.md §11.5).

The paper's servo constants are not recorded (§1.5), so the study's robot is a stand-in chosen by
the servo identification (§11). The same nine champion cells of Table 2 (each group's champion
on R_s, R_g and R_k) are therefore trained on other documented settings too, and here every cell
is set against the paper's on each setting (:func:`cell_fits`, the rule of
:mod:`cpgmlp.analysis.reproduction`: our median over the paper's with both medians' sampling
spread, each cell its own spread), each setting gets an outcome named for what it is
(:func:`setting_outcomes`), and every claim's verdict is read side by side across the settings
(:func:`claims_by_setting`). Groups are compared within one setting only: a claim is decided on
each setting's runs alone, and only the verdicts are set side by side.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import pandas as pd

from cpgmlp.analysis import untrained
from cpgmlp.analysis.aggregate import flagged, robust_view
from cpgmlp.analysis.claims import CLAIMS, FAILS, HOLDS, Cells, cell_pairs
from cpgmlp.analysis.columns import PERFORMANCE_COLUMNS
from cpgmlp.analysis.formats import span
from cpgmlp.analysis.labels import GROUPS, paper_label
from cpgmlp.analysis.paper import paper_table2
from cpgmlp.analysis.reproduction import ABOVE, BELOW, FIT_FIELDS, against_paper

NUMBERS = ("recorded", "robust")
"""The two numbers of a champion: its recorded metric (the paper's protocol) and its robust value
(docs/methods.md §10.4)."""
CONSISTENT, INCONSISTENT, INCOMPLETE = "consistent", "inconsistent", "incomplete"
SAME, DEPENDS, OPEN = ("the same on every setting", "depends on the robot",
                       "not decided on every setting")
"""How a claim's verdicts read across the settings (:func:`across_settings`)."""
DECIDED = (HOLDS, FAILS)
"""The verdicts that decide a claim; the others (not shown, not decidable, not comparable) say
what the runs of a setting could not show."""


def nine_cells() -> pd.DataFrame:
    """The paper's champion cells of Table 2's R columns: ``group, column, arch`` (paper
    label), ``metric`` and ``paper`` (its median), one row per (group, R column)."""
    paper = paper_table2()
    metric = {column.name: column.metric for column in PERFORMANCE_COLUMNS}
    cells = paper[(paper["table"] == "summary") & paper["column"].isin(metric)
                  & paper["group"].isin(GROUPS)]
    return pd.DataFrame({"group": cells["group"], "column": cells["column"],
                         "arch": cells["arch"], "metric": cells["column"].map(metric),
                         "paper": cells["value"].astype(float)}).reset_index(drop=True)


def in_cell(runs: pd.DataFrame, cell: Any) -> pd.Series:
    """Which of ``runs`` belong to ``cell`` (a row of :func:`nine_cells`): its group's runs of
    the paper's champion architecture, trained on the column's reward."""
    return ((runs["group"] == cell.group) & (runs["reward"] == cell.metric)
            & (runs["arch"].map(paper_label) == cell.arch))


def cell_fits(runs: pd.DataFrame) -> pd.DataFrame:
    """Per servo setting of ``runs``, number (:data:`NUMBERS`) and nine cell, the cell's runs
    (:func:`in_cell`) against the paper's median: ``servo, number, group, column, arch, n,
    flagged`` (how many of the n have a champion flagged by the physics checks), ``median,
    paper`` and the fields of :func:`~cpgmlp.analysis.reproduction.against_paper`."""
    views = {"recorded": runs, "robust": robust_view(runs)}
    rows = []
    for servo in dict.fromkeys(runs["servo"]):
        for number, view in views.items():
            for cell in nine_cells().itertuples(index=False):
                chosen = view[(view["servo"] == servo) & in_cell(view, cell)]
                values = chosen[cell.metric].dropna()
                fit = against_paper(values.to_numpy(), cell.paper)
                rows.append({"servo": servo, "number": number, "group": cell.group,
                             "column": cell.column, "arch": cell.arch, "n": len(values),
                             "flagged": int(flagged(chosen.loc[values.index]).sum()),
                             "median": float(values.median()) if len(values) else float("nan"),
                             "paper": cell.paper, **fit})
    return pd.DataFrame(rows, columns=["servo", "number", "group", "column", "arch", "n",
                                       "flagged", "median", "paper", *FIT_FIELDS])


def family_verdict(cells: pd.DataFrame) -> str:
    """A group's three cells on one setting: :data:`INCONSISTENT` if a cell lies below or above
    the paper's, else :data:`INCOMPLETE` if a cell has too few runs for an interval, else
    :data:`CONSISTENT` (every interval holds ×1)."""
    if cells["fit"].isin([BELOW, ABOVE]).any():
        return INCONSISTENT
    return INCOMPLETE if cells["low"].isna().any() else CONSISTENT


def outcome(families: Mapping[str, str]) -> str:
    """A setting's outcome named for what it is, from its groups' :func:`family_verdict`."""
    fitting = [group for group, verdict in families.items() if verdict == CONSISTENT]
    open_ = [group for group, verdict in families.items() if verdict == INCOMPLETE]
    if len(fitting) == len(families):
        return "consistent with every group's cells of the paper"
    if fitting:
        return (f"consistent with the paper's {' and '.join(fitting)} cells only: a stand-in, "
                "not the paper's robot")
    if open_:
        return (f"consistent with no group's cells so far; {' and '.join(open_)} "
                f"{'needs' if len(open_) == 1 else 'need'} more runs")
    return "consistent with none of the paper's groups"


def setting_outcomes(fits: pd.DataFrame) -> pd.DataFrame:
    """Per servo setting and number: each group's :func:`family_verdict`, how many of the nine
    cells hold ×1 in their interval, which lie below or above, and the :func:`outcome`."""
    rows = []
    for (servo, number), cells in fits.groupby(["servo", "number"], sort=False):
        families = {group: family_verdict(cells[cells["group"] == group]) for group in GROUPS}
        off = cells[cells["fit"].isin([BELOW, ABOVE])]
        rows.append({"servo": servo, "number": number, **families,
                     "cells holding ×1": int((~cells["fit"].isin([BELOW, ABOVE])
                                              & cells["low"].notna()).sum()),
                     "cells off": ", ".join(f"{row.group} {row.column} {row.fit}"
                                            for row in off.itertuples()) or "none",
                     "outcome": outcome(families)})
    return pd.DataFrame(rows)


def setting_floors(runs: pd.DataFrame, baselines: pd.DataFrame) -> pd.DataFrame:
    """Per servo setting of ``runs`` and number, the nine cells against the robot standing still
    and under random actions on that setting (``baselines``,
    :func:`cpgmlp.analysis.untrained.floors`): ``servo, number`` and
    :data:`~cpgmlp.analysis.untrained.FLOOR_COLUMNS`, the R columns only. A group is compared
    with its floor before it is compared with another."""
    r_columns = [column.name for column in PERFORMANCE_COLUMNS]
    frames = []
    for servo in dict.fromkeys(runs["servo"]):
        on = runs[runs["servo"] == servo]
        for number, view in (("recorded", on), ("robust", robust_view(on))):
            cells = untrained.floors(view, baselines)
            frames.append(cells[cells["column"].isin(r_columns)].assign(servo=servo,
                                                                          number=number))
    return pd.concat(frames, ignore_index=True)[["servo", "number", *untrained.FLOOR_COLUMNS]]


SEED_KEYS = ("group", "reward", "arch", "seed")
"""What makes two settings' runs the same seed of the same cell."""


def on_shared_seeds(runs: pd.DataFrame, servo: str, other: str) -> pd.DataFrame:
    """The runs of settings ``servo`` and ``other`` whose cell and seed (:data:`SEED_KEYS`) the
    other setting has run too: the two settings on the same seeds of every cell."""
    keys = list(SEED_KEYS)
    ours, theirs = (runs[runs["servo"] == setting] for setting in (servo, other))
    shared = ours[keys].merge(theirs[keys]).drop_duplicates()
    return pd.concat([frame.merge(shared, on=keys) for frame in (ours, theirs)],
                     ignore_index=True)


def paired_outcomes(runs: pd.DataFrame, study_servo: str) -> pd.DataFrame:
    """The study's setting against each other setting of ``runs`` on the seeds both have run
    (:func:`on_shared_seeds`), so that neither holds ×1 more easily for having fewer runs, and
    without the study's fitted runs (those that chose its setting, docs/methods.md §11.3):
    ``versus`` (the other setting), ``runs a cell`` (fewest–most over the nine cells) and the
    columns of :func:`setting_outcomes`, a row per setting and number."""
    fresh = runs[~((runs["servo"] == study_servo) & runs["fitted"].eq(True))]
    frames = []
    for other in dict.fromkeys(runs["servo"]):
        if other == study_servo:
            continue
        fits = cell_fits(on_shared_seeds(fresh, study_servo, other))
        spans = fits.groupby(["servo", "number"], sort=False)["n"].agg(span)
        outcomes = setting_outcomes(fits)
        outcomes.insert(0, "versus", other)
        outcomes.insert(3, "runs a cell", [spans[key] for key in
                                           zip(outcomes["servo"], outcomes["number"],
                                               strict=True)])
        frames.append(outcomes)
    return pd.concat(frames, ignore_index=True)


def across_settings(verdicts: Mapping[str, str]) -> str:
    """One claim's verdicts by setting read together: :data:`SAME` with the verdict when every
    setting gives the same one; :data:`DEPENDS` when one setting decides that the claim holds
    and another that it does not; otherwise :data:`OPEN` (a setting whose runs decide nothing
    neither confirms nor contradicts one that does). The last two list the verdicts with their
    settings: ``depends on the robot: holds on s1, s3; does not hold on s2``."""
    settings_of: dict[str, list[str]] = {}
    for servo, verdict in verdicts.items():
        settings_of.setdefault(verdict, []).append(servo)
    if len(settings_of) == 1:
        return f"{SAME}: {next(iter(settings_of))}"
    label = DEPENDS if set(DECIDED) <= settings_of.keys() else OPEN
    return f"{label}: " + "; ".join(f"{verdict} on {', '.join(servos)}"
                                    for verdict, servos in settings_of.items())


def split_readings(read: pd.Series) -> pd.DataFrame:
    """The readings ``read`` (values of :func:`across_settings`) split, on ``read``'s index,
    into ``reading`` (:data:`SAME`, :data:`DEPENDS` or :data:`OPEN`) and ``verdicts`` (the
    verdicts it names: ``holds on s1, s3; does not hold on s2``)."""
    parts = read.astype(str).str.partition(": ").reindex(columns=[0, 1, 2])  # empty: no columns
    return pd.DataFrame({"reading": parts[0], "verdicts": parts[2]}, index=read.index)


def reading_counts(read: pd.Series) -> dict[str, int]:
    """How many of the readings ``read`` (values of :func:`across_settings`) are each of
    :data:`SAME`, :data:`DEPENDS` and :data:`OPEN`."""
    labels = split_readings(read)["reading"].value_counts()
    return {label: int(labels.get(label, 0)) for label in (SAME, DEPENDS, OPEN)}


UNLEARNED = "resting on cells not shown to learn (robust)"
"""The column of :func:`claims_by_setting` naming, per setting, the R cells a claim rests on
not shown to learn there."""


def unlearned_cells(cells: Cells, floors: pd.DataFrame) -> str:
    """Of the Table 2 ``cells`` a claim rests on, the R cells not shown to learn on each setting
    of ``floors`` (:func:`setting_floors`, robust): ``legacy: PPO/MLP R_g; early: ...``, ""
    if none."""
    unlearned = untrained.not_shown_to_learn(floors[floors["number"] == "robust"],
                                             cell_pairs(cells))
    return "; ".join(f"{servo}: {', '.join(part['group'] + ' ' + part['column'])}"
                     for servo, part in unlearned.groupby("servo", sort=False))


def claims_by_setting(tables: Mapping[str, pd.DataFrame], verdicts: Sequence[tuple[str, str]],
                      floors: pd.DataFrame | None = None) -> pd.DataFrame:
    """Every claim's verdict on each setting: ``tables`` maps a servo setting to its claims
    table, ``verdicts`` names the verdict columns to read (label, column), e.g. ("recorded",
    "verdict"). One row per claim: ``id, statement``, a column ``<setting> <label>`` per
    setting and verdict, ``on every setting (<label>)``, the verdicts read together
    (:func:`across_settings`), one per label, and, given each setting's ``floors``
    (:func:`setting_floors`), :data:`UNLEARNED` (:func:`unlearned_cells`)."""
    settings = list(tables)
    first = tables[settings[0]].set_index("id")
    frame = pd.DataFrame({"id": first.index, "statement": first["statement"].to_numpy()})
    for label, column in verdicts:
        columns = {servo: f"{servo} {label}" for servo in settings}
        for servo in settings:
            frame[columns[servo]] = frame["id"].map(tables[servo].set_index("id")[column])
        frame[f"on every setting ({label})"] = [
            across_settings({servo: row[columns[servo]] for servo in settings})
            for _, row in frame.iterrows()]
    if floors is not None:
        cells = {claim.id: claim.cells for claim in CLAIMS}
        frame[UNLEARNED] = frame["id"].map(lambda claim: unlearned_cells(cells[claim], floors))
    return frame
