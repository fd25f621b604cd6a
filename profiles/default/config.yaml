# Snakemake's workflow-specific default profile: used by every `snakemake` run in this folder
# unless --profile or --workflow-profile says otherwise. Runs locally on every core.
# Threads, paths and cluster settings live in profiles, not in config/*.yaml (config holds the
# data and report roots only so that a config can write elsewhere, e.g. in tests).
cores: all
printshellcmds: true
# A job interrupted earlier is re-run (its <run>.partial resumes the training).
rerun-incomplete: true
# One failed run does not stop the others; the failed job's log is printed.
keep-going: true
show-failed-logs: true
# Training jobs (per rule): threads = CMA-ES evaluation workers; PPO uses one thread.
# set-threads:
#   train_cma: 2
