"""The figure functions of cpgmlp.analysis.figures on a small synthetic table: what each
figure draws and lists, and the files written."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from matplotlib.axes import Axes
from matplotlib.collections import PathCollection
from matplotlib.colors import to_rgba
from matplotlib.figure import Figure
from matplotlib.markers import MarkerStyle
from matplotlib.text import Text

from cpgmlp.analysis import (
    FEATURES,
    RUN_COLUMNS,
    add_impact,
    diversity_figure,
    gait_pca,
    group_tests,
    impact_figure,
    performance_figure,
    violin_figure,
)
from cpgmlp.analysis.figures import (
    FLAGGED_LABEL,
    FLAGGED_MARKER,
    GROUP_COLOURS,
    GROUP_MARKERS,
    MARKED_LABEL,
    REJECTED_MARKER,
)

ARCHS = {  # group: (trainer, [(arch, subgroup, params)])
    "CMA/CPG": ("cma", [("cpg-0", "CC", 8), ("cpg-4", "CC", 30)]),
    "CMA/MLP": ("cma", [("mlp-0-0", "CM0", 72), ("mlp-1-2", "CM1", 42), ("mlp-1-4", "CM1", 78),
                        ("mlp-2-2", "CM2", 48)]),
    "PPO/MLP": ("ppo", [("mlp-0-0", "PM0", 89), ("mlp-1-4", "PM1", 125)]),
}
LINES = ["CMA/CPG", "CMA/MLP m1_w"]
"""The families of ARCHS with two architectures or more: the only ones drawn as lines."""
MEDIAN, CHAMPION = "median over seeds", "champion: best median of its group (dotted: its level)"


@pytest.fixture
def runs() -> pd.DataFrame:
    rng = np.random.default_rng(0)
    rows = [
        {"reward": reward, "trainer": trainer, "arch": arch, "condition": f"{trainer}-{arch}",
         "group": group, "subgroup": subgroup, "seed": seed, "params": params,
         "speed": rng.uniform(0, 1), "gym": rng.uniform(-10, 100), "kernels": rng.uniform(0, 12),
         "wall_time_s": 1.0, "run": f"{reward}/{trainer}-{arch}/seed-{seed}"}
        for reward in ("speed", "gym", "kernels")
        for group, (trainer, archs) in ARCHS.items()
        for arch, subgroup, params in archs
        for seed in (1, 2, 3)
    ]
    return add_impact(pd.DataFrame(rows, columns=list(RUN_COLUMNS)))


def assert_written(figure: Figure, path: Path) -> None:
    assert isinstance(figure, Figure)
    for suffix in (".png", ".pdf"):
        assert path.with_suffix(suffix).stat().st_size > 1000


def shape(points: PathCollection) -> str | None:
    """The marker a scatter was drawn with, recognised from its path."""
    path = points.get_paths()[0]
    for marker in (*GROUP_MARKERS.values(), FLAGGED_MARKER, REJECTED_MARKER, "_"):
        style = MarkerStyle(marker)
        expected = style.get_path().transformed(style.get_transform())
        if expected.vertices.shape == path.vertices.shape and np.allclose(
                expected.vertices, path.vertices):
            return marker
    return None


def scatters(ax: Axes, marker: str, small: bool = False) -> list[PathCollection]:
    """The scatters of ``ax`` drawn with ``marker`` (``small``: only runs' points, not the
    champions' circles or the best runs' large markers)."""
    return [c for c in ax.collections if isinstance(c, PathCollection)
            and len(c.get_offsets()) and shape(c) == marker
            and not (small and c.get_sizes()[0] >= 100)]


def legend_labels(figure: Figure) -> list[str]:
    return [text.get_text() for text in figure.legends[0].get_texts()]


def test_performance_figure_draws_every_seed_and_lists_only_what_it_draws(
        runs: pd.DataFrame, tmp_path: Path) -> None:
    figure = performance_figure(runs, tmp_path / "performance.png")
    assert_written(figure, tmp_path / "performance")
    assert len(figure.axes) == 3 == figure.panels  # one panel per reward, each with data
    assert [ax.get_title(loc="left") for ax in figure.axes] == [
        f"${name}$ (cf. the paper's Figure 4{letter})"
        for name, letter in (("R_s", "a"), ("R_g", "b"), ("R_k", "c"))]
    for ax, reward in zip(figure.axes, ("speed", "gym", "kernels"), strict=True):
        assert ax.get_xscale() == "log"
        trained = runs[runs["reward"] == reward]
        for group, rows in trained.groupby("group"):  # every seed, in its group's colour
            points = scatters(ax, GROUP_MARKERS[group], small=True)
            drawn = np.concatenate([c.get_offsets() for c in points])
            assert sorted(drawn[:, 1]) == pytest.approx(sorted(rows[reward]))
            colours = {tuple(c.get_facecolor()[0]) for c in points}
            assert colours == {to_rgba(GROUP_COLOURS[group])}  # opaque, never faint
        # one median bar per architecture; lines only through families of two or more
        assert sum(len(c.get_offsets()) for c in scatters(ax, "_")) == trained.groupby(
            ["group", "arch"]).ngroups
        assert len([line for line in ax.lines if len(line.get_xdata()) > 2
                    or line.get_transform() == ax.transData]) == len(LINES)
    assert legend_labels(figure) == ["CMA/CPG", "CMA/MLP", "PPO/MLP", "CMA/MLP m1_w", MEDIAN,
                                     CHAMPION]
    assert min(text.get_fontsize() for text in figure.legends[0].get_texts()) >= 9
    partial = runs[runs["reward"] != "gym"]
    assert performance_figure(partial, tmp_path / "partial").panels == 2  # no empty panel
    impact = impact_figure(runs, tmp_path / "sub" / "impact")
    assert_written(impact, tmp_path / "sub" / "impact")
    assert impact.axes[2].get_title(loc="left") == "$I_k$ (cf. the paper's Figure 5c)"


def test_flagged_and_marked_runs_keep_their_groups_colour(runs: pd.DataFrame,
                                                          tmp_path: Path) -> None:
    runs = runs.assign(flags=np.where(runs["seed"] == 2, "timestep", ""),
                       marks=np.where(runs["seed"] == 3, "fragile", ""))
    figure = performance_figure(runs, tmp_path / "performance")
    ax, speed = figure.axes[0], runs[runs["reward"] == "speed"]
    crosses = scatters(ax, FLAGGED_MARKER)
    flagged = speed[speed["seed"] == 2]
    assert sorted(np.concatenate([c.get_offsets() for c in crosses])[:, 1]) == pytest.approx(
        sorted(flagged["speed"]))
    assert {tuple(c.get_facecolor()[0]) for c in crosses} == {
        to_rgba(GROUP_COLOURS[group]) for group in ARCHS}
    hollow = [c for c in ax.collections if isinstance(c, PathCollection)
              and c.get_facecolor().size and tuple(c.get_facecolor()[0]) == to_rgba("white")]
    assert sorted(np.concatenate([c.get_offsets() for c in hollow])[:, 1]) == pytest.approx(
        sorted(speed.loc[speed["seed"] == 3, "speed"]))
    assert {tuple(c.get_edgecolor()[0]) for c in hollow} == {
        to_rgba(GROUP_COLOURS[group]) for group in ARCHS}
    assert legend_labels(figure)[-2:] == [FLAGGED_LABEL, MARKED_LABEL]


def test_a_baseline_far_from_the_runs_is_named_not_drawn(runs: pd.DataFrame,
                                                         tmp_path: Path) -> None:
    from cpgmlp.analysis.labels import RANDOM, STILL

    baselines = pd.DataFrame({"baseline": [STILL, RANDOM], "servo": ["legacy", "legacy"],
                              "speed": [0.0, 0.01], "gym": [-1.0, -900.0],
                              "kernels": [5.0, 4.9]})
    figure = performance_figure(runs.assign(servo="legacy"), tmp_path / "b", baselines)
    gym = figure.axes[1]
    assert gym.get_title(loc="right") == (f"untrained, {RANDOM}: -900 (below)")
    assert gym.get_ylim()[0] > -100  # the runs are not squeezed
    assert legend_labels(figure)[-2:] == [f"untrained: {STILL}", f"untrained: {RANDOM}"]


def test_violin_figure(runs: pd.DataFrame, tmp_path: Path) -> None:
    figure = violin_figure(runs, group_tests(runs), tmp_path / "violins")
    assert_written(figure, tmp_path / "violins")
    labels = {text.get_text() for ax in figure.axes for text in ax.texts}
    assert labels <= {"ns", "*", "**", "***", "****"} and labels
    # 3 runs a group: boxes with the points, no density
    assert not any(type(c).__name__ == "PolyCollection" and len(c.get_paths()[0].vertices) > 50
                   for ax in figure.axes for c in ax.collections)
    assert any(len(c.get_offsets()) == 3 for c in figure.axes[0].collections)
    assert not figure.legends  # nothing flagged or marked: no legend


def test_a_flagged_run_in_the_violins_is_its_own_point_in_its_groups_colour(
        runs: pd.DataFrame, tmp_path: Path) -> None:
    runs = runs.assign(flags=np.where(runs["seed"] == 2, "timestep", ""))
    figure = violin_figure(runs, group_tests(runs), tmp_path / "violins")
    ax = figure.axes[0]
    crosses = scatters(ax, FLAGGED_MARKER)
    assert {tuple(c.get_facecolor()[0]) for c in crosses} == {
        to_rgba(GROUP_COLOURS[group]) for group in ARCHS}
    points = np.concatenate([c.get_offsets() for c in ax.collections
                             if isinstance(c, PathCollection) and len(c.get_offsets())])
    assert len(points) == 9 and len({x for x, _ in points}) == 9  # every run its own place
    assert legend_labels(figure) == [FLAGGED_LABEL]


def features_of(runs: pd.DataFrame, seed: int = 1) -> pd.DataFrame:
    """Gait values whose frequencies vary most (as the fitted ones do), shifted per group."""
    rng = np.random.default_rng(seed)
    shift = runs["group"].map({"CMA/CPG": 0.0, "CMA/MLP": 0.5, "PPO/MLP": 1.0}).to_numpy()
    spread = np.array([0.01, 1.0, 0.3, 0.01] * 4)  # A, f, φ, c of each foot
    values = rng.normal(0, 1, (len(runs), 16)) * spread + shift[:, None]
    return pd.DataFrame(values, index=runs.index, columns=list(FEATURES))


def test_diversity_figure(runs: pd.DataFrame, tmp_path: Path) -> None:
    pca = gait_pca(features_of(runs))
    figure = diversity_figure(runs, pca, tmp_path / "diversity")
    assert_written(figure, tmp_path / "diversity")
    ratio = pca.explained_variance_ratio["PC1"]
    assert figure.axes[0].get_xlabel().startswith(f"PC1 ({ratio:.1%} of the variance; loadings ")
    assert figure.axes[0].get_xlabel().endswith("on the feet's frequencies f)")
    assert FLAGGED_LABEL not in legend_labels(figure)
    marked = runs.assign(flags=np.where(runs["seed"] == 2, "timestep", ""))
    figure = diversity_figure(marked, pca, tmp_path / "flagged")
    assert FLAGGED_LABEL in legend_labels(figure)
    drawn = np.concatenate([c.get_offsets()
                            for c in scatters(figure.axes[0], FLAGGED_MARKER, small=True)])
    expected = pca.coordinates.loc[marked["seed"] == 2, ["PC1", "PC2"]].to_numpy()
    np.testing.assert_allclose(sorted(map(tuple, drawn)), sorted(map(tuple, expected)))


def test_the_best_runs_labels_do_not_overlap(runs: pd.DataFrame, tmp_path: Path) -> None:
    from cpgmlp.analysis.diversity import best_runs

    features = features_of(runs)
    best = best_runs(runs).index
    features.loc[best] = features.loc[best[0]].to_numpy()  # every best run on one point
    figure = diversity_figure(runs, gait_pca(features), tmp_path / "crowded")
    renderer = figure.canvas.get_renderer()
    for note in figure.axes[0].texts:  # at the canvas's resolution (the PDF drew last)
        note.update_positions(renderer)
    boxes = [Text.get_window_extent(note, renderer) for note in figure.axes[0].texts]
    assert len(boxes) == len(best) == 9
    assert not any(a.overlaps(b) for i, a in enumerate(boxes) for b in boxes[i + 1:])  # texts
    assert all(figure.axes[0].bbox.contains(box.x0, box.y0) for box in boxes)


def test_learning_curves_read_each_runs_curve_in_its_unit(tmp_path):
    from cpgmlp.analysis import curve_bands, learning_curve_figure, learning_curves

    folders = []
    for trainer, seed, values in (("cma", 1, [1.0, 2.0]), ("cma", 2, [3.0]), ("ppo", 1, [0.5])):
        folder = tmp_path / f"{trainer}-{seed}"
        folder.mkdir()
        if trainer == "cma":
            curve = pd.DataFrame({"evaluations": [10, 20][:len(values)], "champion": values})
        else:
            curve = pd.DataFrame({"timesteps": [2048], "speed": values, "gym": [9.0],
                                  "kernels": [9.0]})
        curve.to_csv(folder / "curve.csv", index=False)
        folders.append({"reward": "speed", "trainer": trainer, "seed": seed, "run": str(folder),
                        "group": "CMA/CPG" if trainer == "cma" else "PPO/MLP",
                        "condition": f"{trainer}-x"})
    curves = learning_curves(pd.DataFrame(folders))
    assert curves["spent"].tolist() == [10, 20, 10, 2048] and curves["value"].tolist() == [
        1.0, 2.0, 3.0, 0.5]
    bands = curve_bands(curves)
    cma = bands[bands["condition"] == "cma-x"]
    # Seed 2 stopped after 10 evaluations: its last value carries on to 20.
    assert cma["median"].tolist() == [2.0, 2.5]
    learning_curve_figure(bands, tmp_path / "curves.png")
    assert (tmp_path / "curves.png").stat().st_size > 1000


def test_untrained_baselines():
    from cpgmlp.evaluation.baselines import baselines
    from cpgmlp.simulation.episode import EPISODE_DURATION, EPISODE_STEPS
    from cpgmlp.simulation.rewards import rest_reward

    table = baselines("legacy").set_index("baseline")
    still, random = table.iloc[0], table.iloc[1]
    assert abs(still["speed"]) < 1e-9  # the servos hold the spawn pose
    # Standing still earns the kernels at rest at every step: the paper's PPO R_k of 5.02.
    rest = rest_reward("kernels", [0.0, 0.0, 0.075])
    assert still["kernels"] == pytest.approx(rest * EPISODE_STEPS / EPISODE_DURATION, rel=1e-3)
    assert round(still["kernels"], 2) == 5.02
    assert random["gym"] < still["gym"] < 0  # random actions pay the action-change penalty


def test_baselines_per_servo_set_and_each_panel_draws_its_own():
    from cpgmlp.analysis.figures import _baselines_of
    from cpgmlp.evaluation.baselines import baselines

    table = baselines("legacy", "early")
    assert table["servo"].tolist() == ["legacy", "legacy", "early", "early"]
    random = table.iloc[[1, 3]]
    assert random["speed"].iloc[0] != random["speed"].iloc[1]  # other physics, other motion
    panel = pd.DataFrame({"servo": ["early", "early"]})
    assert [row.servo for row in _baselines_of(table, panel)] == ["early", "early"]
    assert _baselines_of(None, panel) == []


def test_group_markers_are_neither_the_flag_cross_nor_the_rejected_plus() -> None:
    crosses = {"x", "X", "+", "P", FLAGGED_MARKER, REJECTED_MARKER}
    assert not crosses & set(GROUP_MARKERS.values())
    assert len(set(GROUP_MARKERS.values())) == len(GROUP_MARKERS)


def test_diversity_figure_draws_the_rejected_runs_as_one_counted_plus(runs: pd.DataFrame,
                                                                      tmp_path: Path) -> None:
    from cpgmlp.analysis.diversity import best_runs

    rng = np.random.default_rng(2)
    features = pd.DataFrame(rng.normal(0, 0.1, (len(runs), 16)), index=runs.index,
                            columns=list(FEATURES))
    pca = gait_pca(features)
    one_best = best_runs(runs).index[:1]
    rejected = pd.Series(runs.index.isin(one_best), index=runs.index)
    figure = diversity_figure(runs, pca, tmp_path / "one", rejected=rejected)
    labels = legend_labels(figure)
    assert "1 run with every foot fit rejected\n(1 of them a best run)" in labels
    assert labels[:3] == ["CMA/CPG", "CMA/MLP", "PPO/MLP"]
    assert [h.get_marker() for h in figure.legends[0].legend_handles[:3]] == [
        GROUP_MARKERS[group] for group in ("CMA/CPG", "CMA/MLP", "PPO/MLP")]
    pluses = scatters(figure.axes[0], REJECTED_MARKER)
    assert len(pluses) == 1 and len(pluses[0].get_offsets()) == 1
    rejected = rejected | (runs["group"] == "PPO/MLP")  # a group with no run drawn
    labels = legend_labels(diversity_figure(runs, pca, tmp_path / "unseen", rejected=rejected))
    assert labels[:2] == ["CMA/CPG", "CMA/MLP"] and "PPO/MLP" not in labels
    assert labels[-1].startswith(f"{int(rejected.sum())} runs with every foot fit rejected")
    assert labels[-1].endswith("\n(every run of PPO/MLP)")


def test_the_robot_medians_figure_draws_each_run_beside_its_cell_with_flagged_ones_crossed(
        tmp_path: Path) -> None:
    from cpgmlp.analysis.figures import robot_medians_figure
    from cpgmlp.analysis.robots import cell_fits
    from test_analysis_robots import nine_cell_runs

    runs = pd.concat([nine_cell_runs("s1", {"CMA/CPG": 1.0, "CMA/MLP": 1.0, "PPO/MLP": 1.0}),
                      nine_cell_runs("s2", {"CMA/CPG": 0.5, "CMA/MLP": 1.0, "PPO/MLP": 1.0})],
                     ignore_index=True)
    tumbling = (runs["servo"] == "s2") & (runs["group"] == "CMA/CPG") & (runs["seed"] <= 2)
    runs.loc[tumbling, "flags"] = "tilt"
    fits = cell_fits(runs)
    assert fits.set_index(["servo", "number", "group", "column"])["flagged"].loc[
        "s2", "robust", "CMA/CPG"].tolist() == [2, 2, 2]
    figure = robot_medians_figure(fits, runs, tmp_path / "robot_medians")
    assert_written(figure, tmp_path / "robot_medians")
    assert len(figure.axes) == 9
    first = figure.axes[0]  # CMA/CPG R_s: ten runs a setting beside the medians
    assert sum(len(c.get_offsets()) for c in first.collections
               if isinstance(c, PathCollection)) == 20
    crosses = np.concatenate([c.get_offsets() for c in scatters(first, FLAGGED_MARKER)])
    assert sorted(crosses[:, 1]) == pytest.approx(
        sorted(runs.loc[tumbling & (runs["reward"] == "speed"), "robust_speed"]))
    assert set(crosses[:, 0]) == {1 - 0.32}  # beside s2's medians
    assert FLAGGED_LABEL in [text.get_text() for text in first.get_legend().get_texts()]
