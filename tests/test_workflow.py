"""The Snakemake workflow: job counts, config validation, lint, notebooks, interruption, helpers."""

import ast
import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import nbformat
import pandas as pd
import pytest
import yaml
from snakemake.utils import validate

from cpgmlp import train
from cpgmlp import workflow as wf  # not "workflow": snakemake.utils.validate reads that global
from cpgmlp.analysis import GROUPS, SUBGROUPS, align_gait, cross_performance_matrix
from cpgmlp.analysis.labels import BEYOND_GROUPS
from cpgmlp.report import artefacts
from cpgmlp.report import page as report
from cpgmlp.robot import SERVO_PATTERN, SERVO_SETS
from cpgmlp.simulation.quirks import QUIRK_SETS
from cpgmlp.simulation.rewards import REWARDS
from cpgmlp.train import default_budget
from cpgmlp.training import run_list
from cpgmlp.training.conditions import GRID, parse_condition
from cpgmlp.training.configs import load_config, setting_configs

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
SCHEMA = ROOT / "config" / "schema.yaml"
NOTEBOOKS = sorted(path.stem for path in (ROOT / "notebooks").glob("*.ipynb"))


def load(name):
    return load_config(ROOT / "config" / f"{name}.yaml")


def snakemake(*args, cwd=ROOT, check=False, **kwargs):
    """Run snakemake (with the workflow's default profile, as users do)."""
    return subprocess.run([SNAKEMAKE, "-s", str(ROOT / "Snakefile"), *args], cwd=cwd,
                          capture_output=True, text=True, check=check, **kwargs)


def job_counts(output):
    """{rule: count} from the 'Job stats' table of `snakemake -n --quiet rules`."""
    table = output.split("Job stats:")[-1]
    return {rule: int(count) for rule, count in re.findall(r"^(\w+)\s+(\d+)\s*$", table, re.M)}


def tiny_config(tmp_path, **changes):
    """A config of a few tiny CMA-ES runs writing into tmp_path."""
    config = {**load("smoke"), "name": "tiny", "rewards": ["speed"], "conditions": ["cma-cpg-0"],
              "seeds": [1, 2], "budgets": {"cma": 10, "ppo": 2048},
              "data_root": str(tmp_path / "data"), "report_root": str(tmp_path / "report"),
              **changes}
    path = tmp_path / "tiny.yaml"
    path.write_text(yaml.safe_dump(config))
    return path


# ----------------------------------------------------------------------------------- configs


def test_paper_and_corrected_configs_are_the_papers_grid():
    names = [condition.name for condition in GRID]
    for name, quirks in (("paper", "paper"), ("corrected", "corrected")):
        config = load(name)
        validate(config, str(SCHEMA))
        assert config["conditions"] == names and len(names) == 35
        assert config["rewards"] == list(REWARDS)
        assert config["seeds"] == list(range(1, 11))
        assert config["budgets"] == {t: default_budget(t) for t in ("cma", "ppo")}
        assert config["quirk_set"] == quirks  # servo: the calibration's (tests/test_results.py)
        assert not report.is_smoke(config)
        assert len(wf.check_config(config)) == 1050
    assert load("paper")["data_root"] != load("corrected")["data_root"]


def test_smoke_config_covers_every_group_and_subgroup_cheaply():
    config = load("smoke")
    validate(config, str(SCHEMA))
    per_reward = {reward: [parse_condition(name) for name in names]
                  for reward, names in config["conditions"].items()}
    for conditions in per_reward.values():
        paper = [c for c in conditions if not c.beyond_paper]
        assert {c.group for c in paper} == set(GROUPS)
        assert {c.subgroup for c in paper} == set(SUBGROUPS)
    beyond = {c.group for conditions in per_reward.values() for c in conditions if c.beyond_paper}
    assert beyond == set(BEYOND_GROUPS)
    assert config["rewards"] == list(REWARDS) and len(config["seeds"]) >= 2
    smoke_budgets = {name: wf.trainers.get(name).smoke_budget for name in wf.trainers.TRAINERS}
    assert config["budgets"] == smoke_budgets
    assert config["smoke"] and report.is_smoke(config)
    assert "not results" in report.report_title(config)
    results = load("results")
    assert not report.is_smoke(results)
    assert report.report_title(results).endswith("(quirk set paper)")  # all 10 of the paper's seeds
    assert len(wf.check_config(config)) == 48 + 2 * len(BEYOND_GROUPS)


CALIBRATION_CELLS = {
    ("speed", "cma-cpg-6"), ("gym", "cma-cpg-4"), ("kernels", "cma-cpg-6"),
    ("speed", "cma-mlp-2-8"), ("gym", "cma-mlp-0-0"),
}


SCREEN = {"legacy": [1, 2, 3], "early": [1, 2, 3], "optuna": [1],
          **{f"kp{kp}-kv{kv}-arm{armature}": [1, 2, 3]
             for kp in (4, 5) for kv in (0.05, 0.5) for armature in (0.002, 0.1)
             if (kp, kv, armature) not in {(4, 0.5, 0.1), (5, 0.05, 0.002)}}}
