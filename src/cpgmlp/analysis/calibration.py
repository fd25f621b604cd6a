"""Which robot produced the paper's numbers: the servo identification's statistics
(docs/methods.md §11), from a run table (:mod:`cpgmlp.evaluation.calibration_runs` loads the runs
and
replays their champions; :mod:`cpgmlp.analysis.screen` states the outcome).

The servo constants behind the paper's data are not recorded. The identification trains CMA-ES
at the paper's budget on the paper's CMA champion cells of Table 2 (``c6`` on R_s, ``c4`` on R_g,
``c6`` on R_k, ``m2_8`` on R_s, ``m0_0`` on R_g) with each candidate servo setting, and tests,
per setting and cell, whether our runs are consistent with the paper's median. Only these five
*trained* cells are evidence: the cross-performance cells of Table 2 are the same runs' other
metrics, not independent observations.

The rule (:func:`identify`), per setting and cell, on the log scale (every value of these cells
is a positive speed or return):

- ``d`` = mean over our seeds of ``log(value)`` minus ``log(paper median)``, the signed log ratio;
- its standard error ``sigma * sqrt(1/n + (pi/2)/10)``: ``n`` of our seeds, plus the noise of the
  paper's median of 10 seeds (the asymptotic variance of a median of 10 normal values); ``sigma``
  is the seed-to-seed spread of ``log(value)``, pooled over every (setting, cell) with two or more
  seeds (one spread for all, its degrees of freedom the pooled ones);
- a two-sided t test of ``d = 0`` at the level 0.05 divided by the number of tests (settings x
  cells, Bonferroni): a cell rejects the setting when ``p`` is below that level, when one of our
  values is not positive, or when a champion of the cell fails the physics checks (an exploit of
  the simulator cannot count as a match for the paper's value, docs/methods.md §10).

A setting is *consistent* with the paper when it has run every cell and no cell rejects it,
*rejected* when one does, *incomplete* otherwise; settings are compared by their log-likelihood
``sum over cells of log t_df(d / se) - log(se)``. The outcome (:class:`Outcome`): one consistent
setting is *identified*; several are *not identified* (more seeds are needed); none with cells
still to run is *not identified* (those cells are needed); none at all means *no setting fits
both families*. Until a setting is identified, the study runs on the fallback: among the
settings with every CPG cell run and no flagged CPG champion, the most likely on the CPG cells.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy import stats

from cpgmlp.analysis.aggregate import flagged as is_flagged
from cpgmlp.analysis.columns import SUMMARY_COLUMNS
from cpgmlp.analysis.formats import number, ratio
from cpgmlp.analysis.labels import paper_label
from cpgmlp.analysis.paper import paper_table2
from cpgmlp.robot import ServoSet, servo_set

ALPHA = 0.05
"""The family-wise level of the identification, Bonferroni-corrected over its tests."""
PAPER_SEEDS = 10
"""Seeds behind each of the paper's medians."""
MEDIAN_VARIANCE = math.pi / 2
"""Asymptotic variance of a sample median of normal values, in units of ``sigma^2 / n``."""
FAMILIES = ("CMA/CPG", "CMA/MLP")
SCREEN = tuple(ServoSet(kp, kv, armature).name for kp in (4.0, 5.0) for kv in (0.05, 0.5)
               for armature in (0.002, 0.1))
"""The factorial screen of the documented constants: kp in {4, 5} x kv in {0.05, 0.5} x
armature in {0.002, 0.1}, 8 corners of which ``legacy`` and ``early`` are two."""

_TRAINED = {column.name: column for column in SUMMARY_COLUMNS
            if not column.metric.startswith("impact_")}


