# results: the report on the committed runs at the paper's budget (results/), training nothing.
# Validated by config/schema.yaml (every key required but train and calibration_root).
name: results
description: "The committed runs at the paper's budget (results/): the paper's champion cells of Table 2 on the study's one robot (servo setting legacy), seeds 1-3, and a first look beyond the paper (PPO on c6, R_s, seed 1); cells without runs are marked not run."
smoke: false
quirk_set: paper
# The servo setting of every group: the study's one robot, the servo identification's outcome
# (docs/methods.md §11.4; `cpgmlp calibration` prints it).
servo: legacy
rewards: [speed, gym, kernels]
conditions:
  # the paper's champion cells; beyond the paper (seed 1 only): ppocpg-cpg-6
  speed: [cma-cpg-6, cma-mlp-2-8, ppo-mlp-2-64, ppocpg-cpg-6]
  gym: [cma-cpg-4, cma-mlp-0-0, ppo-mlp-0-0]
  kernels: [cma-cpg-6, ppo-mlp-2-8]
seeds: [1, 2, 3]
budgets:
  cma: 10000     # evaluations, the paper's
  ppo: 2000000   # timesteps, the paper's
  ppocpg: 2000000  # timesteps, as PPO
data_root: results/paper  # scripts/link-results.py links the calibration runs of the study's servo setting here
report_root: report/results
train: false
calibration_root: results/calibration