"""The servo screen: each setting's seeds (docs/methods.md §11)."""


def test_the_calibration_config_runs_the_papers_champion_cells_on_each_setting():
    studies = setting_configs(load("calibration"))
    assert set(studies) == set(SCREEN)
    for servo, config in studies.items():
        validate(config, str(SCHEMA))
        runs = wf.check_config(config)
        cells = CALIBRATION_CELLS if servo != "optuna" else {
            ("speed", "cma-cpg-6"), ("gym", "cma-cpg-4")}
        assert config["servo"] == servo and config["quirk_set"] == "paper"
        assert config["name"] == f"calibration-{servo}"
        assert config["budgets"] == {t: default_budget(t) for t in ("cma", "ppo")}
        assert {(run.reward, run.condition.name) for run in runs} == cells
        assert sorted({run.seed for run in runs}) == SCREEN[servo]
        assert len(runs) == len(cells) * len(SCREEN[servo])
        assert config["data_root"] == f"results/calibration/{servo}"
        assert config["report_root"] == f"report/calibration/{servo}"


def test_a_fitted_run_is_read_from_the_identifications_data_root(tmp_path):
    calibration = tmp_path / "calibration.yaml"
    calibration.write_text(yaml.safe_dump({
        "name": "screen", "rewards": ["speed"], "conditions": ["cma-cpg-0"], "seeds": [1, 2],
        "data_root": str(tmp_path / "screen"), "report_root": "report",
        "settings": {"legacy": None}}))
    runs = run_list.expand_runs(["speed", "gym"], ["cma-cpg-0", "ppo-mlp-0-0"], [1, 2, 3])
    fitted = {"config": str(calibration), "seeds": [1]}
    read_there = [run for run in run_list.with_fitted(runs, fitted, "legacy") if run.identified_in]
    assert [(run.reward, run.condition.name, run.seed) for run in read_there] == [
        ("speed", "cma-cpg-0", 1)]
    assert read_there[0].folder("data") == tmp_path / "screen/legacy/runs/speed/cma-cpg-0/seed-1"
    assert read_there[0].benchmark("data") == (
        tmp_path / "screen/legacy/workflow/benchmarks/train/speed/cma-cpg-0/seed-1.tsv")
    assert run_list.with_fitted(runs, fitted, "early") == runs  # the screen has no early runs
    assert run_list.with_fitted(runs, None, "legacy") == runs


def test_conditions_per_reward():
    runs = run_list.expand_runs(["speed", "gym"], {"gym": ["cma-cpg-4", "ppo-mlp-0-0"]}, [2])
    assert [(run.reward, run.condition.name, run.seed) for run in runs] == [
        ("gym", "cma-cpg-4", 2), ("gym", "ppo-mlp-0-0", 2)]
    with pytest.raises(ValueError, match="'kernels'"):
        run_list.expand_runs(["speed"], {"kernels": ["cma-cpg-4"]}, [1])
    config = {**load("smoke"), "conditions": {"speed": ["cma-cpg-4"], "gym": ["cma-cpg-44"]}}
    with pytest.raises(Exception, match="cma-cpg4"):
        validate({**config, "conditions": {"speed": ["cma-cpg4"]}}, str(SCHEMA))
    validate(config, str(SCHEMA))
    with pytest.raises(ValueError, match="cma-cpg-44"):
        wf.check_config(config)


def test_schema_enums_and_names_match_the_package():
    from cpgmlp.controllers import ARCH_PATTERN
    from cpgmlp.training.trainers import TRAINERS

    names = yaml.safe_load(SCHEMA.read_text())["$defs"]["condition_list"]["items"]["pattern"]
    assert names == f"^({'|'.join(TRAINERS)})-({ARCH_PATTERN})$"
    assert re.fullmatch(names, "cma-cpg-4") and not re.fullmatch(names, "cma-cpg-04")
    schema = yaml.safe_load(SCHEMA.read_text())["properties"]
    assert schema["rewards"]["items"]["enum"] == list(REWARDS)
    assert schema["quirk_set"]["enum"] == list(QUIRK_SETS)
    assert list(schema["conditions"]["oneOf"][1]["properties"]) == list(REWARDS)
    assert list(schema["budgets"]["properties"]) == list(TRAINERS)
    named, constants = yaml.safe_load(SCHEMA.read_text())["$defs"]["servo_set"]["oneOf"]
    assert named["enum"] == list(SERVO_SETS)
    assert constants["pattern"] == SERVO_PATTERN


