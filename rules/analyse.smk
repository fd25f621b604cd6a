# Analysis: tables and figures from the aggregated run table, one notebook per topic; each
# rule's outputs are the artefacts declared for it in cpgmlp.report.artefacts.
# Tables go to <report_root>/tables/ as CSV and LaTeX, figures to <report_root>/figures/ as PNG
# and PDF.


rule stats:
    """Table 1 (from the implementations), Table 2 left and right, the Mann-Whitney tests
    (asymptotic with continuity correction, as the paper's tooling; and exact), and every cell of
    Table 2 beside the paper's; the
    uncertainty of every cell, the held-out champion selection and the paper's claims against
    the evidence (the gait PCA claims from gait.csv, made by the aggregate rule); the champions
    against the untrained baselines (from the baselines rule's table); the claims these runs
    cannot test with the runs they need, and the answer the report leads with (with the robots
    rule's tables for a config with other servo settings); the physics checks per group, the
    wall time of the training jobs (from their benchmark files) and, for a config with a
    calibration_root, the servo identification of its runs."""
    input:
        notebook=notebook("stats"),
        runs=f"{DATA}/aggregate/runs.csv",
        gait=f"{DATA}/aggregate/gait.csv",
        baselines=f"{REPORT}/tables/baselines.csv",
        robots=tables(*artefacts.names("table", "robots", config)),
        benchmarks=finished_benchmarks(),
        calibration=calibration_summaries(),
    output:
        tables(*artefacts.names("table", "stats", config)),
        notebook=executed("stats"),
    log:
        stage_log("stats"),
    params:
        python=PYTHON,
        papermill=PAPERMILL,
        parameters=lambda wildcards, input: analysis_parameters(
            tables=True,
            gait_csv=input.gait,
            baselines_csv=input.baselines,
            budgets=dict(config["budgets"]),
            robots=bool(input.robots),
            calibration_root=config.get("calibration_root"),
        ),
    conda:
        "envs/cpgmlp.yaml"
    shell:
        ANALYSIS_SHELL


rule baselines:
    """What each reward gives without training on the config's servo setting(s): a robot
    holding its spawn pose and one under random actions (cpgmlp.evaluation.baselines). It simulates (as the
    gaits rule does); the analysis and the report read its table only."""
    input:
        notebook=notebook("baselines"),
    output:
        tables(*artefacts.names("table", "baselines")),
        notebook=executed("baselines"),
    log:
        stage_log("baselines"),
    params:
        python=PYTHON,
        papermill=PAPERMILL,
        parameters=as_yaml({"servo": config["servo"], "tables_dir": f"{REPORT}/tables"}),
    conda:
        "envs/cpgmlp.yaml"
    shell:
        ANALYSIS_SHELL


if config.get("calibration_root"):

    rule transfer:
        """Each servo-identification champion replayed on every documented servo set (cpgmlp
        calibration --transfer-table): it simulates; the report reads its table."""
        input:
            calibration_summaries(),
        output:
            tables(*artefacts.names("table", "transfer", config)),
        log:
            stage_log("transfer"),
        params:
            python=PYTHON,
            root=lambda wildcards: config["calibration_root"],
            tables_dir=lambda wildcards, output: str(Path(output[0]).parent),
        conda:
            "envs/cpgmlp.yaml"
        shell:
            "{params.python} -m cpgmlp.cli calibration {params.root:q} "
            "--transfer-table {params.tables_dir:q} > {log:q} 2>&1"


if config.get("other_settings"):

    rule robots:
        """Which verdicts depend on the robot: the nine champion cells of this config and of the
        configs of other_settings (the same study on other servo settings) against the paper's
        on each setting, each setting's outcome, and every claim decided on each setting's runs
        alone, side by side (cpgmlp.analysis.robots). It simulates the untrained robot on each
        setting (seconds a setting) for the floors of each setting's cells."""
        input:
            notebook=notebook("robots"),
            runs=f"{DATA}/aggregate/runs.csv",
            others=other_setting_runs(),
        output:
            tables(*artefacts.names("table", "robots", config)),
            reported_figures(*artefacts.names("figure", "robots", config),
                             category="Servo settings"),
            notebook=executed("robots"),
        log:
            stage_log("robots"),
        params:
            python=PYTHON,
            papermill=PAPERMILL,
            parameters=lambda wildcards, input: analysis_parameters(
                tables=True, figures=True, other_runs=list(input.others)
            ),
        conda:
            "envs/cpgmlp.yaml"
        shell:
            ANALYSIS_SHELL


