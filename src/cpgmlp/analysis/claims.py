"""The paper's quantitative claims (§4 Results, §5 Discussion and their footnotes) against our
evidence, each with a verdict computed from the analysis tables (docs/methods.md §7.8).

A verdict says no more than its test allows:

- "holds": the test shows what the claim says (a difference significant in the claimed
  direction; for a claim of *no* difference, every pair's interval of Â12 inside the
  equivalence margin :data:`EQUIVALENCE`; for a stated gain, the interval of our gain less the
  paper's own sampling error (:func:`gain_interval`) inside the paper's value ±
  :data:`GAIN_TOLERANCE`);
- "does not hold": the test shows the contrary (a significant difference against the claim, or
  a gain whose interval excludes the paper's band);
- "not shown": neither (p > 0.05 is absence of evidence, not evidence of absence), including a
  claim of no difference that the seeds could not show even on two identical samples;
- "not decidable": a group, column or architecture is missing, or the seeds are too few for any
  arrangement of them to reach the claim's level (:func:`min_p`: the smallest two-sided
  Mann–Whitney p by the method each test applies, Bonferroni-corrected over the column's pairs
  for a claim of significance, uncorrected for a claim on medians), or a verdict that rests on
  a bootstrap interval has fewer than :data:`~cpgmlp.analysis.uncertainty.MIN_BOOTSTRAP` runs
  in a group;
- "not comparable": the claim is on a scale set by the whole grid (Parameter Impact's min–max
  normalisation, the gait PCA) and the runs are not the paper's whole grid.

The verdicts are decided on the exact Mann–Whitney test where a test's pooled sample has no
ties and on the asymptotic one otherwise (:data:`~cpgmlp.analysis.stats.EXACT_IF_NO_TIES`).
Every claim names the Table 2 cells it rests on; its reason says which of them are not shown
to learn here (:func:`~cpgmlp.analysis.untrained.floors`), whatever the verdict.
``paper_tables`` says where the paper's own Table 2 contradicts a claim on champions, or has
another champion than its statement quotes. :func:`claim_table` decides every claim on the
recorded metrics and again on the robust values.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from functools import cache, partial
from math import ceil, comb, sqrt

import numpy as np
import pandas as pd
from scipy.stats import norm, rankdata, spearmanr

from cpgmlp.analysis import untrained
from cpgmlp.analysis.aggregate import robust_view
from cpgmlp.analysis.champions import champion_runs, champions
from cpgmlp.analysis.columns import (
    CROSS_COLUMNS,
    PERFORMANCE_COLUMNS,
    SUMMARY_COLUMNS,
    column_values,
)
from cpgmlp.analysis.diversity import GaitPCA
from cpgmlp.analysis.formats import number, p_value, percent
from cpgmlp.analysis.impact import is_whole_grid
from cpgmlp.analysis.labels import GROUPS, arch_key, paper_label
from cpgmlp.analysis.paper import paper_numbers, paper_table2
from cpgmlp.analysis.significance import group_tests
from cpgmlp.analysis.stats import EXACT, EXACT_IF_NO_TIES, applied_method
from cpgmlp.analysis.uncertainty import (
    CONFIDENCE,
    MIN_BOOTSTRAP,
    N_RESAMPLES,
    SEED,
    can_resample,
    interval,
    probability_of_improvement,
)
from cpgmlp.controllers import architecture
from cpgmlp.simulation.rewards import REWARDS
from cpgmlp.training.conditions import GRID

ALPHA = 0.05
"""Level of every claim that states none."""
LEVELS = (ALPHA, 0.01, 0.001)
"""The significance levels of the paper's claims, loosest first."""
HOLDS, FAILS, NOT_SHOWN, UNDECIDABLE, NOT_COMPARABLE = (
    "holds", "does not hold", "not shown", "not decidable", "not comparable")
VERDICTS = (HOLDS, FAILS, NOT_SHOWN, UNDECIDABLE, NOT_COMPARABLE)
EQUIVALENCE = (0.29, 0.71)
"""Equivalence margin of Vargha–Delaney Â12 for a claim of no difference: no large effect
(Vargha and Delaney's threshold 0.71, and its mirror)."""
EQUIVALENCE_CONFIDENCE = 1 - 2 * ALPHA
"""Confidence of the Â12 intervals against :data:`EQUIVALENCE`: two one-sided tests at
:data:`ALPHA`."""
CLAIM_COLUMNS = ("id", "section", "statement", "evidence", "verdict", "reason", "paper_tables")
"""One row per claim: the paper's ``statement`` and its ``section``, our ``evidence`` (what we
compute, with the numbers), the ``verdict`` and its ``reason`` (always unless it holds; for
a count of significant columns or comparisons, also when it holds; and for every verdict the
cells the claim rests on not shown to learn here), and ``paper_tables``: where the paper's own
Table 2 contradicts the claim or has another champion than the statement quotes, else ""."""
ROBUST_VERDICT, ROBUST_REASON, ROBUST_EVIDENCE = "robust verdict", "robust reason", \
    "robust evidence"
"""The columns :func:`claim_table` adds: the verdict, its reason and the evidence on the robust
values."""
PCA_TOLERANCE = 0.05
"""Absolute tolerance on each explained variance ratio (5 percentage points)."""
GAIN_TOLERANCE = 0.10
"""Absolute tolerance on a relative gain the paper states (10 percentage points)."""
PAPER_SEEDS = 10
"""The seeds of each of the paper's cells."""
OFTEN = 0.25
""""Often": in at least a quarter of the comparisons."""
CPG, CMA_MLP, PPO_MLP = GROUPS
BY_NAME = {column.name: column for column in (*SUMMARY_COLUMNS, *CROSS_COLUMNS)}
R_COLUMNS = tuple(column.name for column in PERFORMANCE_COLUMNS)
R_OF = {column.trained_on: column.name for column in PERFORMANCE_COLUMNS}
"""The R column of each reward: ``speed`` → ``R_s``."""
CROSS_NAMES = tuple(column.name for column in CROSS_COLUMNS)
Cells = tuple[tuple[str, tuple[str, ...]], ...]
"""Table 2 cells: (column, groups) pairs."""


def cell_pairs(cells: Cells) -> list[tuple[str, str]]:
    """``cells`` one (column, group) pair a cell: ``(("R_s", (CPG, PPO)),)`` →
    ``[("R_s", CPG), ("R_s", PPO)]``."""
    return [(name, group) for name, groups in cells for group in groups]


def verdict_counts(verdicts: pd.Series) -> str:
    """How many claims have each verdict, in the order of ``VERDICTS``: ``"holds: 6, does not
    hold: 2, …"``; a verdict no claim has is left out."""
    counts = verdicts.value_counts()
    return ", ".join(f"{verdict}: {counts[verdict]}" for verdict in VERDICTS if verdict in counts)


def min_p(n_a: int, n_b: int, method: str = "asymptotic", pairs: int = 1) -> float:
    """The smallest two-sided Mann–Whitney p of ``n_a`` against ``n_b`` values (one sample
    wholly above the other, no ties; ``method`` as :func:`~cpgmlp.analysis.stats.mann_whitney`,
    so exact for "exact-if-no-ties"), times ``pairs`` (Bonferroni), capped at 1."""
    if min(n_a, n_b) == 0:
        return 1.0
    if method in (EXACT, EXACT_IF_NO_TIES):
        p = 2 / comb(n_a + n_b, n_a)
    else:
        z = (n_a * n_b / 2 - 0.5) / sqrt(n_a * n_b * (n_a + n_b + 1) / 12)
        p = 2 * norm.sf(z)
    return min(1.0, p * pairs)


