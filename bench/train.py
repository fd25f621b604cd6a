"""Training throughput against the raw physics rate, and the projected cost of the full grid.

    python bench/train.py [--generations 2] [--ppo-timesteps 4096] [--json]

In one run: the raw ``mj_step`` rate of the spider (1 Hz gait, one core); CMA-ES evaluations
per second with 1 and 2 workers (as physics steps per second, their ratio to the raw rate per
core); PPO timesteps per second; then the core-hours of the paper's 1,050 runs projected from
per-condition measurements (CMA: a few generations of every CMA condition on R_g, the costliest
reward; PPO: a short training of every PPO condition).
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import torch

from cpgmlp.conditions import GRID
from cpgmlp.episode import EPISODE_STEPS, SUBSTEPS
from cpgmlp.profiles import profile
from cpgmlp.robot import build_model
from cpgmlp.trainers import cma, ppo
from cpgmlp.trainers.base import RunSpec

STEPS_PER_EVALUATION = EPISODE_STEPS * SUBSTEPS
SEEDS = 10
REWARDS = 3


def raw_rate() -> float:
    """Physics steps per second of bare ``mj_step`` on a 1 Hz gait (bench/physics.py)."""
    from physics import raw_rate as measure
    from physics import sinusoidal_gait

    return measure(build_model(), sinusoidal_gait(), episodes=10)


def cma_rate(arch: str, generations: int, workers: int, reward: str = "gym") -> float:
    """CMA-ES evaluations per second over ``generations`` generations (pycma included)."""
    controller = cma.architecture(arch)
    budget = generations * cma.popsize(controller.num_params)
    spec = RunSpec(reward, "cma", arch, 1, budget, profile("paper"), workers)
    with tempfile.TemporaryDirectory() as workdir:
        start = time.perf_counter()
        result = cma.train(spec, Path(workdir))
        elapsed = time.perf_counter() - start
    return result.used / elapsed


def ppo_rate(arch: str, timesteps: int, reward: str = "gym") -> float:
    """PPO timesteps per second, collection and updates, 8 environments, 1 torch thread."""
    spec = RunSpec(reward, "ppo", arch, 1, timesteps, profile("paper"))
    with tempfile.TemporaryDirectory() as workdir:
        start = time.perf_counter()
        result = ppo.train(spec, Path(workdir))
        elapsed = time.perf_counter() - start
    return result.used / elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--generations", type=int, default=2)
    parser.add_argument("--ppo-timesteps", type=int, default=4096)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    torch.set_num_threads(1)

    raw = raw_rate()
    results: dict[str, object] = {"raw_steps_per_s": raw}
    for workers in (1, 2):
        rate = cma_rate("cpg-4", max(args.generations, 3), workers) * STEPS_PER_EVALUATION
        results[f"cma_cpg4_steps_per_s_{workers}w"] = rate
        results[f"cma_cpg4_ratio_{workers}w"] = rate / raw
    results["cma_speedup_2w"] = (results["cma_cpg4_steps_per_s_2w"]
                                 / results["cma_cpg4_steps_per_s_1w"])

    core_seconds: dict[str, float] = {}
    per_run: dict[str, float] = {}
    for condition in GRID:
        if condition.trainer == "cma":
            rate = cma_rate(condition.arch, args.generations, workers=1)
            budget = cma.DEFAULT_BUDGET
        else:
            rate = ppo_rate(condition.arch, args.ppo_timesteps)
            budget = 2_000_000
        per_run[condition.name] = budget / rate
        core_seconds[condition.group] = core_seconds.get(condition.group, 0.0) \
            + per_run[condition.name] * REWARDS * SEEDS
        print(f"{condition.name:16s} {rate:10.1f} /s  -> {per_run[condition.name] / 3600:6.2f} "
              "core-hours per run", flush=True)
    results["core_hours_per_run"] = {k: v / 3600 for k, v in per_run.items()}
    results["core_hours_per_group"] = {k: v / 3600 for k, v in core_seconds.items()}
    results["core_hours_total"] = sum(core_seconds.values()) / 3600
    if args.json:
        print(json.dumps(results, indent=1))
        return
    print(f"raw mj_step (1 Hz gait)       : {raw:10,.0f} steps/s")
    for workers in (1, 2):
        print(f"CMA-ES cpg-4, {workers} worker(s)      : "
              f"{results[f'cma_cpg4_steps_per_s_{workers}w']:10,.0f} steps/s "
              f"= {results[f'cma_cpg4_ratio_{workers}w']:.2f} x raw")
    print(f"CMA-ES speed-up with 2 workers: {results['cma_speedup_2w']:.2f}")
    for group, hours in results["core_hours_per_group"].items():
        print(f"projected {group:8s}          : {hours:10,.0f} core-hours (30 runs per condition)")
    print(f"projected full grid (1,050)   : {results['core_hours_total']:10,.0f} core-hours")


if __name__ == "__main__":
    main()