@pytest.mark.parametrize(("change", "named"), [
    ({"seedz": [1]}, "seedz"),
    ({"budgets": {"cma": 30, "ppo": 2048, "pop": 3}}, "pop"),
    ({"rewards": ["speed", "gymm"]}, "gymm"),
    ({"quirk_set": "papr"}, "papr"),
    ({"servo": "fast"}, "fast"),
    ({"seeds": [0, 1]}, "0"),
    ({"seeds": [1, 2.5]}, "2.5"),
    ({"budgets": {"cma": 0, "ppo": 2048}}, "0"),
    ({"conditions": ["cma-cpg4"]}, "cma-cpg4"),
    ({"conditions": ["sgd-mlp-1-8"]}, "sgd-mlp-1-8"),
    ({"conditions": ["cma-cpg-4", "ppo-mlp-1-2", "cma-cpg-4"]},
     "'cma-cpg-4', 'ppo-mlp-1-2', 'cma-cpg-4'"),
    ({"seeds": [1, 2, 1]}, "[1, 2, 1]"),
    ({"budgets": {"cma": 30, "ppo": -5}}, "-5"),
    ({"settings": {"legacy": None, "fast": None}}, "fast"),
    ({"extends": "paper.yaml"}, "extends"),  # resolved before validation, never left in
])
def test_schema_rejects_a_bad_key_or_value_naming_it(change, named):
    config = {**load("smoke"), **change}
    with pytest.raises(Exception, match=re.escape(named)):
        validate(config, str(SCHEMA))


def test_schema_requires_every_key():
    config = load("smoke")
    del config["data_root"]
    with pytest.raises(Exception, match="data_root"):
        validate(config, str(SCHEMA))


@pytest.mark.parametrize(("change", "named"), [
    ({"conditions": ["ppo-cpg-4"]}, "ppo-cpg-4"),
    ({"conditions": ["cma-mlp-3-8"]}, "cma-mlp-3-8"),
    ({"budgets": {"cma": 5, "ppo": 2048}}, "budget 5"),
    ({"budgets": {"cma": 30, "ppo": 100}}, "budget 100"),
])
def test_check_config_rejects_what_the_schema_cannot(change, named):
    config = {**load("smoke"), **change}
    validate(config, str(SCHEMA))
    with pytest.raises(ValueError, match=re.escape(named)) as error:
        wf.check_config(config)
    assert "config 'smoke'" in str(error.value)


PER_GROUP = {"CMA/CPG": "legacy", "CMA/MLP": "early", "PPO/MLP": "legacy"}


def test_a_servo_set_per_group():
    config = {**load("smoke"), "servo": PER_GROUP,
              "conditions": ["cma-cpg-0", "cma-mlp-0-0", "ppo-mlp-0-0"]}
    validate(config, str(SCHEMA))
    runs = wf.check_config(config)
    expected = {run.condition.name: run_list.expected_summary(run, "paper", PER_GROUP,
                                                        config["budgets"])["servo"]
                for run in runs}
    assert expected == {"cma-cpg-0": "legacy", "cma-mlp-0-0": "early", "ppo-mlp-0-0": "legacy"}
    assert run_list.servo_sets(PER_GROUP) == ["legacy", "early"]
    assert run_list.servo_sets("early") == ["early"]
    assert run_list.servo_text(PER_GROUP) == "CMA/CPG: legacy, CMA/MLP: early, PPO/MLP: legacy"
    with pytest.raises(Exception, match="earley"):
        validate({**config, "servo": {**PER_GROUP, "CMA/MLP": "earley"}}, str(SCHEMA))
    with pytest.raises(ValueError, match=re.escape("'CMA/MPL', which is no group")):
        wf.check_config({**config, "servo": {**PER_GROUP, "CMA/MPL": "early"}})
    lacking = {"CMA/CPG": "legacy", "CMA/MLP": "early"}
    with pytest.raises(ValueError, match=re.escape("no set for the group 'PPO/MLP' of "
                                                   "'ppo-mlp-0-0'")):
        wf.check_config({**config, "servo": lacking})


def test_each_training_job_gets_its_groups_servo_set(tmp_path):
    path = tiny_config(tmp_path, servo=PER_GROUP, conditions=["cma-cpg-0", "cma-mlp-0-0"],
                       budgets={"cma": 30, "ppo": 2048}, seeds=[1])
    result = snakemake("runs", "-n", "--printshellcmds", "--configfile", str(path),
                       cwd=tmp_path, check=True)
    commands = [line for line in result.stdout.splitlines() if "papermill" in line]
    assert len(commands) == 2
    for command in commands:
        servo = "early" if "-p arch mlp-0-0" in command else "legacy"
        assert f"-p servo {servo} " in command, command


def papermill_options(output):
    """{option: value} of each training command of `snakemake -n --printshellcmds`."""
    return [dict(re.findall(r"-p (\w+) (\S+)", line))
            for line in output.splitlines() if "papermill" in line]


def test_a_config_with_settings_trains_every_settings_runs_on_its_servo_set(tmp_path):
    path = tiny_config(tmp_path, settings={"legacy": None, "early": {"seeds": [2]}})
    result = snakemake("-n", "--printshellcmds", "--configfile", str(path), cwd=tmp_path,
                       check=True)
    trained = {(options["servo"], options["out"]) for options in papermill_options(result.stdout)}
    runs = "runs/speed/cma-cpg-0"
    assert trained == {("legacy", f"{tmp_path}/data/legacy/{runs}/seed-1"),
                       ("legacy", f"{tmp_path}/data/legacy/{runs}/seed-2"),
                       ("early", f"{tmp_path}/data/early/{runs}/seed-2")}
    assert job_counts(result.stdout) == {"train_cma": 3, "all": 1, "total": 4}  # no report


