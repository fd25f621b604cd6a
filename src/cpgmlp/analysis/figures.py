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

import pandas as pd
import seaborn as sns
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import to_rgb
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from cpgmlp.analysis.aggregate import flagged
from cpgmlp.analysis.champions import champion_runs, champions
from cpgmlp.analysis.columns import (
    IMPACT_COLUMNS,
    PERFORMANCE_COLUMNS,
    SUMMARY_COLUMNS,
    Column,
    column_values,
)
from cpgmlp.analysis.diversity import GaitPCA, best_runs
from cpgmlp.analysis.labels import (
    ALL_GROUPS,
    BEYOND_GROUPS,
    GROUPS,
    RANDOM,
    REWARD_SUFFIX,
    STILL,
    arch_key,
    paper_label,
)
from cpgmlp.controllers import architecture
from cpgmlp.rewards import REWARDS
from cpgmlp.trainers import get as get_trainer

_TAB10 = sns.color_palette("tab10", 10)
GROUP_COLOURS = dict(zip(ALL_GROUPS, [colour for i, colour in enumerate(_TAB10) if i != 7],
                         strict=False))
"""CPGs blue, CMA-ES MLPs orange, PPO MLPs green, as in the paper; then the groups beyond it
(tab10 without its grey, which marks what belongs to no group)."""
GROUP_MARKERS = dict(zip(ALL_GROUPS, ("o", "s", "^", "D", "v", "p", "h", "*"), strict=True))
"""One marker shape per group, so that groups stay apart in print; none of them a cross or a
plus, which mark flagged and rejected runs (:data:`FLAGGED_STYLE`, :data:`REJECTED_MARKER`)."""
DEPTH_STYLES = {None: "-", 0: "-", 1: "-", 2: "--"}
"""Line style of a series: CPGs and one-layer MLPs solid, two-layer MLPs dashed."""
LABEL_SIZE = 9
"""Font size (points) of the figures' labels: at least 10 px where the report shows them."""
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


def _depth(arch: str) -> int | None:
    """An MLP's number of hidden layers, None for a CPG."""
    return architecture(arch).depth


def series_label(group: str, arch: str) -> str:
    """The legend name of an architecture's series, as the tables name groups: the group for a
    CPG, else the group and the MLP family (``CMA/MLP m0``, ``PPO/MLP m1_w``)."""
    depth = _depth(arch)
    name = group if depth is None else f"{group} m0" if depth == 0 else f"{group} m{depth}_w"
    return f"{name} (beyond the paper)" if group in BEYOND_GROUPS else name


def _series_colour(group: str, arch: str) -> tuple[float, float, float]:
    """The group's colour, darker for perceptrons and lighter for two hidden layers."""
    base = to_rgb(GROUP_COLOURS[group])
    depth = _depth(arch)
    if depth is None:
        return base
    shade = {0: -0.35, 1: 0.0, 2: 0.35}[depth]
    target = (0.0, 0.0, 0.0) if shade < 0 else (1.0, 1.0, 1.0)
    return tuple(c + abs(shade) * (t - c) for c, t in zip(base, target, strict=True))


def _series(values: pd.DataFrame) -> list[tuple[str, str, pd.DataFrame]]:
    """The series of a panel: (group, a representative architecture, its runs) per group and
    MLP family, in the groups' order."""
    keys = values.apply(lambda row: series_label(row["group"], row["arch"]), axis=1)
    order = sorted(set(keys), key=lambda key: (
        ALL_GROUPS.index(values.loc[keys == key, "group"].iloc[0]),
        arch_key(values.loc[keys == key, "arch"].iloc[0])))
    return [(values.loc[keys == key, "group"].iloc[0], values.loc[keys == key, "arch"].iloc[0],
             values[keys == key]) for key in order]


