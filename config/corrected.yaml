# corrected: the paper's grid (config/paper.yaml) with the quirks of the released code switched off
# (docs/methods.md §8). Resolved over its base, validated by config/schema.yaml.
extends: paper.yaml
name: corrected
description: "The paper's grid with the quirks of the released code switched off (docs/methods.md §8): 1,050 runs, full budgets."
quirk_set: corrected
data_root: data/corrected
report_root: report/corrected