def test_snakemake_resolves_a_config_that_extends_another(tmp_path):
    path = tmp_path / "tiny.yaml"
    path.write_text(yaml.safe_dump({
        "extends": str(ROOT / "config" / "smoke.yaml"), "name": "tiny", "rewards": ["gym"],
        "conditions": ["cma-cpg-0"], "seeds": [3], "data_root": "data",
        "report_root": "report"}))
    result = snakemake("runs", "-n", "--printshellcmds", "--configfile", str(path),
                       cwd=tmp_path, check=True)
    [options] = papermill_options(result.stdout)
    assert options["reward"] == "gym" and options["seed"] == "3"
    assert options["budget"] == str(load("smoke")["budgets"]["cma"])  # the base's
    path.write_text("extends: nowhere.yaml\n")
    result = snakemake("-n", "--configfile", str(path), cwd=tmp_path)
    assert result.returncode != 0
    assert f"config {path} extends {tmp_path}/nowhere.yaml, which does not exist" in (
        result.stdout + result.stderr)


def test_a_typo_in_a_config_stops_snakemake_before_any_job(tmp_path):
    path = tiny_config(tmp_path)
    text = path.read_text()
    path.write_text(text.replace("seeds:", "seedz:"))
    result = snakemake("-n", "--configfile", str(path), cwd=tmp_path)
    assert result.returncode != 0
    assert "seedz" in result.stderr + result.stdout
    path.write_text(text.replace("cma-cpg-0", "cma-cpg-5"))
    result = snakemake("-n", "--configfile", str(path), cwd=tmp_path)
    assert result.returncode != 0
    assert "cma-cpg-5" in result.stderr + result.stdout
    assert not (tmp_path / "data").exists()


# ----------------------------------------------------------------------------- the workflow


def test_dry_run_of_the_paper_lists_1050_training_jobs(tmp_path):
    # The paper's config as given, with the outputs redirected so that nothing exists yet.
    result = snakemake("-n", "--quiet", "rules", "--config", f"data_root={tmp_path}/data",
                       f"report_root={tmp_path}/report", check=True)
    counts = job_counts(result.stdout)
    assert counts["train_cma"] == 3 * 18 * 10 and counts["train_ppo"] == 3 * 17 * 10
    assert counts["train_cma"] + counts["train_ppo"] == 1050
    for rule in ("aggregate", "baselines", "stats", "cross_performance", "diversity", "figures",
                 "gaits", "robot", "report", "all"):
        assert counts[rule] == 1, rule
    assert counts["total"] == 1050 + 10


def test_dry_run_of_the_smoke_config_exercises_every_rule(tmp_path):
    result = snakemake("-n", "--quiet", "rules", "--configfile", str(ROOT / "config/smoke.yaml"),
                       "--config", f"data_root={tmp_path}/data", f"report_root={tmp_path}/report",
                       check=True)
    counts = job_counts(result.stdout)
    assert counts["train_cma"] == 3 * 5 * 2 and counts["train_ppo"] == 3 * 3 * 2
    assert counts["train_sepcma"] == counts["train_vkd"] == 2 * 2  # R_s only, 2 seeds
    assert counts["train_ppocpg"] == 2
    # robot, aggregate, baselines, stats, cross_performance, diversity, figures, gaits, report, all
    assert counts["total"] == 48 + 10 + 10


def test_lint_is_clean():
    result = subprocess.run([SNAKEMAKE, "--lint"], cwd=ROOT, capture_output=True, text=True,
                            check=False)
    output = result.stdout + result.stderr
    assert result.returncode == 0, output
    assert "Lints for" not in output, output
    assert "good condition" in output


def parameter_defaults(notebook):
    """{name: value} of the assignments of a notebook's parameters cell."""
    tree = ast.parse(notebook.cells[0].source)
    return {node.targets[0].id: ast.literal_eval(node.value) for node in tree.body
            if isinstance(node, ast.Assign)}


def test_notebooks_are_thin_parameterised_and_without_outputs():
    for name in NOTEBOOKS:
        notebook = nbformat.read(ROOT / "notebooks" / f"{name}.ipynb", as_version=4)
        nbformat.validate(notebook)
        first = notebook.cells[0]
        assert first.cell_type == "code" and "parameters" in first.metadata.get("tags", []), name
        defaults = parameter_defaults(notebook)
        assert defaults, name
        # The study's values come from the workflow (or, for a reviewer's train notebook, from
        # the package's defaults: None), never from a notebook of its own.
        study_values = defaults if name != "train" else {
            key: defaults[key] for key in ("budget", "quirk_set", "servo", "workers")}
        assert {key for key, value in study_values.items() if value is not None} == set(), name
        assert notebook.metadata["kernelspec"]["name"] == "python3"
        for cell in notebook.cells:
            if cell.cell_type == "code":
                assert cell.outputs == [] and cell.execution_count is None, name


