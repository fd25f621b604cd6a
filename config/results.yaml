# results: the report on the committed runs at the paper's budget (results/), training nothing.
# Validated by config/schema.yaml (every key required but train and calibration_root).
name: results
description: "The committed runs at the paper's budget (results/): the paper's champion cells of Table 2, each group with the servo set the calibration chose for it, seeds 1-3, and a first look beyond the paper (sep-CMA-ES on m2_64 and PPO on c6, R_s, seed 1); cells without runs are marked not run."
smoke: false
quirk_set: paper
# The servo set of each group, as the servo calibration chose it (docs/methods.md §11.4): the
# groups run on different physics, as the paper's own groups appear to have; a group beyond the
# paper runs on the set of the paper's CMA-ES group with its controller.
servo:
  CMA/CPG: legacy
  CMA/MLP: early
  PPO/MLP: legacy
  sepCMA/MLP: early
  PPO/CPG: legacy
rewards: [speed, gym, kernels]
conditions:
  # the paper's champion cells; beyond the paper (seed 1 only): sepcma-mlp-2-64, ppocpg-cpg-6
  speed: [cma-cpg-6, cma-mlp-2-8, ppo-mlp-2-64, sepcma-mlp-2-64, ppocpg-cpg-6]
  gym: [cma-cpg-4, cma-mlp-0-0, ppo-mlp-0-0]
  kernels: [cma-cpg-6, ppo-mlp-2-8]
seeds: [1, 2, 3]
budgets:
  cma: 10000     # evaluations, the paper's
  ppo: 2000000   # timesteps, the paper's
  sepcma: 10000  # evaluations, as CMA-ES
  ppocpg: 2000000  # timesteps, as PPO
data_root: results/paper  # scripts/link-results.py links the calibration runs of each group's set here
report_root: report/results
train: false
calibration_root: results/calibration
