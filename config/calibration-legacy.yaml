# calibration-legacy: CMA-ES on the paper's champion cells of Table 2 (left) with the `legacy` servo
# set, at the paper's budget. The runs are committed under results/; docs/methods.md §11.
# Validated by config/schema.yaml (every key required; see its descriptions).
name: calibration-legacy
description: "Servo calibration, set legacy: CMA-ES at the paper's budget on the champion cells of Table 2, seeds 1-3 (15 runs)."
smoke: false
quirk_set: paper
servo: legacy
rewards: [speed, gym, kernels]
conditions:
  speed: [cma-cpg-6, cma-mlp-2-8]
  gym: [cma-cpg-4, cma-mlp-0-0]
  kernels: [cma-cpg-6]
seeds: [1, 2, 3]
budgets:
  cma: 10000     # evaluations, the paper's
  ppo: 2000000   # timesteps, the paper's
data_root: results/calibration/legacy
report_root: report/calibration/legacy