CHECKPOINTED_BUDGET = 120
"""Evaluations of a CMA/CPG c0 run (population 10) that checkpoints once before it ends: at
generation 10 of 12."""


def wait_for(condition, timeout, what):
    start = time.monotonic()
    while not condition():
        if time.monotonic() - start > timeout:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.2)


def _default_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.mark.slow  # ~30 s: three tiny training jobs
def test_interrupted_workflow_resumes_without_redoing_or_keeping_half_runs(tmp_path,
                                                                          paused_holder):
    """Ctrl-C while the second of two runs trains; the re-run keeps the first run untouched and
    finishes the second; no half-written run folder is ever visible."""
    config = tiny_config(tmp_path, budgets={"cma": CHECKPOINTED_BUDGET, "ppo": 2048})
    runs = tmp_path / "data" / "runs" / "speed" / "cma-cpg-0"
    args = [SNAKEMAKE, "-s", str(ROOT / "Snakefile"), "--configfile", str(config), "--cores", "1",
            "runs"]
    with open(tmp_path / "first.log", "w") as log:
        # A shell runs background jobs with SIGINT ignored, and children inherit that: give
        # snakemake the terminal's default, as Ctrl-C meets it.
        process = subprocess.Popen(args, cwd=tmp_path, stdout=log, stderr=subprocess.STDOUT,
                                   start_new_session=True, preexec_fn=_default_sigint)
        try:
            def finished():
                return [d for d in runs.glob("seed-?") if (d / "summary.json").is_file()]

            def checkpointed():
                return [d for d in runs.glob("seed-?.partial") if (d / "checkpoint.pkl").is_file()]

            wait_for(lambda: finished() and checkpointed(), 600,
                     "one finished run and one in training past a checkpoint")
            # Paused, the run in training cannot finish before Ctrl-C has ended the workflow.
            with paused_holder(checkpointed()[0].with_suffix(".claim")):
                os.killpg(process.pid, signal.SIGINT)  # what Ctrl-C in a terminal does
                process.wait(60)
        finally:
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGKILL)
    assert process.returncode != 0
    (done,) = finished()
    (other,) = {runs / "seed-1", runs / "seed-2"} - {done}
    assert not other.exists() or not any(other.iterdir())  # never half a run folder
    assert list(runs.glob("seed-?.partial"))  # the resume state survives
    stamp = {path.name: path.stat().st_mtime_ns for path in done.iterdir()}
    summary = (done / "summary.json").read_text()

    result = subprocess.run(args, cwd=tmp_path, capture_output=True, text=True, check=False,
                            timeout=900)
    assert result.returncode == 0, result.stderr[-3000:]
    assert {path.name: path.stat().st_mtime_ns for path in done.iterdir()} == stamp
    assert (done / "summary.json").read_text() == summary
    assert (other / "summary.json").is_file() and (other / "train.ipynb").is_file()
    assert not list(runs.glob("*.partial")) and not list(runs.glob("*.train.*ipynb"))
    assert job_counts(result.stderr)["train_cma"] == 1  # only the interrupted run
    assert f"Missing output files: {other}" in result.stderr
    summary = json.loads((other / "summary.json").read_text())
    assert summary["budget"] == CHECKPOINTED_BUDGET and summary["condition"] == "cma-cpg-0"


def test_a_run_whose_checkpoint_is_damaged_is_finished_by_its_one_job(tmp_path, interrupt):
    """A ``.partial`` folder whose checkpoint was cut short (a copied or half-synced folder, a
    failing disk): the run's job sets the checkpoint aside, saying so in one line of its
    notebook, trains the run from its beginning and succeeds at its first attempt, with the
    metrics of an uninterrupted run."""
    config = tiny_config(tmp_path, budgets={"cma": CHECKPOINTED_BUDGET, "ppo": 2048}, seeds=[1])
    settings = yaml.safe_load(config.read_text())
    spec = train.make_spec("speed", "cma", "cpg-0", 1, CHECKPOINTED_BUDGET,
                              settings["quirk_set"], settings["servo"])
    reference = train.train_run(spec, tmp_path / "reference")
    run = tmp_path / "data" / "runs" / "speed" / "cma-cpg-0" / "seed-1"
    interrupt.at_evaluation(11)  # after the checkpoint of generation 10
    with pytest.raises(KeyboardInterrupt):
        train.train_run(spec, run)
    interrupt.off()
    checkpoint = run.with_name("seed-1.partial") / "checkpoint.pkl"
    checkpoint.write_bytes(checkpoint.read_bytes()[:1000])

    result = snakemake("--configfile", str(config), "--cores", "1", "runs", cwd=tmp_path,
                       timeout=900)
    assert result.returncode == 0, result.stderr[-3000:]
    assert job_counts(result.stderr)["train_cma"] == 1 and "Trying to restart" not in result.stderr
    notebook = nbformat.read(run / "train.ipynb", as_version=4)
    lines = [line for cell in notebook.cells for output in cell.get("outputs", [])
             if output.get("name") == "stderr" for line in output["text"].splitlines()]
    (line,) = [line for line in lines if line.startswith("cpgmlp:")]
    assert line.startswith(f"cpgmlp: set aside the checkpoint {checkpoint}: damaged (truncated: ")
    assert line.endswith("kept as checkpoint.damaged.pkl, the run trains from its beginning")
    assert (run / "checkpoint.damaged.pkl").stat().st_size == 1000
    summaries = [json.loads((folder / "summary.json").read_text()) for folder in (reference, run)]
    assert summaries[1]["metrics"] == summaries[0]["metrics"]
    assert summaries[1]["attempts"] == 2  # the stopped attempt, then the job's