rule cross_performance:
    """Every condition's median of each metric, per reward it was trained on."""
    input:
        notebook=notebook("cross_performance"),
        runs=f"{DATA}/aggregate/runs.csv",
    output:
        tables(*artefacts.names("table", "cross_performance")),
        notebook=executed("cross_performance"),
    log:
        stage_log("cross_performance"),
    params:
        python=PYTHON,
        papermill=PAPERMILL,
        parameters=analysis_parameters(tables=True),
    conda:
        "envs/cpgmlp.yaml"
    shell:
        ANALYSIS_SHELL


rule diversity:
    """Gait diversity: PCA of the 16 gait values per run, contours per group; how many foot fits
    were kept and rejected (and why) per group."""
    input:
        notebook=notebook("diversity"),
        runs=f"{DATA}/aggregate/runs.csv",
        gait=f"{DATA}/aggregate/gait.csv",
    output:
        tables(*artefacts.names("table", "diversity")),
        reported_figures(*artefacts.names("figure", "diversity"), category="Gait diversity"),
        notebook=executed("diversity"),
    log:
        stage_log("diversity"),
    params:
        python=PYTHON,
        papermill=PAPERMILL,
        parameters=lambda wildcards, input: analysis_parameters(
            tables=True, figures=True, gait_csv=input.gait
        ),
    conda:
        "envs/cpgmlp.yaml"
    shell:
        ANALYSIS_SHELL


rule figures:
    """Performance and Parameter Impact against the parameter count; violins with stars; the
    learning curves (from each run folder's curve.csv)."""
    input:
        notebook=notebook("figures"),
        runs=f"{DATA}/aggregate/runs.csv",
        baselines=f"{REPORT}/tables/baselines.csv",
        curves=run_folders(),
    output:
        reported_figures(*artefacts.names("figure", "figures"), category="Performance"),
        notebook=executed("figures"),
    log:
        stage_log("figures"),
    params:
        python=PYTHON,
        papermill=PAPERMILL,
        parameters=lambda wildcards, input: analysis_parameters(
            figures=True, baselines_csv=input.baselines
        ),
    conda:
        "envs/cpgmlp.yaml"
    shell:
        ANALYSIS_SHELL


rule robot:
    """The robot (the paper's Figure 1), rendered offscreen (MUJOCO_GL defaults to osmesa)."""
    output:
        png=f"{REPORT}/figures/robot.png",
        pdf=f"{REPORT}/figures/robot.pdf",
    log:
        stage_log("robot"),
    params:
        python=PYTHON,
    conda:
        "envs/cpgmlp.yaml"
    shell:
        "MUJOCO_GL=${{MUJOCO_GL:-osmesa}} {params.python} -m cpgmlp.cli render "
        "--out {output.png:q} > {log:q} 2>&1"


rule gaits:
    """The best run of each group on each reward: its video, filmstrip and foot heights with the
    fitted sinusoids (cpgmlp.evaluation.gait_media), listed in gaits.csv; filmed by {threads} processes
    side by side (--set-threads gaits=N)."""
    threads: 2
    input:
        notebook=notebook("gaits"),
        runs=f"{DATA}/aggregate/runs.csv",
        folders=run_folders(),
    output:
        gaits=directory(f"{REPORT}/gaits"),
        notebook=executed("gaits"),
    log:
        stage_log("gaits"),
    params:
        python=PYTHON,
        papermill=PAPERMILL,
        parameters=lambda wildcards, threads: analysis_parameters(
            gaits_dir=f"{REPORT}/gaits", workers=threads
        ),
    conda:
        "envs/cpgmlp.yaml"
    shell:
        f"MUJOCO_GL=${{{{MUJOCO_GL:-osmesa}}}} {ANALYSIS_SHELL}"
