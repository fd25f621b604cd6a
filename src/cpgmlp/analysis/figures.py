"""The paper's figures from the run table (docs/methods.md §7.5), drawn on Agg canvases, saved
as PNG and PDF.

Every function takes DataFrames and an output path (its suffix is replaced by ``.png`` and
``.pdf``), writes both files and returns the figure. No pyplot state is touched.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pandas as pd
import seaborn as sns
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from cpgmlp.analysis.aggregate import flagged
from cpgmlp.analysis.baselines import RANDOM, STILL
from cpgmlp.analysis.champions import champion_runs, champions
from cpgmlp.analysis.columns import SUMMARY_COLUMNS, Column, column_values
from cpgmlp.analysis.diversity import GaitPCA, best_runs
from cpgmlp.analysis.labels import (
    ALL_GROUPS,
    BEYOND_GROUPS,
    BEYOND_SUBGROUPS,
    GROUPS,
    REWARD_SUFFIX,
    SUBGROUPS,
    paper_label,
)
from cpgmlp.analysis.uncertainty import CONFIDENCE, SEED
from cpgmlp.rewards import REWARDS
from cpgmlp.trainers import get as get_trainer

GROUP_COLOURS = dict(zip(ALL_GROUPS, sns.color_palette("tab10", len(ALL_GROUPS)), strict=True))
"""CPGs blue, CMA-ES MLPs orange, PPO MLPs green, as in the paper; then the groups beyond it."""
SUBGROUP_COLOURS = {
    "CC": GROUP_COLOURS["CMA/CPG"],
    **dict(zip(SUBGROUPS[1:4], sns.color_palette("Oranges_r", 4)[:3], strict=True)),
    **dict(zip(SUBGROUPS[4:7], sns.color_palette("Greens_r", 4)[:3], strict=True)),
    **dict(zip(BEYOND_SUBGROUPS, sns.color_palette("Greys_r", len(BEYOND_SUBGROUPS) + 1),
               strict=False)),
}
PERFORMANCE_COLUMNS = SUMMARY_COLUMNS[:3]
IMPACT_COLUMNS = SUMMARY_COLUMNS[3:]
N_BOOT = 1000
"""Bootstrap resamples of the figures' confidence bands (seaborn's percentile bootstrap)."""
KDE_MIN_RUNS = 3
"""Distinct points a group needs for its density contour."""
KDE_THRESHOLD = 0.05
"""One contour at the 5 % iso-proportion level of all groups' joint density (levels=1): it
encloses 95 % of the probability mass."""


def _figure(width: float, height: float) -> Figure:
    figure = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(figure)
    return figure


def _save(figure: Figure, path: str | Path) -> Figure:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    for suffix in (".png", ".pdf"):
        figure.savefig(path.with_suffix(suffix), dpi=150)
    return figure


def _math(name: str) -> str:
    return f"${name}$"


def _groups(frame: pd.DataFrame) -> list[str]:
    return [group for group in ALL_GROUPS if group in set(frame["group"])]


def _title(group: str) -> str:
    return f"{group}\n(beyond the paper)" if group in BEYOND_GROUPS else group


def _versus_params(runs: pd.DataFrame, columns: Sequence[Column], path: str | Path,
                   baselines: pd.DataFrame | None = None) -> Figure:
    """One row per column, one panel per group: median over seeds per architecture against the
    parameter count (one log x axis for all) per sub-group, its bootstrap confidence band, the
    champion marked by dotted lines;
    the ``baselines`` (:func:`cpgmlp.analysis.baselines`) of the column's metric on the servo
    set of the panel's runs as grey lines."""
    groups = _groups(runs)
    figure = _figure(3.2 * len(groups), 2.4 * len(columns))
    axes = figure.subplots(len(columns), len(groups), squeeze=False, sharex=True, sharey="row")
    for row, column in enumerate(columns):
        values = column_values(runs, column)
        best = champions(runs, column, groups).set_index("group")
        for col, group in enumerate(groups):
            ax, data = axes[row, col], values[values["group"] == group]
            subgroups = [s for s in (*SUBGROUPS, *BEYOND_SUBGROUPS) if s in set(data["subgroup"])]
            sns.lineplot(data=data, x="params", y="value", hue="subgroup", hue_order=subgroups,
                         palette=SUBGROUP_COLOURS, estimator="median",
                         errorbar=("ci", 100 * CONFIDENCE), n_boot=N_BOOT, seed=SEED,
                         marker="o", ax=ax, legend=row == 0)
            if group in best.index:
                _mark_champion(ax, data, best.loc[group])
            _mark_flagged(ax, data, data["params"])
            for baseline in _baselines_of(baselines, data):
                ax.axhline(getattr(baseline, column.metric), color="0.6",
                           linestyle=BASELINE_STYLES[baseline.baseline], linewidth=1)
            ax.set(xscale="log", xlabel="parameters", ylabel=_math(column.name))
            if row == 0:
                ax.set_title(_title(group))
    return _save(figure, path)


