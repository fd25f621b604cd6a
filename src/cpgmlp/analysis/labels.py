"""Names used across the analysis: groups, sub-groups, architecture order and paper labels.

Project names (``cpg-4``, ``mlp-2-8``) are the data's; the paper's labels (``c4``, ``m2_8``, the
spelling of its Table 2; :func:`cpgmlp.training.conditions.paper_label`) are for presentation only,
and
:func:`present` puts a table in them.
"""

from __future__ import annotations

import re

import pandas as pd

from cpgmlp.controllers import architecture
from cpgmlp.training.conditions import BEYOND_PAPER, paper_label

GROUPS = ("CMA/CPG", "CMA/MLP", "PPO/MLP")
"""The three trainer/controller groups, in the paper's order."""
SUBGROUPS = ("CC", "CM0", "CM1", "CM2", "PM0", "PM1", "PM2")
"""Colour sub-groups: CPGs, then MLPs by trainer and depth."""
BEYOND_GROUPS = tuple(dict.fromkeys(condition.group for condition in BEYOND_PAPER))
"""The groups beyond the paper (:data:`cpgmlp.training.conditions.BEYOND_PAPER`): never in the
paper's
tests, champions or Table 2, shown apart and marked."""
BEYOND_SUBGROUPS = tuple(dict.fromkeys(condition.subgroup for condition in BEYOND_PAPER
                                       if condition.subgroup not in SUBGROUPS))
ALL_GROUPS = GROUPS + BEYOND_GROUPS
ALL_SUBGROUPS = SUBGROUPS + BEYOND_SUBGROUPS
RANDOM_EPISODES = 10
"""Episodes of random actions whose median is the random baseline
(:mod:`cpgmlp.evaluation.baselines`)."""
STILL = "still (zero actions)"
"""The baseline of a robot holding its spawn pose."""
RANDOM = f"random actions (median of {RANDOM_EPISODES})"
"""The baseline of a robot driven by random actions."""
REWARD_SUFFIX = {"speed": "s", "gym": "g", "kernels": "k"}
"""The paper's subscript of each reward: R_s, R_g, R_k."""

def arch_key(arch: str) -> tuple[int, int, int]:
    """Sort key of an architecture: CPGs by neighbourhood, then MLPs by depth and width."""
    return architecture(arch).sort_key


def latex_label(arch: str) -> str:
    """The paper's label typeset as in its Table 2: ``c$_{4}$``, ``m$^{2}_{8}$``."""
    family, first, second = arch_key(arch)
    return f"c$_{{{first}}}$" if family == 0 else f"m$^{{{first}}}_{{{second}}}$"


def latex_column(name: str) -> str:
    """A Table 2 column name in math mode: ``R_s`` → ``$R_s$``, ``Rs/Rg`` → ``$R_s/R_g$``."""
    return "$" + re.sub(r"([RI])_?([sgk])", r"\1_\2", name) + "$"


ARCH_COLUMNS = ("arch", "arch_a", "arch_b", "arch_ours", "arch_paper")
"""Columns of the analysis tables that hold an architecture."""
_PAPER_LABEL = re.compile(r"c\d+|m\d+_\d+")


def display_label(arch: str) -> str:
    """:func:`paper_label` of a project name; a paper label (or a missing value) unchanged."""
    if not isinstance(arch, str) or _PAPER_LABEL.fullmatch(arch):
        return arch
    return paper_label(arch)


def present(frame: pd.DataFrame) -> pd.DataFrame:
    """A table in the paper's names, as the report and its CSV and LaTeX files show it: every
    architecture column as ``c6`` or ``m2_8``, and a ``condition`` column as group and label
    (``CMA/MLP m2_8``: the same width exists in both trainers)."""
    frame = frame.copy()
    for column in ARCH_COLUMNS:
        if column in frame.columns:
            frame[column] = frame[column].map(display_label)
    if {"condition", "group"} <= set(frame.columns):
        frame["condition"] = [f"{group} {display_label(condition.split('-', 1)[1])}"
                              if isinstance(condition, str) and "-" in condition else condition
                              for group, condition in zip(frame["group"], frame["condition"],
                                                          strict=True)]
    return frame
