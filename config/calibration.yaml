# calibration: the servo identification (docs/methods.md §11): CMA-ES at the paper's budget on the
# paper's champion cells of Table 2 (left), seeds 1-3, on each servo setting below: the corners of
# the screen (kp in {4, 5} x kv in {0.05, 0.5} x armature in {0.002, 0.1}) and the documented sets.
# The workflow trains every setting's runs (the runs are committed under results/); the config of
# setting <s> is this one with servo <s>, named calibration-<s>, under <data_root>/<s> and
# <report_root>/<s> (cpgmlp.training.configs.setting_configs). Validated by config/schema.yaml.
extends: paper.yaml
name: calibration
description: "Servo calibration: CMA-ES at the paper's budget on the five calibration cells of Table 2, seeds 1-3, on each servo setting."
conditions:
  speed: [cma-cpg-6, cma-mlp-2-8]
  gym: [cma-cpg-4, cma-mlp-0-0]
  kernels: [cma-cpg-6]
seeds: [1, 2, 3]
data_root: results/calibration
report_root: report/calibration
settings:
  kp4-kv0.05-arm0.002:
  kp4-kv0.05-arm0.1:
  kp4-kv0.5-arm0.002:
  kp5-kv0.05-arm0.1:
  kp5-kv0.5-arm0.002:
  kp5-kv0.5-arm0.1:
  legacy:
  early:
  optuna:  # seed 1 only, to confirm it is far off
    rewards: [speed, gym]
    conditions: {speed: [cma-cpg-6], gym: [cma-cpg-4], kernels: null}
    seeds: [1]
