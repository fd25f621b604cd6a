"""Training one run: the validated run spec with every default in one place, and the training
into a run folder that a killed attempt resumes (:mod:`cpgmlp.training.run_folder`).

The CLI's ``train`` and the train notebook (so every workflow job) call :func:`prepare_run`
then :func:`train_run`.
"""

from __future__ import annotations

import json
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pandas as pd

from cpgmlp.evaluation.champion import verified_physics_checks
from cpgmlp.robot import DEFAULT_SERVO, servo_set
from cpgmlp.simulation.quirks import DEFAULT_QUIRK_SET
from cpgmlp.simulation.quirks import quirk_set as named_quirk_set
from cpgmlp.simulation.rewards import check_reward, episodic_all
from cpgmlp.training import provenance, trainers
from cpgmlp.training.atomic import write_json_atomic
from cpgmlp.training.claim import claimed
from cpgmlp.training.conditions import parse_condition
from cpgmlp.training.run_folder import (
    CURVE,
    FINAL_EPISODE,
    SUMMARY,
    RunFolderError,
    RunRecord,
    as_json,
    ensure_not_finished,
    finish,
    is_finished,
    is_json,
    partial_dir,
    run_dir,
    set_aside,
    write_episode,
)
from cpgmlp.training.trainers.base import RunSpec, Trainer, TrainingResult, check_seed


def default_budget(trainer: str) -> int:
    """The paper's budget: 10,000 evaluations (cma) or 2,000,000 timesteps (ppo)."""
    return trainers.get(trainer).default_budget


REVIEWER_ROOT = Path("data/reviewer")
"""Where a run trained without an output folder goes (:func:`default_out`)."""


def make_spec(reward: str, trainer: str, arch: str, seed: int, budget: int | None = None,
              quirk_set: str | None = None, servo: str | None = None,
              **options: int | None) -> RunSpec:
    """A validated :class:`RunSpec`; ``ValueError`` naming the first bad value, before any work.

    None takes the default: the paper's budget (:func:`default_budget`), the quirk set
    :data:`DEFAULT_QUIRK_SET`, the servo setting ``DEFAULT_SERVO``. ``options`` are the
    trainer's own (:attr:`~cpgmlp.training.trainers.Trainer.options`: ``workers``,
    ``checkpoint_every``); left out or None, :class:`RunSpec`'s defaults.
    """
    check_reward(reward)
    parse_condition(f"{trainer}-{arch}")  # a trainer that cannot train this architecture
    check_seed(seed)
    trainer_ = trainers.get(trainer)
    given = {name: value for name, value in options.items() if value is not None}
    for name in given:
        if name not in trainer_.options:
            readers = [other for other in trainers.TRAINERS
                       if name in trainers.get(other).options]
            if not readers:
                raise ValueError(f"unknown training option {name!r}")
            raise ValueError(f"{name} only applies to trainer {' or '.join(readers)}, "
                             f"not {trainer}")
    budget = trainer_.check_budget(trainer_.default_budget if budget is None else budget, arch)
    return RunSpec(reward=reward, trainer=trainer, arch=arch, seed=int(seed), budget=budget,
                   quirk_set=named_quirk_set(quirk_set or DEFAULT_QUIRK_SET),
                   servo=servo or DEFAULT_SERVO, **given)


def default_out(spec: RunSpec, root: Path = REVIEWER_ROOT) -> Path:
    """A run's folder when none is given: ``<root>/<quirk_set>-<servo>-<budget>/`` then the
    usual ``<reward>/<trainer>-<arch>/seed-<n>``."""
    return run_dir(Path(root) / f"{spec.quirk_set.name}-{spec.servo}-{spec.budget}",
                   spec.reward, spec.trainer, spec.arch, spec.seed)