@dataclass(frozen=True)
class Evidence:
    """The analysis tables a verdict reads: the runs (with :func:`add_impact`'s columns), the
    tests of :func:`group_tests` over every column a claim tests, the gait PCA if made, the
    floors of :func:`~cpgmlp.analysis.untrained.floors` if made, and the Mann–Whitney
    ``method`` the tests were asked for (it also decides the comparisons no test row holds:
    a champion against its group's other architectures)."""

    runs: pd.DataFrame
    tests: pd.DataFrame
    pca: GaitPCA | None = None
    floors: pd.DataFrame | None = None
    method: str = EXACT_IF_NO_TIES

    def cells(self, name: str) -> pd.DataFrame:
        """Each group's champion of column ``name``: ``arch, median, n`` indexed by group."""
        return champions(self.runs, BY_NAME[name]).set_index("group")

    def test(self, name: str, group_a: str, group_b: str) -> pd.Series | None:
        """The test of column ``name`` between two groups (either order), if made."""
        tests = self.tests[self.tests["column"] == name]
        pair = tests[tests["group_a"].isin([group_a, group_b])
                     & tests["group_b"].isin([group_a, group_b])]
        return pair.iloc[0] if len(pair) else None

    def pairs(self, name: str) -> int:
        """The number of pairs tested in column ``name`` (its Bonferroni factor)."""
        return int((self.tests["column"] == name).sum())

    def unlearned(self, cells: Cells) -> str:
        """Each of ``cells`` not shown to learn here by the floors table, with its median and
        each floor it does not clear; "" if none (or no floors table)."""
        if self.floors is None:
            return ""
        rows = untrained.not_shown_to_learn(self.floors, cell_pairs(cells))
        return "; ".join(_unlearned_text(row) for _, row in rows.iterrows())


def _unlearned_text(row: pd.Series) -> str:
    """A floors row not shown to learn here: ``PPO/MLP not shown to learn here on R_k: median 5.15,
    standing still 5.02, p = 0.13``."""
    floors = [f"{label} {number(row[key])}, p = {p_value(row[f'p_{key}'])}"
              for key, label in (("still", "standing still"), ("random", "random actions"))
              if row[f"p_{key}"] > untrained.FLOOR_LEVEL]
    return (f"{row['group']} not shown to learn here on {row['column']}: median "
            f"{number(row['median'])}, " + " and ".join(floors))


@dataclass(frozen=True)
class Finding:
    evidence: str
    verdict: str
    reason: str = ""


@dataclass(frozen=True)
class Claim:
    """A claim of the paper: ``statement`` (quote or paraphrase) in ``section``; ``decide``,
    which computes the finding from the evidence; ``cells``, the Table 2 cells it rests on;
    ``quoted``, the champions its statement names, as (column, group, architecture)."""

    id: str
    section: str
    statement: str
    decide: Callable[[Evidence], Finding]
    cells: Cells
    quoted: tuple[tuple[str, str, str], ...] = ()
    grid: tuple[tuple[str, str], ...] = ()
    """Beyond its champion cells, the (group, reward) pairs whose every architecture of the
    paper's grid the claim compares (its champion among them, or a trend over them)."""
    whole_grid: bool = False
    """Whether the claim needs the paper's whole grid (Parameter Impact's scale, the gait PCA)."""

    def needs(self) -> tuple[tuple[str, str], ...]:
        """The (reward, condition) pairs the claim is tested on as the paper states it, in the
        grid's order: the paper's champion of each of its cells, every condition of each pair of
        :attr:`grid`, or every condition of the whole grid."""
        champions = paper_champions()
        wanted = {(BY_NAME[name].trained_on, group, champions[name, group])
                  for name, group in cell_pairs(self.cells)}
        return tuple((reward, condition.name) for reward in REWARDS for condition in GRID
                     if self.whole_grid or (condition.group, reward) in self.grid
                     or (reward, condition.group, condition.arch) in wanted)

    def paper_tables(self, champions: Mapping[tuple[str, str], str]) -> str:
        """Where the paper's own Table 2 (its ``champions``, :func:`paper_champions`)
        contradicts the claim's rule on champions, and each champion the statement quotes that
        the table does not have; "" if neither."""
        contradicted = (self.decide.on_paper(champions)
                        if isinstance(self.decide, OnChampions) else "")
        misquoted = [f"the statement quotes {paper_label(arch)} for {group} {name}, the paper's "
                     f"Table 2 has {paper_label(champions[name, group])}"
                     for name, group, arch in self.quoted if champions[name, group] != arch]
        return "; ".join(filter(None, (contradicted, *misquoted)))


def _on(names: Sequence[str], groups: Sequence[str] = GROUPS) -> Cells:
    """The cells of ``groups`` in each column of ``names``."""
    return tuple((name, tuple(groups)) for name in names)


def paper_champions() -> dict[tuple[str, str], str]:
    """The champion of each (column, group) of the paper's Table 2, as a project name."""
    names = {(condition.group, condition.label): condition.arch for condition in GRID}
    return {(row.column, row.group): names[row.group, row.arch]
            for row in paper_table2().itertuples()}


def _undecidable(reason: str, evidence: str = "") -> Finding:
    return Finding(evidence, UNDECIDABLE, reason)


def _not_comparable(what: str) -> Finding:
    return Finding("", NOT_COMPARABLE, f"{what} is on the scale of the paper's whole grid "
                                       "(105 conditions x 10 seeds), which these runs are not")


def _verdict(evidence: str, holds: bool, reason: str) -> Finding:
    return Finding(evidence, HOLDS, "") if holds else Finding(evidence, FAILS, reason)


def _missing(cells: pd.DataFrame, groups: Sequence[str], name: str) -> str:
    absent = [group for group in groups if group not in cells.index]
    return f"no runs of {', '.join(absent)} for {name}" if absent else ""


def _too_few(n: Sequence[tuple[int, int, str]], pairs: int, level: float) -> str:
    """Why tests ``n`` (each one's sample sizes and the method it applies) cannot decide at
    ``level``, naming each that cannot reach it with its smallest p, or ""."""
    bounds = {test: min_p(*test, pairs) for test in dict.fromkeys(n)}
    short = {test: p for test, p in bounds.items() if p >= level}
    if not short:
        return ""
    methods = {method for _, _, method in short}
    sizes = " and ".join(f"{a} vs {b}" + (f" ({method})" if len(methods) > 1 else "")
                         for a, b, method in short)
    smallest = " and ".join(map(p_value, short.values()))
    correction = f"×{pairs} Bonferroni" if pairs > 1 else "uncorrected"
    how = f"{methods.pop()}, {correction}" if len(methods) == 1 else correction
    return (f"too few seeds: with n = {sizes} the smallest p possible ({how}) is {smallest}, "
            f"not below {level:g}")