def calibration_cells(runs: pd.DataFrame) -> pd.DataFrame:
    """One row per (servo setting, trained Table 2 cell) that ``runs`` fill: a paper champion
    cell of a CMA group (R_s, R_g or R_k of its champion architecture, trained on that reward).

    Columns: ``servo, group, column, arch`` (paper label), ``trained_on, paper`` (its median),
    ``n``, ``seeds``, ``values`` (ours, per seed), ``median``, ``flagged`` (runs whose physics
    checks fail) and ``logs`` (per-seed ``log(value)``, ``-inf`` where not positive).
    """
    paper = paper_table2()
    labels = runs["arch"].map(paper_label)
    flagged = is_flagged(runs)
    rows = []
    for servo in sorted(runs["servo"].unique(), key=setting_order):
        for cell in paper.itertuples(index=False):
            column = _TRAINED.get(cell.column)
            if column is None or cell.table != "summary" or not cell.group.startswith("CMA/"):
                continue
            chosen = ((runs["servo"] == servo) & (runs["reward"] == column.trained_on)
                      & (runs["group"] == cell.group) & (labels == cell.arch))
            if not chosen.any():
                continue
            order = runs[chosen].sort_values("seed").index
            values = runs.loc[order, column.metric].to_numpy(dtype=float)
            with np.errstate(divide="ignore", invalid="ignore"):
                logs = np.where(values > 0, np.log(np.where(values > 0, values, 1.0)), -np.inf)
            rows.append({
                "servo": servo, "group": cell.group, "column": cell.column, "arch": cell.arch,
                "trained_on": column.trained_on, "paper": float(cell.value), "n": len(values),
                "seeds": runs.loc[order, "seed"].astype(int).tolist(),
                "values": values.tolist(), "median": float(np.median(values)),
                "flagged": int(flagged[order].sum()), "logs": logs.tolist(),
            })
    return pd.DataFrame(rows)


def setting_order(setting: str) -> tuple[int, float, float, float, str]:
    """Documented sets first (``legacy``, ``early``, ``optuna``), then the others by constants."""
    named = ("legacy", "early", "optuna")
    if setting in named:
        return (named.index(setting), 0.0, 0.0, 0.0, setting)
    constants = servo_set(setting)
    return (len(named), constants.kp, constants.kv, constants.armature, setting)


def pooled_log_spread(cells: pd.DataFrame) -> tuple[float, int]:
    """The seed-to-seed standard deviation of ``log(value)`` pooled over every (setting, cell)
    with two or more seeds, all positive, and its degrees of freedom (``nan, 0`` if none)."""
    squares, df = 0.0, 0
    for logs in cells["logs"] if len(cells) else []:
        logs = np.asarray(logs)
        if len(logs) >= 2 and np.isfinite(logs).all():
            squares += float(((logs - logs.mean()) ** 2).sum())
            df += len(logs) - 1
    return (math.sqrt(squares / df), df) if df else (math.nan, 0)


def cell_tests(cells: pd.DataFrame, alpha: float = ALPHA) -> pd.DataFrame:
    """``cells`` (:func:`calibration_cells`) with each cell's test: ``log_ratio`` (``d``),
    ``se``, ``low``/``high`` (the ratio's interval ``exp(d -/+ t se)`` at the corrected level),
    ``t``, ``p``, ``level`` (the corrected level), ``loglik`` and ``verdict``
    (``consistent``, ``rejected``, ``not positive`` or ``flagged``)."""
    sigma, df = pooled_log_spread(cells)
    level = alpha / max(len(cells), 1)
    quantile = stats.t.ppf(1 - level / 2, df) if df else math.nan
    rows = []
    for cell in cells.itertuples(index=False):
        logs = np.asarray(cell.logs)
        se = sigma * math.sqrt(1 / cell.n + MEDIAN_VARIANCE / PAPER_SEEDS)
        d = float(logs.mean()) - math.log(cell.paper)
        if not np.isfinite(logs).all():
            t, p, loglik, verdict = -math.inf, 0.0, -math.inf, "not positive"
        else:
            t = d / se
            p = float(2 * stats.t.sf(abs(t), df)) if df else math.nan
            loglik = float(stats.t.logpdf(t, df) - math.log(se)) if df else math.nan
            verdict = "rejected" if p < level else "consistent"
        if cell.flagged and verdict == "consistent":
            verdict = "flagged"
        rows.append({**cell._asdict(), "log_ratio": d, "se": se, "t": t, "p": p,
                     "low": math.exp(d - quantile * se), "high": math.exp(d + quantile * se),
                     "level": level, "loglik": loglik, "verdict": verdict})
    return pd.DataFrame(rows)


