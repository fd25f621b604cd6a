"""A finished run's champion replayed: checked bit for bit against its recorded final episode
and metrics (the package's one notion of "replays bit for bit"), and its physics checks
(:mod:`cpgmlp.evaluation.diagnostics`) written or refreshed."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from cpgmlp.robot import ServoLike
from cpgmlp.simulation.episode import EpisodeRecord
from cpgmlp.simulation.rewards import episodic_all
from cpgmlp.training import trainers
from cpgmlp.training.atomic import placed_after, write_json_atomic
from cpgmlp.training.provenance import cpu_model, git_commit
from cpgmlp.training.run_folder import (
    FINAL_EPISODE,
    SUMMARY,
    RunRecord,
    read_episode,
    write_episode,
)
from cpgmlp.training.trainers.base import Trainer


def verify_replay(replayed: EpisodeRecord, folder: Path,
                  metrics: Mapping[str, float]) -> EpisodeRecord:
    """``replayed`` if it is the run's recorded final episode bit for bit: the same core
    positions, actions and feet as ``folder``'s :data:`FINAL_EPISODE`, and the recorded
    ``metrics`` (:attr:`RunRecord.metrics`, or those of a run being written). The contact
    term is not compared row by row: its last bits follow the summation order of the code that
    recorded it (up to 4e-15 apart in runs of older versions), and R_g, the metric that reads
    it, is compared. The one notion of "replays bit for bit" of the package; ``ValueError``
    naming the run and what differs."""
    if episodic_all(replayed) != dict(metrics):
        raise ValueError(f"the champion of {str(folder)!r} replays to {episodic_all(replayed)}, "
                         f"not to the recorded {dict(metrics)}")
    recorded = read_episode(folder)
    for name in ("core_pos", "action", "feet"):
        if not np.array_equal(getattr(replayed, name), getattr(recorded, name)):
            raise ValueError(f"the champion of {str(folder)!r} replays to another episode than "
                             f"its {FINAL_EPISODE} ({name} differs)")
    return replayed


def verified_physics_checks(folder: Path, trainer: Trainer, arch: str, servo: ServoLike,
                            metrics: Mapping[str, float]) -> dict[str, Any]:
    """The physics checks of the champion saved in ``folder``
    (:func:`cpgmlp.evaluation.diagnostics.checked_rollout`), after checking that it replays to its
    final
    episode and ``metrics`` bit for bit (:func:`verify_replay`)."""
    replayed, checks = _replay_champion(folder, trainer, arch, servo)
    try:
        verify_replay(replayed, folder, metrics)
    except ValueError as error:
        raise ValueError(f"{error}; physics checks not written") from None
    return checks


def _replay_champion(folder: Path, trainer: Trainer, arch: str,
                     servo: ServoLike) -> tuple[EpisodeRecord, dict[str, Any]]:
    """The episode of the champion saved in ``folder`` and its physics checks
    (:func:`cpgmlp.evaluation.diagnostics.checked_rollout`)."""
    from cpgmlp.evaluation.diagnostics import checked_rollout
    from cpgmlp.simulation.physics import SpiderSim

    policy = trainer.champion_policy(folder, arch)
    return checked_rollout(policy, SpiderSim(servo=servo))


def replay(record: RunRecord, servo: ServoLike | None = None) -> EpisodeRecord:
    """The final episode of a finished run's champion, replayed on its recorded servo constants
    (:attr:`RunRecord.servo_constants`; or on ``servo``) by its trainer's engine (CMA-ES: the
    batch engine; PPO: the env's simulation)."""
    from cpgmlp.robot import build_model

    return trainers.get(record.trainer).champion_episode(
        record.folder, record.arch, build_model(servo or record.servo_constants))


def verified_replay(record: RunRecord) -> EpisodeRecord:
    """:func:`replay` on the run's own servo constants, checked by :func:`verify_replay`."""
    return verify_replay(replay(record), record.folder, record.metrics)


def add_physics_checks(out: Path) -> dict[str, Any]:
    """Replay a finished run's champion, check that it gives the recorded metrics bit for bit,
    and write this version's physics checks into ``summary.json`` (for runs made before the
    checks, or some of them, existed). ``ValueError`` if the replay differs; the summary is
    then left untouched."""
    record = RunRecord.load(out)
    checks = verified_physics_checks(record.folder, trainers.get(record.trainer), record.arch,
                                     record.servo_constants, record.metrics)
    write_json_atomic(record.folder / SUMMARY,
                      placed_after(record.stored, "metrics", "physics_checks", checks))
    return checks


def add_missing_checks(out: Path) -> dict[str, Any]:
    """Complete the physics checks in a finished run's ``summary.json`` with the ones they lack
    that a single replay at the recorded timestep gives (the core's tilt,
    :func:`cpgmlp.evaluation.diagnostics.with_tilt`), after checking that the replay is the recorded
    episode bit for bit; every stored value is kept, and complete checks are left untouched.
    ``ValueError`` if the replay differs or the stored checks cannot be completed."""
    from cpgmlp.evaluation.diagnostics import tilted_rollout, with_tilt
    from cpgmlp.simulation.physics import SpiderSim

    record = RunRecord.load(out)
    checks = record.physics_checks or {}
    if "max_tilt_deg" in checks:
        return checks
    policy = trainers.get(record.trainer).champion_policy(record.folder, record.arch)
    replayed, tilt = tilted_rollout(policy, SpiderSim(servo=record.servo_constants))
    try:
        verify_replay(replayed, record.folder, record.metrics)
        checks = with_tilt(checks, tilt)
    except ValueError as error:
        raise ValueError(f"{error}; physics checks not completed") from None
    write_json_atomic(record.folder / SUMMARY, {**record.stored, "physics_checks": checks})
    return checks


def reevaluate(out: Path) -> dict[str, float]:
    """Evaluate a finished run's champion again with this version's evaluator, and rewrite its
    final episode, metrics and physics checks (for runs whose evaluation changed after they
    trained, docs/methods.md §6.1). ``summary.json`` keeps what it replaced under
    ``reevaluated``, with the commit and CPU of the re-evaluation; the curve stays as trained."""
    record = RunRecord.load(out)
    episode, checks = _replay_champion(record.folder, trainers.get(record.trainer), record.arch,
                                       record.servo_constants)
    write_episode(episode, record.folder / FINAL_EPISODE)
    metrics = episodic_all(episode)
    reevaluated = {"previous_metrics": record.metrics, "git_commit": git_commit(),
                   "cpu": cpu_model()}
    write_json_atomic(record.folder / SUMMARY,
                      {**record.stored, "metrics": metrics, "physics_checks": checks,
                       "reevaluated": reevaluated})
    return metrics