def _too_few_to_resample(samples: dict[str, np.ndarray]) -> str:
    """Why ``samples`` (group: values) are too small for a bootstrap interval (the rule of
    :func:`~cpgmlp.analysis.uncertainty.can_resample`, which :func:`interval` applies), or ""."""
    short = {group: len(values) for group, values in samples.items()
             if not can_resample(values)}
    if not short:
        return ""
    sizes = " and ".join(f"{group} {n}" for group, n in short.items())
    return (f"too few seeds for a bootstrap interval: {sizes} runs, fewer than "
            f"{MIN_BOOTSTRAP}")


def _size(test: pd.Series) -> tuple[int, int, str]:
    """A test's sample sizes and the method it applied."""
    return int(test["n_a"]), int(test["n_b"]), str(test["method"])


def _sizes(tests: pd.DataFrame) -> list[tuple[int, int, str]]:
    return [_size(test) for _, test in tests.iterrows()]


def _test_text(test: pd.Series, first: str) -> str:
    """A test's corrected p and Vargha–Delaney Â12 of group ``first`` over the other group (the
    probability that a run of ``first`` beats one of the other, ties counting half)."""
    a12 = test["a12"] if test["group_a"] == first else 1 - test["a12"]
    return f"p_corr = {p_value(test['p_corrected'])}, Â12 = {number(a12)}"


def champion_values(runs: pd.DataFrame, column) -> dict[str, np.ndarray]:
    """Each group's champion runs' values of ``column``."""
    values = champion_runs(runs, column)
    return {group: frame["value"].to_numpy() for group, frame in values.groupby("group")}


def _cell_text(cells: pd.DataFrame, group: str) -> str:
    cell = cells.loc[group]
    return f"{group} {paper_label(cell['arch'])} {number(cell['median'])} (n={cell['n']})"


# ------------------------------------------------------------------------ tests between groups


def _inside_margin(bounds: tuple[float, float]) -> bool:
    low, high = bounds
    return EQUIVALENCE[0] <= low <= high <= EQUIVALENCE[1]


@cache
def identical_interval(n_a: int, n_b: int) -> tuple[float, float]:
    """The Â12 interval :func:`no_difference` gives two identical samples of ``n_a`` and
    ``n_b`` values (spread evenly over one range: Â12 = 0.5), the best case the seeds allow."""
    return interval([np.linspace(0, 1, n_a), np.linspace(0, 1, n_b)],
                    probability_of_improvement, EQUIVALENCE_CONFIDENCE)


def _cannot_show(bounds: dict[tuple[int, int], tuple[float, float]]) -> str:
    """Why seeds of sizes ``bounds`` (each with :func:`identical_interval`) cannot show an
    equivalence."""
    sizes = " and ".join(f"{a} vs {b}" for a, b in bounds)
    intervals = " and ".join(f"[{number(low)}, {number(high)}]" for low, high in bounds.values())
    some = "an Â12 interval" if len(bounds) == 1 else "Â12 intervals"
    return (f"no difference found; equivalence cannot be shown with n = {sizes} seeds (two "
            f"identical samples give {some} of {intervals}, the margin is "
            f"[{EQUIVALENCE[0]:g}, {EQUIVALENCE[1]:g}])")


def no_difference(name: str) -> Callable[[Evidence], Finding]:
    """No pair of groups differs in column ``name``: every pair's Â12 interval at
    :data:`EQUIVALENCE_CONFIDENCE` (two one-sided tests; all pairs at once by the
    intersection–union principle, which needs no correction) inside :data:`EQUIVALENCE`; not
    shown if even two identical samples of a pair's sizes would not be
    (:func:`identical_interval`); not decidable below :data:`MIN_BOOTSTRAP` runs a group."""
    def decide(ev: Evidence) -> Finding:
        if name.startswith("I_") and not is_whole_grid(ev.runs):
            return _not_comparable(f"Parameter Impact {name}")
        tests = ev.tests[ev.tests["column"] == name]
        missing = _missing(ev.cells(name), GROUPS, name)
        if missing:
            return _undecidable(missing)
        too_few = _too_few(_sizes(tests), len(tests), ALPHA)
        text = "; ".join(f"{t['group_a']} vs {t['group_b']}: {_test_text(t, t['group_a'])}"
                         for _, t in tests.iterrows())
        if too_few:
            return _undecidable(too_few, text)
        differ = tests[tests["p_corrected"] <= ALPHA]
        if len(differ):
            pairs = ", ".join(f"{t['group_a']} vs {t['group_b']}" for _, t in differ.iterrows())
            return Finding(text, FAILS, f"differ at corrected p ≤ {ALPHA:g}: {pairs}")
        samples = champion_values(ev.runs, BY_NAME[name])
        too_few = _too_few_to_resample(samples)
        if too_few:
            return _undecidable(too_few, text)
        tested = list(tests[["group_a", "group_b"]].itertuples(index=False, name=None))
        bounds = {(a, b): interval([samples[a], samples[b]], probability_of_improvement,
                                   EQUIVALENCE_CONFIDENCE) for a, b in tested}
        text += "; Â12 intervals ({:.1%}): {}".format(EQUIVALENCE_CONFIDENCE, ", ".join(
            f"{a} vs {b} [{number(low)}, {number(high)}]"
            for (a, b), (low, high) in bounds.items()))
        best = {(len(samples[a]), len(samples[b])): identical_interval(len(samples[a]),
                                                                       len(samples[b]))
                for a, b in tested}
        unreachable = {n: bound for n, bound in best.items() if not _inside_margin(bound)}
        if unreachable:
            return Finding(text, NOT_SHOWN, _cannot_show(unreachable))
        beyond = [f"{a} vs {b} [{number(low)}, {number(high)}]"
                  for (a, b), (low, high) in bounds.items() if not _inside_margin((low, high))]
        if not beyond:
            return Finding(text, HOLDS)
        return Finding(text, NOT_SHOWN, "no pair differs significantly, but Â12 intervals reach "
                                        f"beyond the equivalence margin {EQUIVALENCE}: "
                                        f"{', '.join(beyond)}")
    return decide


def ordered(name: str, relations: Sequence[tuple[str, str, float]]
            ) -> Callable[[Evidence], Finding]:
    """Each (lower, higher, level): the median of ``higher`` is above that of ``lower`` with
    corrected p below ``level`` in column ``name``; a relation significant the other way does
    not hold, one not significant is not shown."""
    def decide(ev: Evidence) -> Finding:
        if name.startswith("I_") and not is_whole_grid(ev.runs):
            return _not_comparable(f"Parameter Impact {name}")
        cells = ev.cells(name)
        missing = _missing(cells, sorted({g for r in relations for g in r[:2]}, key=GROUPS.index),
                           name)
        if missing:
            return _undecidable(missing)
        tests = [ev.test(name, low, high) for low, high, _ in relations]
        if any(test is None for test in tests):
            return _undecidable(f"the tests table lacks a pair of {name}")
        texts = "; ".join(f"{_cell_text(cells, low)} < {_cell_text(cells, high)}: "
                          f"{_test_text(test, low)}"
                          for (low, high, _), test in zip(relations, tests, strict=True))
        sizes_by_level: dict[float, list[tuple[int, int, str]]] = {}
        for (_, _, level), test in zip(relations, tests, strict=True):
            sizes_by_level.setdefault(level, []).append(_size(test))
        too_few = [_too_few(sizes, ev.pairs(name), level)
                   for level, sizes in sizes_by_level.items()]
        if any(too_few):
            return _undecidable("; ".join(reason for reason in too_few if reason), texts)
        against, unshown = [], []
        for (low, high, level), test in zip(relations, tests, strict=True):
            above = cells.loc[low, "median"] < cells.loc[high, "median"]
            if test["p_corrected"] >= level:
                unshown.append(f"{low} < {high} not significant at p < {level:g}")
            elif not above:
                against.append(f"{high} < {low} at p < {level:g}")
        if against:
            return Finding(texts, FAILS, "; ".join(against))
        if unshown:
            return Finding(texts, NOT_SHOWN, "; ".join(unshown))
        return Finding(texts, HOLDS)
    return decide


