"""The paper's figures from the run table (docs/methods.md §7.5), drawn on Agg canvases, saved
as PNG and PDF.

Every function takes DataFrames and an output path (its suffix is replaced by ``.png`` and
``.pdf``), writes both files and returns the figure. No pyplot state is touched.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import seaborn as sns
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import PathCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.text import Text
from matplotlib.transforms import Bbox

from cpgmlp.analysis.aggregate import flagged, marked, robust_view
from cpgmlp.analysis.champions import champion_runs, champions
from cpgmlp.analysis.columns import (
    IMPACT_COLUMNS,
    PERFORMANCE_COLUMNS,
    SUMMARY_COLUMNS,
    Column,
    column_values,
)
from cpgmlp.analysis.diversity import GaitPCA, best_runs, loading_shares
from cpgmlp.analysis.formats import number as write_number
from cpgmlp.analysis.formats import percent
from cpgmlp.analysis.labels import (
    ALL_GROUPS,
    BEYOND_GROUPS,
    GROUPS,
    RANDOM,
    REWARD_SUFFIX,
    STILL,
    paper_label,
)
from cpgmlp.analysis.robots import in_cell, nine_cells
from cpgmlp.controllers import architecture
from cpgmlp.simulation.rewards import REWARDS
from cpgmlp.training.trainers import get as get_trainer

_TAB10 = sns.color_palette("tab10", 10)
GROUP_COLOURS = dict(zip(ALL_GROUPS, [colour for i, colour in enumerate(_TAB10) if i != 7],
                         strict=False))
"""CPGs blue, CMA-ES MLPs orange, PPO MLPs green, as in the paper; then the groups beyond it
(tab10 without its grey, which marks what belongs to no group)."""
GROUP_MARKERS = dict(zip(ALL_GROUPS, ("o", "s", "^", "D", "v", "p", "h", "*"), strict=True))
"""One marker shape per group, so that groups stay apart in print; none of them a cross or a
plus, which mark flagged and rejected runs (:data:`FLAGGED_MARKER`, :data:`REJECTED_MARKER`)."""
FLAGGED_MARKER = "X"
"""The shape of a run whose champion fails a physics check (docs/methods.md §10), drawn in its
group's colour."""
FLAGGED_LABEL = "flagged by the physics checks"
MARKED_LABEL = "robust mark: fragile or integrator (hollow)"
"""A run with a robust evaluation's mark (docs/methods.md §10.4) is drawn hollow, in its shape."""
REJECTED_MARKER = "+"
"""The one point of the gait PCA's runs whose every foot fit is rejected."""
DEPTH_STYLES = {None: "-", 0: "-", 1: "-", 2: "--"}
"""Line style of a series: CPGs and one-layer MLPs solid, two-layer MLPs dashed."""
EDGE = "0.15"
"""The edge of a filled point."""
LABEL_SIZE = 9
"""Font size (points) of the figures' labels: at least 10 px where the report shows them."""
KDE_MIN_RUNS = 3
"""Distinct points a group needs for its density contour."""
KDE_THRESHOLD = 0.05
"""One contour at the 5 % iso-proportion level of all groups' joint density (levels=1): it
encloses 95 % of the joint density's mass, not of each group's runs."""
JITTER_DECADES = 0.07
"""Width (decades of the log parameter axis) over which an architecture's seeds are spread."""
BASELINE_REACH = 0.3
"""An untrained baseline further than this share of a panel's data range beyond the data is
named above the panel instead of drawn, so that it does not squeeze the runs."""
PAPER_FIGURES = {PERFORMANCE_COLUMNS: 4, IMPACT_COLUMNS: 5}
"""The paper's figure of each set of columns; its panels (a)–(c) are the columns in order."""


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


def _depth(arch: str) -> int | None:
    """An MLP's number of hidden layers, None for a CPG."""
    return architecture(arch).depth


def group_label(group: str) -> str:
    """The legend name of a group's points."""
    return f"{group} (beyond the paper)" if group in BEYOND_GROUPS else group


