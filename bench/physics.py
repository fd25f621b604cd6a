"""Raw MuJoCo step rate of the spider45 against the rollout engine's, measured in one run.

    python bench/physics.py [--episodes N] [--repeats R] [--servo legacy] [--json]

Prints the median physics steps per second, over interleaved repeats, of the raw ``mj_step``
loop (zero control, and a 1 Hz sinusoidal gait written every 25 steps) and of
``cpgmlp.simulation.rollout.rollout`` on the same gait, and their ratio.
"""

from __future__ import annotations

import argparse
import json
import time

import mujoco
import numpy as np

from cpgmlp.robot import DEFAULT_SERVO, build_model
from cpgmlp.simulation.episode import CONTROL_PERIOD, EPISODE_STEPS, SUBSTEPS
from cpgmlp.simulation.physics import ACTION_SCALE, SpiderSim
from cpgmlp.simulation.rollout import rollout


def sinusoidal_gait(frequency: float = 1.0) -> np.ndarray:
    """A (200, 8) open-loop gait: every hinge at ``frequency`` Hz, legs a quarter period apart."""
    t = np.arange(1, EPISODE_STEPS + 1)[:, None] * CONTROL_PERIOD
    phase = np.repeat(np.arange(4) * np.pi / 2, 2)[None, :] + np.tile([0.0, np.pi / 2], 4)
    return np.sin(2 * np.pi * frequency * t + phase)


def raw_rate(model: mujoco.MjModel, actions: np.ndarray | None, episodes: int) -> float:
    """Physics steps per second of bare ``mj_step`` calls, 25 per control update."""
    data = mujoco.MjData(model)
    start = time.perf_counter()
    for _ in range(episodes):
        mujoco.mj_resetData(model, data)
        for k in range(EPISODE_STEPS):
            if actions is not None:
                data.ctrl[:] = actions[k] * ACTION_SCALE
            mujoco.mj_step(model, data, nstep=SUBSTEPS)
    return episodes * EPISODE_STEPS * SUBSTEPS / (time.perf_counter() - start)


def rollout_rate(sim: SpiderSim, actions: np.ndarray, episodes: int) -> float:
    """Physics steps per second of whole recorded episodes through the rollout engine."""
    start = time.perf_counter()
    for _ in range(episodes):
        rollout(actions, sim)
    return episodes * EPISODE_STEPS * SUBSTEPS / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=10, help="episodes per measurement")
    parser.add_argument("--repeats", type=int, default=5, help="interleaved measurements")
    parser.add_argument("--servo", default=DEFAULT_SERVO)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    model = build_model(args.servo)
    gait = sinusoidal_gait()
    sim = SpiderSim(model)
    rollout_rate(sim, gait, 1)  # warm-up
    samples: dict[str, list[float]] = {"raw_zero_control": [], "raw_gait": [], "rollout_gait": []}
    for _ in range(args.repeats):  # interleaved, so that load on the machine hits all alike
        samples["raw_zero_control"].append(raw_rate(model, None, args.episodes))
        samples["raw_gait"].append(raw_rate(model, gait, args.episodes))
        samples["rollout_gait"].append(rollout_rate(sim, gait, args.episodes))
    results = {name: float(np.median(values)) for name, values in samples.items()}
    ratios = np.array(samples["rollout_gait"]) / np.array(samples["raw_gait"])
    results["ratio_rollout_over_raw"] = float(np.median(ratios))
    if args.json:
        print(json.dumps(results))
        return
    print(f"raw mj_step, zero control : {results['raw_zero_control']:>10,.0f} steps/s")
    print(f"raw mj_step, 1 Hz gait    : {results['raw_gait']:>10,.0f} steps/s")
    print(f"rollout, 1 Hz gait        : {results['rollout_gait']:>10,.0f} steps/s")
    print(f"rollout / raw (median of {args.repeats}): {results['ratio_rollout_over_raw']:.3f}")


if __name__ == "__main__":
    main()
