"""The servo identification as the report states it (docs/methods.md §11): the screen of settings
with one verdict word per setting and the seeds behind it, and the identification in three
sentences (why, what was tried, the outcome), from :func:`~cpgmlp.analysis.calibration.
identification`'s tables. :func:`identify_servo` computes the identification once, the stats rule
writes its tables, and the report and the README read them back (:func:`read_identification`).

Per setting the verdict is the rule's (``consistent``, ``rejected``, ``incomplete``); each
family's column says which of its cells reject it and how (``below`` or ``above`` the paper's
median, ``flagged`` by the physics checks, ``not positive``), and ``flagged champions`` counts
the runs whose champion fails a physics check, so that no column contradicts the verdict.
"""

from __future__ import annotations

from dataclasses import asdict
from pathlib import Path
from typing import NamedTuple

import pandas as pd

from cpgmlp.analysis.calibration import (
    FAMILIES,
    SCREEN,
    Outcome,
    cell_report,
    identification,
    paper_cells,
)
from cpgmlp.analysis.formats import markdown_table

SCREEN_COLUMNS = ("servo", "kp", "kv", "armature", "cells", "seeds a cell", *FAMILIES,
                  "flagged champions", *(f"loglik {family}" for family in FAMILIES), "loglik",
                  "verdict")
"""The screen's columns: per setting its constants, the cells run and their seeds, each
family's word, the flagged champions, the log-likelihoods and the setting's verdict."""


def _cell_word(cell: pd.Series) -> str:
    """How a cell rejects its setting: ``R_g below``, ``R_s flagged``, ``R_s not positive``."""
    if cell["verdict"] == "rejected":
        return f"{cell['column']} {'below' if cell['log_ratio'] < 0 else 'above'}"
    return f"{cell['column']} {cell['verdict']}"


def _seeds(n: pd.Series) -> str:
    """``1`` or ``1–3``: the seeds of a setting's cells."""
    low, high = int(n.min()), int(n.max())
    return f"{low}" if low == high else f"{low}–{high}"


def screen_table(tested: pd.DataFrame, settings: pd.DataFrame) -> pd.DataFrame:
    """One row per setting of ``settings`` (:func:`~cpgmlp.analysis.calibration.setting_table`)
    with the words of ``tested`` (:func:`~cpgmlp.analysis.calibration.cell_tests`), columns
    :data:`SCREEN_COLUMNS`."""
    rows = []
    for _, setting in settings.iterrows():
        own = tested[tested["servo"] == setting["servo"]]
        row = {**setting[["servo", "kp", "kv", "armature", "cells"]],
               "seeds a cell": _seeds(own["n"]) if len(own) else "–"}
        for family in FAMILIES:
            cells = own[own["group"] == family]
            bad = cells[cells["verdict"] != "consistent"]
            expected = sum(group == family for group, _ in paper_cells())
            row[family] = ("rejected: " + ", ".join(_cell_word(cell) for _, cell in bad.iterrows())
                           if len(bad) else "not run" if cells.empty
                           else "consistent" if len(cells) == expected
                           else f"incomplete ({len(cells)} of {expected} cells)")
            row[f"loglik {family}"] = setting[f"loglik {family}"]
        row["flagged champions"] = f"{int(own['flagged'].sum())} of {int(own['n'].sum())}"
        row["loglik"], row["verdict"] = setting["loglik"], setting["verdict"]
        rows.append(row)
    return pd.DataFrame(rows, columns=list(SCREEN_COLUMNS))


def _names(servos: list[str], left: set[str]) -> str:
    """``legacy and early``, or ``the other 6 corners`` when ``servos`` are every corner of the
    screen in ``left``."""
    if len(servos) > 2 and set(servos) == left:
        return f"the other {len(servos)} corners"
    return " and ".join([", ".join(servos[:-1]), servos[-1]]) if len(servos) > 1 else servos[0]


def _grouped(screen: pd.DataFrame) -> str:
    """The settings by seeds and cells run, most seeds first: ``3 seeds a cell on legacy and
    early, 1 seed a cell on the other 6 corners, 1 seed on 2 of 5 cells on optuna``."""
    run = screen[screen["seeds a cell"] != "–"]
    left = set(run["servo"]) & set(SCREEN)
    parts = []
    keys = sorted(dict.fromkeys(zip(run["seeds a cell"], run["cells"], strict=True)),
                  key=lambda key: (-int(key[0].split("–")[-1]), key[1] != run["cells"].max()))
    for seeds, cells in keys:
        part = run[(run["seeds a cell"] == seeds) & (run["cells"] == cells)]
        servos = list(part["servo"])
        noun = "seed" if seeds == "1" else "seeds"
        done, total = cells.split(" of ")
        where = f"{noun} a cell" if done == total else f"{noun} on {done} of {total} cells"
        parts.append(f"{seeds} {where} on {_names(servos, left)}")
        left -= set(servos)
    return ", ".join(parts)