def paper_cells() -> list[tuple[str, str]]:
    """The (group, column) cells the identification runs: the paper's CMA champions on R_s,
    R_g and R_k, except CMA/MLP's R_k champion (m1_16), which the calibration configs do not
    train."""
    paper = paper_table2()
    return [(row.group, row.column) for row in paper.itertuples(index=False)
            if row.table == "summary" and row.group.startswith("CMA/") and row.column in _TRAINED
            and (row.group, row.column) != ("CMA/MLP", "R_k")]


def setting_table(tested: pd.DataFrame, screen: tuple[str, ...] = SCREEN) -> pd.DataFrame:
    """Per setting (each one run, and every corner of ``screen``): its constants, cells run of
    :func:`paper_cells`, each family's verdict, log-likelihoods (CPG cells, MLP cells, all) and
    the setting's verdict (``consistent``, ``rejected`` or ``incomplete``)."""
    wanted = paper_cells()
    rows = []
    run = list(dict.fromkeys(tested["servo"])) if len(tested) else []
    settings = sorted({*run, *screen}, key=setting_order)
    for servo in settings:
        chosen = tested[tested["servo"] == servo] if len(tested) else tested
        constants = servo_set(servo)
        row = {"servo": servo, "kp": constants.kp, "kv": constants.kv,
               "armature": constants.armature, "cells": f"{len(chosen)} of {len(wanted)}"}
        for family in FAMILIES:
            own = chosen[chosen["group"] == family]
            expected = sum(group == family for group, _ in wanted)
            bad = own[own["verdict"] != "consistent"]
            row[family] = ("rejected: " + ", ".join(f"{c} {v}" for c, v in
                                                    zip(bad["column"], bad["verdict"],
                                                        strict=True))
                           if len(bad) else "consistent" if len(own) == expected
                           else "not run" if own.empty
                           else f"incomplete ({len(own)} of {expected} cells)")
            row[f"loglik {family}"] = float(own["loglik"].sum()) if len(own) else math.nan
        row["CMA/CPG cells run"] = int((chosen["group"] == "CMA/CPG").sum())
        row["loglik"] = float(chosen["loglik"].sum()) if len(chosen) else math.nan
        rejected = (chosen["verdict"] != "consistent").any()
        row["verdict"] = ("rejected" if rejected else
                          "consistent" if len(chosen) == len(wanted) else "incomplete")
        row["plausible"] = bool(chosen["flagged"].sum() == 0)
        row["CMA/CPG plausible"] = bool(chosen[chosen["group"] == "CMA/CPG"]["flagged"].sum() == 0)
        rows.append(row)
    return pd.DataFrame(rows)


@dataclass(frozen=True)
class Outcome:
    """The identification's outcome and the one servo setting the study then runs on."""

    status: str
    """``identified``, ``not identified`` or ``no setting fits both families``."""
    study_servo: str
    reason: str


