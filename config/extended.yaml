# extended: the paper's grid (config/paper.yaml) plus the conditions beyond it (docs/methods.md §5.4,
# §5.5, §6.2): sep-CMA-ES and VkD-CMA-ES on all 17 MLPs and on c6, PPO on the four CPGs. The paper
# config stays exactly the paper's. Resolved over its base, validated by config/schema.yaml.
extends: paper.yaml
name: extended
description: "The paper's grid (35 conditions) plus the conditions beyond it: sep-CMA-ES and VkD-CMA-ES on the 17 MLPs and c6, PPO on the 4 CPGs (40 conditions), x 3 rewards x 10 seeds, full budgets, every quirk of the released code on."
# A list replaces its base's: the paper's 35 conditions, then the 40 beyond the paper.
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
  # Beyond the paper: sep-CMA-ES (diagonal covariance) and VkD-CMA-ES, c6 and all 17 MLPs
  - sepcma-cpg-6
  - sepcma-mlp-0-0
  - sepcma-mlp-1-1
  - sepcma-mlp-1-2
  - sepcma-mlp-1-4
  - sepcma-mlp-1-8
  - sepcma-mlp-1-16
  - sepcma-mlp-1-32
  - sepcma-mlp-1-64
  - sepcma-mlp-1-128
  - sepcma-mlp-2-1
  - sepcma-mlp-2-2
  - sepcma-mlp-2-4
  - sepcma-mlp-2-8
  - sepcma-mlp-2-16
  - sepcma-mlp-2-32
  - sepcma-mlp-2-64
  - sepcma-mlp-2-128
  - vkd-cpg-6
  - vkd-mlp-0-0
  - vkd-mlp-1-1
  - vkd-mlp-1-2
  - vkd-mlp-1-4
  - vkd-mlp-1-8
  - vkd-mlp-1-16
  - vkd-mlp-1-32
  - vkd-mlp-1-64
  - vkd-mlp-1-128
  - vkd-mlp-2-1
  - vkd-mlp-2-2
  - vkd-mlp-2-4
  - vkd-mlp-2-8
  - vkd-mlp-2-16
  - vkd-mlp-2-32
  - vkd-mlp-2-64
  - vkd-mlp-2-128
  # Beyond the paper: PPO training the CPGs (PPO/CPG)
  - ppocpg-cpg-0
  - ppocpg-cpg-2
  - ppocpg-cpg-4
  - ppocpg-cpg-6
budgets:         # merged with the paper's cma and ppo
  sepcma: 10000  # evaluations, as CMA-ES
  vkd: 10000     # evaluations, as CMA-ES
  ppocpg: 2000000  # timesteps, as PPO
# data_root: the paper config's (data): its runs are shared, only the new ones train
report_root: report/extended
