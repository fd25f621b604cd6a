# cpgmlp workflow: train every (reward, condition, seed) of a config by executing
# notebooks/train.ipynb with papermill, aggregate the runs, analyse them and render the report.
#
#   snakemake --profile profiles/default                              # the paper (config/paper.yaml)
#   snakemake --profile profiles/default --configfile config/smoke.yaml   # make smoke
#   snakemake -n --quiet rules                                        # the jobs, counted per rule
#   snakemake --profile profiles/default --configfile config/calibration.yaml  # every setting's runs
#
# Stages live in rules/*.smk; their helpers in rules/common.smk and src/cpgmlp/workflow.py.

configfile: "config/paper.yaml"


include: "rules/common.smk"
include: "rules/train.smk"


if SCREEN:

    rule all:
        """The runs of every setting of the config (config/calibration.yaml's)."""
        default_target: True
        input:
            run_folders(),

else:

    include: "rules/aggregate.smk"
    include: "rules/analyse.smk"
    include: "rules/report.smk"

    rule all:
        default_target: True
        input:
            f"{REPORT}/index.html",