def series_label(group: str, arch: str) -> str:
    """The legend name of an architecture's series, as the tables name groups: the group for a
    CPG, else the group and the MLP family (``CMA/MLP m0``, ``PPO/MLP m1_w``)."""
    depth = _depth(arch)
    name = group if depth is None else f"{group} m0" if depth == 0 else f"{group} m{depth}_w"
    return f"{name} (beyond the paper)" if group in BEYOND_GROUPS else name


def _draw_runs(ax: Axes, data: pd.DataFrame, x: pd.Series, y: pd.Series, size: float = 24,
               best: bool = False) -> None:
    """Every run of ``data`` as a point at ``(x, y)`` in its group's colour and shape; a run
    flagged by the physics checks as :data:`FLAGGED_MARKER`, a run with a robust mark hollow
    (edged in its colour). ``best``: filled points get a black edge."""
    keys = [data["group"], flagged(data).rename("flag"), marked(data).rename("mark")]
    for (group, flag, mark), rows in data.groupby(keys, sort=False):
        colour = GROUP_COLOURS[group]
        ax.scatter(x[rows.index], y[rows.index], s=size,
                   marker=FLAGGED_MARKER if flag else GROUP_MARKERS[group],
                   facecolors="white" if mark else colour,
                   edgecolors=colour if mark else "black" if best else EDGE,
                   linewidths=(2.0 if best else 1.2) if mark else 1.2 if best else 0.5,
                   zorder=4 if best else 3)


def _group_handle(group: str) -> Line2D:
    return Line2D([], [], linestyle="none", marker=GROUP_MARKERS[group], markersize=7,
                  markerfacecolor=GROUP_COLOURS[group], markeredgecolor=EDGE)


def _status_handles(data: pd.DataFrame) -> dict[str, Line2D]:
    """The legend entries of the flagged and marked runs of ``data``, if it has any."""
    handles = {}
    if flagged(data).any():
        handles[FLAGGED_LABEL] = Line2D([], [], linestyle="none", marker=FLAGGED_MARKER,
                                        markersize=8, markerfacecolor="0.6",
                                        markeredgecolor=EDGE)
    if marked(data).any():
        handles[MARKED_LABEL] = Line2D([], [], linestyle="none", marker="o", markersize=7,
                                       markerfacecolor="white", markeredgecolor="0.35",
                                       markeredgewidth=1.2)
    return handles


_LABEL_OFFSETS = ((6, 4), (6, -12), (-6, 4), (-6, -12), (0, 12), (0, -22), (16, 16),
                  (16, -26), (-16, 16), (-16, -26), (28, 0), (-28, 0))
"""Offsets (points) tried in turn for a label beside its point; the far ones get a leader."""


def _place_labels(ax: Axes, labels: Sequence[tuple[str, float, float]]) -> list[Text]:
    """Annotate each ``(text, x, y)`` at the first of :data:`_LABEL_OFFSETS` whose text box
    (padded by 1.5 points) stays in the axes and overlaps no label placed before and no point
    drawn but its own; failing that, where it overlaps least (labels and the axes' frame weigh
    ten times a point). The figure's layout is fixed first, so that the boxes are the ones
    drawn."""
    figure = ax.get_figure()
    if figure.get_layout_engine() is not None:
        figure.draw_without_rendering()
        figure.set_layout_engine("none")
    renderer = figure.canvas.get_renderer()
    pad = 1.5 * figure.dpi / 72  # points: text extents differ slightly between resolutions
    points = _point_boxes(ax)
    placed: list[Text] = []
    taken: list[Bbox] = []
    for text, x, y in labels:
        own = ax.transData.transform((x, y))
        others = [box for box in points if not box.contains(*own)]
        best: tuple[float, Text, Bbox] | None = None
        for dx, dy in _LABEL_OFFSETS:
            note = ax.annotate(text, (x, y), textcoords="offset points", xytext=(dx, dy),
                               ha="left" if dx >= 0 else "right", fontsize=LABEL_SIZE - 1,
                               zorder=6, arrowprops={"arrowstyle": "-", "lw": 0.5,
                                                     "color": "0.3", "shrinkB": 6}
                               if abs(dx) + abs(dy) > 20 else None)
            note.update_positions(renderer)
            box = Text.get_window_extent(note, renderer).padded(pad)
            cost = (10 * (_overlap(box, taken) + box.width * box.height
                          - _overlap(box, [ax.bbox])) + _overlap(box, others))
            if best is None or cost < best[0]:
                if best is not None:
                    best[1].remove()
                best = (cost, note, box)
            else:
                note.remove()
            if cost == 0:
                break
        placed.append(best[1])
        taken.append(best[2])
    return placed


