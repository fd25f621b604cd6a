"""The robust evaluation (cpgmlp.evaluation.robust, docs/methods.md §10.4): its perturbations, its
marks
on synthetic values, and a committed champion evaluated on the batch engine."""

from pathlib import Path

import numpy as np
import pytest

from cpgmlp.controllers import architecture
from cpgmlp.evaluation.robust import (
    ENSEMBLE,
    FRAGILE,
    INTEGRATOR,
    SCALE,
    Ensemble,
    ensemble_metrics,
    evaluate_champion,
    is_fragile,
    is_integrator_sensitive,
    retention,
    robust_block,
    with_robust,
)
from cpgmlp.robot import build_model
from cpgmlp.simulation.physics import SpiderSim
from cpgmlp.simulation.rollout import rollout_many
from cpgmlp.training import trainers
from cpgmlp.training.run_folder import RunRecord

ROOT = Path(__file__).resolve().parents[1]
CPG_RUN = ROOT / "results" / "paper" / "runs" / "speed" / "cma-cpg-6" / "seed-2"
SMALL = Ensemble(variants=3, refinements=(1, 2))


def test_the_ensemble_perturbs_height_and_hinges_within_its_scales_reproducibly():
    perturbations = ENSEMBLE.perturbations()
    assert perturbations.shape == (ENSEMBLE.variants, 9) and ENSEMBLE.variants >= 10
    largest = np.abs(perturbations).max(axis=1)
    assert largest == pytest.approx(np.geomspace(1e-8, 1e-6, ENSEMBLE.variants), rel=1e-12)
    assert np.array_equal(perturbations, Ensemble().perturbations())
    assert ENSEMBLE.refinements == (1, 2, 4)


def test_spawn_offsets_move_the_root_height_and_the_hinge_angles_only():
    sim = SpiderSim()
    offsets = ENSEMBLE.spawn_offsets(sim)
    moved = np.flatnonzero(np.abs(offsets).sum(axis=0))
    assert list(moved) == [2, *sorted(sim.qpos_index)]
    assert np.array_equal(offsets[:, 2], ENSEMBLE.perturbations()[:, 0])


def test_the_batch_engine_spawns_where_the_offsets_say_and_is_unchanged_without_them():
    model = build_model()
    actions = np.zeros((2, 200, 8))
    plain = rollout_many(actions, model=model)
    offsets = np.zeros((2, model.nq))
    offsets[1, 2] = 1e-6
    moved = rollout_many(actions, model=model, spawn_offsets=offsets)
    assert np.array_equal(moved[0].core_pos, plain[0].core_pos)
    assert moved[1].core_pos[0, 2] - plain[1].core_pos[0, 2] == pytest.approx(1e-6, rel=1e-6)
    with pytest.raises(ValueError, match="spawn offsets have shape"):
        rollout_many(actions, model=model, spawn_offsets=np.zeros((3, model.nq)))


@pytest.mark.parametrize(("reward", "recorded", "robust", "fragile"), [
    ("speed", 1.0, 0.81, False),
    ("speed", 1.0, 0.79, True),
    ("speed", 1.0, 1.21, True),        # two-sided: an ensemble that does better is marked too
    ("speed", 0.01, 0.029, False),     # slow: the tolerance is 20 % of 0.1 m/s
    ("speed", 0.01, 0.031, True),
    ("speed", -0.8, -0.65, False),     # negative: 20 % of its size
    ("speed", -0.8, -0.63, True),
    ("gym", -1.0, 2.9, False),         # standing still: 20 % of 20
    ("gym", -1.0, 3.1, True),
    ("kernels", 5.0, 3.9, True),
])
def test_fragile_is_two_sided_and_defined_for_slow_and_negative_champions(reward, recorded,
                                                                         robust, fragile):
    assert is_fragile(reward, recorded, robust) is fragile


def test_retention_is_a_share_only_of_a_value_of_some_size():
    assert retention("speed", 0.5, 0.4) == pytest.approx(0.8)
    assert retention("speed", SCALE["speed"] / 2, 0.01) is None


def test_a_finer_timestep_beyond_the_perturbation_spread_marks_the_integrator():
    same = np.array([1.0, 1.1, 0.9, 1.05])
    assert not is_integrator_sensitive("speed", same, np.array([0.95, 1.0, 1.1]))
    assert not is_integrator_sensitive("speed", same, same - 0.2)  # inside range + 20 %
    assert is_integrator_sensitive("speed", same, same - 0.5)
    spread = np.array([0.2, 1.5, 0.6])  # a chaotic gait: its own spread is the yardstick
    assert not is_integrator_sensitive("speed", spread, np.array([0.3, 0.4, 0.5]))


def test_the_block_gives_the_median_quartiles_share_and_marks():
    values = {"dt": {"speed": [0.4, 0.5, 0.6], "gym": [1, 2, 3], "kernels": [5, 5, 5]},
              "dt/2": {"speed": [0.0, 0.0, 0.1], "gym": [1, 2, 3], "kernels": [5, 5, 5]}}
    block = robust_block("speed", {"speed": 1.0, "gym": 2.0, "kernels": 5.0}, values)
    assert block["metrics"] == {"speed": 0.5, "gym": 2.0, "kernels": 5.0}
    assert block["statistics"]["dt"]["speed"] == pytest.approx(
        {"median": 0.5, "q1": 0.45, "q3": 0.55, "min": 0.4, "max": 0.6})
    assert block["retention"] == pytest.approx(0.5)
    assert block["marks"] == [FRAGILE, INTEGRATOR]
    summary = with_robust({"metrics": {}, "physics_checks": {}, "wall_time_s": 1.0}, block)
    assert list(summary) == ["metrics", "physics_checks", "robust", "wall_time_s"]


def test_a_committed_cpg_champion_replays_on_the_ensemble_engine_and_keeps_its_speed():
    record = RunRecord.load(CPG_RUN)
    block = evaluate_champion(CPG_RUN, "speed", trainers.get("cma"), "cpg-6",
                              record.servo_constants, record.metrics, SMALL)
    assert set(block["values"]) == {"dt", "dt/2"}
    assert len(block["values"]["dt"]["speed"]) == SMALL.variants
    assert 0.95 < block["retention"] < 1.05 and block["marks"] == []


def test_a_champion_that_does_not_replay_to_its_record_is_refused():
    record = RunRecord.load(CPG_RUN)
    wrong = {**record.metrics, "speed": record.metrics["speed"] + 1e-12}
    with pytest.raises(ValueError, match="robust evaluation not written"):
        evaluate_champion(CPG_RUN, "speed", trainers.get("cma"), "cpg-6",
                          record.servo_constants, wrong, SMALL)


def test_unperturbed_ensemble_metrics_equal_the_single_engine():
    genome = np.load(CPG_RUN / "champion.npy")
    model = build_model(RunRecord.load(CPG_RUN).servo_constants)
    unperturbed, _ = ensemble_metrics("cpg-6", genome, model, Ensemble(variants=1,
                                                                        refinements=(1,)))
    from cpgmlp.simulation.rewards import episodic_all
    from cpgmlp.simulation.rollout import rollout

    assert unperturbed == episodic_all(rollout(architecture("cpg-6").policy(genome),
                                               SpiderSim(model)))
