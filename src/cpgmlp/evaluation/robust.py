"""Robust evaluation: a champion replayed from imperceptibly perturbed spawn states
(docs/methods.md §10.4).

A champion's recorded metric is one floating-point trajectory: the paper's protocol, and for a
chaotic closed loop a property of that one trajectory as much as of the controller. The
:data:`ENSEMBLE` replays the champion from :attr:`Ensemble.variants` spawn states, each moved
by at most 10⁻⁸–10⁻⁶ (spawn height in metres, hinge angles in radians), at the recorded physics
timestep and at half and a quarter of it, all on the batch engine
(:func:`cpgmlp.simulation.rollout.rollout_many`). The median over the variants at the recorded
timestep is
the controller's number, the *robust* value; two marks read the ensemble: :data:`FRAGILE` (the
robust value is not the recorded one) and :data:`INTEGRATOR` (a finer timestep moves the gait
further than the perturbations do).
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from cpgmlp.controllers import architecture
from cpgmlp.robot import ServoLike, build_model
from cpgmlp.simulation.episode import NUM_HINGES
from cpgmlp.simulation.physics import SpiderSim
from cpgmlp.simulation.rewards import REWARDS, SCALE, episodic_all, tolerance
from cpgmlp.simulation.rollout import rollout_many
from cpgmlp.training import trainers
from cpgmlp.training.atomic import write_json_atomic
from cpgmlp.training.provenance import git_commit
from cpgmlp.training.run_folder import SUMMARY, RunRecord
from cpgmlp.training.trainers.base import Trainer


@dataclass(frozen=True)
class Ensemble:
    """The perturbations of a robust evaluation: ``variants`` spawn states, variant i moved by
    ``scale_i · d_i``, with scales log-spaced from ``smallest`` to ``largest`` and directions
    ``d_i`` uniform in [-1, 1]⁹ (spawn height, then the 8 hinge angles, in the actuators' order),
    scaled so that their largest component is ±1, drawn from numpy's generator seeded
    ``seed``; replayed at the recorded timestep divided by each of ``refinements``."""

    variants: int = 12
    smallest: float = 1e-8
    largest: float = 1e-6
    refinements: tuple[int, ...] = (1, 2, 4)
    seed: int = 0

    def directions(self) -> np.ndarray:
        """``(variants, 9)``: each row's largest component is ±1."""
        rng = np.random.default_rng(self.seed)
        raw = rng.uniform(-1.0, 1.0, (self.variants, 1 + NUM_HINGES))
        return raw / np.abs(raw).max(axis=1, keepdims=True)

    def perturbations(self) -> np.ndarray:
        """``(variants, 9)``: spawn-height offset (m), then the 8 hinge-angle offsets (rad)."""
        scales = np.geomspace(self.smallest, self.largest, self.variants)
        return self.directions() * scales[:, None]

    def spawn_offsets(self, sim: SpiderSim) -> np.ndarray:
        """``(variants, nq)`` offsets of the spawn ``qpos`` of ``sim``'s model."""
        model = sim.model
        free = int(np.flatnonzero(model.jnt_type == mujoco.mjtJoint.mjJNT_FREE)[0])
        offsets = np.zeros((self.variants, model.nq))
        perturbations = self.perturbations()
        offsets[:, model.jnt_qposadr[free] + 2] = perturbations[:, 0]
        offsets[:, sim.qpos_index] = perturbations[:, 1:]
        return offsets


ENSEMBLE = Ensemble()
"""The robust evaluation of every champion."""

FRAGILE = "fragile"
INTEGRATOR = "integrator"
MARKS = (FRAGILE, INTEGRATOR)


def label(refinement: int) -> str:
    """``dt`` for the recorded timestep, ``dt/2`` for half of it, ..."""
    return "dt" if refinement == 1 else f"dt/{refinement}"


def is_fragile(reward: str, recorded: float, robust: float) -> bool:
    """Whether the robust value does not keep the recorded one, either way: farther from it
    than :func:`~cpgmlp.simulation.rewards.tolerance` (two-sided, so a champion whose ensemble does
    better
    is marked too, and defined for slow and negative champions)."""
    return not abs(robust - recorded) <= tolerance(reward, recorded)


def is_integrator_sensitive(reward: str, same: np.ndarray, refined: np.ndarray) -> bool:
    """Whether the median of ``refined`` (the ensemble at a finer timestep) lies outside the
    range of ``same`` (the ensemble at the recorded timestep) widened by the tolerance of its
    median: a finer timestep moves the gait further than imperceptible perturbations do."""
    median = float(np.median(same))
    slack = tolerance(reward, median)
    low, high = float(np.min(same)) - slack, float(np.max(same)) + slack
    return not low <= float(np.median(refined)) <= high


def retention(reward: str, recorded: float, robust: float) -> float | None:
    """The share of its recorded value the robust value keeps; None where the recorded value
    is smaller than the metric's :data:`SCALE` (a share of nearly nothing means nothing)."""
    return robust / recorded if abs(recorded) >= SCALE[reward] else None


def ensemble_metrics(arch: str, genome: np.ndarray, model: mujoco.MjModel,
                     ensemble: Ensemble = ENSEMBLE, workers: int = 1
                     ) -> tuple[dict[str, float], dict[str, dict[str, list[float]]]]:
    """The metrics of ``genome`` (a controller of ``arch``) from the deterministic spawn, and
    per timestep :func:`label` the metrics of every variant: ``{"dt": {"speed": [...], ...},
    "dt/2": ...}``. Each timestep is one batch of the variants (the first batch also holds
    the unperturbed episode)."""
    controller = architecture(arch)
    values: dict[str, dict[str, list[float]]] = {}
    unperturbed: dict[str, float] = {}
    for refinement in ensemble.refinements:
        refined = copy.deepcopy(model)
        refined.opt.timestep = model.opt.timestep / refinement
        offsets = ensemble.spawn_offsets(SpiderSim(refined))
        if refinement == 1:
            offsets = np.vstack([np.zeros(offsets.shape[1]), offsets])
        genomes = np.repeat(np.asarray(genome, dtype=float)[None], len(offsets), axis=0)
        episodes = rollout_many(controller.population_policy(genomes), len(genomes),
                                model=refined, workers=workers, spawn_offsets=offsets)
        metrics = [episodic_all(episode) for episode in episodes]
        if refinement == 1:
            unperturbed, metrics = metrics[0], metrics[1:]
        values[label(refinement)] = {reward: [m[reward] for m in metrics] for reward in REWARDS}
    return unperturbed, values


def _quartiles(values: list[float]) -> dict[str, float]:
    q1, median, q3 = np.percentile(values, [25, 50, 75])
    return {"median": float(median), "q1": float(q1), "q3": float(q3),
            "min": float(np.min(values)), "max": float(np.max(values))}


def robust_block(reward: str, recorded: Mapping[str, float],
                 values: Mapping[str, Mapping[str, list[float]]],
                 ensemble: Ensemble = ENSEMBLE) -> dict[str, Any]:
    """The ``robust`` block of a summary from the ensemble's ``values``
    (:func:`ensemble_metrics`) of a champion trained on ``reward`` whose recorded metrics are
    ``recorded``: the robust values (medians at the recorded timestep), per timestep and
    metric the median, quartiles and range, the share of the trained metric kept and the
    marks."""
    same = values[label(1)]
    median = {metric: float(np.median(same[metric])) for metric in REWARDS}
    marks = []
    if is_fragile(reward, recorded[reward], median[reward]):
        marks.append(FRAGILE)
    if any(is_integrator_sensitive(reward, np.asarray(same[reward]), np.asarray(v[reward]))
           for key, v in values.items() if key != label(1)):
        marks.append(INTEGRATOR)
    return {
        "ensemble": {**asdict(ensemble), "refinements": list(ensemble.refinements),
                     "perturbed": ["spawn height (m)", "hinge angles (rad)"]},
        "metrics": median,
        "retention": retention(reward, recorded[reward], median[reward]),
        "marks": marks,
        "statistics": {key: {metric: _quartiles(v[metric]) for metric in REWARDS}
                       for key, v in values.items()},
        "values": {key: {metric: list(map(float, v[metric])) for metric in REWARDS}
                   for key, v in values.items()},
    }


def evaluate_champion(folder: Path, reward: str, trainer: Trainer, arch: str, servo: ServoLike,
                      recorded: Mapping[str, float], ensemble: Ensemble = ENSEMBLE,
                      workers: int = 1) -> dict[str, Any]:
    """The robust block (:func:`robust_block`) of the champion saved in ``folder``, after
    checking that the batch engine replays it from the deterministic spawn to ``recorded``
    bit for bit (``ValueError`` naming the run otherwise)."""
    genome = trainer.champion_genome(folder, arch)
    unperturbed, values = ensemble_metrics(arch, genome, build_model(servo), ensemble, workers)
    if unperturbed != dict(recorded):
        raise ValueError(f"the champion of {str(folder)!r} replays on the batch engine to "
                         f"{unperturbed}, not to the recorded {dict(recorded)}; robust "
                         "evaluation not written")
    return {**robust_block(reward, recorded, values, ensemble), "git_commit": git_commit()}


def evaluate_run(record: RunRecord, ensemble: Ensemble = ENSEMBLE,
                 workers: int = 1) -> dict[str, Any]:
    """:func:`evaluate_champion` of a finished run, on what its record says it was trained."""
    return evaluate_champion(record.folder, record.reward, trainers.get(record.trainer),
                             record.arch, record.servo_constants, record.metrics, ensemble,
                             workers)


def add_robust_evaluation(out: Path, ensemble: Ensemble = ENSEMBLE,
                          workers: int = 1) -> dict[str, Any]:
    """Evaluate a finished run's champion robustly (:func:`evaluate_run`) and write the
    block into its ``summary.json`` as ``robust``, after ``physics_checks``, replacing an older
    one; nothing else in the summary changes."""
    record = RunRecord.load(out)
    block = evaluate_run(record, ensemble, workers)
    write_json_atomic(record.folder / SUMMARY, with_robust(record.stored, block))
    return block


def with_robust(summary: Mapping[str, Any], block: Mapping[str, Any]) -> dict[str, Any]:
    """``summary`` with ``block`` as its ``robust`` entry, placed after ``physics_checks``."""
    updated: dict[str, Any] = {}
    for key, value in summary.items():
        if key != "robust":
            updated[key] = value
        if key == "physics_checks":
            updated["robust"] = dict(block)
    if "robust" not in updated:
        updated["robust"] = dict(block)
    return updated