def _point_boxes(ax: Axes) -> list[Bbox]:
    """A box (display units) around every scatter point of ``ax``, as wide as its marker."""
    boxes = []
    for points in ax.collections:
        if not isinstance(points, PathCollection) or not len(points.get_offsets()):
            continue
        sizes = np.resize(points.get_sizes(), len(points.get_offsets()))
        for (x, y), size in zip(ax.transData.transform(points.get_offsets()), sizes,
                                strict=True):
            half = np.sqrt(size) * ax.get_figure().dpi / 72 / 2
            boxes.append(Bbox.from_bounds(x - half, y - half, 2 * half, 2 * half))
    return boxes


def _overlap(box: Bbox, others: Sequence[Bbox]) -> float:
    """The area ``box`` shares with ``others``, summed."""
    def area(other: Bbox) -> float:
        width = min(box.x1, other.x1) - max(box.x0, other.x0)
        height = min(box.y1, other.y1) - max(box.y0, other.y0)
        return max(width, 0.0) * max(height, 0.0)

    return sum(area(other) for other in others)


def _spread(data: pd.DataFrame, by: Sequence[str] = ("group",),
            width: float = 0.24) -> pd.Series:
    """Each run's offset from its place: the runs of each ``by`` key evenly over ``width`` in
    seed order, so that every run has its own point."""
    keys = [data[name] for name in by]
    rank = data.groupby(keys)["seed"].rank(method="first") - 1
    size = data.groupby(keys)["seed"].transform("size")
    return (rank / (size - 1).where(size > 1, 1) - 0.5).where(size > 1, 0.0) * width


def _versus_params(runs: pd.DataFrame, columns: Sequence[Column], path: str | Path,
                   baselines: pd.DataFrame | None = None) -> Figure:
    """One panel per column with runs (the paper's figure :data:`PAPER_FIGURES`, panels (a)–(c)),
    the parameter count on a log x axis: every seed as a point in its group's colour and shape
    (:func:`_draw_runs`: flagged runs as crosses, marked runs hollow), each architecture's
    median over seeds as a bar; a family of two or more architectures joined by its medians'
    line and its seeds' min–max band; each paper group's champion circled, named and projected
    (dotted); the untrained ``baselines`` of the runs' servo setting as grey lines. The legend
    holds what is drawn. The figure's ``panels`` attribute counts the panels drawn."""
    shown = [column for column in columns if not column_values(runs, column).empty]
    figure = _figure(7.5, 2.7 * max(1, len(shown)) + 1.1)
    axes = figure.subplots(max(1, len(shown)), 1, squeeze=False, sharex=True)[:, 0]
    groups: dict[str, Any] = {}
    lines: dict[str, Any] = {}
    marks: dict[str, Any] = {}
    floors: dict[str, Any] = {}
    names: list[tuple[Axes, list[tuple[str, float, float]]]] = []
    for ax, column in zip(axes, shown, strict=False):
        values = column_values(runs, column)
        groups.update({group_label(g): _group_handle(g) for g in _groups(values)})
        _draw_runs(ax, values, values["params"]
                   * 10 ** _spread(values, ("group", "arch"), JITTER_DECADES), values["value"])
        lines.update(_draw_medians(ax, values))
        names.append((ax, _draw_champions(ax, runs, column, values)))
        floors.update(_draw_baselines(ax, _baselines_of(baselines, values), column, values))
        _style_panel(ax, column, columns)
    axes[-1].set_xlabel("parameters (log scale; PPO's include its critic)", fontsize=LABEL_SIZE)
    marks["median over seeds"] = Line2D([], [], linestyle="none", marker="_", markersize=12,
                                        markeredgewidth=2, color=EDGE)
    if any(labels for _, labels in names):
        marks["champion: best median of its group (dotted: its level)"] = Line2D(
            [], [], linestyle=":", marker="o", markerfacecolor="none", markeredgecolor="black",
            color="0.4", markersize=9)
    status = _status_handles(pd.concat([column_values(runs, c) for c in shown])) if shown else {}
    handles = {**groups, **lines, **marks, **status, **floors}
    figure.legend(handles=list(handles.values()), labels=list(handles), loc="outside lower center",
                  ncols=2, fontsize=LABEL_SIZE, frameon=False)
    for ax, labels in names:
        _place_labels(ax, labels)
    figure.panels = len(shown)
    return _save(figure, path)