def _family_words(word: str) -> str:
    """A family's screen word in a sentence: ``rejected: R_g below`` → ``rejected (R_g
    below)``."""
    verdict, _, cells = word.partition(": ")
    return f"{verdict} ({cells})" if cells else verdict


def brief(screen: pd.DataFrame, outcome: Outcome) -> tuple[str, str, str]:
    """The identification in three sentences: why it was needed, what was tried, the outcome
    (``screen``: :func:`screen_table`; ``outcome``: the rule's)."""
    why = ("The paper does not record the servo constants (kp, kv, armature) behind its numbers, "
           "and the documented ones change them by large factors (docs/methods.md §1.5), so the "
           "study first chose its one robot by a servo identification (docs/methods.md §11).")
    corners = sum(servo in SCREEN for servo in screen["servo"])
    others = [servo for servo in screen["servo"] if servo not in SCREEN]
    tried = (f"CMA-ES at the paper's budget trained the paper's {len(paper_cells())} CMA-ES "
             f"champion cells on {len(screen)} servo settings, the {corners} corners of the "
             "documented constants (kp 4 or 5, kv 0.05 or 0.5, armature 0.002 or 0.1)"
             + (f" and {', '.join(others)}" if others else "")
             + f", with {_grouped(screen)}, and tested each cell against the paper's median.")
    counts = screen["verdict"].value_counts()
    tally = ", ".join(f"{counts[word]} {word}" for word in ("consistent", "rejected",
                                                             "incomplete") if word in counts)
    study = screen.set_index("servo").loc[outcome.study_servo]
    seeds = f"{study['seeds a cell']} seed{'' if study['seeds a cell'] == '1' else 's'} a cell"
    words = " and ".join(f"its {family} cells {_family_words(study[family])}"
                         for family in FAMILIES)
    result = (f"Outcome: {outcome.status} (of the {len(screen)} settings, {tally}); the study "
              f"runs on {outcome.study_servo}, with {words}, on {seeds} "
              f"({study['flagged champions']} champions flagged).")
    return why, tried, result


class Identification(NamedTuple):
    """The servo identification as its tables hold it: the screen (:func:`screen_table`), each
    setting's cells against the paper's (:func:`~cpgmlp.analysis.calibration.cell_report`), the
    rule's per-setting table and its outcome."""

    screen: pd.DataFrame
    cells: pd.DataFrame
    settings: pd.DataFrame
    outcome: Outcome

    def tables(self) -> dict[str, pd.DataFrame]:
        """Its tables by artefact name (:data:`TABLES`), the outcome a one-row table."""
        frames = {**self._asdict(), "outcome": pd.DataFrame([asdict(self.outcome)])}
        return {TABLES[field]: frame for field, frame in frames.items()}


TABLES = {"screen": "calibration_screen", "cells": "calibration_cells",
          "settings": "calibration_settings", "outcome": "calibration_outcome"}
"""The artefact (:mod:`cpgmlp.report.artefacts`) of each table of an :class:`Identification`."""
_TEXT = {"calibration_screen": ["seeds a cell"], "calibration_cells": ["ours (per seed)"],
         "calibration_outcome": list(Outcome.__dataclass_fields__)}
"""The columns read back as text, whose values may look like numbers (``1``, ``0.48``)."""


def identify_servo(runs: pd.DataFrame) -> Identification:
    """The :class:`Identification` of the calibration ``runs``: the one place it is computed
    (the stats rule writes its tables, which the report and the README read back)."""
    tested, settings, outcome = identification(runs)
    return Identification(screen_table(tested, settings), cell_report(tested),
                          settings.drop(columns=["CMA/CPG cells run", "CMA/CPG plausible"]),
                          outcome)


def read_identification(tables_dir: str | Path) -> Identification:
    """The :class:`Identification` whose tables (:meth:`Identification.tables`) are in
    ``tables_dir``."""
    frames = {field: pd.read_csv(Path(tables_dir) / f"{name}.csv",
                                 dtype=dict.fromkeys(_TEXT.get(name, []), str))
              for field, name in TABLES.items()}
    outcome = Outcome(**frames.pop("outcome").iloc[0].to_dict())
    return Identification(**frames, outcome=outcome)


def markdown(identified: Identification) -> str:
    """The identification as ``cpgmlp calibration`` prints it and docs/results.md shows it: the
    per-cell tests, the per-setting table and the outcome, in Markdown."""
    outcome = identified.outcome
    outcome_line = (f"Outcome: **{outcome.status}**; the study's servo setting: "
                    f"**{outcome.study_servo}**. {outcome.reason[0].upper()}{outcome.reason[1:]}.")
    return "\n\n".join([markdown_table(identified.cells), markdown_table(identified.settings),
                         outcome_line])
