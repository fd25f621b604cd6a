# results: the report on the committed runs at the paper's budget (results/), training nothing.
# The paper's config (config/paper.yaml) on its champion cells; validated by config/schema.yaml.
extends: paper.yaml
name: results
description: "The committed runs at the paper's budget (results/): the paper's champion cells of Table 2 on the study's one robot (servo setting kp5-kv0.5-arm0.002, the servo identification's outcome), seeds 1-10 (seed 1 of the CMA-ES cells is the identification's, the rest fresh), and PPO/CPG on c6 beyond the paper; runs not yet trained are marked not run."
conditions:
  # the paper's champion cells; beyond the paper: ppocpg-cpg-6
  speed: [cma-cpg-6, cma-mlp-2-8, ppo-mlp-2-64, ppocpg-cpg-6]
  gym: [cma-cpg-4, cma-mlp-0-0, ppo-mlp-0-0]
  kernels: [cma-cpg-6, cma-mlp-1-16, ppo-mlp-2-8]
budgets:           # merged with the paper's cma and ppo
  ppocpg: 2000000  # timesteps, as PPO
# the runs trained for the report itself (fresh)
data_root: results/paper
report_root: report/results
train: false
calibration_root: results/calibration
# seed 1 of the five CMA-ES calibration cells is the identification's run on the study's servo
# setting (fitted: it chose the robot), read from the calibration config's data root
fitted: {config: config/calibration.yaml, seeds: [1]}
# the same nine cells on the other documented servo settings: which verdicts depend on the robot
other_settings: [config/legacy.yaml, config/early.yaml]