def _draw_medians(ax: Axes, values: pd.DataFrame) -> dict[str, Line2D]:
    """Each architecture's median over seeds as a bar in its group's colour; each family of
    two or more architectures as a line through its medians over its seeds' min–max band.
    Returns the lines' legend entries (line and group shape), by series label: a CPG group's
    replaces its points' entry."""
    per_arch = (values.groupby(["group", "arch", "params"], sort=False)["value"]
                .agg(["median", "min", "max"]).reset_index())
    ax.scatter(per_arch["params"], per_arch["median"], marker="_", s=220, linewidths=2.2,
               color=[GROUP_COLOURS[group] for group in per_arch["group"]], zorder=4)
    drawn = {}
    series = per_arch.apply(lambda row: series_label(row["group"], row["arch"]), axis=1)
    for label, family in per_arch.groupby(series, sort=False):
        if len(family) < 2:
            continue
        family = family.sort_values("params")
        group = family["group"].iloc[0]
        style = {"color": GROUP_COLOURS[group], "lw": 1.4,
                 "linestyle": DEPTH_STYLES[_depth(family["arch"].iloc[0])]}
        ax.plot(family["params"], family["median"], zorder=2, **style)
        ax.fill_between(family["params"], family["min"], family["max"], color=style["color"],
                        alpha=0.12, lw=0)
        drawn[label] = Line2D([], [], marker=GROUP_MARKERS[group], markersize=7,
                              markerfacecolor=style["color"], markeredgecolor=EDGE, **style)
    return drawn


def _draw_champions(ax: Axes, runs: pd.DataFrame, column: Column,
                    values: pd.DataFrame) -> list[tuple[str, float, float]]:
    """Each paper group's champion circled at its median, with a dotted line at that level;
    returns the labels to place (its name at its median)."""
    labels = []
    for champion in champions(runs, column, groups=GROUPS).itertuples():
        params = values.loc[(values["group"] == champion.group)
                            & (values["arch"] == champion.arch), "params"].iloc[0]
        ax.scatter([params], [champion.median], s=170, facecolors="none", edgecolors="black",
                   linewidths=1.1, zorder=5)
        ax.axhline(champion.median, color=GROUP_COLOURS[champion.group], linestyle=":", lw=1,
                   zorder=1)
        labels.append((paper_label(champion.arch), params, champion.median))
    return labels


BASELINE_STYLES = {STILL: "--", RANDOM: "-."}


def _baselines_of(baselines: pd.DataFrame | None, data: pd.DataFrame) -> list[Any]:
    """The baselines on the servo sets of a panel's runs."""
    if baselines is None:
        return []
    return list(baselines[baselines["servo"].isin(set(data["servo"]))].itertuples())


def _draw_baselines(ax: Axes, baselines: Sequence[Any], column: Column,
                    values: pd.DataFrame) -> dict[str, Line2D]:
    """Each baseline within :data:`BASELINE_REACH` of the panel's data as a grey line (returned
    by legend label); those beyond it named with their value above the panel's right corner."""
    low, high = values["value"].min(), values["value"].max()
    reach = BASELINE_REACH * ((high - low) or 1.0)
    drawn, beyond = {}, []
    for baseline in baselines:
        level = getattr(baseline, column.metric)
        if low - reach <= level <= high + reach:
            drawn[f"untrained: {baseline.baseline}"] = ax.axhline(
                level, color="0.55", lw=1, linestyle=BASELINE_STYLES[baseline.baseline])
        else:
            side = "below" if level < low else "above"
            beyond.append(f"untrained, {baseline.baseline}: {write_number(level)} ({side})")
    if beyond:
        ax.set_title("; ".join(beyond), loc="right", fontsize=LABEL_SIZE - 1, color="0.35")
    return drawn


