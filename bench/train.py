"""Training throughput against the raw physics rate, and the projected cost of the full grid.

    python bench/train.py [--generations 3] [--repeats 3] [--ppo-timesteps 4096]
                          [--no-projection] [--json]

In one run: the raw ``mj_step`` rate on the episodes of a CMA-ES-like population of CPGs (one
core); the rollout engine on the same episodes with 1 and 2 workers; whole CMA-ES training
(pycma included) in physics steps per second against that raw rate; then the core-hours of the
paper's 1,050 runs projected from per-condition measurements (CMA: a few generations of every
CMA condition on R_g, the costliest reward; PPO: a short training of every PPO condition).
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import mujoco
import numpy as np
import torch

from cpgmlp.robot import DEFAULT_SERVO, build_model
from cpgmlp.simulation.episode import EPISODE_STEPS, NUM_HINGES, SUBSTEPS
from cpgmlp.simulation.physics import ACTION_SCALE
from cpgmlp.simulation.quirks import quirk_set
from cpgmlp.simulation.rollout import rollout_many
from cpgmlp.training.conditions import GRID
from cpgmlp.training.trainers import cma, ppo
from cpgmlp.training.trainers.base import DEFAULT_BUDGETS, RunSpec, popsize

STEPS_PER_EVALUATION = EPISODE_STEPS * SUBSTEPS
SEEDS = 10
REWARDS = 3


def population_actions(arch: str = "cpg-4", seed: int = 1) -> np.ndarray:
    """Open-loop actions of a CMA-ES-like first generation: genomes x0 + sigma0 N(0, I)."""
    controller = cma.architecture(arch)
    rng = np.random.default_rng(seed)
    size = popsize(controller.num_params)
    genomes = cma.X0 + cma.SIGMA0 * rng.standard_normal((size, controller.num_params))
    return controller.actions_batch(genomes)


def raw_rate(model: mujoco.MjModel, actions: np.ndarray) -> float:
    """Physics steps per second of bare ``mj_step`` on the same episodes, one core."""
    data = mujoco.MjData(model)
    start = time.perf_counter()
    for episode in actions:
        mujoco.mj_resetData(model, data)
        for action in episode:
            data.ctrl[:] = action * ACTION_SCALE
            mujoco.mj_step(model, data, nstep=SUBSTEPS)
    return actions.size // NUM_HINGES * SUBSTEPS / (time.perf_counter() - start)


def engine_rate(model: mujoco.MjModel, actions: np.ndarray, workers: int) -> float:
    """Physics steps per second of ``rollout_many`` (contact term on, as for R_g)."""
    start = time.perf_counter()
    rollout_many(actions, model=model, workers=workers)
    return actions.size // NUM_HINGES * SUBSTEPS / (time.perf_counter() - start)


def cma_rate(arch: str, generations: int, workers: int, reward: str = "gym") -> float:
    """CMA-ES evaluations per second over ``generations`` generations (pycma included)."""
    controller = cma.architecture(arch)
    budget = generations * popsize(controller.num_params)
    spec = RunSpec(reward, "cma", arch, 1, budget, quirk_set("paper"), DEFAULT_SERVO, workers)
    with tempfile.TemporaryDirectory() as workdir:
        start = time.perf_counter()
        result = cma.train(spec, Path(workdir))
        elapsed = time.perf_counter() - start
    return result.used / elapsed


def ppo_rate(arch: str, timesteps: int, reward: str = "gym") -> float:
    """PPO timesteps per second, collection and updates, 8 environments, 1 torch thread."""
    spec = RunSpec(reward, "ppo", arch, 1, timesteps, quirk_set("paper"), DEFAULT_SERVO)
    with tempfile.TemporaryDirectory() as workdir:
        start = time.perf_counter()
        result = ppo.train(spec, Path(workdir))
        elapsed = time.perf_counter() - start
    return result.used / elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--generations", type=int, default=3)
    parser.add_argument("--repeats", type=int, default=3, help="interleaved engine measurements")
    parser.add_argument("--ppo-timesteps", type=int, default=4096)
    parser.add_argument("--no-projection", action="store_true",
                        help="only the throughput ratios, not the per-condition projection")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    torch.set_num_threads(1)

    model = build_model()
    actions = population_actions()
    samples: dict[str, list[float]] = {"raw": [], "engine_1w": [], "engine_2w": []}
    for _ in range(args.repeats):  # interleaved, so that load on the machine hits all alike
        samples["raw"].append(raw_rate(model, actions))
        for workers in (1, 2):
            samples[f"engine_{workers}w"].append(engine_rate(model, actions, workers))
    raw = float(np.median(samples["raw"]))
    results: dict[str, object] = {"raw_steps_per_s": raw}
    for workers in (1, 2):
        ratios = np.array(samples[f"engine_{workers}w"]) / np.array(samples["raw"])
        results[f"engine_ratio_{workers}w"] = float(np.median(ratios))
        rate = cma_rate("cpg-4", args.generations, workers) * STEPS_PER_EVALUATION
        results[f"cma_cpg4_steps_per_s_{workers}w"] = rate
        results[f"cma_cpg4_ratio_{workers}w"] = rate / raw
    results["cma_speedup_2w"] = (results["cma_cpg4_steps_per_s_2w"]
                                 / results["cma_cpg4_steps_per_s_1w"])

    core_seconds: dict[str, float] = {}
    per_run: dict[str, float] = {}
    for condition in () if args.no_projection else GRID:
        if condition.trainer == "cma":
            rate = cma_rate(condition.arch, args.generations, workers=1)
        else:
            rate = ppo_rate(condition.arch, args.ppo_timesteps)
        budget = DEFAULT_BUDGETS[condition.trainer]
        per_run[condition.name] = budget / rate
        core_seconds[condition.group] = core_seconds.get(condition.group, 0.0) \
            + per_run[condition.name] * REWARDS * SEEDS
        print(f"{condition.name:16s} {rate:10.1f} /s  -> {per_run[condition.name] / 3600:6.2f} "
              "core-hours per run", flush=True)
    results["core_hours_per_run"] = {k: v / 3600 for k, v in per_run.items()}
    results["core_hours_per_group"] = {k: v / 3600 for k, v in core_seconds.items()}
    results["core_hours_total"] = sum(core_seconds.values()) / 3600 if per_run else None
    if args.json:
        print(json.dumps(results, indent=1))
        return
    print(f"raw mj_step (CMA-like CPGs)   : {raw:10,.0f} steps/s")
    for workers in (1, 2):
        print(f"rollout_many, {workers} worker(s)      : "
              f"{results[f'engine_ratio_{workers}w']:10.2f} x raw")
    for workers in (1, 2):
        print(f"CMA-ES cpg-4, {workers} worker(s)      : "
              f"{results[f'cma_cpg4_steps_per_s_{workers}w']:10,.0f} steps/s "
              f"= {results[f'cma_cpg4_ratio_{workers}w']:.2f} x raw")
    print(f"CMA-ES speed-up with 2 workers: {results['cma_speedup_2w']:.2f}")
    for group, hours in results["core_hours_per_group"].items():
        print(f"projected {group:8s}          : {hours:10,.0f} core-hours (30 runs per condition)")
    if per_run:
        print(f"projected full grid (1,050)   : {results['core_hours_total']:10,.0f} core-hours")


if __name__ == "__main__":
    main()
