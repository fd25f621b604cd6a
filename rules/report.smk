# The report: notebooks/report.ipynb executed with every table and figure; it writes
# <report_root>/index.html, a page that stands alone (its figures embedded, no script or style
# fetched from outside).


rule report:
    input:
        notebook=notebook("report"),
        runs=f"{DATA}/aggregate/runs.csv",
        provenance=f"{DATA}/aggregate/provenance.json",
        tables=tables(*artefacts.names("table", None, config)),
        figures=figures(*artefacts.names("figure", None, config)),
        gaits=f"{REPORT}/gaits",
        methods="docs/methods.md",
    output:
        html=f"{REPORT}/index.html",
        methods=f"{REPORT}/methods.html",
        notebook=executed("report"),
    log:
        stage_log("report"),
    params:
        python=PYTHON,
        papermill=PAPERMILL,
        parameters=lambda wildcards, input, output: as_yaml(
            {
                "config": dict(config),
                "config_files": config_sources(),
                "runs_csv": input.runs,
                "provenance_json": input.provenance,
                "report_root": str(Path(output.html).parent),
                "methods_md": input.methods,
            }
        ),
    conda:
        "envs/cpgmlp.yaml"
    shell:
        "{params.python} {params.papermill} {input.notebook:q} {output.notebook:q} "
        "-y {params.parameters:q} > {log:q} 2>&1"
