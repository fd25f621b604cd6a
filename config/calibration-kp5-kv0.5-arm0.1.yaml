# calibration-kp5-kv0.5-arm0.1: one corner of the servo screen (kp in {4, 5} x kv in {0.05, 0.5} x armature in
# {0.002, 0.1}, docs/methods.md §11): CMA-ES at the paper's budget on the paper's champion cells
# of Table 2. The runs are committed under results/.
# Validated by config/schema.yaml (every key required; see its descriptions).
name: calibration-kp5-kv0.5-arm0.1
description: "Servo screen, corner kp5-kv0.5-arm0.1: CMA-ES at the paper's budget on the five calibration cells of Table 2, seeds 1-3."
smoke: false
quirk_set: paper
servo: kp5-kv0.5-arm0.1
rewards: [speed, gym, kernels]
conditions:
  speed: [cma-cpg-6, cma-mlp-2-8]
  gym: [cma-cpg-4, cma-mlp-0-0]
  kernels: [cma-cpg-6]
seeds: [1, 2, 3]
budgets:
  cma: 10000     # evaluations, the paper's
  ppo: 2000000   # timesteps, the paper's
data_root: results/calibration/kp5-kv0.5-arm0.1
report_root: report/calibration/kp5-kv0.5-arm0.1