def cpg_often_better(ev: Evidence) -> Finding:
    """CMA/CPG significantly above an MLP group in at least :data:`OFTEN` of the comparisons
    (Parameter Impact columns only on the paper's whole grid); fewer is not shown."""
    names = [name for name in BY_NAME if ev.pairs(name)
             and (not name.startswith("I_") or is_whole_grid(ev.runs))]
    tests = ev.tests[ev.tests["column"].isin(names) & (ev.tests["group_a"] == CPG)]
    if tests.empty:
        return _undecidable("no tests of CMA/CPG against an MLP group")
    better = tests[(tests["p_corrected"] <= ALPHA) & (tests["a12"] > 0.5)]
    listed = "; ".join(f"{t['column']} vs {t['group_b']} ({_test_text(t, CPG)})"
                       for _, t in better.iterrows())
    text = (f"CMA/CPG above an MLP group at corrected p ≤ {ALPHA:g} in {len(better)} of "
            f"{len(tests)} comparisons over {len(names)} columns"
            + (f": {listed}" if listed else ""))
    pairs = max(ev.pairs(name) for name in names)
    too_few = _too_few(_sizes(tests), pairs, ALPHA)
    if too_few:
        return _undecidable(too_few, text)
    tally = (f"significant in {len(better)} of {len(tests)} comparisons, "
             f"{ceil(OFTEN * len(tests))} needed")
    return Finding(text, HOLDS if len(better) >= OFTEN * len(tests) else NOT_SHOWN, tally)


# ----------------------------------------------------------------------- medians of groups


Judge = Callable[[Evidence], tuple[str, str, str]]
"""From the evidence: (what we find, the verdict, its reason)."""


def _holds_if(holds: bool, reason: str) -> tuple[str, str]:
    return (HOLDS, "") if holds else (FAILS, reason)


def _separable(ev: Evidence, name: str, groups: Sequence[str]) -> str:
    """Why the medians of ``groups`` in column ``name`` decide no ordering (the tests between
    them could not reach significance, or were not made), or ""."""
    pairs = [(a, b) for i, a in enumerate(groups) for b in groups[i + 1:]]
    tests = [ev.test(name, a, b) for a, b in pairs]
    if any(test is None for test in tests):
        return f"the tests table lacks a pair of {name}"
    return _too_few([_size(test) for test in tests], ev.pairs(name), ALPHA)


def on_medians(columns: Sequence[tuple[str, Sequence[str]]], judge: Judge
               ) -> Callable[[Evidence], Finding]:
    """A claim on the champions of the groups of each (column, groups): not decidable if a
    group is missing or its seeds cannot reach a significant test, not comparable for a
    Parameter Impact column off the whole grid, else ``judge``'s verdict."""
    def decide(ev: Evidence) -> Finding:
        impact = [name for name, _ in columns if name.startswith("I_")]
        if impact and not is_whole_grid(ev.runs):
            return _not_comparable(f"Parameter Impact {', '.join(impact)}")
        for name, groups in columns:
            missing = _missing(ev.cells(name), groups, name)
            if missing:
                return _undecidable(missing)
        why = next(filter(None, (_separable(ev, name, groups) for name, groups in columns)), "")
        text, verdict, reason = judge(ev)
        return _undecidable(why, text) if why else Finding(text, verdict, reason)
    return decide


def _beats(ev: Evidence, name: str, winner: str, loser: str) -> bool:
    """Whether ``winner``'s champion median is above ``loser``'s in column ``name`` with a
    corrected p ≤ :data:`ALPHA`."""
    test = ev.test(name, winner, loser)
    cells = ev.cells(name)
    return (test is not None and test["p_corrected"] <= ALPHA
            and cells.loc[winner, "median"] > cells.loc[loser, "median"])


def _tally(wins: int, losses: int, total: int, least: int, what: str) -> tuple[str, str]:
    """The verdict of "at least ``least`` of ``total`` columns": ``wins`` significant for the
    claim, ``losses`` significant against it."""
    if wins >= least:
        return HOLDS, f"significant for {what} in {wins} of {total} columns, {least} needed"
    if losses > total - least:
        return FAILS, f"significantly against {what} in {losses} of {total} columns"
    return NOT_SHOWN, f"significant for {what} in {wins} of {total} columns, {least} needed"


def best_group(names: Sequence[str], group: str, least: int) -> Callable[[Evidence], Finding]:
    """``group`` significantly above both other groups in at least ``least`` of ``names``."""
    def judge(ev: Evidence) -> tuple[str, str, str]:
        wins = losses = 0
        texts = []
        for name in names:
            others = [g for g in GROUPS if g != group]
            best = ev.cells(name)["median"].idxmax()
            wins += all(_beats(ev, name, group, other) for other in others)
            losses += any(_beats(ev, name, other, group) for other in others)
            tests = [(other, ev.test(name, group, other)) for other in others]
            texts.append(f"{name} best median {best}, " + ", ".join(
                f"{group} vs {other} ({_test_text(test, group)})"
                for other, test in tests if test is not None))
        return ("; ".join(texts),
                *_tally(wins, losses, len(names), least, f"{group} best"))
    return on_medians([(name, GROUPS) for name in names], judge)


def cma_above_ppo(names: Sequence[str], least: int) -> Callable[[Evidence], Finding]:
    """The better CMA-ES group significantly above PPO/MLP in at least ``least`` columns."""
    def judge(ev: Evidence) -> tuple[str, str, str]:
        texts, wins, losses = [], 0, 0
        for name in names:
            cells = ev.cells(name)
            cma = cells.loc[[CPG, CMA_MLP], "median"].idxmax()
            wins += _beats(ev, name, cma, PPO_MLP)
            losses += _beats(ev, name, PPO_MLP, cma)
            test = ev.test(name, cma, PPO_MLP)
            texts.append(f"{name}: {_cell_text(cells, cma)} vs {_cell_text(cells, PPO_MLP)}, "
                         f"{_test_text(test, cma)}" if test is not None else name)
        return ("; ".join(texts),
                *_tally(wins, losses, len(names), least, "CMA-ES above PPO"))
    return on_medians([(name, GROUPS) for name in names], judge)


def _ratio_of_medians(a: np.ndarray, b: np.ndarray, axis: int = -1) -> np.ndarray:
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.median(a, axis=axis) / np.median(b, axis=axis)