def _versus_params(runs: pd.DataFrame, columns: Sequence[Column], path: str | Path,
                   baselines: pd.DataFrame | None = None) -> Figure:
    """One panel per column with runs: per group and MLP family, every seed as a point, the
    median over seeds per architecture as a line and the seeds' range as a band, against the
    parameter count (log x); each paper group's champion circled and named; runs flagged by the
    physics checks as red crosses; the untrained ``baselines`` of the runs' servo setting as
    grey lines. The figure's ``panels`` attribute counts the panels drawn (all with data)."""
    shown = [column for column in columns if not column_values(runs, column).empty]
    figure = _figure(7.5, 2.9 * max(1, len(shown)) + 0.9)
    axes = figure.subplots(max(1, len(shown)), 1, squeeze=False, sharex=True)[:, 0]
    handles: dict[str, Any] = {}
    for ax, column in zip(axes, shown, strict=False):
        values = column_values(runs, column)
        for group, arch, data in _series(values):
            colour, marker = _series_colour(group, arch), GROUP_MARKERS[group]
            per_arch = data.groupby("params")["value"].agg(["median", "min", "max"])
            label = series_label(group, arch)
            ax.scatter(data["params"], data["value"], color=colour, marker=marker, s=14,
                       alpha=0.55, linewidths=0)
            line = ax.plot(per_arch.index, per_arch["median"], color=colour, marker=marker,
                           markersize=5, linestyle=DEPTH_STYLES[_depth(arch)], lw=1.4)[0]
            ax.fill_between(per_arch.index, per_arch["min"], per_arch["max"], color=colour,
                            alpha=0.15, lw=0)
            handles.setdefault(label, line)
        for champion in champions(runs, column, groups=GROUPS).itertuples():
            params = values.loc[(values["group"] == champion.group)
                                & (values["arch"] == champion.arch), "params"].iloc[0]
            ax.scatter([params], [champion.median], s=140, facecolors="none",
                       edgecolors="black", linewidths=1.1, zorder=4)
            ax.annotate(paper_label(champion.arch), (params, champion.median),
                        textcoords="offset points", xytext=(6, 5), fontsize=LABEL_SIZE - 1)
        _mark_flagged(ax, values, values["params"])
        for baseline in _baselines_of(baselines, values):
            handles.setdefault(f"untrained: {baseline.baseline}", ax.axhline(
                getattr(baseline, column.metric), color="0.55", lw=1,
                linestyle=BASELINE_STYLES[baseline.baseline]))
        ax.set_xscale("log")
        ax.xaxis.set_tick_params(labelbottom=True)
        ax.set_xlabel("parameters", fontsize=LABEL_SIZE)
        ax.set_ylabel(_math(column.name), fontsize=LABEL_SIZE)
        ax.tick_params(labelsize=LABEL_SIZE)
        ax.grid(alpha=0.3, lw=0.5)
    if flagged(runs).any():
        handles[FLAGGED_LABEL] = _flagged_handle()
    handles["champion (best median)"] = Line2D([], [], linestyle="none", marker="o",
                                               markerfacecolor="none", markeredgecolor="black",
                                               markersize=9)
    figure.legend(handles=list(handles.values()), labels=list(handles), loc="outside lower center",
                  ncols=2, fontsize=LABEL_SIZE, frameon=False)
    figure.panels = len(shown)
    return _save(figure, path)


BASELINE_STYLES = {STILL: "--", RANDOM: "-."}


def _baselines_of(baselines: pd.DataFrame | None, data: pd.DataFrame) -> list[Any]:
    """The baselines on the servo sets of a panel's runs."""
    if baselines is None:
        return []
    return list(baselines[baselines["servo"].isin(set(data["servo"]))].itertuples())


FLAGGED_STYLE = {"marker": "x", "color": "crimson", "s": 36, "zorder": 5, "linewidths": 1.5}
"""How a run whose champion fails a physics check (docs/methods.md §10) is drawn."""
FLAGGED_LABEL = "flagged by the physics checks"
REJECTED_MARKER = "+"
"""The one point of the gait PCA's runs whose every foot fit is rejected."""