def prepare_run(reward: str, trainer: str, arch: str, seed: int, budget: int | None = None,
                quirk_set: str | None = None, servo: str | None = None,
                out: str | Path | None = None, **options: int | None) -> tuple[RunSpec, Path]:
    """The run to train and its folder, checked before any work (:func:`make_spec`; a folder
    holding a finished run is refused): the one entry point of the CLI's ``train`` and of the
    train notebook, so both have the same defaults. ``out`` None or empty: :func:`default_out`."""
    spec = make_spec(reward, trainer, arch, seed, budget, quirk_set, servo, **options)
    folder = Path(out) if out else default_out(spec)
    ensure_not_finished(folder)
    return spec, folder


def run_summary(spec: RunSpec, trainer: Trainer, result: TrainingResult, seconds: list[float],
                checks: dict[str, Any], command: str | None = None) -> dict[str, Any]:
    """The ``summary.json`` payload of a finished run of ``spec`` by ``trainer``: ``seconds``
    of each attempt, ``checks`` the final episode's physics checks
    (:func:`cpgmlp.evaluation.champion.verified_physics_checks`)."""
    condition = parse_condition(f"{spec.trainer}-{spec.arch}")
    return {
        "reward": spec.reward,
        "trainer": spec.trainer,
        "arch": spec.arch,
        "condition": condition.name,
        "group": condition.group,
        "depth": condition.depth,
        "width": condition.width,
        "neighbourhood": condition.neighbourhood,
        "seed": spec.seed,
        "params": condition.num_params,
        "budget": spec.budget,
        "budget_unit": trainer.unit,
        "used": result.used,
        "stop_reason": result.stop_reason,
        "quirk_set": spec.quirk_set.name,
        "quirks": list(spec.quirk_set.quirks),
        "servo": spec.servo,
        "servo_constants": servo_set(spec.servo).as_dict(),
        "trainer_options": as_json(result.options),
        "metrics": episodic_all(result.final_episode),
        "physics_checks": checks,
        **{key: value for key, value in result.extra.items() if is_json(value)},
        **provenance.current(sum(seconds), len(seconds), command),
    }


ATTEMPTS = "attempts.json"
"""Wall seconds of each attempt at a run, kept in ``<run>.partial`` until it finishes; the
attempt under way is kept as ``{"started": <epoch seconds>}``."""


def _killed_attempt_seconds(started: float, partial: Path) -> float:
    """Seconds from ``started`` to the last file an attempt killed without notice (SIGTERM,
    SIGKILL, a cancelled cluster job) wrote into ``partial``: its work up to its last checkpoint."""
    written = [path.stat().st_mtime for path in partial.rglob("*")
               if path.is_file() and path.name != ATTEMPTS]
    return max(0.0, max(written, default=started) - started)


def _attempt_seconds(ledger: Path, partial: Path) -> list[float]:
    """The seconds of every earlier attempt the ledger records; a ledger that cannot be read is
    set aside (:func:`~cpgmlp.training.run_folder.set_aside`) and its attempts are not counted."""
    if not ledger.is_file():
        return []
    try:
        entries = json.loads(ledger.read_text())
        if not isinstance(entries, list):
            raise TypeError("not a list of attempts")
        return [float(entry) if isinstance(entry, float | int)
                else _killed_attempt_seconds(float(entry["started"]), partial)
                for entry in entries]
    except (ValueError, TypeError, KeyError) as error:
        reason = (f"not valid JSON ({error})" if isinstance(error, json.JSONDecodeError)
                  else f"not a list of attempts ({type(error).__name__}: {error})")
        set_aside(ledger, "record of attempts", "damaged", f"damaged, {reason}",
                  "the wall time of the run's earlier attempts is not counted")
        return []


@contextmanager
def _timed_attempt(partial: Path) -> Iterator[list[float]]:
    """Time one attempt at a run into ``partial``'s ledger, also when it fails, is interrupted
    or is killed; yield the seconds of every attempt, this one last."""
    ledger = partial / ATTEMPTS
    seconds = _attempt_seconds(ledger, partial)
    write_json_atomic(ledger, [*seconds, {"started": time.time()}])
    seconds.append(0.0)
    start = time.perf_counter()
    try:
        yield seconds
    finally:
        seconds[-1] = time.perf_counter() - start
        write_json_atomic(ledger, seconds)