def _resampled_ratios(rng: np.random.Generator, high: np.ndarray, low: np.ndarray,
                      n_high: int, n_low: int) -> np.ndarray:
    """:data:`N_RESAMPLES` ratios of the median of ``n_high`` values drawn from ``high`` to
    that of ``n_low`` drawn from ``low``, with replacement."""
    return (np.median(rng.choice(high, (N_RESAMPLES, n_high)), axis=1)
            / np.median(rng.choice(low, (N_RESAMPLES, n_low)), axis=1))


def _log(ratios: np.ndarray | float) -> np.ndarray:
    """The log of ratios of medians, a ratio ≤ 0 (a gain of −100 % or less) as −∞."""
    return np.log(np.clip(ratios, 0, None))


def gain_interval(high: np.ndarray, low: np.ndarray, confidence: float = CONFIDENCE
                  ) -> tuple[float, float]:
    """The percentile interval of our gain median(high) / median(low) − 1 less the sampling
    error of a gain the paper measured on :data:`PAPER_SEEDS` seeds a group, modelled by ours:
    on the log scale, log r* − (log r'* − log r̂), r* a resample of our ratio of medians, r'* an
    independent one whose samples have :data:`PAPER_SEEDS` values each (drawn from ours), r̂
    our ratio (both medians positive); :data:`N_RESAMPLES` of each, generator seeded
    :data:`SEED`; back-transformed to a gain. A resampled ratio ≤ 0 is −∞ on the log scale; a
    resample left undefined (−∞ less −∞) counts as the lowest for the lower bound and as the
    highest for the upper; the bounds are order statistics, rounded outwards. NaN bounds if
    every resample gives the same value."""
    rng = np.random.default_rng(SEED)
    with np.errstate(divide="ignore", invalid="ignore"):
        ours = _resampled_ratios(rng, high, low, len(high), len(low))
        paper = _resampled_ratios(rng, high, low, PAPER_SEEDS, PAPER_SEEDS)
        logs = _log(ours) - _log(paper) + _log(np.median(high) / np.median(low))
    tail = (1 - confidence) / 2
    undefined = np.isnan(logs)
    lower = np.quantile(np.where(undefined, -np.inf, logs), tail, method="lower")
    upper = np.quantile(np.where(undefined, np.inf, logs), 1 - tail, method="higher")
    if lower == upper:
        return np.nan, np.nan
    return float(np.expm1(lower)), float(np.expm1(upper))


def gain(name: str, low: str, high: str, paper: float) -> Callable[[Evidence], Finding]:
    """The median of ``high`` exceeds that of ``low`` by ``paper`` (relative): holds when
    :func:`gain_interval` (our gain less the paper's sampling error) lies inside ``paper`` ±
    :data:`GAIN_TOLERANCE`, does not hold when it lies outside that band; not shown if a
    median is not positive; not decidable below :data:`MIN_BOOTSTRAP` runs a group."""
    def judge(ev: Evidence) -> tuple[str, str, str]:
        cells = ev.cells(name)
        for group in (low, high):
            if not cells.loc[group, "median"] > 0:
                return (_cell_text(cells, group), NOT_SHOWN,
                        f"{group}'s median is not positive: no ratio of medians to compare")
        samples = champion_values(ev.runs, BY_NAME[name])
        ours = cells.loc[high, "median"] / cells.loc[low, "median"] - 1
        too_few = _too_few_to_resample({group: samples[group] for group in (high, low)})
        if too_few:
            return (f"{_cell_text(cells, high)} over {_cell_text(cells, low)}: "
                    f"{percent(ours, sign=True)} "
                    f"(paper {paper:+.0%})", UNDECIDABLE, too_few)
        lo, hi = gain_interval(samples[high], samples[low])
        factor = (_params(ev.runs, high, cells.loc[high, "arch"])
                  / _params(ev.runs, low, cells.loc[low, "arch"]))
        counted = (f"the {CONFIDENCE:.0%} interval of our gain less the paper's sampling error "
                   f"(its {PAPER_SEEDS}-seed medians, modelled by resampling ours)")
        text = (f"{_cell_text(cells, high)} over {_cell_text(cells, low)}: "
                f"{percent(ours, sign=True)} ({counted}: {percent(lo, sign=True)} to "
                f"{percent(hi, sign=True)}; paper {paper:+.0%}) with {number(factor)}× the "
                "parameters")
        band = (paper - GAIN_TOLERANCE, paper + GAIN_TOLERANCE)
        band_text = (f"the paper's {paper:+.0%} ± {GAIN_TOLERANCE * 100:.0f} points "
                     f"({band[0]:+.0%} to {band[1]:+.0%})")
        if np.isnan(lo):
            return text, NOT_SHOWN, "no interval: every resample gives the same gain"
        if band[0] <= lo and hi <= band[1]:
            return text, HOLDS, ""
        if hi < band[0] or lo > band[1]:
            return text, FAILS, f"{counted} lies outside {band_text}"
        return text, NOT_SHOWN, f"{counted} reaches beyond {band_text}"
    return on_medians([(name, [low, high])], judge)


def _impact_below_half(ev: Evidence) -> tuple[str, str, str]:
    """I_s of PPO/MLP's R_s champion is less than half that of CMA/CPG's R_s champion (the
    bootstrap interval of the ratio of their medians below 0.5)."""
    cells = ev.cells("R_s")
    values = column_values(ev.runs, BY_NAME["I_s"])
    impact = {g: values.loc[(values["group"] == g) & (values["arch"] == cells.loc[g, "arch"]),
                            "value"].to_numpy() for g in (CPG, PPO_MLP)}
    label = {g: paper_label(cells.loc[g, "arch"]) for g in (CPG, PPO_MLP)}
    if not np.median(impact[CPG]) > 0:
        return f"I_s median of {CPG} {number(np.median(impact[CPG]))}", NOT_SHOWN, "not positive"
    too_few = _too_few_to_resample(impact)
    if too_few:
        return f"I_s of {PPO_MLP} against {CPG}", UNDECIDABLE, too_few
    low, high = interval([impact[PPO_MLP], impact[CPG]], _ratio_of_medians)
    text = (f"I_s medians: {PPO_MLP} {label[PPO_MLP]} {number(np.median(impact[PPO_MLP]))}, "
            f"{CPG} {label[CPG]} {number(np.median(impact[CPG]))}; ratio's 95 % interval "
            f"[{number(low)}, {number(high)}]")
    if high < 0.5:
        return text, HOLDS, ""
    if low > 0.5:
        return text, FAILS, "the ratio's interval is above one half"
    return text, NOT_SHOWN, "the ratio's interval reaches one half"


def _params(runs: pd.DataFrame, group: str, arch: str) -> int:
    """The parameter count of ``arch`` as ``group`` trains it (PPO's counts the critic)."""
    chosen = runs.loc[(runs["group"] == group) & (runs["arch"] == arch), "params"]
    return int(chosen.iloc[0])


# ------------------------------------------------------------------ champions within a group


Champion = Callable[[str, str], str]
"""The champion architecture of a column and group."""
Alternatives = Callable[[str, str], pd.DataFrame]
"""Per column and group, the group's architectures (index ``arch``, in the order of
:func:`arch_key`) with ``median, n, params``."""
ChampionJudge = Callable[[Champion, Alternatives], tuple[str, str, str]]
"""From a set of champions and their alternatives: (what we find, the verdict, its reason)."""


