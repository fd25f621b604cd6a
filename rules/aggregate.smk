# Aggregation: every finished run folder into one table (data/aggregate/runs.csv, one row per
# run, cpgmlp.analysis.collect_runs), the 16 gait values per run (gait.csv, cpgmlp.analysis
# gait_table) and what the runs were made with (provenance.json).


rule aggregate:
    input:
        notebook=notebook("aggregate"),
        runs=run_folders(),
    output:
        runs=f"{DATA}/aggregate/runs.csv",
        gait=f"{DATA}/aggregate/gait.csv",
        provenance=f"{DATA}/aggregate/provenance.json",
        notebook=executed("aggregate"),
    log:
        stage_log("aggregate"),
    params:
        python=PYTHON,
        papermill=PAPERMILL,
        parameters=lambda wildcards, output: as_yaml(
            {
                **grid_parameters(),
                "identification_root": config.get("calibration_root"),
                "runs_csv": output.runs,
                "gait_csv": output.gait,
                "provenance_json": output.provenance,
            }
        ),
    conda:
        "envs/cpgmlp.yaml"
    shell:
        "{params.python} {params.papermill} {input.notebook:q} {output.notebook:q} "
        "-y {params.parameters:q} > {log:q} 2>&1"