def _mark_flagged(ax: Axes, data: pd.DataFrame, x: pd.Series, y: pd.Series | None = None) -> None:
    """Each run of ``data`` flagged by the physics checks as a cross at ``(x, y)``, ``y`` its
    ``value`` unless given."""
    marked = flagged(data)
    y = data["value"] if y is None else y
    if marked.any():
        ax.scatter(x[marked], y[marked], **FLAGGED_STYLE)


def _flagged_handle() -> Line2D:
    """The legend entry of :func:`_mark_flagged`'s crosses."""
    return Line2D([], [], linestyle="none", marker=FLAGGED_STYLE["marker"],
                  color=FLAGGED_STYLE["color"])


def performance_figure(runs: pd.DataFrame, path: str | Path,
                       baselines: pd.DataFrame | None = None) -> Figure:
    """Performance R_s, R_g, R_k (runs trained on each) against the parameter count, with the
    untrained ``baselines`` as grey lines (:func:`_versus_params`)."""
    return _versus_params(runs, PERFORMANCE_COLUMNS, path, baselines)


def impact_figure(runs: pd.DataFrame, path: str | Path) -> Figure:
    """Parameter Impact I_s, I_g, I_k against the parameter count (needs :func:`add_impact`)."""
    return _versus_params(runs, IMPACT_COLUMNS, path)


MIN_VIOLIN = 10
"""Fewest runs of every group of a panel for violins; below, boxes with every run as a point."""


