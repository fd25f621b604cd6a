# early: the study of config/legacy.yaml on the `early` servo set, the earliest constants the
# authors' comments name (docs/methods.md §11): the third robot of the claims-by-setting map.
# Validated by config/schema.yaml once resolved over its bases.
extends: legacy.yaml
name: early
description: "The paper's nine champion cells of Table 2 on the early servo set, seeds 1-5 at the paper's budget (seeds 1-3 of the CMA-ES calibration cells are the servo screen's runs), for the claims-by-setting map; runs not yet trained are marked not run."
servo: early
data_root: results/early
report_root: report/early
