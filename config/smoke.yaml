# smoke: the whole workflow on a budget one machine runs in minutes. Its numbers are not results.
# The paper's config (config/paper.yaml) with its own grid and budgets; validated by
# config/schema.yaml.
extends: paper.yaml
name: smoke
description: "Every rule on tiny budgets: 8 conditions covering each group and sub-group (CC, CM0, CM1, CM2, PM0, PM1, PM2), 3 rewards, 2 seeds (48 runs), plus one condition of each group beyond the paper on R_s (10 runs), 2-3 CMA-ES generations, one PPO rollout."
smoke: true
conditions:
  # The paper's groups on every reward: 8 conditions covering each group and sub-group.
  speed:
    - cma-cpg-0      # CC (8 parameters)
    - cma-cpg-6      # CC (36)
    - cma-mlp-0-0    # CM0
    - cma-mlp-1-2    # CM1
    - cma-mlp-2-2    # CM2
    - ppo-mlp-0-0    # PM0
    - ppo-mlp-1-2    # PM1
    - ppo-mlp-2-2    # PM2
    # Beyond the paper, on speed only: one condition of each new group.
    - sepcma-cpg-6   # sepCMA/CPG
    - sepcma-mlp-1-2 # sepCMA/MLP
    - vkd-cpg-6      # VkD/CPG
    - vkd-mlp-2-2    # VkD/MLP
    - ppocpg-cpg-4   # PPO/CPG
  gym: &paper_only
    - cma-cpg-0
    - cma-cpg-6
    - cma-mlp-0-0
    - cma-mlp-1-2
    - cma-mlp-2-2
    - ppo-mlp-0-0
    - ppo-mlp-1-2
    - ppo-mlp-2-2
  kernels: *paper_only
seeds: [1, 2]
budgets:
  cma: 30          # evaluations: 3 generations of popsize 10 (cpg-0), 2 of 14-15 (cpg-6, mlp-2-2)
  ppo: 2048        # timesteps: one rollout of the 8 environments x 256 steps
  sepcma: 30       # evaluations, as cma
  vkd: 30          # evaluations, as cma
  ppocpg: 2048     # timesteps, as ppo
data_root: data/smoke
report_root: report/smoke