def train_run(spec: RunSpec, out: Path, progress: bool = False,
              command: str | None = None) -> Path:
    """Train ``spec`` into the run folder ``out``, resuming an interrupted attempt.

    ``command`` is what made the run, for its summary (default: this process's command line).
    The summary's wall time sums every attempt. A failure to write (read-only folder, full
    disk) raises ``OSError`` naming the folder; the run is then not published, and its
    checkpoints stay for a later attempt. A checkpoint that cannot be loaded is set aside and the
    run trains from its beginning (:mod:`cpgmlp.training.checkpoint`), a record of attempts that
    cannot
    be read is set aside and its attempts are not counted; a checkpoint of another run raises
    :class:`~cpgmlp.training.run_folder.RunFolderError` naming it. One process trains a folder at a
    time
    (:func:`~cpgmlp.training.claim.claimed`): a second one raises
    :class:`~cpgmlp.training.claim.RunClaimedError` naming the first, and touches nothing. The
    published
    folder keeps no checkpoint; a ``.partial`` folder that already holds the run's summary (an
    attempt ended between writing it and publishing) is published as it is, without training.
    """
    out = Path(out)
    ensure_not_finished(out)
    trainer = trainers.get(spec.trainer)
    partial = partial_dir(out)
    with claimed(out):
        ensure_not_finished(out)  # finished by the claim's previous holder
        try:
            if not _holds_finished(spec, partial):
                partial.mkdir(parents=True, exist_ok=True)
                with _timed_attempt(partial) as seconds:
                    result = trainer.train(spec, partial, progress=progress)
                _write_results(spec, trainer, result, partial, seconds, command)
        except OSError as error:
            raise OSError(error.errno, f"cannot write the run folder {partial}: "
                                       f"{error.strerror or error}") from error
        return finish(partial, out)


IDENTITY = ("reward", "trainer", "arch", "seed", "budget", "quirk_set", "servo")
"""The summary fields that name a run."""


def _holds_finished(spec: RunSpec, partial: Path) -> bool:
    """Whether ``partial`` holds the finished run ``spec``
    (:func:`~cpgmlp.training.run_folder.finish`
    not done); :class:`~cpgmlp.training.run_folder.RunFolderError` naming it if it holds another
    run."""
    if not is_finished(partial):
        return False
    record = RunRecord.load(partial)
    recorded = {key: getattr(record, key) for key in IDENTITY}
    expected = {**{key: getattr(spec, key) for key in IDENTITY}, "quirk_set": spec.quirk_set.name}
    if recorded != expected:
        raise RunFolderError(f"{str(partial)!r} holds the finished run {recorded}, not "
                             f"{expected}; train that run into its own folder, or move the "
                             f"folder away to train this run")
    return True


def _write_results(spec: RunSpec, trainer: Trainer, result: TrainingResult, partial: Path,
                   seconds: list[float], command: str | None) -> None:
    """The finished files, the summary last (its presence marks the run complete). The physics
    checks and the robust evaluation (:mod:`cpgmlp.evaluation.robust`) replay the saved champion,
    so they
    describe exactly what a reader replays."""
    from cpgmlp.evaluation.robust import evaluate_champion, with_robust

    pd.DataFrame(result.curve).to_csv(partial / CURVE, index=False)
    write_episode(result.final_episode, partial / FINAL_EPISODE)
    trainer.save_champion(result.champion, partial)
    metrics = episodic_all(result.final_episode)
    checks = verified_physics_checks(partial, trainer, spec.arch, spec.servo, metrics)
    robust = evaluate_champion(partial, spec.reward, trainer, spec.arch, spec.servo,
                               metrics, workers=spec.workers)
    (partial / ATTEMPTS).unlink()
    summary = run_summary(spec, trainer, result, seconds, checks, command)
    write_json_atomic(partial / SUMMARY, with_robust(summary, robust))
