"""The robust evaluation's rate against the raw physics step rate, measured in one run.

    python bench/robust.py [--runs N] [--repeats R] [--workers W] [--json]

Evaluates the champions of the first ``N`` committed runs of each group under ``results/paper``
robustly (cpgmlp.evaluation.robust: 12 perturbed spawns at the recorded timestep, half and a
quarter of it,
plus the unperturbed check), and in the same run measures bare ``mj_step`` calls on the same
model. Prints physics steps per second of both, their ratio, the episodes per second of the
evaluation (an episode at a quarter of the timestep counting as one) and the projected time for
the 90 champions of the nine Table 2 cells at 10 seeds.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from cpgmlp.evaluation.robust import ENSEMBLE, ensemble_metrics
from cpgmlp.robot import build_model
from cpgmlp.simulation.episode import EPISODE_STEPS, SUBSTEPS
from cpgmlp.training import trainers
from cpgmlp.training.run_folder import RunRecord

ROOT = Path(__file__).resolve().parents[1]


def champions(runs_per_group: int) -> list[tuple[str, np.ndarray, object]]:
    """(arch, genome, model) of the first runs of each (reward, condition) under
    results/paper."""
    chosen = []
    for condition in sorted((ROOT / "results" / "paper" / "runs").glob("*/*")):
        for run in sorted(condition.glob("seed-*"))[:runs_per_group]:
            record = RunRecord.load(run)
            genome = trainers.get(record.trainer).champion_genome(run, record.arch)
            chosen.append((record.arch, genome, build_model(record.servo_constants)))
    return chosen


def physics_steps() -> int:
    """Physics steps of one robust evaluation (the unperturbed episode included)."""
    per_episode = EPISODE_STEPS * SUBSTEPS
    return per_episode * (1 + ENSEMBLE.variants * sum(ENSEMBLE.refinements))


def main() -> None:
    from physics import raw_rate, sinusoidal_gait

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=1, help="runs per cell")
    parser.add_argument("--repeats", type=int, default=3, help="interleaved measurements")
    parser.add_argument("--workers", type=int, default=1, help="threads per batch")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    chosen = champions(args.runs)
    gait = sinusoidal_gait()
    samples: dict[str, list[float]] = {"raw_gait": [], "robust": []}
    for _ in range(args.repeats):  # interleaved, so that load on the machine hits both alike
        samples["raw_gait"].append(raw_rate(chosen[0][2], gait, 10))
        start = time.perf_counter()
        for arch, genome, model in chosen:
            ensemble_metrics(arch, genome, model, workers=args.workers)
        seconds = time.perf_counter() - start
        samples["robust"].append(len(chosen) * physics_steps() / seconds)
    results = {name: float(np.median(values)) for name, values in samples.items()}
    results["ratio_robust_over_raw"] = float(np.median(
        np.array(samples["robust"]) / np.array(samples["raw_gait"])))
    results["episodes_per_s"] = results["robust"] / (EPISODE_STEPS * SUBSTEPS)
    results["champion_s"] = physics_steps() / results["robust"]
    results["ninety_champions_min"] = 90 * results["champion_s"] / 60
    results["champions_measured"] = len(chosen)
    if args.json:
        print(json.dumps(results))
        return
    print(f"raw mj_step, 1 Hz gait   : {results['raw_gait']:>10,.0f} steps/s")
    print(f"robust evaluation        : {results['robust']:>10,.0f} steps/s "
          f"({results['episodes_per_s']:.1f} episode-equivalents/s, {len(chosen)} champions)")
    print(f"robust / raw (median of {args.repeats}): {results['ratio_robust_over_raw']:.3f}")
    print(f"one champion {results['champion_s']:.1f} s; the 90 champions of Table 2's nine "
          f"cells {results['ninety_champions_min']:.1f} min on {args.workers} thread(s)")


if __name__ == "__main__":
    main()
