# legacy: the paper's nine champion cells of Table 2 on the `legacy` servo set, the released code's
# earlier set (docs/methods.md §11), seeds 1-5 at the paper's budget, training nothing: the second
# robot of the claims-by-setting map. Its groups are compared with each other only, never with
# another setting's. The paper's config (config/paper.yaml) on those cells; validated by
# config/schema.yaml.
extends: paper.yaml
name: legacy
description: "The paper's nine champion cells of Table 2 on the legacy servo set, seeds 1-5 at the paper's budget (seeds 1-3 of the CMA-ES calibration cells are the servo screen's runs), for the claims-by-setting map; runs not yet trained are marked not run."
servo: legacy
conditions:
  speed: [cma-cpg-6, cma-mlp-2-8, ppo-mlp-2-64]
  gym: [cma-cpg-4, cma-mlp-0-0, ppo-mlp-0-0]
  kernels: [cma-cpg-6, cma-mlp-1-16, ppo-mlp-2-8]
seeds: [1, 2, 3, 4, 5]
data_root: results/legacy
report_root: report/legacy
train: false
calibration_root: results/calibration
# seeds 1-3 of the five CMA-ES calibration cells are the servo screen's runs on this set
# (fitted), read from the calibration config's data root
fitted: {config: config/calibration.yaml, seeds: [1, 2, 3]}