BASELINE_STYLES = {STILL: "--", RANDOM: "-."}


def _baselines_of(baselines: pd.DataFrame | None, data: pd.DataFrame) -> list[Any]:
    """The baselines on the servo sets of a panel's runs."""
    if baselines is None:
        return []
    return list(baselines[baselines["servo"].isin(set(data["servo"]))].itertuples())


def _mark_champion(ax: Axes, data: pd.DataFrame, champion: pd.Series) -> None:
    params = data.loc[data["arch"] == champion["arch"], "params"].iloc[0]
    ax.axvline(params, linestyle=":", color="0.3", linewidth=1)
    ax.axhline(champion["median"], linestyle=":", color="0.3", linewidth=1)
    ax.annotate(paper_label(champion["arch"]), (params, champion["median"]),
                textcoords="offset points", xytext=(3, 3), fontsize=8)


FLAGGED_STYLE = {"marker": "x", "color": "crimson", "s": 36, "zorder": 5, "linewidths": 1.5}
"""How a run whose champion fails a physics check (docs/methods.md §10) is drawn."""


def _mark_flagged(ax: Axes, data: pd.DataFrame, x: pd.Series) -> None:
    """Each run of ``data`` flagged by the physics checks as a cross at ``(x, value)``."""
    marked = flagged(data)
    if marked.any():
        ax.scatter(x[marked], data.loc[marked, "value"], **FLAGGED_STYLE)


def performance_figure(runs: pd.DataFrame, path: str | Path,
                       baselines: pd.DataFrame | None = None) -> Figure:
    """Performance R_s, R_g, R_k (runs trained on each) against the parameter count, with the
    untrained ``baselines`` as grey lines."""
    return _versus_params(runs, PERFORMANCE_COLUMNS, path, baselines)


def impact_figure(runs: pd.DataFrame, path: str | Path) -> Figure:
    """Parameter Impact I_s, I_g, I_k against the parameter count (needs :func:`add_impact`)."""
    return _versus_params(runs, IMPACT_COLUMNS, path)