def _alternatives(ev: Evidence, name: str, group: str) -> pd.DataFrame:
    """Per architecture of ``group`` in column ``name``: median, n and parameters."""
    values = column_values(ev.runs, BY_NAME[name])
    values = values[values["group"] == group]
    table = values.groupby("arch").agg(median=("value", "median"), n=("value", "size"),
                                       params=("params", "max"))
    return table.reindex(sorted(table.index, key=arch_key))


def _champion(ev: Evidence, name: str, group: str) -> str:
    """``group``'s champion of column ``name`` (ties to the first in :func:`arch_key` order)."""
    return _alternatives(ev, name, group)["median"].idxmax()


def _paper_alternatives(champions: Mapping[tuple[str, str], str], name: str, group: str
                        ) -> pd.DataFrame:
    """``group``'s architectures of the paper's grid as :func:`_alternatives` gives ours: the
    paper's champion of column ``name`` (of ``champions``) with median 1, every other 0; the
    paper's seeds; the parameters as the group trains them."""
    conditions = sorted((c for c in GRID if c.group == group), key=lambda c: arch_key(c.arch))
    return pd.DataFrame(
        {"median": [float(c.arch == champions[name, group]) for c in conditions],
         "n": PAPER_SEEDS, "params": [c.num_params for c in conditions]},
        index=pd.Index([c.arch for c in conditions], name="arch"))


def _champion_missing(ev: Evidence, name: str, group: str, needed: Sequence[str],
                      least: int) -> str:
    """What ``group`` lacks in column ``name`` for a claim on its champion: an architecture of
    ``needed``, or ``least`` architectures in all; "" if nothing."""
    table = _alternatives(ev, name, group)
    absent = [arch for arch in needed if arch not in table.index]
    if absent:
        return f"{group} lacks {', '.join(map(paper_label, absent))} for {name}"
    return f"{group} has fewer than {least} architectures for {name}" if len(table) < least \
        else ""


def _champion_seeds(ev: Evidence, name: str, group: str) -> str:
    """Why seeds are too few to tell ``group``'s champion of ``name`` from another (each
    comparison by the method :attr:`Evidence.method` applies to its two samples), or ""."""
    values = column_values(ev.runs, BY_NAME[name])
    runs = {arch: frame["value"].to_numpy()
            for arch, frame in values[values["group"] == group].groupby("arch")}
    best = runs.pop(_champion(ev, name, group))
    n = [(len(best), len(other), applied_method(best, other, ev.method))
         for other in runs.values()]
    return _too_few(n, 1, ALPHA)


@dataclass(frozen=True)
class OnChampions:
    """A claim on the champions of ``groups`` in columns ``names`` (a :class:`Claim`'s
    ``decide``): not decidable if an architecture of ``needed`` was not run or fewer than
    ``least`` were, or if seeds are too few to tell a champion from another architecture; else
    ``judge``'s verdict."""

    names: Sequence[str]
    groups: Sequence[str]
    needed: Sequence[str]
    judge: ChampionJudge
    least: int = 2

    def __call__(self, ev: Evidence) -> Finding:
        keys = [(name, group) for name in self.names for group in self.groups]
        missing = next(filter(None, (_champion_missing(ev, *key, self.needed, self.least)
                                     for key in keys)), "")
        if missing:
            return _undecidable(missing)
        text, verdict, reason = self.judge(partial(_champion, ev), partial(_alternatives, ev))
        why = next(filter(None, (_champion_seeds(ev, *key) for key in keys)), "")
        return _undecidable(why, text) if why else Finding(text, verdict, reason)

    def on_paper(self, champions: Mapping[tuple[str, str], str]) -> str:
        """``judge``'s reason on the paper's own Table 2 (its ``champions``) where its verdict
        there is that the claim does not hold, else ""."""
        _, verdict, reason = self.judge(lambda name, group: champions[name, group],
                                        partial(_paper_alternatives, champions))
        return f"in the paper's own Table 2, {reason}" if verdict == FAILS else ""


def _hidden(arch: str) -> int:
    """An MLP's hidden neurons, depth × width: m0_0 to m1_16 and m2_8 have at most 16, the
    paper's m2_64 has 128."""
    mlp = architecture(arch)
    return mlp.depth * mlp.width


def _with_hidden(arch: str) -> str:
    return f"{paper_label(arch)} ({_hidden(arch)} hidden neurons)"


def champion_in(names: Sequence[str], groups: Sequence[str], allowed: Callable[[str], bool],
                needed: Sequence[str], what: str,
                describe: Callable[[str], str] = paper_label) -> OnChampions:
    """The champion of every group of ``groups`` in every column of ``names`` is ``allowed``
    (``what`` says which are; ``describe`` names a champion that is not); ``needed``: the
    architectures the claim is about, which must have been run."""
    def judge(champion: Champion, _: Alternatives) -> tuple[str, str, str]:
        chosen = {(name, group): champion(name, group) for name in names for group in groups}
        wrong = [f"the {group} {name} champion is {describe(arch)}"
                 for (name, group), arch in chosen.items() if not allowed(arch)]
        return ("champions: " + ", ".join(f"{name} {group} {paper_label(arch)}"
                                          for (name, group), arch in chosen.items()),
                *_holds_if(not wrong, f"{', '.join(wrong)}, not {what}"))
    return OnChampions(names, groups, needed, judge)


def small_champion(names: Sequence[str], group: str, interior: bool) -> OnChampions:
    """The champion of ``group`` has at most the median parameter count of the group's
    architectures (``interior``: neither the smallest nor the largest, a bell-shaped curve)."""
    def judge(champion: Champion, alternatives: Alternatives) -> tuple[str, str, str]:
        texts, wrong = [], []
        for name in names:
            table = alternatives(name, group)
            label = paper_label(champion(name, group))
            params = table.loc[champion(name, group), "params"]
            low, high, middle = table["params"].agg(["min", "max", "median"])
            texts.append(f"{name}: {label} ({number(params)} of {number(low)}–{number(high)} "
                         f"parameters, median {number(middle)})")
            if interior and not low < params < high:
                wrong.append(f"the {group} {name} champion {label} is the group's "
                             f"{'smallest' if params == low else 'largest'} architecture "
                             f"({number(params)} parameters)")
            elif not interior and params > middle:
                wrong.append(f"the {group} {name} champion {label} has {number(params)} "
                             f"parameters, more than the median {number(middle)} of the group's "
                             f"{len(table)} architectures")
        return "; ".join(texts), *_holds_if(not wrong, "; ".join(wrong))
    return OnChampions(names, [group], [], judge, least=3 if interior else 2)


