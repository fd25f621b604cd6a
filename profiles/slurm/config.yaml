# Snakemake profile: run the workflow on a SLURM cluster with snakemake-executor-plugin-slurm.
#
#   snakemake --profile profiles/slurm                                  # the paper (1,050 runs)
#   snakemake --profile profiles/slurm --configfile config/smoke.yaml   # every rule, tiny budgets
#
# Run it on the login node (not inside an sbatch job), e.g. in tmux/screen: Snakemake submits one
# SLURM job per training run and polls their state; it must stay alive until the end. Stopping it
# (Ctrl-C) cancels the submitted jobs; starting it again picks up where it stopped.
# See profiles/slurm/README.md for the cluster-specific settings (partition, account), trying this
# on a local single-node SLURM (scripts/local-slurm.sh) and how to bundle small jobs.

executor: slurm

# At most this many SLURM jobs queued or running at a time (the paper is 1,050 training jobs of
# 15 min to 2 h on one core each). Most clusters limit jobs per user (often 500-1,000 submitted);
# keep this below your limit. Raise it if your share of the cluster allows more.
jobs: 200

# Submissions per second: sbatch calls are cheap for us but each one is a slurmctld RPC; 1,050
# submissions at 2/s take ~9 minutes, which is nothing against the hours the runs take.
max-jobs-per-second: 2
# Status polls per second at most (one sacct/squeue call covers all active jobs; the plugin
# itself waits 40 s before the first poll, then 10 s longer after each poll without news, up to
# 180 s).
max-status-checks-per-second: 1

# Resources of every rule that does not set its own. The training rules (train_cma, train_ppo in
# rules/train.smk) set threads, mem_mb and runtime themselves from the measured costs
# (cpgmlp.workflow.MEM_MB and runtime_minutes: CMA-ES 1 GB and ~55 min for the paper's 10,000
# evaluations, i.e. ~2x the ~15-30 min measured; PPO 2 GB and ~2 h for 2,000,000 timesteps, ~2x the
# 0.6-1.0 CPU-hours measured), so these defaults apply to the analysis and report rules (minutes,
# < 2 GB) and to anything new.
# Giving `--default-resources` on the command line replaces this whole list (not one entry):
# repeat all of it there, or copy this profile and edit it (see README.md).
default-resources:
  # Your cluster's partition (`sinfo -s`). Without it the plugin submits to the cluster's default
  # partition (the one `sinfo` marks with '*').
  # slurm_partition: "compute"
  # Your account, if the cluster requires one (`sacctmgr show assoc user=$USER`). Without it the
  # plugin tries to guess one from `sacct` and otherwise submits without an account.
  # slurm_account: "myproject"
  mem_mb: 2000          # MB per job (sbatch --mem)
  runtime: 30           # minutes per job (sbatch -t); the analysis notebooks take a few minutes
  # Cores per job (sbatch --cpus-per-task): Snakemake's threads of the rule. This is also what the
  # plugin does when cpus_per_task is unset; a constant here would override `threads:`.
  cpus_per_task: "threads"

# Training jobs: threads = CMA-ES evaluation workers (train_cma's runtime divides by them; PPO uses
# one thread). One thread per job gives the most runs per core-hour; more threads finish each run
# sooner. Uncomment to use 4 cores per CMA-ES run:
# set-threads:
#   train_cma: 4
# Per-rule resources override the rule's own, e.g. a partition for the long PPO runs or more
# memory (the values are Python expressions; `attempt` is 1, then 2, 3 on retries):
# set-resources:
#   train_ppo:
#     slurm_partition: "long"
#     mem_mb: "2000 * attempt"

# A job that failed (node failure, preemption, time or memory limit, scancel) is submitted again,
# up to twice. A re-run training job resumes from its checkpoint in <run>.partial/.
retries: 2
# Jobs interrupted earlier (Snakemake killed, node lost) are re-run instead of stopping the run.
rerun-incomplete: true
# One failed run does not stop the 1,049 others; its log is printed.
keep-going: true
show-failed-logs: true
printshellcmds: true
# Seconds to wait for a job's output files to appear on the login node: on a shared file system
# (NFS, Lustre) files written on a compute node can show up late.
latency-wait: 60

# Bundling small jobs: the workflow declares no `group:`, so every job is its own SLURM job. For
# the paper that is right (1,050 training jobs of 15 min - 2 h, then 7 analysis jobs of minutes).
# For config/smoke.yaml, whose 58 training runs take seconds each, bundle them on the command
# line; `--resources` with local scope caps what one bundle asks for (jobs of a bundle that would
# run side by side have their cores and memory added up), see README.md:
#   snakemake --profile profiles/slurm --configfile config/smoke.yaml \
#     --groups train_cma=smoke train_ppo=smoke train_sepcma=smoke train_vkd=smoke train_ppocpg=smoke --group-components smoke=29 \
#     --resources mem_mb=8000 cpus_per_task=4 --set-resource-scopes cpus_per_task=local

# Executor plugin settings (snakemake --help, "slurm" section).
# SLURM's log of each job goes to .snakemake/slurm_logs/ (kept for failed jobs, deleted for
# successful ones, old ones pruned after 10 days); elsewhere with e.g.
# slurm-logdir: "data/workflow/slurm-logs"
# Job state polling: the plugin uses `sacct` when installed (needs slurmdbd accounting) and
# otherwise `squeue`. On a cluster without accounting (sacct says "Slurm accounting storage is
# disabled"), set `slurm-status-command: squeue` and make sure MinJobAge >= 120 s
# (`scontrol show config | grep MinJobAge`), or Snakemake never learns that a job finished.
# slurm-status-command: squeue