def violin_figure(runs: pd.DataFrame, tests: pd.DataFrame, path: str | Path,
                  columns: Sequence[Column] = SUMMARY_COLUMNS) -> Figure:
    """Violins of each group's champion architecture per column, the tests' stars between groups.

    ``tests`` is :func:`~cpgmlp.analysis.significance.group_tests` of the same runs.
    """
    ncols = min(3, len(columns))
    nrows = -(-len(columns) // ncols)
    figure = _figure(3.4 * ncols, 3.0 * nrows)
    axes = figure.subplots(nrows, ncols, squeeze=False).ravel()
    for ax, column in zip(axes, columns, strict=False):
        data = champion_runs(runs, column)
        if data.empty:
            _not_run(ax, column)
            continue
        groups = _groups(data)
        sns.violinplot(data=data, x="group", y="value", order=groups, hue="group",
                       hue_order=groups, palette=GROUP_COLOURS, cut=0, inner="point", ax=ax)
        archs = data.groupby("group")["arch"].first()
        ax.set_xticks(range(len(groups)),
                      [f"{group}\n{paper_label(archs[group])}" for group in groups])
        ax.set(xlabel="", ylabel=_math(column.name))
        _mark_flagged(ax, data, data["group"].map(groups.index))
        _draw_stars(ax, tests[tests["column"] == column.name], groups, data["value"])
    for ax in axes[len(columns):]:
        ax.set_visible(False)
    return _save(figure, path)


def _not_run(ax: Axes, column: Column) -> None:
    """An empty panel for a column no run fills (a results config with a partial grid)."""
    ax.text(0.5, 0.5, "not run", ha="center", va="center", transform=ax.transAxes)
    ax.set(xticks=[], yticks=[], ylabel=_math(column.name))


def _draw_stars(ax: Axes, tests: pd.DataFrame, groups: list[str], values: pd.Series) -> None:
    """A bracket per test above the violins, labelled with its stars."""
    top, span = values.max(), (values.max() - values.min()) or 1.0
    step = 0.1 * span
    for level, test in enumerate(tests.itertuples(), start=1):
        x_a, x_b = groups.index(test.group_a), groups.index(test.group_b)
        y = top + level * step
        ax.plot([x_a, x_a, x_b, x_b], [y - step / 4, y, y, y - step / 4], color="0.2", lw=0.8)
        ax.text((x_a + x_b) / 2, y, test.stars, ha="center", va="bottom", fontsize=8)
    ax.set_ylim(top=top + (len(tests) + 1) * step)


def diversity_figure(runs: pd.DataFrame, pca: GaitPCA, path: str | Path,
                     rejected: pd.Series | None = None) -> Figure:
    """The gait PCA: per-group KDE contour covering 95 % of the density, every run as a point,
    the best run per (group, reward) highlighted (marker per reward); explained variance ratios
    on the axes. The runs ``rejected`` marks (every foot's fit rejected, indexed as ``runs``:
    :func:`~cpgmlp.analysis.diversity.all_rejected`) share one point; they count in the PCA and
    the contours, as in the paper, but are drawn apart: one grey cross with their number."""
    points = pca.coordinates.join(runs[["group", "reward"]])
    groups = _groups(points)
    failed = (pd.Series(False, index=points.index) if rejected is None
              else rejected.reindex(points.index, fill_value=False))
    figure = _figure(6.0, 5.0)
    ax = figure.subplots()
    # A density needs a spread of points: groups of fewer than KDE_MIN_RUNS distinct points (a
    # partial grid) are drawn as points only.
    distinct = points.drop_duplicates(["PC1", "PC2"]).groupby("group").size()
    dense = [group for group in groups if distinct.get(group, 0) >= KDE_MIN_RUNS]
    if dense:
        sns.kdeplot(data=points[points["group"].isin(dense)], x="PC1", y="PC2", hue="group",
                    hue_order=dense, palette=GROUP_COLOURS, common_norm=True, levels=1,
                    thresh=KDE_THRESHOLD, warn_singular=False, ax=ax)
    fitted = points[~failed]
    sns.scatterplot(data=fitted, x="PC1", y="PC2", hue="group", hue_order=groups,
                    palette=GROUP_COLOURS, s=10, alpha=0.4, legend=False, ax=ax)
    best = points.loc[best_runs(runs.loc[points.index]).index]
    sns.scatterplot(data=best[~failed.loc[best.index]], x="PC1", y="PC2", hue="group",
                    hue_order=groups, palette=GROUP_COLOURS, style="reward", s=120,
                    edgecolor="black", linewidth=1.2, ax=ax)
    if failed.any():
        x, y = points.loc[failed, ["PC1", "PC2"]].iloc[0]
        hidden = int(failed.loc[best.index].sum())
        ax.scatter([x], [y], marker="X", s=90, color="0.4", zorder=3)
        ax.annotate(f"{int(failed.sum())} runs with every foot fit rejected"
                    + (f", {hidden} of them best runs" if hidden else ""),
                    (x, y), textcoords="offset points", xytext=(8, -12), fontsize=8, color="0.3")
    ratio = pca.explained_variance_ratio
    ax.set(xlabel=f"PC1 ({ratio['PC1']:.1%} of variance)",
           ylabel=f"PC2 ({ratio['PC2']:.1%} of variance)")
    return _save(figure, path)


def learning_curve_figure(bands: pd.DataFrame, path: str | Path) -> Figure:
    """One row per reward, one panel per budget unit (CMA-ES and its variants count
    evaluations, PPO timesteps): per condition the median over seeds of the trained reward's
    value with its interquartile band, coloured by group. ``bands`` is
    :func:`cpgmlp.analysis.curves.curve_bands`."""
    rewards = [reward for reward in REWARDS if reward in set(bands["reward"])]
    units = {"evaluations": "CMA-ES", "timesteps": "PPO"}
    unit_of = {condition: get_trainer(condition.split("-", 1)[0]).unit
               for condition in set(bands.get("condition", []))}
    figure = _figure(9.0, 2.8 * max(1, len(rewards)))
    axes = figure.subplots(max(1, len(rewards)), 2, squeeze=False)
    for row, reward in zip(axes, rewards, strict=True):
        for ax, (unit, trainer) in zip(row, units.items(), strict=True):
            mine = bands[(bands["reward"] == reward) & bands["condition"].map(unit_of).eq(unit)]
            if mine.empty:
                ax.text(0.5, 0.5, "not run", ha="center", va="center", transform=ax.transAxes)
            for (group, _), line in mine.groupby(["group", "condition"], sort=False):
                colour = GROUP_COLOURS[group]
                ax.plot(line["spent"], line["median"], color=colour, lw=0.9, alpha=0.8)
                ax.fill_between(line["spent"], line["q1"], line["q3"], color=colour, alpha=0.15,
                                lw=0)
            ax.set(xlabel=unit, ylabel=_math(f"R_{REWARD_SUFFIX[reward]}"),
                   title=f"{trainer} on {_math(f'R_{REWARD_SUFFIX[reward]}')}")
    shown = _groups(bands) if len(bands) else list(GROUPS)
    handles = [Line2D([], [], color=GROUP_COLOURS[group], label=group) for group in shown]
    figure.legend(handles=handles, loc="outside lower center", ncols=len(handles))
    return _save(figure, path)
