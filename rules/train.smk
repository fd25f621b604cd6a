# Training: one job per (reward, condition, seed), executing notebooks/train.ipynb.
#
# cpgmlp.train.train_run works in <run>.partial/ (its checkpoint: a re-run resumes) and renames it
# to <run>, without the checkpoint, when finished. papermill writes the executed notebook beside the
# run folder, one file per attempt (<run>.train.<pid>.ipynb, see TRAIN_SHELL), moved in only after
# papermill has finished, so nothing writes into <run> or <run>.partial while train_run works.
# <run> is a directory() output: Snakemake removes the folder of a failed or interrupted job, never
# <run>.partial.
#
# The notebook is a param, not an input: editing it (or the package) does not invalidate
# finished runs, which record the git commit they were made with in summary.json. Re-train with
# --forcerun train_cma train_ppo.
#
# CMA-ES evaluates each generation on {threads} workers (default 1: with many more jobs than
# cores one thread per job is the most throughput; raise it with --set-threads train_cma=4).
# PPO runs torch on one thread. Memory grows with each retry (attempt 1, 2, 3), so a job killed
# for memory does not fail the same way again.

# {data_root} is the config's, or for a config with settings (config/calibration.yaml) each
# setting's own, whose study gives the job its budget, quirk set and servo set (study_of).
#
# One rule per trainer of the registry (cpgmlp.training.trainers.TRAINERS: train_cma, train_ppo, then
# those beyond the paper), so that a new trainer is one new module and one registry entry.
for trainer_name in TRAINERS:

    rule:
        name:
            f"train_{trainer_name}"
        output:
            run=directory(
                str(run_list.run_folder("{data_root}", "{reward}", trainer_name, "{arch}", "{seed}"))
            ),
        log:
            str(run_list.log_file("{data_root}", "{reward}", trainer_name, "{arch}", "{seed}")),
        benchmark:
            str(run_list.benchmark_file("{data_root}", "{reward}", trainer_name, "{arch}", "{seed}"))
        threads: 1
        resources:
            **train_resources(trainer_name),
        params:
            **train_params(trainer_name),
        conda:
            "envs/cpgmlp.yaml"
        shell:
            TRAIN_SHELL


rule runs:
    """Every training run of the config, nothing downstream."""
    input:
        run_folders(),