# --------------------------------------------------------------------------------- helpers


def test_run_layout_and_patterns():
    run = run_list.expand_runs(["gym"], ["cma-cpg-4"], [3])[0]
    assert run.folder("d") == Path("d/runs/gym/cma-cpg-4/seed-3")
    assert run.benchmark("d") == Path("d/workflow/benchmarks/train/gym/cma-cpg-4/seed-3.tsv")
    assert run_list.benchmark_of(run.folder("d")) == run.benchmark("d")
    assert str(run_list.run_folder("d", "{reward}", "ppo", "{arch}", "{seed}")) == \
        "d/runs/{reward}/ppo-{arch}/seed-{seed}"
    assert wf.pending_notebook_stem(run.folder("d")) == \
        Path("d/runs/gym/cma-cpg-4/seed-3.train")


def test_a_job_passes_workers_only_to_the_trainers_that_read_them():
    assert wf.trainer_parameters("cma", 2) == "-p workers 2"
    assert wf.trainer_parameters("ppo", 1) == ""


def test_runtime_estimates():
    assert wf.runtime_minutes("cma", 30) == wf.STARTUP_MINUTES + 1
    assert wf.runtime_minutes("cma", 10_000, threads=4) < \
        wf.runtime_minutes("cma", 10_000)
    assert 60 <= wf.runtime_minutes("ppo", 2_000_000) <= 200
    with pytest.raises(ValueError, match="sgd"):
        wf.runtime_minutes("sgd", 10)


def test_check_report_names_what_is_missing(tmp_path):
    problems = report.check_report(tmp_path)
    assert f"missing {tmp_path / 'index.html'}" in problems
    assert f"missing {tmp_path / 'figures' / 'robot.pdf'}" in problems
    assert f"missing {tmp_path / 'gaits' / 'gaits.csv'}" in problems
    (tmp_path / "gaits").mkdir()
    (tmp_path / "gaits" / "gaits.csv").write_text(
        "video,filmstrip,feet,poster\na.mp4,a.png,a-feet.png,a-poster.png\n")
    assert f"missing {tmp_path / 'gaits' / 'a.mp4'}" in report.check_report(tmp_path)
    for path in report.report_files(tmp_path):
        path.parent.mkdir(parents=True, exist_ok=True)
        if path.name != "gaits.csv":
            path.write_text("x")
    sections = "".join(f'<section id="{name}"></section>' for name in report.report_sections())
    (tmp_path / "index.html").write_text(sections)
    assert report.check_report(tmp_path) == []
    (tmp_path / "index.html").write_text(sections.replace('id="wall-time"', ""))
    assert report.check_report(tmp_path) == [f"{tmp_path / 'index.html'} lacks section id "
                                               "'wall-time'"]
    assert report.main([str(tmp_path)]) == 1


def test_side_by_side_sets_ours_beside_the_papers():
    comparison = pd.DataFrame([
        {"table": "summary", "group": "CMA/CPG", "column": "R_s", "value_ours": 0.5,
         "arch_ours": "c4", "bold_ours": True, "star_ours": True, "value_paper": 0.63,
         "arch_paper": "c6", "bold_paper": False, "star_paper": False, "n_ours": 3,
         "flagged_ours": 0, "same_arch": False},
        {"table": "summary", "group": "PPO/MLP", "column": "R_s", "value_ours": float("nan"),
         "arch_ours": float("nan"), "bold_ours": float("nan"), "star_ours": float("nan"),
         "value_paper": 0.93, "arch_paper": "m2_64", "bold_paper": True, "star_paper": True,
         "n_ours": 0, "flagged_ours": 0, "same_arch": False},
        {"table": "cross", "group": "CMA/CPG", "column": "Rs/Rg", "value_ours": 0.1,
         "arch_ours": "c0", "bold_ours": False, "star_ours": False, "value_paper": 0.64,
         "arch_paper": "c4", "bold_paper": True, "star_paper": False, "n_ours": 3,
         "flagged_ours": 0, "same_arch": False},
    ])
    frame = report.side_by_side(comparison, "summary")
    assert frame.loc[("CMA/CPG", "median"), ("R_s", "recorded")] == "<b>0.500*</b>"
    assert frame.loc[("CMA/CPG", "arch"), ("R_s", "paper")] == "c6"
    assert frame.loc[("PPO/MLP", "median"), ("R_s", "recorded")] == "not run"
    assert frame.loc[("PPO/MLP", "n"), ("R_s", "recorded")] == "0"
    assert frame.loc[("CMA/CPG", "n"), ("R_s", "recorded")] == "3"
    assert frame.loc[("CMA/CPG", "n"), ("R_s", "paper")] == "10"
    assert frame.loc[("PPO/MLP", "median"), ("R_s", "paper")] == "<b>0.93*</b>"
    assert list(frame.columns.get_level_values(0).unique()) == ["R_s"]




