"""Memory and time per generation of the large-scale CMA-ES variants at the largest genomes.

    python bench/large_cma.py [--dimensions 18696 36497] [--generations 3] [--json]

Per dimension n and variant (sep-CMA-ES, VkD-CMA-ES; full CMA-ES only where its n × n
covariance fits in memory): the peak memory pycma's state allocates (tracemalloc) and the
seconds of one ``ask`` + ``tell`` on a cheap fitness, with the paper's options, x0 = 0.5,
σ0 = 0.5 and pycma's default population size. n = 18,696 is the largest genome of the grid
(m2_128); n = 36,497 the largest parameter count of Table 1 (PPO's m2_128, critic included).
Then, to set those seconds against a generation's evaluations, the raw ``mj_step`` rate of this
machine in the same run: an evaluation is 200 × 25 physics steps.
"""

from __future__ import annotations

import argparse
import json
import time
import tracemalloc
from typing import Any

import cma as pycma
import mujoco
import numpy as np

from cpgmlp.robot import build_model
from cpgmlp.simulation.episode import EPISODE_STEPS, SUBSTEPS
from cpgmlp.training.trainers import cma, large_cma

FULL_CMA_MAX_DIMENSION = 6000
"""Above this the full covariance (n² doubles, several copies) would not fit this machine."""


def variants(dimension: int) -> dict[str, dict[str, Any]]:
    full = {"cma": {}} if dimension <= FULL_CMA_MAX_DIMENSION else {}
    return {**full, **large_cma.VARIANTS}


def generation_cost(dimension: int, variant: dict[str, Any], generations: int) -> dict[str, float]:
    """Peak traced memory (MB) and mean seconds per ask + tell over ``generations``."""
    tracemalloc.start()
    options = {**cma.OPTIONS, **variant, **cma.QUIET, "seed": 1}
    es = pycma.CMAEvolutionStrategy(np.full(dimension, cma.X0), cma.SIGMA0, options)
    start = time.perf_counter()
    for _ in range(generations):
        genomes = es.ask()
        es.tell(genomes, [float(np.sum((genome - 0.3) ** 2)) for genome in genomes])
    seconds = (time.perf_counter() - start) / generations
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return {"popsize": es.popsize, "seconds_per_generation": seconds, "peak_mb": peak / 1e6}


def raw_steps_per_second(seconds: float = 2.0) -> float:
    """Bare ``mj_step`` rate of the robot at rest, one core."""
    model = build_model()
    data = mujoco.MjData(model)
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        mujoco.mj_step(model, data, nstep=SUBSTEPS)
        steps += SUBSTEPS
    return steps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dimensions", type=int, nargs="+", default=[18696, 36497])
    parser.add_argument("--generations", type=int, default=3)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    raw = raw_steps_per_second()
    evaluation_seconds = EPISODE_STEPS * SUBSTEPS / raw
    rows = []
    for dimension in args.dimensions:
        for name, variant in variants(dimension).items():
            cost = generation_cost(dimension, variant, args.generations)
            cost["generation_vs_evaluations"] = cost["seconds_per_generation"] / (
                cost["popsize"] * evaluation_seconds)
            rows.append({"n": dimension, "variant": name, **cost})
    if args.json:
        print(json.dumps({"raw_steps_per_second": raw, "rows": rows}, indent=2))
        return
    print(f"raw mj_step: {raw:,.0f} steps/s, so one evaluation ≈ {evaluation_seconds:.3f} s")
    print(f"{'n':>7} {'variant':>8} {'λ':>4} {'s/generation':>13} {'peak MB':>8} "
          f"{'× λ evaluations':>16}")
    for row in rows:
        print(f"{row['n']:>7} {row['variant']:>8} {row['popsize']:>4} "
              f"{row['seconds_per_generation']:>13.3f} {row['peak_mb']:>8.1f} "
              f"{row['generation_vs_evaluations']:>16.3f}")


if __name__ == "__main__":
    main()