def trend(group: str, reward: str, variable: str, sign: int) -> Callable[[Evidence], Finding]:
    """Spearman's ρ between ``variable`` (``neighbourhood`` or ``params``) and the reward over
    the group's runs trained on it: sign ``sign`` at two-sided p ≤ :data:`ALPHA`."""
    def decide(ev: Evidence) -> Finding:
        runs = ev.runs[(ev.runs["group"] == group) & (ev.runs["reward"] == reward)]
        x = runs["arch"].map(lambda arch: arch_key(arch)[1]) if variable == "neighbourhood" \
            else runs["params"]
        if x.nunique() < 2 or len(runs) < 3:
            return _undecidable(f"{group} has fewer than 2 {variable} values or 3 runs on "
                                f"{reward}")
        best = spearmanr(x, rankdata(x, method="ordinal")).pvalue
        rho, p = spearmanr(x, runs[reward])
        text = (f"Spearman ρ({variable}, {reward}) over {len(runs)} {group} runs = "
                f"{number(rho)}, p = {p_value(p)}")
        if not best <= ALPHA:
            return _undecidable(f"too few runs: the smallest p possible is {p_value(best)}", text)
        direction = "positive" if sign > 0 else "negative"
        if p > ALPHA:
            return Finding(text, NOT_SHOWN, f"no significant trend at p ≤ {ALPHA:g}")
        if sign * rho > 0:
            return Finding(text, HOLDS)
        return Finding(text, FAILS, f"a significant trend against the {direction} one")
    return decide


# -------------------------------------------------------------------------------- gait PCA


def pca_variance(ev: Evidence) -> Finding:
    """Both explained variance ratios within :data:`PCA_TOLERANCE` of the paper's; only a PCA
    of the paper's whole grid is comparable."""
    if not is_whole_grid(ev.runs):
        return _not_comparable("the gait PCA")
    if ev.pca is None:
        return _undecidable("no gait PCA given")
    ours = ev.pca.explained_variance_ratio.to_numpy()[:2]
    paper = np.array(paper_numbers()["gait_pca_explained_variance_ratio"])
    text = (f"ours {percent(ours[0])} and {percent(ours[1])}, the paper's {paper[0]:.1%} and "
            f"{paper[1]:.1%}")
    return _verdict(text, bool((abs(ours - paper) <= PCA_TOLERANCE).all()),
                    f"more than {PCA_TOLERANCE:.0%} points from the paper's")


def pca_area(ev: Evidence) -> Finding:
    """Both MLP groups' runs cover a larger area of the PCA plane than CMA/CPG's: the area
    π·√det(covariance) of each group's 1-σ ellipse (independent of its number of runs); only a
    PCA of the paper's whole grid is comparable."""
    if not is_whole_grid(ev.runs):
        return _not_comparable("the gait PCA")
    if ev.pca is None:
        return _undecidable("no gait PCA given")
    groups = ev.runs.loc[ev.pca.coordinates.index, "group"]
    counts = groups.value_counts()
    if any(counts.get(group, 0) < 3 for group in GROUPS):
        return _undecidable(f"fewer than 3 runs of a group: {counts.to_dict()}")
    area = {group: np.pi * np.sqrt(np.linalg.det(np.cov(
        ev.pca.coordinates[groups == group].to_numpy(), rowvar=False))) for group in GROUPS}
    text = "1-σ ellipse areas: " + ", ".join(f"{g} {number(a)}" for g, a in area.items())
    return _verdict(text, area[CMA_MLP] > area[CPG] and area[PPO_MLP] > area[CPG],
                    "an MLP group's area is not above CMA/CPG's")


def _is_cpg(sizes: set[int]) -> Callable[[str], bool]:
    return lambda arch: architecture(arch).neighbourhood in sizes