def _style_panel(ax: Axes, column: Column, columns: Sequence[Column]) -> None:
    """Log x, the column's name as y label, the paper's panel as title."""
    letter = "abc"[list(columns).index(column)]
    figure = PAPER_FIGURES.get(tuple(columns))
    paper = f" (cf. the paper's Figure {figure}{letter})" if figure else ""
    ax.set_title(f"{_math(column.name)}{paper}", fontsize=LABEL_SIZE, loc="left")
    ax.set_xscale("log")
    ax.xaxis.set_tick_params(labelbottom=True)
    ax.set_ylabel(_math(column.name), fontsize=LABEL_SIZE)
    ax.tick_params(labelsize=LABEL_SIZE)
    ax.grid(alpha=0.3, lw=0.5)


def performance_figure(runs: pd.DataFrame, path: str | Path,
                       baselines: pd.DataFrame | None = None) -> Figure:
    """Performance R_s, R_g, R_k (runs trained on each) against the parameter count, with the
    untrained ``baselines`` (:func:`_versus_params`; the paper's Figure 4)."""
    return _versus_params(runs, PERFORMANCE_COLUMNS, path, baselines)


def impact_figure(runs: pd.DataFrame, path: str | Path) -> Figure:
    """Parameter Impact I_s, I_g, I_k against the parameter count (needs :func:`add_impact`;
    the paper's Figure 5)."""
    return _versus_params(runs, IMPACT_COLUMNS, path)


MIN_VIOLIN = 10
"""Fewest runs of every group of a panel for violins; below, boxes with every run as a point."""