def identify(settings: pd.DataFrame, tested: pd.DataFrame | None = None) -> Outcome:
    """The outcome of the rule (see the module docstring) from :func:`setting_table`; with the
    per-cell ``tested`` (:func:`cell_tests`), an outcome where nothing fits also says which
    settings match the paper's MLP values only with flagged champions."""
    consistent = settings[settings["verdict"] == "consistent"]
    incomplete = settings[settings["verdict"] == "incomplete"]
    missing = (f"{', '.join(incomplete['servo'])} are not rejected yet and need their missing "
               "cells" if len(incomplete) else "")
    if len(consistent) == 1 and not len(incomplete):
        name = consistent["servo"].iloc[0]
        return Outcome("identified", name, f"{name} is the one setting consistent with the "
                                           "paper on every cell")
    if len(consistent):
        best = consistent.sort_values("loglik", ascending=False)["servo"].iloc[0]
        found = (f"{len(consistent)} settings are consistent with the paper "
                 f"({', '.join(consistent['servo'])}): add seeds to them"
                 if len(consistent) > 1 else f"{best} is consistent with the paper")
        return Outcome("not identified", best,
                       "; ".join(filter(None, [found, missing]))
                       + f"; the study runs on the most likely, {best}")
    fallback = _fallback(settings)
    if len(incomplete):
        return Outcome("not identified", fallback,
                       f"no setting that has run every cell is consistent with the paper; "
                       f"{missing}; until then the study runs on {fallback}, the most likely "
                       "on the CPG cells among the settings with no flagged CPG champion")
    return Outcome("no setting fits both families", fallback,
                   f"every setting is rejected by a cell; the study runs on {fallback}, the "
                   "most likely on the CPG cells among the settings with no flagged CPG champion"
                   + _mlp_needs(tested))


def _mlp_needs(tested: pd.DataFrame | None) -> str:
    """Which MLP cells only physics-flagged champions match (their test alone would pass)."""
    if tested is None or tested.empty:
        return ""
    only = tested[(tested["group"] == "CMA/MLP") & (tested["verdict"] == "flagged")]
    if only.empty:
        return "; no setting's MLP champions match the paper's MLP values"
    cells = ", ".join(f"{row.servo} on CMA/MLP {row.column} ({ratio(math.exp(row.log_ratio))})"
                      for row in only.itertuples())
    return (f"; the paper's MLP values are matched only by champions that fail the physics "
            f"checks: {cells}")


NO_CANDIDATE_SERVO = "legacy"
"""The fallback when no setting has every CPG cell run with plausible champions: the released
code's set. Not the package's default, which is the outcome itself."""


def _fallback(settings: pd.DataFrame) -> str:
    """Among the settings with every CPG cell run and no flagged CPG champion, the most likely
    on the CPG cells; ``NO_CANDIDATE_SERVO`` if there is none."""
    expected = sum(group == "CMA/CPG" for group, _ in paper_cells())
    candidates = settings[(settings["CMA/CPG cells run"] == expected)
                          & settings["CMA/CPG plausible"]]
    if candidates.empty:
        return NO_CANDIDATE_SERVO
    return str(candidates.sort_values("loglik CMA/CPG", ascending=False)["servo"].iloc[0])


def identification(runs: pd.DataFrame, screen: tuple[str, ...] = SCREEN,
                   ) -> tuple[pd.DataFrame, pd.DataFrame, Outcome]:
    """The per-cell tests, the per-setting table (the settings run and every corner of
    ``screen``) and the outcome of the calibration ``runs``."""
    tested = cell_tests(calibration_cells(runs))
    settings = setting_table(tested, screen)
    return tested, settings, identify(settings, tested)


def cell_report(tested: pd.DataFrame) -> pd.DataFrame:
    """The per-cell tests as the report and ``cpgmlp calibration`` print them."""
    return pd.DataFrame({
        "servo": tested["servo"], "group": tested["group"], "column": tested["column"],
        "arch": tested["arch"], "paper": tested["paper"], "n": tested["n"],
        "ours (per seed)": [", ".join(map(number, values)) for values in tested["values"]],
        "median": tested["median"], "× paper": np.exp(tested["log_ratio"]),
        "interval": [f"{ratio(low, '')}–{ratio(high, '')}" for low, high in
                     zip(tested["low"], tested["high"], strict=True)],
        "p": tested["p"], "flagged runs": [f"{f} of {n}" for f, n in
                                           zip(tested["flagged"], tested["n"], strict=True)],
        "verdict": tested["verdict"],
    })