def test_side_by_side_leads_with_the_robust_value_and_gives_each_number_s_fit():
    cell = {"table": "summary", "group": "CMA/MLP", "column": "R_s", "value_ours": 1.2,
            "arch_ours": "m2_8", "bold_ours": True, "star_ours": False, "value_paper": 0.9,
            "arch_paper": "m2_8", "bold_paper": True, "star_paper": False, "n_ours": 10,
            "flagged_ours": 2, "same_arch": True, "value_robust": 0.6, "arch_robust": "m2_8",
            "bold_robust": False, "star_robust": False, "n_robust": 10, "flagged_robust": 2,
            "scale_ours": "ratio", "estimate_ours": 1.33, "low_ours": 0.9, "high_ours": 1.9,
            "fit_ours": "not shown", "scale_robust": "ratio", "estimate_robust": 0.67,
            "low_robust": 0.5, "high_robust": 0.9, "fit_robust": "below",
            "checkpoint_median": float("nan")}
    frame = report.side_by_side(pd.DataFrame([cell]), "summary")
    assert list(frame.columns.get_level_values(1)) == ["robust", "recorded", "paper"]
    assert frame.loc[("CMA/MLP", "median"), ("R_s", "robust")] == f"0.600{report.FLAG_MARK}"
    assert frame.loc[("CMA/MLP", "vs paper"), ("R_s", "robust")] == (
        f'×0.67 <span class="nowrap">(0.50–0.90)</span> {report.badge("below")}')
    assert frame.loc[("CMA/MLP", "vs paper"), ("R_s", "recorded")] == (
        f'×1.33 <span class="nowrap">(0.90–1.90)</span> {report.badge("not shown")}')
    assert ("CMA/MLP", "last checkpoints") not in frame.index


def toy_runs():
    rows = []
    for reward in REWARDS:
        for name in ("cma-cpg-0", "cma-mlp-0-0", "ppo-mlp-1-2"):
            condition = parse_condition(name)
            for seed in (1, 2):
                rows.append({"reward": reward, "trainer": condition.trainer,
                             "arch": condition.arch, "condition": name,
                             "group": condition.group, "subgroup": condition.subgroup,
                             "seed": seed, "params": condition.num_params, "speed": seed * 0.1,
                             "gym": seed * 1.0, "kernels": seed * 2.0, "wall_time_s": 1.0,
                             "run": f"runs/{reward}/{name}/seed-{seed}"})
    return pd.DataFrame(rows)


def test_cross_performance_matrix():
    matrix = cross_performance_matrix(toy_runs())
    assert len(matrix) == 9
    assert list(matrix["trained_on"][:3]) == ["speed"] * 3
    assert list(matrix["group"][:3]) == list(GROUPS)
    assert (matrix["n"] == 2).all() and (matrix["flagged"] == 0).all()
    assert matrix["speed"].tolist() == pytest.approx([0.15] * 9)
    runs = toy_runs()
    runs["flags"] = ""
    runs.loc[runs.index[0], "flags"] = "timestep"
    assert cross_performance_matrix(runs)["flagged"].tolist() == [1] + [0] * 8


def test_align_gait_follows_the_run_table():
    runs = toy_runs()
    gait = pd.DataFrame({"run": runs["run"][::-1]})
    for k, name in enumerate(gait_features()):
        gait[name] = k
    features = align_gait(runs, gait)
    assert features.index.equals(runs.index)
    with pytest.raises(ValueError, match="lack gait values"):
        align_gait(runs, gait.iloc[1:])


def gait_features():
    from cpgmlp.analysis import FEATURES

    return FEATURES


def test_the_report_page_stands_alone_with_its_contents():
    sections = [report.Section("config", "Title", "<p>x</p>", level=1),
                report.Section("a", "A"), report.Section("b", "B <i>b</i>")]
    page = report.page_html("Title & more", sections)
    assert page.startswith("<!DOCTYPE html>") and "<title>Title &amp; more</title>" in page
    assert '<section id="config"><h1>Title</h1><p>x</p></section>' in page
    assert '<li><a href="#b">B <i>b</i></a></li>' in page
    assert all(f'<a href="#{name}">' in page for name in ("config", "a", "b"))
    assert "http" not in page and "<script" not in page


def test_methods_references_become_links_between_tags_and_plain_words_inside_them():
    text = report.link_methods('<img alt="flagged (docs/methods.md §10)"/><p>see docs/methods.md '
                               '§10 and docs/methods.md</p>')
    assert text == ('<img alt="flagged (methods §10)"/><p>see <a href="methods.html#s10">'
                    'methods §10</a> and <a href="methods.html">methods</a></p>')


