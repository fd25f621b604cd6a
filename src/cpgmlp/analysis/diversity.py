"""Gait diversity (docs/methods.md §7.6): a sinusoid fitted to each foot's height, 16 values per
run, PCA.

Per foot (front, left, back, right) the z of the foot point at rows k = 1…200 (t = 0.05 k), the
first int(0.1 n) samples dropped, is fitted with A·sin(ωt + φ) + c by ``curve_fit``'s defaults
(Levenberg–Marquardt, no bounds) from f0 = the dominant non-zero rfft frequency of the kept samples
(bin 0 is skipped, so de-meaning would change nothing), A0 = √2·std, φ0 = 0, c0 = mean, ω0 = 2π f0.
The fit (A, f = ω/2π, φ, c) is kept as fitted (no sign or phase canonicalisation: the paper's
values go into the PCA; :func:`canonical` is the same curve with A ≥ 0, for display) unless
``curve_fit`` raises (RuntimeError when it does not converge, ValueError on non-finite samples),
or |A| ≥ 0.5, |c| ≥ 0.5 or |f| < 0.25 Hz (or a value is not finite): then the foot's four values
are 0. The OptimizeWarning "covariance could not be estimated" is not a failure (the covariance
is not used) and is silenced. These are the paper's rules, and only they zero a foot: a foot that
does not move (its kept samples swing, as √2·std, less than :data:`STILL_SWING`) is fitted like
any other, and the fit summary counts those the rules keep (:data:`KEPT_STILL`).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.optimize import OptimizeWarning, curve_fit
from sklearn.decomposition import PCA

from cpgmlp.analysis.aggregate import ROBUST_COLUMNS
from cpgmlp.simulation.episode import FEET, EpisodeRecord
from cpgmlp.simulation.rewards import REWARDS
from cpgmlp.training.run_folder import read_episode

FOOT_PARAMETERS = ("A", "f", "phi", "c")
FEATURES = tuple(f"{foot}_{name}" for foot in FEET for name in FOOT_PARAMETERS)
"""The 16 values of a run: front A f phi c, left …, back …, right …."""
TRANSIENT_FRACTION = 0.1
"""Fraction of the samples dropped at the start of the episode."""
MAX_AMPLITUDE = 0.5
MAX_OFFSET = 0.5
MIN_FREQUENCY = 0.25
"""Hz; the released code keeps f ≥ 0.25 (the paper's text says < 0.25)."""
STILL_SWING = 0.002
"""m; a foot whose kept heights swing (√2·std) less than this does not move (docs/methods.md
§7.6): a foot held still by its servos still settles after the dropped transient by up to
1.1 mm. The paper's rules may keep a sinusoid fitted to that settling."""
KEPT_STILL = f"kept, not moving (√2·std < {STILL_SWING * 1000:g} mm)"
"""The fit summary's count of the feet the paper's rules keep although they do not move."""


def sinusoid(t: np.ndarray, amplitude: float, omega: float, phase: float,
             offset: float) -> np.ndarray:
    """A·sin(ωt + φ) + c."""
    return amplitude * np.sin(omega * t + phase) + offset


def fit_sinusoid(t: np.ndarray, z: np.ndarray) -> tuple[float, float, float, float] | None:
    """(A, f, φ, c) of the least-squares sinusoid through uniformly sampled ``z(t)``, or None."""
    spectrum = np.abs(np.fft.rfft(z))
    frequencies = np.fft.rfftfreq(len(z), d=t[1] - t[0])
    f0 = frequencies[1 + np.argmax(spectrum[1:])]
    guess = (np.sqrt(2) * np.std(z), 2 * np.pi * f0, 0.0, np.mean(z))
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", OptimizeWarning)
            (amplitude, omega, phase, offset), _ = curve_fit(sinusoid, t, z, p0=guess)
    except (RuntimeError, ValueError):
        return None
    return float(amplitude), float(omega / (2 * np.pi)), float(phase), float(offset)


def canonical(fit: tuple[float, float, float, float]) -> tuple[float, float, float, float]:
    """The same sinusoid with A ≥ 0 and φ in [−π, π): A·sin(ωt + φ) = −A·sin(ωt + φ + π)."""
    amplitude, frequency, phase, offset = fit
    if amplitude < 0:
        amplitude, phase = -amplitude, phase + np.pi
    return amplitude, frequency, float((phase + np.pi) % (2 * np.pi) - np.pi), offset


def swing(z: np.ndarray) -> float:
    """The amplitude of a sinusoid with the spread of ``z``: √2·std (the fit's A0)."""
    return float(np.sqrt(2) * np.std(z))


def kept_samples(t: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The samples a foot's sinusoid is fitted to: the first ``int(0.1 n)`` dropped."""
    skip = int(TRANSIENT_FRACTION * len(t))
    return np.asarray(t)[skip:], np.asarray(z)[skip:]


@dataclass(frozen=True)
class FootFit:
    """A foot's sinusoid (A, f, φ, c) as fitted (None if ``curve_fit`` raised), why the rules of
    the module zero it (None if it is kept) and the swing of its kept samples (m, NaN when they
    are not finite)."""

    fit: tuple[float, float, float, float] | None
    rejection: str | None
    swing: float

    @property
    def still(self) -> bool:
        """Whether the foot does not move: it swings less than :data:`STILL_SWING`."""
        return bool(self.swing < STILL_SWING)


def fit_foot(t: np.ndarray, z: np.ndarray) -> FootFit:
    """A foot's fit after the transient is dropped, with the rule that rejects it, if any."""
    t, z = kept_samples(t, z)
    if not np.isfinite(z).all():
        return FootFit(None, "non-finite heights", float("nan"))
    motion = swing(z)
    fit = fit_sinusoid(t, z)
    if fit is None:
        return FootFit(None, "no convergence", motion)
    amplitude, frequency, _, offset = fit
    rules = ((not np.isfinite(fit).all(), "non-finite fit"),
             (abs(amplitude) >= MAX_AMPLITUDE, f"|A| ≥ {MAX_AMPLITUDE}"),
             (abs(offset) >= MAX_OFFSET, f"|c| ≥ {MAX_OFFSET}"),
             (abs(frequency) < MIN_FREQUENCY, f"f < {MIN_FREQUENCY} Hz"))
    return FootFit(fit, next((reason for broken, reason in rules if broken), None), motion)


def foot_features(t: np.ndarray, z: np.ndarray) -> np.ndarray:
    """A foot's (A, f, φ, c) after the transient is dropped, zeroed by the rules of the module."""
    return _values(fit_foot(t, z))


def _values(foot: FootFit) -> np.ndarray:
    return np.zeros(len(FOOT_PARAMETERS)) if foot.rejection else np.array(foot.fit)


def foot_fits(record: EpisodeRecord) -> list[FootFit]:
    """Each foot's fit of an episode (rows k = 1…n; row 0, the reset state, is not used)."""
    time, heights = record.time[1:], record.feet[1:, :, 2]
    return [fit_foot(time, heights[:, foot]) for foot in range(len(FEET))]


def _features(fits: list[FootFit]) -> np.ndarray:
    return np.concatenate([_values(fit) for fit in fits])


def gait_features(record: EpisodeRecord) -> np.ndarray:
    """The 16 values of an episode, a rejected foot's four as 0."""
    return _features(foot_fits(record))


REJECTIONS = tuple(f"{foot}_rejection" for foot in FEET)
"""Columns of :func:`gait_table` naming why a foot's fit is rejected ("" when it is kept)."""
SWINGS = tuple(f"{foot}_swing" for foot in FEET)
"""Columns of :func:`gait_table` with each foot's swing (√2·std of its kept heights, m)."""


def gait_table(runs: pd.DataFrame, root: str | Path = ".") -> pd.DataFrame:
    """The 16 values of every run (``final_episode.csv`` of ``root / run``), why each foot's fit
    is rejected (:data:`REJECTIONS`) and how much it swings (:data:`SWINGS`), indexed as
    ``runs``."""
    fits = [foot_fits(read_episode(Path(root) / run)) for run in runs["run"]]
    values = pd.DataFrame([_features(run) for run in fits], index=runs.index,
                          columns=list(FEATURES))
    reasons = pd.DataFrame([[fit.rejection or "" for fit in run] for run in fits],
                           index=runs.index, columns=list(REJECTIONS))
    swings = pd.DataFrame([[fit.swing for fit in run] for run in fits],
                          index=runs.index, columns=list(SWINGS))
    return values.join(reasons).join(swings)


def fit_summary(runs: pd.DataFrame, gait: pd.DataFrame) -> pd.DataFrame:
    """Per group: runs, feet fitted, those of them that do not move (:data:`KEPT_STILL`), feet
    rejected per reason, and the runs whose four fits were all rejected (their 16 values are 0:
    they sit on one point of the PCA). ``gait`` is ``gait.csv`` (:func:`gait_table` with a
    ``run`` column)."""
    reasons = _rejections(runs, gait)
    still = _columns(runs, gait, SWINGS).lt(STILL_SWING)
    rows = []
    for group, frame in reasons.groupby(runs["group"], sort=False):
        feet = frame.to_numpy().ravel()
        counts = pd.Series(feet[feet != ""]).value_counts()
        kept_still = still.loc[frame.index].to_numpy().ravel() & (feet == "")
        rows.append({"group": group, "runs": len(frame), "feet": feet.size,
                     "fitted": int((feet == "").sum()), KEPT_STILL: int(kept_still.sum()),
                     **{f"rejected: {reason}": int(n) for reason, n in counts.items()},
                     "runs with every fit rejected": int(frame.ne("").all(axis=1).sum())})
    return pd.DataFrame(rows).fillna(0)


def all_rejected(runs: pd.DataFrame, gait: pd.DataFrame) -> pd.Series:
    """Per run (indexed as ``runs``), whether every foot's fit is rejected."""
    return _rejections(runs, gait).ne("").all(axis=1)


def _rejections(runs: pd.DataFrame, gait: pd.DataFrame) -> pd.DataFrame:
    """The :data:`REJECTIONS` of ``gait.csv`` ("" for a kept foot), indexed as ``runs``."""
    return _columns(runs, gait, REJECTIONS).fillna("")


def _columns(runs: pd.DataFrame, gait: pd.DataFrame, columns: tuple[str, ...]) -> pd.DataFrame:
    """``columns`` of ``gait.csv`` in the order and with the index of ``runs``."""
    values = gait.set_index("run").loc[runs["run"], list(columns)]
    values.index = runs.index
    return values


@dataclass(frozen=True)
class GaitPCA:
    """PCA of the gait table: per-component loadings, explained variance ratios, run coordinates."""

    components: pd.DataFrame
    explained_variance_ratio: pd.Series
    coordinates: pd.DataFrame


def gait_pca(features: pd.DataFrame, n_components: int = 2,
             fit_on: pd.Index | None = None) -> GaitPCA:
    """PCA of the gait table (centred, not scaled), fitted on the runs ``fit_on`` (default all:
    the paper's groups, so that runs beyond the paper are placed in its space without moving
    it) and giving the coordinates of every run."""
    names = [f"PC{i + 1}" for i in range(n_components)]
    pca = PCA(n_components=n_components)
    pca.fit(features.to_numpy() if fit_on is None else features.loc[fit_on].to_numpy())
    coordinates = pca.transform(features.to_numpy())
    return GaitPCA(
        components=pd.DataFrame(pca.components_, index=names, columns=features.columns),
        explained_variance_ratio=pd.Series(pca.explained_variance_ratio_, index=names),
        coordinates=pd.DataFrame(coordinates, index=features.index, columns=names),
    )


def loading_shares(pca: GaitPCA) -> pd.DataFrame:
    """Per component, the share of its squared loadings on each foot parameter (A, f, φ, c,
    summed over the four feet): what its axis measures. Each row sums to 1."""
    squared = pca.components**2
    parameter = [name.rsplit("_", 1)[1] for name in squared.columns]  # front_phi: phi
    shares = squared.T.groupby(parameter).sum().T[list(FOOT_PARAMETERS)]
    return shares.div(shares.sum(axis=1), axis=0)


def _text(cell: object) -> str:
    """A run table's ``flags`` or ``marks`` cell as text ("" for none, also when read back as
    NaN)."""
    return cell if isinstance(cell, str) else ""


def _trained_values(runs: pd.DataFrame, columns: dict[str, str]) -> pd.Series:
    """Each run's value of the reward it was trained on, read from ``columns[reward]``."""
    return pd.Series([runs.at[index, columns[reward]] for index, reward in runs["reward"].items()],
                     index=runs.index, dtype=float)


def best_runs(runs: pd.DataFrame) -> pd.DataFrame:
    """Per (reward, group), the run whose gait the report shows and the diversity figure
    highlights: the best by the robust value of the reward it was trained on (docs/methods.md
    §10.4; the recorded value for a run without one, the first if tied) among the runs with
    neither a physics flag nor a robust mark, or, in a group where every run has one, its best
    run, whose flags and marks then say so."""
    recorded = _trained_values(runs, {reward: reward for reward in REWARDS})
    score = _trained_values(runs, ROBUST_COLUMNS).fillna(recorded)
    clean = runs["flags"].map(_text).eq("") & runs["marks"].map(_text).eq("")
    chosen = []
    for _, frame in runs.groupby(["reward", "group"], sort=False):
        candidates = frame.index[clean[frame.index]]
        chosen.append(score[candidates if len(candidates) else frame.index].idxmax())
    return runs.loc[chosen]


def align_gait(runs: pd.DataFrame, gait: pd.DataFrame) -> pd.DataFrame:
    """The 16 gait values of ``gait.csv`` (column ``run`` plus :data:`FEATURES`) in the order and
    with the index of ``runs``; ``ValueError`` naming a run without gait values."""
    by_run = gait.set_index("run")
    missing = [run for run in runs["run"] if run not in by_run.index]
    if missing:
        raise ValueError(f"{len(missing)} run(s) lack gait values, e.g. {missing[0]!r}")
    features = by_run.loc[runs["run"], list(FEATURES)]
    features.index = runs.index
    return features