def violin_figure(runs: pd.DataFrame, tests: pd.DataFrame, path: str | Path,
                  columns: Sequence[Column] = SUMMARY_COLUMNS) -> Figure:
    """Violins (boxes below :data:`MIN_VIOLIN` runs a group) of each group's champion
    architecture per column with every run as a point (:func:`_draw_runs`), the tests' stars
    between groups; a legend of the flagged and marked runs' shapes, if any.

    ``tests`` is :func:`~cpgmlp.analysis.significance.group_tests` of the same runs.
    """
    ncols = min(3, len(columns))
    nrows = -(-len(columns) // ncols)
    figure = _figure(3.4 * ncols, 3.0 * nrows + 0.4)
    axes = figure.subplots(nrows, ncols, squeeze=False).ravel()
    drawn = []
    for ax, column in zip(axes, columns, strict=False):
        data = champion_runs(runs, column)
        if data.empty:
            _not_run(ax, column)
            continue
        drawn.append(data)
        groups = _groups(data)
        style = {"data": data, "x": "group", "y": "value", "order": groups, "hue": "group",
                 "hue_order": groups, "palette": GROUP_COLOURS, "legend": False, "ax": ax}
        if data.groupby("group").size().min() >= MIN_VIOLIN:
            sns.violinplot(**style, cut=0, inner=None, alpha=0.35)
        else:  # a density of a few values would invent a shape: show them
            sns.boxplot(**style, width=0.5, fliersize=0, boxprops={"alpha": 0.35})
        x = data["group"].map(groups.index).astype(float) + _spread(data)
        _draw_runs(ax, data, x, data["value"], size=30)
        archs = data.groupby("group")["arch"].first()
        ax.set_xticks(range(len(groups)),
                      [f"{group}\n{paper_label(archs[group])}" for group in groups])
        ax.set(xlabel="", ylabel=_math(column.name))
        _draw_stars(ax, tests[tests["column"] == column.name], groups, data["value"])
    for ax in axes[len(columns):]:
        ax.set_visible(False)
    status = _status_handles(pd.concat(drawn)) if drawn else {}
    if status:
        figure.legend(handles=list(status.values()), labels=list(status),
                      loc="outside lower center", ncols=2, fontsize=LABEL_SIZE, frameon=False)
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


PARAMETER_NAMES = {"A": "amplitudes A", "f": "frequencies f", "phi": "phases φ",
                   "c": "offsets c"}


def pca_axis_label(pca: GaitPCA, component: str) -> str:
    """A PCA axis's label: its share of the variance and the foot parameter that dominates
    its loadings (:func:`~cpgmlp.analysis.diversity.loading_shares`)."""
    shares = loading_shares(pca).loc[component]
    top = shares.idxmax()
    return (f"{component} ({percent(pca.explained_variance_ratio[component])} of the variance; "
            f"loadings {percent(shares[top])} on the feet's {PARAMETER_NAMES[top]})")


def diversity_figure(runs: pd.DataFrame, pca: GaitPCA, path: str | Path,
                     rejected: pd.Series | None = None) -> Figure:
    """The gait PCA (the paper's Figure 6): per-group KDE contour at the 5 % iso-proportion
    level of the joint density, every run as a point (:func:`_draw_runs`), the best run per
    (group, reward) (:func:`~cpgmlp.analysis.diversity.best_runs`, the gait the report shows)
    large with a black edge and its reward named (labels placed apart). The
    runs ``rejected`` marks (every foot's fit rejected, indexed as ``runs``:
    :func:`~cpgmlp.analysis.diversity.all_rejected`) share one point; they count in the PCA
    and the contours, as in the paper, but are drawn apart: one black plus with their number,
    naming the groups none of whose runs is drawn elsewhere. Axes: the variance share and the
    dominant foot parameter of each component (:func:`pca_axis_label`). The legend, below the
    axes, shows each drawn group and the shapes of flagged and marked runs drawn."""
    points = pca.coordinates.join(runs[["group", "reward"]])
    groups = _groups(points)
    failed = (pd.Series(False, index=points.index) if rejected is None
              else rejected.reindex(points.index, fill_value=False))
    figure = _figure(6.4, 6.6)
    ax = figure.subplots()
    # A density needs a spread of points: groups of fewer than KDE_MIN_RUNS distinct points (a
    # partial grid) are drawn as points only.
    distinct = points.drop_duplicates(["PC1", "PC2"]).groupby("group").size()
    dense = [group for group in groups if distinct.get(group, 0) >= KDE_MIN_RUNS]
    if dense:
        sns.kdeplot(data=points[points["group"].isin(dense)], x="PC1", y="PC2", hue="group",
                    hue_order=dense, palette=GROUP_COLOURS, common_norm=True, levels=1,
                    thresh=KDE_THRESHOLD, warn_singular=False, legend=False, ax=ax)
    fitted = points[~failed]
    checked = runs.loc[fitted.index]
    _draw_runs(ax, checked, fitted["PC1"], fitted["PC2"], size=22)
    best = points.loc[best_runs(runs.loc[points.index]).index]
    shown = best[~failed.loc[best.index]]
    _draw_runs(ax, runs.loc[shown.index], shown["PC1"], shown["PC2"], size=130, best=True)
    drawn = [group for group in groups if (fitted["group"] == group).any()]
    handles = {group_label(group): _group_handle(group) for group in drawn}
    handles.update(_status_handles(checked))
    if failed.any():
        handles[_rejected_label(points, failed, best, drawn)] = _draw_rejected(ax, points, failed)
    ax.set(xlabel=pca_axis_label(pca, "PC1"), ylabel=pca_axis_label(pca, "PC2"))
    figure.legend(handles=list(handles.values()), labels=list(handles),
                  loc="outside lower center", ncols=2, fontsize=LABEL_SIZE - 1, frameon=False)
    _place_labels(ax, [(_math(f"R_{REWARD_SUFFIX[run.reward]}"), run.PC1, run.PC2)
                       for run in shown.itertuples()])
    return _save(figure, path)


def _draw_rejected(ax: Axes, points: pd.DataFrame, failed: pd.Series) -> Line2D:
    """The shared point of the runs whose every foot fit is rejected; its legend entry."""
    x, y = points.loc[failed, ["PC1", "PC2"]].iloc[0]
    ax.scatter([x], [y], marker=REJECTED_MARKER, s=160, color="black", linewidths=2, zorder=3)
    return Line2D([], [], linestyle="none", marker=REJECTED_MARKER, color="black",
                  markersize=10, markeredgewidth=2)


def _rejected_label(points: pd.DataFrame, failed: pd.Series, best: pd.DataFrame,
                    drawn: list[str]) -> str:
    """How many runs share the rejected point, how many best runs among them and the groups
    with no run drawn elsewhere."""
    count, hidden = int(failed.sum()), int(failed.loc[best.index].sum())
    unseen = [group for group in _groups(points) if group not in drawn]
    return (f"{count} run{'' if count == 1 else 's'} with every foot fit rejected"
            + (f"\n({hidden} of them {'a best run' if hidden == 1 else 'best runs'})"
               if hidden else "")
            + (f"\n(every run of {', '.join(unseen)})" if unseen else ""))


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
                ax.plot(line["spent"], line["median"], color=colour, lw=0.9, alpha=0.8,
                        marker=GROUP_MARKERS[group], markersize=3)
                ax.fill_between(line["spent"], line["q1"], line["q3"], color=colour, alpha=0.15,
                                lw=0)
            ax.set(xlabel=unit, ylabel=_math(f"R_{REWARD_SUFFIX[reward]}"),
                   title=f"{trainer} on {_math(f'R_{REWARD_SUFFIX[reward]}')}")
    shown = _groups(bands) if len(bands) else list(GROUPS)
    handles = [Line2D([], [], color=GROUP_COLOURS[group], marker=GROUP_MARKERS[group],
                      label=group) for group in shown]
    figure.legend(handles=handles, loc="outside lower center", ncols=min(4, len(handles)),
                  fontsize=LABEL_SIZE, frameon=False)
    return _save(figure, path)


def robot_medians_figure(fits: pd.DataFrame, runs: pd.DataFrame, path: str | Path) -> Figure:
    """The nine champion cells on each servo setting beside the paper's
    (:func:`cpgmlp.analysis.robots.cell_fits` of ``runs``): one panel per cell (rows: groups,
    columns: R_s, R_g, R_k), per setting our median (filled: robust, hollow: recorded) with the
    95 % interval of its fit to the paper's median, each run's robust value beside them
    (:func:`_draw_runs`: flagged runs as crosses, marked runs hollow), and the paper's median as
    a dashed line."""
    columns = list(dict.fromkeys(fits["column"]))
    groups = [group for group in GROUPS if group in set(fits["group"])]
    settings = list(dict.fromkeys(fits["servo"]))
    robust = robust_view(runs[runs["servo"].isin(settings)])
    cells_of = {(cell.group, cell.column): cell for cell in nine_cells().itertuples(index=False)}
    figure = _figure(3.4 * len(columns), 2.4 * len(groups))
    axes = figure.subplots(len(groups), len(columns), squeeze=False)
    for (row, group), (col, column) in itertools.product(enumerate(groups), enumerate(columns)):
        ax = axes[row][col]
        cells = fits[(fits["group"] == group) & (fits["column"] == column)]
        for offset, (number, filled) in zip((-0.12, 0.12), (("robust", True), ("recorded", False)),
                                            strict=True):
            mine = cells[cells["number"] == number].set_index("servo").reindex(settings)
            x = [i + offset for i in range(len(settings))]
            ratio = mine["scale"] == "ratio"
            low = (mine["low"] * mine["paper"]).where(ratio, mine["low"] + mine["paper"])
            high = (mine["high"] * mine["paper"]).where(ratio, mine["high"] + mine["paper"])
            colour = GROUP_COLOURS[group]
            ax.errorbar(x, mine["median"], yerr=[mine["median"] - low, high - mine["median"]],
                        fmt="o", color=colour, mfc=colour if filled else "white", capsize=2,
                        label=number)
        cell = cells_of[group, column]
        mine = robust[in_cell(robust, cell)]
        position = mine["servo"].map({servo: i - 0.32 for i, servo in enumerate(settings)})
        _draw_runs(ax, mine, position, mine[cell.metric], size=10)
        ax.axhline(cells["paper"].iloc[0], color="0.3", linestyle="--", linewidth=1,
                   label="paper")
        ax.set_xticks(range(len(settings)), settings, rotation=15, fontsize=7)
        ax.set_title(f"{group} {cells['arch'].iloc[0]}, {_math(column)}", fontsize=9)
    handles, labels = axes[0][0].get_legend_handles_labels()
    status = _status_handles(robust)
    axes[0][0].legend([*handles, *status.values()], [*labels, *status], fontsize=6, loc="best")
    return _save(figure, path)
