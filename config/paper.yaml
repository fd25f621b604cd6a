# paper: The paper's grid: 35 conditions x 3 rewards x 10 seeds = 1,050 runs, full budgets, every quirk of the released code on (docs/methods.md §8).
# The base of the other study configs (their `extends`); validated by config/schema.yaml (every key
# required; see its descriptions).
name: paper
description: "The paper's grid: 35 conditions x 3 rewards x 10 seeds = 1,050 runs, full budgets, every quirk of the released code on (docs/methods.md §8)."
smoke: false
quirk_set: paper
# The servo setting of every group: the study's one robot, the servo identification's outcome
# (docs/methods.md §11.4; `cpgmlp calibration` prints it).
servo: kp5-kv0.5-arm0.002
rewards: [speed, gym, kernels]
# docs/methods.md §6: 35 conditions per reward.
conditions:
  # CMA/CPG: c0, c2, c4, c6
  - cma-cpg-0
  - cma-cpg-2
  - cma-cpg-4
  - cma-cpg-6
  # CMA/MLP: m0 and m1_w, m2_w except m1_128, m2_64, m2_128
  - cma-mlp-0-0
  - cma-mlp-1-1
  - cma-mlp-1-2
  - cma-mlp-1-4
  - cma-mlp-1-8
  - cma-mlp-1-16
  - cma-mlp-1-32
  - cma-mlp-1-64
  - cma-mlp-2-1
  - cma-mlp-2-2
  - cma-mlp-2-4
  - cma-mlp-2-8
  - cma-mlp-2-16
  - cma-mlp-2-32
  # PPO/MLP: all 17
  - ppo-mlp-0-0
  - ppo-mlp-1-1
  - ppo-mlp-1-2
  - ppo-mlp-1-4
  - ppo-mlp-1-8
  - ppo-mlp-1-16
  - ppo-mlp-1-32
  - ppo-mlp-1-64
  - ppo-mlp-1-128
  - ppo-mlp-2-1
  - ppo-mlp-2-2
  - ppo-mlp-2-4
  - ppo-mlp-2-8
  - ppo-mlp-2-16
  - ppo-mlp-2-32
  - ppo-mlp-2-64
  - ppo-mlp-2-128
seeds: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
budgets:
  cma: 10000     # evaluations (2,000,000 control steps / 200)
  ppo: 2000000   # timesteps
data_root: data
report_root: report/paper
