"""The paper's Table 2 (packaged as ``cpgmlp/data/paper_table2.csv``) beside ours, cell by cell."""

from __future__ import annotations

import json
from importlib.resources import files

import pandas as pd

from cpgmlp.analysis.labels import paper_label

KEYS = ["table", "group", "column"]


def paper_table2() -> pd.DataFrame:
    """The paper's Table 2: ``table, group, column, value, arch`` (paper labels), ``bold, star``."""
    with files("cpgmlp").joinpath("data", "paper_table2.csv").open() as handle:
        paper = pd.read_csv(handle, dtype={"arch": str})
    return paper.astype({"bold": bool, "star": bool})


def paper_numbers() -> dict[str, list[float]]:
    """The paper's other numbers (packaged as ``cpgmlp/data/paper_numbers.json``), by name."""
    with files("cpgmlp").joinpath("data", "paper_numbers.json").open() as handle:
        return {name: entry["values"] for name, entry in json.load(handle).items()}


def compare_with_paper(ours: pd.DataFrame, paper: pd.DataFrame | None = None) -> pd.DataFrame:
    """Our :func:`table2` joined to every cell of the paper's, in the paper's order.

    Columns: ``table, group, column``, then ``value, arch, bold, star`` suffixed ``_ours`` and
    ``_paper`` (our architecture as a paper label), ``n_ours`` (our runs of the cell's
    architecture; 0 for a cell we lack, whose other values are NaN), ``flagged_ours`` (how many
    of them fail a physics check) and ``same_arch``.
    """
    paper = paper_table2() if paper is None else paper
    ours = ours.assign(arch=ours["arch"].map(paper_label))
    for name in ("n", "flagged"):
        if name not in ours:
            ours = ours.assign(**{name: pd.NA})
    joined = paper.merge(ours.rename(columns={"n": "n_ours", "flagged": "flagged_ours"}),
                         on=KEYS, how="left", suffixes=("_paper", "_ours"))
    joined["n_ours"] = joined["n_ours"].fillna(0).astype(int)
    joined["flagged_ours"] = joined["flagged_ours"].fillna(0).astype(int)
    joined["same_arch"] = joined["arch_ours"] == joined["arch_paper"]
    fields = [f"{name}_{side}" for side in ("ours", "paper")
              for name in ("value", "arch", "bold", "star")]
    return joined[[*KEYS, *fields, "n_ours", "flagged_ours", "same_arch"]]