def violin_figure(runs: pd.DataFrame, tests: pd.DataFrame, path: str | Path,
                  columns: Sequence[Column] = SUMMARY_COLUMNS) -> Figure:
    """Violins (boxes with every point below :data:`MIN_VIOLIN` runs a group) of each group's
    champion architecture per column, the tests' stars between groups.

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
        x = data["group"].map(groups.index).astype(float)
        if data.groupby("group").size().min() >= MIN_VIOLIN:
            sns.violinplot(data=data, x="group", y="value", order=groups, hue="group",
                           hue_order=groups, palette=GROUP_COLOURS, cut=0, inner="point",
                           ax=ax)
        else:  # a density of a few values would invent a shape: show them
            sns.boxplot(data=data, x="group", y="value", order=groups, hue="group",
                        hue_order=groups, palette=GROUP_COLOURS, width=0.5, fliersize=0,
                        boxprops={"alpha": 0.35}, ax=ax)
            x += _spread(data)
            for group, rows in data.groupby("group"):
                ax.scatter(x[rows.index], rows["value"], color=GROUP_COLOURS[group], s=36,
                           edgecolors="black", linewidths=0.6, zorder=3)
        archs = data.groupby("group")["arch"].first()
        ax.set_xticks(range(len(groups)),
                      [f"{group}\n{paper_label(archs[group])}" for group in groups])
        ax.set(xlabel="", ylabel=_math(column.name))
        _mark_flagged(ax, data, x)
        _draw_stars(ax, tests[tests["column"] == column.name], groups, data["value"])
    for ax in axes[len(columns):]:
        ax.set_visible(False)
    return _save(figure, path)


def _spread(data: pd.DataFrame, width: float = 0.24) -> pd.Series:
    """Each run's horizontal offset from its group's position: the group's runs evenly over
    ``width`` in seed order, so that a flagged run's cross lands on its own point."""
    rank = data.groupby("group")["seed"].rank(method="first") - 1
    size = data.groupby("group")["seed"].transform("size")
    return (rank / (size - 1).where(size > 1, 1) - 0.5).where(size > 1, 0.0) * width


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
    """The gait PCA: per-group KDE contour at the 5 % iso-proportion level of the joint
    density, every run as a point (colour and shape per group), the best run per (group,
    reward) large with a black edge and its reward named; explained variance ratios on the
    axes. The runs ``rejected`` marks (every foot's fit rejected, indexed as ``runs``:
    :func:`~cpgmlp.analysis.diversity.all_rejected`) share one point; they count in the PCA
    and the contours, as in the paper, but are drawn apart: one black plus with their
    number, naming the groups none of whose runs is drawn elsewhere. The legend shows each
    drawn group in its colour and shape. Every other run flagged by the physics checks
    carries a cross."""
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
    markers = {group: GROUP_MARKERS[group] for group in groups}
    sns.scatterplot(data=fitted, x="PC1", y="PC2", hue="group", hue_order=groups,
                    palette=GROUP_COLOURS, style="group", markers=markers, s=18, alpha=0.5,
                    legend=False, ax=ax)
    best = points.loc[best_runs(runs.loc[points.index]).index]
    shown = best[~failed.loc[best.index]]
    sns.scatterplot(data=shown, x="PC1", y="PC2", hue="group", hue_order=groups,
                    palette=GROUP_COLOURS, style="group", markers=markers, s=130,
                    edgecolor="black", linewidth=1.2, legend=False, ax=ax)
    for run in shown.itertuples():  # which reward each best run was trained on
        ax.annotate(_math(f"R_{REWARD_SUFFIX[run.reward]}"), (run.PC1, run.PC2),
                    textcoords="offset points", xytext=(7, 5), fontsize=LABEL_SIZE - 1)
    drawn = [group for group in groups if (fitted["group"] == group).any()]
    handles = [Line2D([], [], linestyle="none", marker=GROUP_MARKERS[group], markersize=10,
                      markerfacecolor=GROUP_COLOURS[group], markeredgecolor="black")
               for group in drawn]
    labels = list(drawn)
    checked = runs.loc[fitted.index]
    _mark_flagged(ax, checked, fitted["PC1"], fitted["PC2"])
    if flagged(checked).any():
        handles.append(_flagged_handle())
        labels.append(FLAGGED_LABEL)
    if failed.any():
        x, y = points.loc[failed, ["PC1", "PC2"]].iloc[0]
        hidden = int(failed.loc[best.index].sum())
        ax.scatter([x], [y], marker=REJECTED_MARKER, s=160, color="black", linewidths=2,
                   zorder=3)
        handles.append(Line2D([], [], linestyle="none", marker=REJECTED_MARKER, color="black",
                              markersize=10, markeredgewidth=2))
        count = int(failed.sum())
        unseen = [group for group in groups if group not in drawn]
        labels.append(f"{count} run{'' if count == 1 else 's'} with every foot fit rejected"
                      + (f"\n({hidden} of them {'a best run' if hidden == 1 else 'best runs'})"
                         if hidden else "")
                      + (f"\n(every run of {', '.join(unseen)})" if unseen else ""))
    ax.legend(handles, labels, fontsize=LABEL_SIZE - 1)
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


def robot_medians_figure(fits: pd.DataFrame, path: str | Path) -> Figure:
    """The nine champion cells on each servo setting beside the paper's
    (:func:`cpgmlp.analysis.robots.cell_fits`): one panel per cell (rows: groups, columns:
    R_s, R_g, R_k), per setting our median (filled: robust, hollow: recorded) with the 95 %
    interval of its fit to the paper's median, and the paper's median as a dashed line."""
    columns = list(dict.fromkeys(fits["column"]))
    groups = [group for group in GROUPS if group in set(fits["group"])]
    settings = list(dict.fromkeys(fits["servo"]))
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
        ax.axhline(cells["paper"].iloc[0], color="0.3", linestyle="--", linewidth=1,
                   label="paper")
        ax.set_xticks(range(len(settings)), settings, rotation=15, fontsize=7)
        ax.set_title(f"{group} {cells['arch'].iloc[0]}, {_math(column)}", fontsize=9)
    axes[0][0].legend(fontsize=7, loc="best")
    return _save(figure, path)
