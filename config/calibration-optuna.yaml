# calibration-optuna: CMA-ES on the paper's champion cells of Table 2 (left) with the `optuna` servo
# set, at the paper's budget. The runs are committed under results/; docs/methods.md §11.
# Validated by config/schema.yaml (every key required; see its descriptions).
name: calibration-optuna
description: "Servo calibration, set optuna: CMA-ES at the paper's budget on the champion cells of Table 2, seed 1 (to confirm it is far off) (2 runs)."
smoke: false
quirk_set: paper
servo: optuna
rewards: [speed, gym]
conditions:
  speed: [cma-cpg-6]
  gym: [cma-cpg-4]
seeds: [1]
budgets:
  cma: 10000     # evaluations, the paper's
  ppo: 2000000   # timesteps, the paper's
data_root: results/calibration/optuna
report_root: report/calibration/optuna
