"""The figure functions of cpgmlp.analysis.figures on a small synthetic table: files written."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from matplotlib.figure import Figure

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

ARCHS = {  # group: (trainer, [(arch, subgroup, params)])
    "CMA/CPG": ("cma", [("cpg-0", "CC", 8), ("cpg-4", "CC", 30)]),
    "CMA/MLP": ("cma", [("mlp-0-0", "CM0", 72), ("mlp-1-2", "CM1", 42), ("mlp-2-2", "CM2", 48)]),
    "PPO/MLP": ("ppo", [("mlp-0-0", "PM0", 89), ("mlp-1-4", "PM1", 125)]),
}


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


def test_performance_and_impact_figures(runs: pd.DataFrame, tmp_path: Path) -> None:
    from cpgmlp.analysis.figures import GROUP_MARKERS, series_label

    figure = performance_figure(runs, tmp_path / "performance.png")
    assert_written(figure, tmp_path / "performance")
    assert len(figure.axes) == 3 == figure.panels  # one panel per reward, each with data
    assert figure.axes[0].get_xscale() == "log"
    for ax in figure.axes:
        # every seed as a point, a median line and a band per series, the champions circled
        series = {series_label(g, a) for g, (_, archs) in ARCHS.items() for a, _, _ in archs}
        assert len(ax.lines) >= len(series)
        points = sum(len(c.get_offsets()) for c in ax.collections if c.get_offsets().size)
        assert points >= len(runs) // 3
        bands = [c for c in ax.collections if type(c).__name__ in ("PolyCollection",
                                                                   "FillBetweenPolyCollection")]
        assert len(bands) == len(series)
        assert {line.get_marker() for line in ax.lines} <= set(GROUP_MARKERS.values())
    labels = [text.get_text() for text in figure.legends[0].get_texts()]
    assert "CMA/MLP m1_w" in labels and "CMA/CPG" in labels and "PPO/MLP m0" in labels
    assert min(text.get_fontsize() for text in figure.legends[0].get_texts()) >= 9
    partial = runs[runs["reward"] != "gym"]
    assert performance_figure(partial, tmp_path / "partial").panels == 2  # no empty panel
    assert_written(impact_figure(runs, tmp_path / "sub" / "impact"), tmp_path / "sub" / "impact")


def test_violin_figure(runs: pd.DataFrame, tmp_path: Path) -> None:
    figure = violin_figure(runs, group_tests(runs), tmp_path / "violins")
    assert_written(figure, tmp_path / "violins")
    labels = {text.get_text() for ax in figure.axes for text in ax.texts}
    assert labels <= {"ns", "*", "**", "***", "****"} and labels
    # 3 runs a group: boxes with the points, no density
    assert not any(type(c).__name__ == "PolyCollection" and len(c.get_paths()[0].vertices) > 50
                   for ax in figure.axes for c in ax.collections)
    assert any(len(c.get_offsets()) == 3 for c in figure.axes[0].collections)


def test_a_flagged_runs_cross_lands_on_its_own_point(runs: pd.DataFrame, tmp_path: Path) -> None:
    from matplotlib.colors import to_rgba

    from cpgmlp.analysis.figures import FLAGGED_STYLE

    runs = runs.assign(flags=np.where(runs["seed"] == 2, "timestep", ""))
    ax = violin_figure(runs, group_tests(runs), tmp_path / "violins").axes[0]
    drawn = [c for c in ax.collections if len(c.get_offsets())]
    is_cross = [c.get_edgecolor().shape[0] and tuple(c.get_edgecolor()[0])
                == to_rgba(FLAGGED_STYLE["color"]) for c in drawn]
    crosses = {tuple(p) for c, cross in zip(drawn, is_cross, strict=True) if cross
               for p in c.get_offsets()}
    points = {tuple(p) for c, cross in zip(drawn, is_cross, strict=True) if not cross
              for p in c.get_offsets()}
    assert len(crosses) == 3 and crosses <= points  # one per group, on its seed-2 point
    assert len({x for x, _ in points}) == len(points)  # every point has its own place


def test_diversity_figure(runs: pd.DataFrame, tmp_path: Path) -> None:
    from matplotlib.colors import to_rgba

    from cpgmlp.analysis.figures import FLAGGED_LABEL, FLAGGED_STYLE

    rng = np.random.default_rng(1)
    shift = runs["group"].map({"CMA/CPG": 0.0, "CMA/MLP": 0.5, "PPO/MLP": 1.0}).to_numpy()
    features = pd.DataFrame(rng.normal(0, 0.1, (len(runs), 16)) + shift[:, None],
                            index=runs.index, columns=list(FEATURES))
    pca = gait_pca(features)
    figure = diversity_figure(runs, pca, tmp_path / "diversity")
    assert_written(figure, tmp_path / "diversity")
    assert "%" in figure.axes[0].get_xlabel()
    assert FLAGGED_LABEL not in [t.get_text() for t in figure.axes[0].get_legend().get_texts()]
    marked = runs.assign(flags=np.where(runs["seed"] == 2, "timestep", ""))
    ax = diversity_figure(marked, pca, tmp_path / "flagged").axes[0]
    assert FLAGGED_LABEL in [t.get_text() for t in ax.get_legend().get_texts()]
    crosses = [c.get_offsets() for c in ax.collections if len(c.get_offsets())
               and tuple(c.get_edgecolor()[0]) == to_rgba(FLAGGED_STYLE["color"])]
    expected = pca.coordinates.loc[marked["seed"] == 2, ["PC1", "PC2"]].to_numpy()
    assert len(crosses) == 1 and np.allclose(np.asarray(crosses[0]), expected)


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
    from cpgmlp.baselines import baselines
    from cpgmlp.episode import EPISODE_DURATION, EPISODE_STEPS
    from cpgmlp.rewards import rest_reward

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
    from cpgmlp.baselines import baselines

    table = baselines("legacy", "early")
    assert table["servo"].tolist() == ["legacy", "legacy", "early", "early"]
    random = table.iloc[[1, 3]]
    assert random["speed"].iloc[0] != random["speed"].iloc[1]  # other physics, other motion
    panel = pd.DataFrame({"servo": ["early", "early"]})
    assert [row.servo for row in _baselines_of(table, panel)] == ["early", "early"]
    assert _baselines_of(None, panel) == []


def test_group_markers_are_neither_the_flag_cross_nor_the_rejected_plus() -> None:
    from cpgmlp.analysis.figures import FLAGGED_STYLE, GROUP_MARKERS, REJECTED_MARKER

    crosses = {"x", "X", "+", "P", FLAGGED_STYLE["marker"], REJECTED_MARKER}
    assert not crosses & set(GROUP_MARKERS.values())
    assert len(set(GROUP_MARKERS.values())) == len(GROUP_MARKERS)


def test_diversity_figure_draws_the_rejected_runs_as_one_counted_plus(runs: pd.DataFrame,
                                                                      tmp_path: Path) -> None:
    from cpgmlp.analysis.diversity import best_runs
    from cpgmlp.analysis.figures import GROUP_MARKERS

    rng = np.random.default_rng(2)
    features = pd.DataFrame(rng.normal(0, 0.1, (len(runs), 16)), index=runs.index,
                            columns=list(FEATURES))
    pca = gait_pca(features)
    one_best = best_runs(runs).index[:1]
    rejected = pd.Series(runs.index.isin(one_best), index=runs.index)
    ax = diversity_figure(runs, pca, tmp_path / "one", rejected=rejected).axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "1 run with every foot fit rejected\n(1 of them a best run)" in labels
    legend = ax.get_legend()
    assert [t.get_text() for t in legend.get_texts()][:3] == ["CMA/CPG", "CMA/MLP", "PPO/MLP"]
    assert [h.get_marker() for h in legend.legend_handles[:3]] == [
        GROUP_MARKERS[group] for group in ("CMA/CPG", "CMA/MLP", "PPO/MLP")]
    rejected = rejected | (runs["group"] == "PPO/MLP")  # a group with no run drawn
    ax = diversity_figure(runs, pca, tmp_path / "unseen", rejected=rejected).axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels[:2] == ["CMA/CPG", "CMA/MLP"] and "PPO/MLP" not in labels
    assert labels[-1].startswith(f"{int(rejected.sum())} runs with every foot fit rejected")
    assert labels[-1].endswith("\n(every run of PPO/MLP)")
