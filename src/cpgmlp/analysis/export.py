"""Writing the tables to a folder as CSV (tidy, full precision) and LaTeX (as in the paper)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pandas as pd

from cpgmlp.analysis.columns import CROSS, SUMMARY
from cpgmlp.analysis.labels import GROUPS, latex_column, latex_label, present
from cpgmlp.analysis.stats import METHOD_NAMES


def _cell(text: str, bold: bool) -> str:
    return rf"\textbf{{{text}}}" if bold else text


def table2_layout(cells: pd.DataFrame, table: str, digits: int = 2) -> pd.DataFrame:
    """One half of :func:`table2` as typeset: per group a median row and an architecture row.

    Bold cells are wrapped in ``\\textbf{}``, a star is appended to a starred median; a missing
    cell is ``--``.
    """
    part = cells[cells["table"] == table]
    columns = list(dict.fromkeys(part["column"]))
    index = pd.MultiIndex.from_product([[g for g in GROUPS if g in set(part["group"])],
                                        ["median", "arch"]])
    layout = pd.DataFrame("--", index=index, columns=[latex_column(c) for c in columns])
    for cell in part.itertuples():
        header = latex_column(cell.column)
        value = _cell(f"{cell.value:.{digits}f}", cell.bold) + ("*" if cell.star else "")
        layout.loc[(cell.group, "median"), header] = value
        layout.loc[(cell.group, "arch"), header] = _cell(latex_label(cell.arch), cell.bold)
    return layout


def write_table(frame: pd.DataFrame, folder: str | Path, name: str,
                latex: pd.DataFrame | None = None, **to_latex: Any) -> list[Path]:
    """``<folder>/<name>.csv`` from ``frame`` and ``<name>.tex`` from ``latex`` (default: the
    frame itself, escaped, without index), both in the paper's names (:func:`present`);
    ``to_latex`` options go to ``DataFrame.to_latex``."""
    frame = present(frame)
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    csv, tex = folder / f"{name}.csv", folder / f"{name}.tex"
    frame.to_csv(csv, index=False)
    if latex is None:
        defaults = {"index": False, "escape": True, "float_format": "%.3g"}
        latex, to_latex = frame, {**defaults, **to_latex}
    tex.write_text(latex.to_latex(**to_latex))
    return [csv, tex]


def write_tables(cells: pd.DataFrame, tests: pd.DataFrame, folder: str | Path,
                 comparison: pd.DataFrame | None = None) -> list[Path]:
    """Table 2's two halves, the tests and (if given) the paper comparison, as CSV and LaTeX."""
    methods = ", ".join(METHOD_NAMES[method] for method in tests["method"].unique())
    captions = {
        SUMMARY: "Champion architecture per group (median over seeds); bold: best group; *: "
                 f"better than both other groups, two-sided Mann--Whitney U ({methods}), "
                 r"Bonferroni-corrected $p \le 0.05$.",
        CROSS: r"Cross-performance: column A/B is metric A of the runs trained on B.",
    }
    paths = []
    for table, caption in captions.items():
        layout = table2_layout(cells, table)
        paths += write_table(cells[cells["table"] == table], folder, f"table2_{table}",
                             latex=layout, escape=False, caption=caption)
    paths += write_table(tests, folder, "tests")
    if comparison is not None:
        paths += write_table(comparison, folder, "paper_comparison")
    return paths