CLAIMS: tuple[Claim, ...] = (
    Claim("rs-no-difference", "§4.1, footnote",
          "R_s: no significant difference between the groups (Mann–Whitney, Bonferroni)",
          no_difference("R_s"), _on(["R_s"])),
    Claim("rg-ppo-below", "§4.1, footnote",
          "R_g: PPO/MLP lower than both CMA/CPG and CMA/MLP with p < 0.001",
          ordered("R_g", [(PPO_MLP, CPG, 0.001), (PPO_MLP, CMA_MLP, 0.001)]), _on(["R_g"])),
    Claim("rk-no-difference", "§4.1", "R_k: no statistical difference", no_difference("R_k"),
          _on(["R_k"])),
    Claim("is-no-difference", "§4.2", "I_s results in similar scores (no statistical "
          "difference)", no_difference("I_s"), _on(["I_s"]), whole_grid=True),
    Claim("ig-order", "§4.2, footnote", "I_g: PPO/MLP < CMA/MLP < CMA/CPG, significant at "
          "p < 0.01", ordered("I_g", [(PPO_MLP, CMA_MLP, 0.01), (CMA_MLP, CPG, 0.01),
                                      (PPO_MLP, CPG, 0.01)]), _on(["I_g"]), whole_grid=True),
    Claim("ik-order", "§4.2, footnote", "I_k: PPO/MLP < CMA/CPG, p < 0.001 and PPO/MLP < "
          "CMA/MLP, p < 0.05", ordered("I_k", [(PPO_MLP, CPG, 0.001), (PPO_MLP, CMA_MLP, 0.05)]),
          _on(["I_k"]), whole_grid=True),
    *(Claim(f"cpg-bigger-better-{reward}", "§4.1, Figure 4", "CPGs generally benefit from "
            f"having more parameters ({reward}; Spearman over runs of neighbourhood)",
            trend(CPG, reward, "neighbourhood", +1), _on([R_OF[reward]], [CPG]),
            grid=((CPG, reward),))
      for reward in REWARDS),
    Claim("cpg-fully-connected", "§4.1", "CPGs, with the exception of R_g, should be used in a "
          "fully connected setting (c6 champion of R_s and R_k)",
          champion_in(["R_s", "R_k"], [CPG], _is_cpg({6}), ["cpg-6"], "c6"),
          _on(["R_s", "R_k"], [CPG]), grid=((CPG, "speed"), (CPG, "kernels"))),
    Claim("cpg-c4-c6", "§5", "c4 (30 parameters) and c6 (36) outperform loosely connected "
          "alternatives (CMA/CPG champion of R_s, R_g, R_k)",
          champion_in(R_COLUMNS, [CPG], _is_cpg({4, 6}), ["cpg-0", "cpg-2", "cpg-4", "cpg-6"],
                      "c4 or c6"), _on(R_COLUMNS, [CPG]),
          grid=tuple((CPG, reward) for reward in REWARDS)),
    Claim("cma-small-mlps", "§4.1", "CMA-ES favours small networks (m2_8 and m1_2 for R_s and "
          "R_k): champion at most the median parameter count of the CMA/MLP architectures",
          small_champion(["R_s", "R_k"], CMA_MLP, interior=False), _on(["R_s", "R_k"], [CMA_MLP]),
          quoted=(("R_s", CMA_MLP, "mlp-2-8"), ("R_k", CMA_MLP, "mlp-1-2")),
          grid=((CMA_MLP, "speed"), (CMA_MLP, "kernels"))),
    Claim("cma-mlp-bell", "§4.1", "MLPs trained with CMA-ES exhibit a bell-shaped curve for "
          "R_s and R_k (best median neither the smallest nor the largest network)",
          small_champion(["R_s", "R_k"], CMA_MLP, interior=True), _on(["R_s", "R_k"], [CMA_MLP]),
          grid=((CMA_MLP, "speed"), (CMA_MLP, "kernels"))),
    Claim("ppo-rk-larger-worse", "§4.1", "With R_k the larger PPO networks do not even reach "
          "the performance of the smaller ones (Spearman over runs of parameters)",
          trend(PPO_MLP, "kernels", "params", -1), _on(["R_k"], [PPO_MLP]),
          grid=((PPO_MLP, "kernels"),)),
    Claim("ppo-below-cma", "§4.1", "The performance of PPO is lower than that of CMA-ES on R_g "
          "and R_k (the better CMA-ES group's champion significantly above PPO/MLP's on both)",
          cma_above_ppo(["R_g", "R_k"], 2), _on(["R_g", "R_k"])),
    Claim("rg-perceptrons", "§4.1", "The gymnasium-based reward led to a dominance of pure "
          "perceptrons (m0_0) in both MLP groups",
          champion_in(["R_g"], [CMA_MLP, PPO_MLP], lambda arch: arch == "mlp-0-0",
                      ["mlp-0-0"], "m0_0"), _on(["R_g"], [CMA_MLP, PPO_MLP]),
          grid=((CMA_MLP, "gym"), (PPO_MLP, "gym"))),
    Claim("rs-gain-3pct", "§4.1", "Increasing the parameters by a factor of almost 50 (CMA/MLP "
          "m2_8 to PPO/MLP m2_64) only changed R_s by 3 %", gain("R_s", CMA_MLP, PPO_MLP, 0.03),
          _on(["R_s"], [CMA_MLP, PPO_MLP]),
          quoted=(("R_s", CMA_MLP, "mlp-2-8"), ("R_s", PPO_MLP, "mlp-2-64"))),
    Claim("rs-gain-47pct", "§4.2", "The 47 % increase in R_s between CPGs and PPO-trained MLPs "
          "is made with a parameter increase of 27958 %", gain("R_s", CPG, PPO_MLP, 0.47),
          _on(["R_s"], [CPG, PPO_MLP])),
    Claim("is-half", "§4.2", "Scaled with I_s, the PPO/MLP R_s champion has less than half the "
          "efficiency of the CPG's", on_medians([("R_s", [CPG, PPO_MLP]), ("I_s", [CPG, PPO_MLP])],
                                       _impact_below_half),
          _on(["R_s", "I_s"], [CPG, PPO_MLP]), whole_grid=True),
    Claim("cross-cpg-best", "§4.3", "Overall, CPGs seem to perform better across the board "
          "(CMA/CPG significantly above both MLP groups in at least half of the cross-performance "
          "columns)",
          best_group(CROSS_NAMES, CPG, 3), _on(CROSS_NAMES)),
    Claim("cross-cpg-rg", "§4.3", "… especially with respect to R_g (CMA/CPG significantly "
          "above both MLP groups in Rg/Rs and Rg/Rk)", best_group(["Rg/Rs", "Rg/Rk"], CPG, 2),
          _on(["Rg/Rs", "Rg/Rk"])),
    Claim("cpg-often-significant", "§4.3", "CPGs often statistically outperform MLPs with either "
          f"CMA or PPO training (in at least {OFTEN:.0%} of the tests over Table 2's columns)",
          cpg_often_better, _on(list(BY_NAME))),
    Claim("cma-all-around", "§5", "CMA-ES had better all-around outcomes (the better CMA-ES "
          "group's champion significantly above PPO/MLP's in at least 2 of R_s, R_g, R_k)",
          cma_above_ppo(R_COLUMNS, 2), _on(R_COLUMNS)),
    Claim("mlp-shallow", "§5", "MLP champion architectures use between 0 and 16 hidden neurons "
          "(R_s, R_g, R_k, both MLP groups)",
          champion_in(R_COLUMNS, [CMA_MLP, PPO_MLP], lambda arch: _hidden(arch) <= 16,
                      ["mlp-1-32"], "at most 16 hidden neurons", _with_hidden),
          _on(R_COLUMNS, [CMA_MLP, PPO_MLP]),
          grid=tuple((group, reward) for group in (CMA_MLP, PPO_MLP) for reward in REWARDS)),
    Claim("pca-variance", "§4.4, Figure 6", "The PCA's explained variance ratios are 25.6 % and "
          f"22.8 % (ours within {PCA_TOLERANCE:.0%} points)", pca_variance, (), whole_grid=True),
    Claim("pca-mlp-area", "§4.4, §5", "Both MLP variations occupy a larger area of the PCA "
          "space: CPGs are less proficient at generating diverse gaits", pca_area, (),
          whole_grid=True),
)
"""Every claim checked, in the paper's order."""


def claims(runs: pd.DataFrame, tests: pd.DataFrame, pca: GaitPCA | None = None,
           floors: pd.DataFrame | None = None, method: str = EXACT_IF_NO_TIES) -> pd.DataFrame:
    """Every claim of :data:`CLAIMS` with its finding, one row per claim (columns
    :data:`CLAIM_COLUMNS`). ``runs`` needs :func:`add_impact`'s columns, ``tests`` the tests
    (:func:`group_tests`, by ``method``) of Table 2's columns, ``pca`` the gait PCA of the same
    runs, ``floors`` their :func:`~cpgmlp.analysis.untrained.floors` (without it, no reason
    names a cell not shown to learn)."""
    evidence = Evidence(runs, tests, pca, floors, method)
    champions = paper_champions()
    rows = []
    for claim in CLAIMS:
        finding = claim.decide(evidence)
        reason = "; ".join(filter(None, (finding.reason, evidence.unlearned(claim.cells))))
        rows.append({"id": claim.id, "section": claim.section, "statement": claim.statement,
                     "evidence": finding.evidence, "verdict": finding.verdict,
                     "reason": reason, "paper_tables": claim.paper_tables(champions)})
    return pd.DataFrame(rows, columns=list(CLAIM_COLUMNS))


def _decided(runs: pd.DataFrame, pca: GaitPCA | None, method: str,
             baselines: pd.DataFrame | None) -> pd.DataFrame:
    """:func:`claims` on ``runs``, with their tests by ``method`` of every Table 2 column and,
    given ``baselines``, their floors."""
    tests = group_tests(runs, (*SUMMARY_COLUMNS, *CROSS_COLUMNS), method)
    floors = None if baselines is None else untrained.floors(runs, baselines)
    return claims(runs, tests, pca, floors, method)


def claim_table(runs: pd.DataFrame, pca: GaitPCA | None = None,
                method: str = EXACT_IF_NO_TIES,
                baselines: pd.DataFrame | None = None) -> pd.DataFrame:
    """:func:`claims` on the paper's groups of ``runs`` (tests by ``method``; floors against
    ``baselines``, the ``baselines`` table, if given), decided on the recorded metrics (the
    paper's protocol) in ``verdict``, ``reason`` and ``evidence``, and on the robust values in
    :data:`ROBUST_VERDICT`, :data:`ROBUST_REASON` and :data:`ROBUST_EVIDENCE`: every run, each
    metric replaced by its robust value (:func:`~cpgmlp.analysis.aggregate.robust_view`, which
    makes Parameter Impact again from them), tests and floors made again, the same gait PCA."""
    paper = runs[runs["group"].isin(GROUPS)]
    table = _decided(paper, pca, method, baselines)
    robust = _decided(robust_view(paper), pca, method, baselines)
    return table.assign(**{ROBUST_VERDICT: robust["verdict"].to_numpy(),
                           ROBUST_REASON: robust["reason"].to_numpy(),
                           ROBUST_EVIDENCE: robust["evidence"].to_numpy()})
