# Config validation and the helpers every stage uses. The run list, the file layout and the
# resource estimates come from cpgmlp.workflow, which the notebooks use too.

import json
import os
import re
import sys
from pathlib import Path

from snakemake.exceptions import WorkflowError
from snakemake.utils import min_version, validate

from cpgmlp.training import run_list

from cpgmlp.report import artefacts
from cpgmlp.training import configs
from cpgmlp import workflow as wf
from cpgmlp.training.conditions import parse_condition
from cpgmlp.controllers import ARCH_PATTERN
from cpgmlp.training.run_folder import SUMMARY
from cpgmlp.training.trainers import TRAINERS
from cpgmlp.workdir import recover_stale_locks, recovery_message

min_version("9.0")

# A workflow killed hard leaves Snakemake's locks behind: they are removed when no other workflow
# runs in this directory (cpgmlp.workdir), so that the same command simply goes on. Only in a
# main process (a cluster job's own snakemake takes no part).
if workflow.is_main_process:
    if stale := recover_stale_locks():
        print(recovery_message(stale), file=sys.stderr)


def given_config_files():
    """The config files of the workflow in the order they apply: those of --configfile, else the
    Snakefile's default (a later file's keys replace an earlier one's)."""
    given = workflow.config_settings.configfiles
    return [Path(path) for path in given] if given else [Path(workflow.configfiles[-1])]


def resolved_config():
    """The config files with their bases (``extends``, cpgmlp.training.configs.load_config), merged in
    order, then --config's values over them."""
    resolved = {}
    for path in given_config_files():
        resolved = configs.merged(resolved, configs.load_config(path))
    return configs.merged(resolved, workflow.config_settings.config)


# Snakemake merged the config files as they are; the workflow's config is them resolved over
# their bases instead. A missing base or a cycle stops here, naming the file.
try:
    resolved = resolved_config()
except ValueError as error:
    raise WorkflowError(str(error)) from None
config.clear()
config.update(resolved)

# A config with settings (config/calibration.yaml) stands for one study per servo setting, each
# with its own data_root: the workflow trains the runs of all of them and reports on none.
STUDIES = list(configs.setting_configs(config).values()) or [config]
SCREEN = configs.SETTINGS in config

# A typo'd key, a bad reward, quirk set or servo set, or a seed < 1 fails here, naming it.
# Once, in the main process: a job's own snakemake (a cluster job) gets the checked config,
# and importing the schema's format checkers costs it seconds.
if workflow.is_main_process:
    for study in [config, *STUDIES] if SCREEN else STUDIES:
        validate(study, "../config/schema.yaml")
# What the schema cannot check: conditions (parse_condition), repeated seeds, budgets of at
# least one generation (cma) or one rollout (ppo).
try:
    GRIDS = {study["data_root"]: (study, wf.check_config(study)) for study in STUDIES}
except ValueError as error:
    raise WorkflowError(str(error)) from None

DATA = config["data_root"]
REPORT = config["report_root"]
# train: false reports on the finished runs only and trains nothing (e.g. the committed results/).
TRAIN = config.get("train", True)
if not TRAIN:
    GRIDS = {root: (study, run_list.finished_runs(runs, root)) for root, (study, runs) in GRIDS.items()}
    if not any(runs for _, runs in GRIDS.values()):
        raise WorkflowError(f"config {config['name']!r} trains nothing and no run of its grid "
                            f"is finished under {DATA}")
RUNS = [run for _, runs in GRIDS.values() for run in runs]
# The interpreter running snakemake: its venv has papermill, nbconvert, the kernel and cpgmlp.
PYTHON = sys.executable
NOTEBOOKS = Path(workflow.basedir) / "notebooks"
PAPERMILL = "-m papermill --kernel python3 --no-progress-bar --log-output"


wildcard_constraints:
    data_root="|".join(re.escape(root) for root in GRIDS),
    reward="|".join(config["rewards"]),
    arch=ARCH_PATTERN,
    seed=r"\d+",


def notebook(name):
    """The notebook source of a stage."""
    return str(NOTEBOOKS / f"{name}.ipynb")


def executed(name):
    """Where an analysis notebook is kept as executed."""
    return str(wf.executed_notebook(DATA, name))


def stage_log(name):
    return f"{DATA}/workflow/logs/{name}.log"


def run_folders():
    """The run folders of the config (of every setting's study, for a config with settings)."""
    return [str(run.folder(root)) for root, (_, runs) in GRIDS.items() for run in runs]


def tables(*names):
    return [f"{REPORT}/tables/{name}.{ext}" for name in names for ext in ("csv", "tex")]


def figures(*names):
    return [f"{REPORT}/figures/{name}.{ext}" for name in names for ext in ("png", "pdf")]


def reported_figures(*names, category):
    """The PNG and PDF of each figure as rule outputs, the PNG flagged for `snakemake --report`."""
    return [
        path if not path.endswith(".png") else report(path, category=category)
        for path in figures(*names)
    ]


def calibration_summaries():
    """The summary.json of every servo-identification run under the config's calibration_root
    (none without one): what the servo identification's tables are computed from."""
    root = config.get("calibration_root")
    if not root:
        return []
    return sorted(str(path) for path in Path(root).glob("*/runs/*/*/seed-*/summary.json"))


def other_setting_runs():
    """The finished run folders of every config of ``other_settings`` (none without it): the
    same study on other servo settings, which the report's claims-by-setting map reads."""
    folders = []
    for path in config.get("other_settings", []):
        other = configs.load_config(path)
        validate(other, "../config/schema.yaml")
        runs = run_list.finished_runs(wf.check_config(other), other["data_root"])
        folders += [str(run.folder(other["data_root"])) for run in runs]
    return folders


