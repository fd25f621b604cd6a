"""The cost of the pinned CPU dispatch (docs/methods.md §12): CMA-ES throughput against the raw
physics rate, per dispatch setting, each in a fresh interpreter.

    python bench/dispatch.py [--generations 3] [--repeats 3] [--json]

Settings: ``native`` (``CPGMLP_NATIVE_DISPATCH=1``: numpy and OpenBLAS choose by CPU), ``pinned``
(the package's default) and ``numpy-x86-v2`` (pinned, numpy also without AVX2). In each, the raw
``mj_step`` rate and a short CMA-ES training (R_k, cpg-6: numpy's ``exp`` and OpenBLAS's
``dgemv`` both on the path) are measured, ``--repeats`` times; the ratio of their physics
steps per CPU second (``time.process_time``) cancels most of the load other processes put on
the machine, and the settings take turns (one fresh interpreter per setting and repeat) so that
changes of load hit all alike.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys

import numpy as np

from cpgmlp.training.dispatch import NATIVE, NUMPY_FEATURES, OPENBLAS_CORE

SETTINGS = {
    "native": {NATIVE: "1"},
    "pinned": {},
    "numpy-x86-v2": {NUMPY_FEATURES: "X86_V3 X86_V4 AVX512_ICL AVX512_SPR"},
}

_MEASURE = """
import json, sys, time
from cpgmlp.training import dispatch
from cpgmlp.controllers import architecture
from cpgmlp.simulation.episode import NUM_HINGES, SUBSTEPS
from cpgmlp.robot import build_model
from cpgmlp.training.trainers.base import popsize
from train import STEPS_PER_EVALUATION, cma_rate, population_actions, raw_rate

def cpu_seconds(run, *args):
    start = time.process_time()
    run(*args)
    return time.process_time() - start

generations = int(sys.argv[1])
model, actions = build_model(), population_actions("cpg-6")
raw = actions.size // NUM_HINGES * SUBSTEPS / cpu_seconds(raw_rate, model, actions)
evaluations = generations * popsize(architecture("cpg-6").num_params)
seconds = cpu_seconds(cma_rate, "cpg-6", generations, 1, "kernels")
print(json.dumps({"ratio": evaluations * STEPS_PER_EVALUATION / seconds / raw,
                  "active": dispatch.active()}))
"""


def measure(variables: dict[str, str], generations: int) -> dict:
    """The CMA-ES/raw ratio in a fresh interpreter whose environment adds ``variables``."""
    environ = {k: v for k, v in os.environ.items() if k not in (NATIVE, NUMPY_FEATURES,
                                                                 OPENBLAS_CORE)}
    result = subprocess.run([sys.executable, "-c", _MEASURE, str(generations)],
                            env={**environ, **variables}, capture_output=True, text=True,
                            check=True, cwd=os.path.dirname(os.path.abspath(__file__)))
    return json.loads(result.stdout.splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--generations", type=int, default=3)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    samples: dict[str, list[dict]] = {name: [] for name in SETTINGS}
    for _ in range(args.repeats):
        for name, variables in SETTINGS.items():
            samples[name].append(measure(variables, args.generations))
    results = {name: {"ratio": float(np.median([s["ratio"] for s in runs])),
                      "ratios": [s["ratio"] for s in runs], "active": runs[0]["active"]}
               for name, runs in samples.items()}
    native = results["native"]["ratio"]
    for result in results.values():
        result["cost_vs_native"] = native / result["ratio"] - 1
    if args.json:
        print(json.dumps(results, indent=1))
        return
    for name, result in results.items():
        print(f"{name:13s} CMA-ES {result['ratio']:.3f} x raw physics, "
              f"{result['cost_vs_native']:+.1%} time vs native  ({result['active']})")


if __name__ == "__main__":
    main()