def test_the_files_section_links_every_table_and_figure_file():
    files = report.files_html().html
    for name in artefacts.names("table"):
        assert f'href="tables/{name}.csv"' in files and f'href="tables/{name}.tex"' in files
    for name in artefacts.names("figure"):
        assert f'href="figures/{name}.png"' in files and f'href="figures/{name}.pdf"' in files


def test_a_workflow_killed_hard_goes_on_with_the_same_command(tmp_path, paused_holder):
    """SIGKILL of snakemake's whole process group while a run trains leaves Snakemake's locks;
    the same command removes them in one line (no other workflow runs there) and finishes the
    run, resumed from its checkpoint, with the metrics of an uninterrupted workflow's."""
    killed, clean = tmp_path / "killed", tmp_path / "clean"
    commands = {}
    for folder in (killed, clean):
        folder.mkdir()
        config = tiny_config(folder, budgets={"cma": CHECKPOINTED_BUDGET, "ppo": 2048},
                             seeds=[1])
        commands[folder] = [SNAKEMAKE, "-s", str(ROOT / "Snakefile"), "--configfile",
                            str(config), "--cores", "1", "runs"]
    run = killed / "data" / "runs" / "speed" / "cma-cpg-0" / "seed-1"
    with open(killed / "first.log", "w") as log:
        process = subprocess.Popen(commands[killed], cwd=killed, stdout=log,
                                   stderr=subprocess.STDOUT, start_new_session=True)
        try:
            wait_for(lambda: (run.with_name("seed-1.partial") / "checkpoint.pkl").is_file(), 600,
                     "the run in training with a checkpoint")
            # The training kernel runs in a session of its own (papermill starts it so) and
            # would end within a second of its parent: paused from its checkpoint on, it is
            # killed with the group before it can go further.
            with paused_holder(run.with_name("seed-1.claim")) as holder:
                os.killpg(process.pid, signal.SIGKILL)
                os.kill(holder.pid, signal.SIGKILL)
        finally:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait(60)
    assert list((killed / ".snakemake" / "locks").glob("*.lock")), "the kill left no lock"
    result = subprocess.run(commands[killed], cwd=killed, capture_output=True, text=True,
                            check=False, timeout=900)
    assert result.returncode == 0, result.stderr[-3000:]
    (line,) = [line for line in result.stderr.splitlines() if line.startswith("cpgmlp: removed")]
    assert "killed" in line and str(killed) in line
    subprocess.run(commands[clean], cwd=clean, capture_output=True, check=True, timeout=900)
    summaries = [json.loads((folder / "data" / "runs" / "speed" / "cma-cpg-0" / "seed-1" /
                             "summary.json").read_text()) for folder in (killed, clean)]
    assert summaries[0]["metrics"] == summaries[1]["metrics"]
    assert (summaries[0]["attempts"], summaries[1]["attempts"]) == (2, 1)  # resumed, not redone


def test_a_job_of_a_run_that_another_process_trains_waits_for_it(tmp_path):
    """A workflow's job of a run folder that another process holds (as after a restart while
    the killed workflow's cluster jobs go on) waits for the holder, naming it in one line, and
    then succeeds with nothing to do: the run is the holder's, neither trained twice nor lost
    (a failed job would have Snakemake remove the folder the holder publishes)."""
    config = tiny_config(tmp_path, budgets={"cma": 60, "ppo": 2048}, seeds=[1])
    run = tmp_path / "data" / "runs" / "speed" / "cma-cpg-0" / "seed-1"
    holder = subprocess.Popen(
        [str(Path(sys.executable).with_name("cpgmlp")), "train", "--reward", "speed",
         "--trainer", "cma", "--arch", "cpg-0", "--seed", "1", "--budget", "60",
         "--checkpoint-every", "2", "--servo", yaml.safe_load(config.read_text())["servo"],
         "--out", str(run)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    log, job = tmp_path / "job.log", None
    try:
        wait_for(lambda: (run.with_name("seed-1.partial") / "checkpoint.pkl").is_file(), 600,
                 "the holder training with a checkpoint")
        # Stopped, the holder keeps its claim and cannot finish before the job has seen it.
        holder.send_signal(signal.SIGSTOP)
        with open(log, "w") as output:
            job = subprocess.Popen([SNAKEMAKE, "-s", str(ROOT / "Snakefile"), "--configfile",
                                    str(config), "--cores", "1", str(run)], cwd=tmp_path,
                                   stdout=output, stderr=subprocess.STDOUT)
            try:
                wait_for(lambda: "is being trained by" in log.read_text(), 600,
                         "the job waiting for the holder")
            finally:
                holder.send_signal(signal.SIGCONT)
            job.wait(900)
        holder.wait(120)  # its claim ends before its interpreter does
    finally:
        for process in (holder, job):
            if process is not None and process.poll() is None:
                process.kill()
    assert holder.wait() == 0 and job.returncode == 0, log.read_text()[-3000:]
    assert f"is being trained by process {holder.pid} on " in log.read_text()
    summary = json.loads((run / "summary.json").read_text())
    assert summary["attempts"] == 1 and summary["command"].startswith("cpgmlp train")
    assert not (run / "train.ipynb").exists()  # the job trained nothing