def finished_benchmarks():
    """The benchmark file of every run finished when the workflow starts (the wall-time table;
    a run trained in this invocation adds its file before the stats rule runs)."""
    return [str(path) for run in run_list.finished_runs(RUNS, DATA)
            if (path := run.benchmark(DATA)).is_file()]


def grid_parameters():
    """The notebook parameters naming the config's runs (see cpgmlp.training.run_list.expand_runs) and
    what each must have been made with (cpgmlp.training.run_list.expected_summary)."""
    return {
        "data_root": DATA,
        "rewards": list(config["rewards"]),
        "conditions": config["conditions"],
        "seeds": list(config["seeds"]),
        "quirk_set": config["quirk_set"],
        "servo": config["servo"],
        "budgets": dict(config["budgets"]),
        "fitted": config.get("fitted"),
        "only_finished": not TRAIN,
    }


def config_sources():
    """The config files in the order they apply (each file's bases, ``extends``, before it),
    then any --config overrides."""
    files = [os.path.relpath(file) for path in given_config_files() for file in configs.chain(path)]
    sources = list(dict.fromkeys(files))
    overrides = workflow.config_settings.config
    if overrides:
        sources.append("--config " + " ".join(f"{key}={value}" for key, value in overrides.items()))
    return sources


def as_yaml(parameters):
    """papermill -y text for a dict of notebook parameters (JSON is YAML)."""
    return json.dumps(parameters)


# ------------------------------------------------------------------ shell commands and params

# A job of a run that another process trains (a workflow restarted while its killed
# predecessor's cluster jobs go on) first waits for that holder (cpgmlp.training.claim): a failed job
# would have Snakemake remove its output, the folder the holder publishes. The job then has
# nothing to do if the holder finished the run, and resumes it otherwise. Each attempt writes its
# executed notebook and its log under names of its own (<run>.train.<pid>.ipynb, <log>.<pid>),
# so that a second training, which the holder's claim refuses, touches none of the holder's
# files. Snakemake deletes {log} before every job, so an attempt's log takes that name only when
# the attempt ends; the finished one also clears what killed attempts left.
TRAIN_SHELL = (
    "{params.python} -m cpgmlp.training.claim {output.run:q} || exit $?; "
    "if [ -f {params.finished:q} ]; then exit 0; fi; "
    "notebook={params.pending:q}.$$.ipynb; attempt_log={log:q}.$$; "
    "if OMP_NUM_THREADS={threads} MKL_NUM_THREADS={threads} OPENBLAS_NUM_THREADS={threads} "
    "{params.python} {params.papermill} {params.notebook:q} \"$notebook\" "
    "-p reward {wildcards.reward} -p trainer {params.trainer} -p arch {wildcards.arch} "
    "-p seed {wildcards.seed} -p budget {params.budget} -p quirk_set {params.quirk_set} "
    "-p servo {params.servo} {params.options} -p out {output.run:q} > \"$attempt_log\" 2>&1; "
    "then mv \"$notebook\" {output.run:q}/train.ipynb && "
    "cp \"$attempt_log\" {output.run:q}/train.log && mv \"$attempt_log\" {log:q} && "
    "rm -f {params.pending:q}.*.ipynb {log:q}.*; "
    "else status=$?; mv \"$attempt_log\" {log:q}; rm -f \"$notebook\"; exit $status; fi"
)


def study_of(wildcards):
    """The config of a training job's data root (the config's own, or a setting's)."""
    return GRIDS[wildcards.data_root][0]


def budget_of(trainer, study):
    """A study's budget of a trainer; a trainer the study does not name (so none of its
    conditions: wf.check_config requires the budget) gets the paper's, for its unused rule."""
    return study["budgets"].get(trainer, wf.trainers.get(trainer).default_budget)


def train_resources(trainer):
    """A training job's memory (growing with each retry) and runtime, from its trainer."""
    return {
        "mem_mb": lambda wildcards, attempt: wf.MEM_MB[trainer] * attempt,
        "runtime": lambda wildcards, threads: wf.runtime_minutes(
            trainer, budget_of(trainer, study_of(wildcards)), threads),
    }


def train_params(trainer):
    return {
        "python": PYTHON,
        "papermill": PAPERMILL,
        "notebook": notebook("train"),
        "trainer": trainer,
        "budget": lambda wildcards: budget_of(trainer, study_of(wildcards)),
        "quirk_set": lambda wildcards: study_of(wildcards)["quirk_set"],
        # The study's servo set, or its group's (a per-group servo setting).
        "servo": lambda wildcards: run_list.servo_of(study_of(wildcards)["servo"],
                                               parse_condition(f"{trainer}-{wildcards.arch}")),
        "pending": lambda wildcards, output: str(wf.pending_notebook_stem(output.run)),
        "finished": lambda wildcards, output: str(Path(output.run) / SUMMARY),
        "options": lambda wildcards, threads: wf.trainer_parameters(trainer, threads),
    }


ANALYSIS_SHELL = (
    "{params.python} {params.papermill} {input.notebook:q} {output.notebook:q} "
    "-y {params.parameters:q} > {log:q} 2>&1"
)


def analysis_parameters(tables=False, figures=False, **extra):
    """Notebook parameters: the run table, the output folders asked for, and ``extra``."""
    parameters = {"runs_csv": f"{DATA}/aggregate/runs.csv", **extra}
    if tables:
        parameters["tables_dir"] = f"{REPORT}/tables"
    if figures:
        parameters["figures_dir"] = f"{REPORT}/figures"
    return as_yaml(parameters)


