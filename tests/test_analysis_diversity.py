"""Gait diversity of cpgmlp.analysis.diversity: sinusoid fits, zeroing rules, the 16 values, PCA."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from cpgmlp.analysis import diversity
from cpgmlp.analysis.diversity import (
    FEATURES,
    KEPT_STILL,
    REJECTIONS,
    STILL_SWING,
    SWINGS,
    all_rejected,
    best_runs,
    canonical,
    fit_foot,
    fit_sinusoid,
    fit_summary,
    foot_features,
    gait_features,
    gait_pca,
    gait_table,
    loading_shares,
    sinusoid,
)
from cpgmlp.evaluation import gait_media
from cpgmlp.simulation.episode import EpisodeRecord
from cpgmlp.training.run_folder import write_episode

T = 0.05 * np.arange(1, 201)  # rows k = 1…200: 20 Hz for 10 s


def wave(amplitude: float, frequency: float, phase: float, offset: float,
         t: np.ndarray = T) -> np.ndarray:
    return amplitude * np.sin(2 * np.pi * frequency * t + phase) + offset


def record(heights: np.ndarray) -> EpisodeRecord:
    """An episode whose four feet have heights ``heights`` (201 × 4, row 0 the reset state)."""
    rows = len(heights)
    feet = np.zeros((rows, 4, 3))
    feet[:, :, 2] = heights
    return EpisodeRecord(time=0.05 * np.arange(rows), core_pos=np.zeros((rows, 3)),
                         action=np.zeros((rows, 8)), contact=np.zeros(rows), feet=feet)


def test_a_known_sinusoid_is_recovered() -> None:
    values = foot_features(T, wave(0.05, 1.2, 0.3, 0.04))
    np.testing.assert_allclose(values, [0.05, 1.2, 0.3, 0.04], atol=1e-6)


def test_the_first_tenth_of_the_samples_is_dropped() -> None:
    z = wave(0.05, 1.2, 0.3, 0.04)
    z[:20] = 0.4  # int(0.1 · 200) = 20 samples of transient: ignored, so the fit stays exact
    np.testing.assert_allclose(foot_features(T, z), [0.05, 1.2, 0.3, 0.04], atol=1e-6)
    z[20] = 0.4  # the 21st sample is fitted
    assert not np.allclose(foot_features(T, z), [0.05, 1.2, 0.3, 0.04], atol=1e-4)


def test_the_fit_is_not_canonicalised() -> None:
    # Started from φ0 = 0, the fit of -0.05·sin(...) keeps its negative amplitude.
    amplitude, frequency, phase, offset = foot_features(T, wave(-0.05, 0.8, 0.0, 0.02))
    assert amplitude == pytest.approx(-0.05, abs=1e-6)
    assert (frequency, phase, offset) == pytest.approx((0.8, 0.0, 0.02), abs=1e-6)


@pytest.mark.parametrize(
    ("amplitude", "frequency", "offset", "rule"),
    [(0.6, 1.2, 0.0, "|A| >= 0.5"), (0.05, 1.2, 0.7, "|c| >= 0.5"),
     (0.05, 1.2, -0.7, "|c| >= 0.5"), (0.05, 0.1, 0.0, "|f| < 0.25")],
)
def test_implausible_fits_are_zeroed(amplitude: float, frequency: float, offset: float,
                                     rule: str) -> None:
    z = wave(amplitude, frequency, 0.0, offset)
    fit = fit_sinusoid(T[20:], z[20:])
    assert fit is not None  # the fit itself succeeds: the rule zeroes it
    assert fit[0] == pytest.approx(amplitude, rel=1e-3)
    assert fit[1] == pytest.approx(frequency, rel=1e-3)
    assert fit[3] == pytest.approx(offset, abs=1e-6)
    assert foot_features(T, z).tolist() == [0.0, 0.0, 0.0, 0.0], rule


def test_a_frequency_just_above_the_threshold_is_kept() -> None:
    assert foot_features(T, wave(0.05, 0.3, 0.0, 0.0))[1] == pytest.approx(0.3, rel=1e-4)


def test_a_non_finite_trajectory_makes_curve_fit_raise_and_is_zeroed() -> None:
    z = wave(0.05, 1.2, 0.3, 0.04)
    z[100] = np.nan
    assert fit_sinusoid(T[20:], z[20:]) is None  # curve_fit raised ValueError
    assert foot_features(T, z).tolist() == [0.0, 0.0, 0.0, 0.0]


def test_a_fit_that_does_not_converge_is_zeroed(monkeypatch: pytest.MonkeyPatch) -> None:
    def no_convergence(*args: object, **kwargs: object) -> None:
        raise RuntimeError("Optimal parameters not found: maxfev reached")

    monkeypatch.setattr(diversity, "curve_fit", no_convergence)
    assert fit_sinusoid(T, wave(0.05, 1.2, 0.3, 0.04)) is None
    assert foot_features(T, wave(0.05, 1.2, 0.3, 0.04)).tolist() == [0.0, 0.0, 0.0, 0.0]


def test_a_constant_foot_does_not_make_curve_fit_raise() -> None:
    # curve_fit only warns (covariance not estimable); the fit is flat at the constant.
    amplitude, _, _, offset = fit_sinusoid(T, np.full(200, 0.0375))
    assert amplitude == pytest.approx(0.0, abs=1e-12)
    assert offset == pytest.approx(0.0375)


def test_a_foot_held_still_keeps_its_fit_by_the_papers_rules() -> None:
    # As PPO/MLP R_g seed 9's front foot: held in the air, swaying by a tenth of a millimetre.
    # The paper's rules (|A|, |c| < 0.5, f ≥ 0.25 Hz) keep it; it is marked as not moving.
    z = wave(-0.0001, 0.37, 0.0, 0.0573)
    foot = fit_foot(T, z)
    assert foot.rejection is None and foot.still
    assert foot.swing == pytest.approx(0.0001, rel=0.05)
    amplitude, frequency, _, offset = canonical(foot.fit)
    assert (amplitude, frequency, offset) == pytest.approx((0.0001, 0.37, 0.0573), rel=1e-6)
    np.testing.assert_array_equal(foot_features(T, z), foot.fit)


@pytest.mark.parametrize(("scale", "moving"), [(0.9, False), (1.1, True), (5.0, True)])
def test_a_foot_moves_from_the_still_swing_on(scale: float, moving: bool) -> None:
    # 1.5 Hz over the kept 8.95 s: whole cycles but for a tenth, so √2·std ≈ A.
    z = wave(scale * STILL_SWING, 1.5, 0.4, 0.07)
    foot = fit_foot(T, z)
    assert foot.rejection is None and foot.still is not moving
    np.testing.assert_allclose(canonical(foot.fit), [scale * STILL_SWING, 1.5, 0.4, 0.07],
                               atol=1e-6)


@pytest.mark.parametrize("pose", [0.0, 0.6, -0.8])
def test_a_robot_holding_a_pose_has_no_moving_foot(pose: float) -> None:
    # The derivation of STILL_SWING (docs/methods.md §7.6): constant actions on the study's
    # servo set leave each foot settling after the dropped transient, never a gait.
    from cpgmlp.simulation.episode import EPISODE_STEPS, NUM_HINGES
    from cpgmlp.simulation.rollout import rollout

    episode = rollout(np.full((EPISODE_STEPS, NUM_HINGES), pose))
    assert all(foot.still for foot in diversity.foot_fits(episode))


def test_the_canonical_fit_is_the_same_curve_with_a_non_negative_amplitude() -> None:
    for fit in ((-0.05, 0.8, 0.3, 0.02), (0.05, 0.8, -4.7, 0.02), (-0.01, 2.0, 7.0, 0.0)):
        amplitude, frequency, phase, offset = canonical(fit)
        assert amplitude == abs(fit[0]) and -np.pi <= phase < np.pi
        assert (frequency, offset) == (fit[1], fit[3])
        np.testing.assert_allclose(sinusoid(T, amplitude, 2 * np.pi * frequency, phase, offset),
                                   sinusoid(T, fit[0], 2 * np.pi * fit[1], fit[2], fit[3]),
                                   atol=1e-12)


def test_sixteen_values_in_foot_then_parameter_order() -> None:
    assert FEATURES[:5] == ("front_A", "front_f", "front_phi", "front_c", "left_A")
    assert FEATURES[-4:] == ("right_A", "right_f", "right_phi", "right_c")
    t = 0.05 * np.arange(201)
    feet = {"front": (0.01, 0.5, 0.1, 0.011), "left": (0.02, 1.0, 0.2, 0.022),
            "back": (0.03, 1.5, 0.3, 0.033), "right": (0.04, 2.0, 0.4, 0.044)}
    heights = np.column_stack([wave(*parameters, t=t) for parameters in feet.values()])
    # Fitted: rows 1…200 less int(0.1 · 200) = 20, so rows 0 (the reset state) to 20 are not.
    heights[:21] = 5.0
    fitted = gait_features(record(heights)).reshape(4, 4)
    expected = np.array(list(feet.values()))
    np.testing.assert_allclose(fitted[:, [1, 3]], expected[:, [1, 3]], atol=1e-6)  # f, c
    # A and φ as fitted may be (-A, φ ± π): the same curve, so compare A·sin φ and A·cos φ.
    for (a, _, phi, _), (a0, _, phi0, _) in zip(fitted, expected, strict=True):
        assert (a * np.sin(phi), a * np.cos(phi)) == pytest.approx(
            (a0 * np.sin(phi0), a0 * np.cos(phi0)), abs=1e-6)


def test_gait_table_reads_the_run_folders(tmp_path: Path) -> None:
    t = 0.05 * np.arange(201)
    for name, frequency in (("a", 1.0), ("b", 2.0)):
        (tmp_path / name).mkdir()
        heights = np.column_stack([wave(0.02, frequency, 0.0, 0.04, t=t)] * 4)
        write_episode(record(heights), tmp_path / name / "final_episode.csv")
    runs = pd.DataFrame({"run": ["a", "b"]}, index=[7, 9])
    table = gait_table(runs, root=tmp_path)
    assert table.index.tolist() == [7, 9]
    assert list(table.columns) == [*FEATURES, *REJECTIONS, *SWINGS]
    np.testing.assert_allclose(table["left_f"], [1.0, 2.0], atol=1e-6)
    assert (table[list(REJECTIONS)] == "").all(axis=None)
    np.testing.assert_allclose(table[list(SWINGS)], 0.02, rtol=0.01)  # √2·std of whole cycles


def test_rejected_fits_are_counted_per_group_with_their_reasons(tmp_path: Path) -> None:
    t = 0.05 * np.arange(201)
    feet = {"kept": [wave(0.02, 1.0, 0.0, 0.04, t=t)] * 4,
            "one-big": [wave(0.8, 1.0, 0.0, 0.04, t=t)] + [wave(0.02, 1.0, 0.0, 0.04, t=t)] * 3,
            "all-slow": [wave(0.02, 0.1, 0.0, 0.04, t=t)] * 4,
            "one-still": [wave(0.0001, 0.37, 0.0, 0.05, t=t)]
                         + [wave(0.02, 1.0, 0.0, 0.04, t=t)] * 3}
    for name, heights in feet.items():
        (tmp_path / name).mkdir()
        write_episode(record(np.column_stack(heights)), tmp_path / name / "final_episode.csv")
    runs = pd.DataFrame({"run": list(feet),
                         "group": ["CMA/CPG", "CMA/MLP", "CMA/MLP", "CMA/CPG"]})
    gait = gait_table(runs, root=tmp_path)
    assert gait.loc[1, "front_rejection"] == "|A| ≥ 0.5" and gait.loc[1, "left_rejection"] == ""
    assert gait.loc[1, "front_A"] == 0.0 and gait.loc[1, "left_A"] != 0.0
    gait.insert(0, "run", runs["run"])
    assert gait.loc[3, "front_rejection"] == ""  # still, kept by the paper's rules
    assert gait.loc[3, "front_f"] == pytest.approx(0.37, rel=1e-6)
    assert all_rejected(runs, gait).tolist() == [False, False, True, False]
    summary = fit_summary(runs, gait).set_index("group")
    assert summary.loc["CMA/CPG", ["runs", "feet", "fitted", KEPT_STILL]].tolist() == [2, 8, 8, 1]
    assert summary.loc["CMA/MLP", ["runs", "feet", "fitted", KEPT_STILL]].tolist() == [2, 8, 3, 0]
    assert summary.loc["CMA/MLP", "rejected: |A| ≥ 0.5"] == 1
    assert summary.loc["CMA/MLP", "rejected: f < 0.25 Hz"] == 4
    assert summary.loc["CMA/MLP", "runs with every fit rejected"] == 1
    assert summary.loc["CMA/CPG", "runs with every fit rejected"] == 0


def test_pca_of_two_clusters() -> None:
    rng = np.random.default_rng(3)
    centres = np.repeat([[0.0] * 16, [0.05] * 8 + [1.0] * 8], 5, axis=0)
    features = pd.DataFrame(centres + rng.normal(0, 0.01, (10, 16)), columns=list(FEATURES),
                            index=range(100, 110))
    pca = gait_pca(features)
    assert pca.coordinates.shape == (10, 2)
    assert pca.coordinates.index.tolist() == list(range(100, 110))
    assert pca.components.shape == (2, 16)
    assert list(pca.components.columns) == list(FEATURES)
    ratios = pca.explained_variance_ratio
    assert ratios.sum() <= 1.0
    assert ratios["PC1"] > 0.9 > ratios["PC2"]
    first = pca.coordinates["PC1"]
    assert (np.sign(first[:5]) != np.sign(first.iloc[5])).all()
    assert (np.sign(first[5:]) == np.sign(first.iloc[5])).all()
    np.testing.assert_allclose(first.mean(), 0.0, atol=1e-12)  # centred


def test_best_run_per_group_and_reward_by_robust_value_among_runs_without_flags_or_marks(
) -> None:
    nan = float("nan")
    runs = pd.DataFrame({
        "group": ["CMA/CPG"] * 5 + ["CMA/MLP"] * 2 + ["CMA/CPG"] * 2,
        "reward": ["speed"] * 7 + ["gym"] * 2,
        "speed": [0.9, 0.5, 0.8, 0.9, 0.4, 0.9, 0.8, 9.0, 9.0],  # recorded
        "robust_speed": [0.2, 0.6, 0.7, 0.9, nan, 0.9, 0.8, nan, nan],
        "gym": [0.0] * 7 + [10.0, 30.0],
        "robust_gym": [nan] * 7 + [40.0, nan],  # a run without one counts its recorded value
        "flags": ["", "", "", "tilt", nan, "timestep", "unchecked", "", ""],
        "marks": ["", "", "fragile", "", "", "", "", "", nan],
    }, index=list("abcdefghi"))
    # CMA/CPG speed: a beats b recorded but not robustly; c is marked, d flagged. CMA/MLP: every
    # run has a flag (unchecked counts), so its best run is shown, marked as such.
    assert best_runs(runs).index.tolist() == ["b", "f", "h"]
    assert gait_media.watched_runs is best_runs  # the figure highlights the gaits to watch


def test_pca_fitted_on_some_runs_places_the_others_without_moving() -> None:
    rng = np.random.default_rng(5)
    paper = pd.DataFrame(rng.normal(size=(20, 16)), columns=list(FEATURES))
    extra = pd.DataFrame(rng.normal(5.0, 1.0, size=(4, 16)), columns=list(FEATURES),
                         index=range(20, 24))
    both = pd.concat([paper, extra])
    alone, placed = gait_pca(paper), gait_pca(both, fit_on=paper.index)
    pd.testing.assert_series_equal(placed.explained_variance_ratio,
                                   alone.explained_variance_ratio)
    pd.testing.assert_frame_equal(placed.coordinates.loc[paper.index], alone.coordinates)
    assert list(placed.coordinates.index) == list(both.index)


def test_loading_shares_say_which_foot_parameter_an_axis_measures() -> None:
    rng = np.random.default_rng(7)
    spread = np.array([0.01, 1.0, 0.1, 0.01] * 4)  # the frequencies vary most, as fitted
    features = pd.DataFrame(rng.normal(size=(40, 16)) * spread, columns=list(FEATURES))
    shares = loading_shares(gait_pca(features))
    assert list(shares.columns) == ["A", "f", "phi", "c"]
    np.testing.assert_allclose(shares.sum(axis=1), 1.0)
    assert shares.loc["PC1"].idxmax() == "f" and shares.loc["PC1", "f"] > 0.9
