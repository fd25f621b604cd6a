"""The committed runs at the paper's budget (results/): every champion replays to its recorded
metrics bit for bit, and a fresh clone reports on them without training anything."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

from cpgmlp.evaluation.champion import verified_replay
from cpgmlp.simulation.rewards import episodic_all
from cpgmlp.training import run_list
from cpgmlp.training.run_folder import SUMMARY, RunRecord

ROOT = Path(__file__).resolve().parents[1]
RUNS = sorted(path.parent for path in (ROOT / "results").glob(f"**/runs/*/*/seed-*/{SUMMARY}"))
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))


def test_results_hold_runs():
    assert RUNS, "no committed runs under results/"


@pytest.mark.parametrize("run", RUNS, ids=lambda path: str(path.relative_to(ROOT / "results")))
def test_every_committed_champion_replays_bit_for_bit(run):
    record = RunRecord.load(run)
    assert episodic_all(verified_replay(record)) == record.metrics
    assert {"refined_timestep", "max_self_contact_pairs"} <= record.physics_checks.keys()
    assert not (run / "checkpoint.pkl").exists()


def test_every_committed_champion_has_its_robust_evaluation():
    missing = [str(run.relative_to(ROOT)) for run in RUNS if RunRecord.load(run).robust is None]
    assert not missing, f"no robust evaluation (cpgmlp robust --write): {missing}"


def _one_run_per_group() -> list[Path]:
    from cpgmlp.training.conditions import parse_condition

    chosen: dict[str, Path] = {}
    for run in RUNS:
        chosen.setdefault(parse_condition(RunRecord.load(run).condition).group, run)
    return list(chosen.values())


@pytest.mark.parametrize("run", _one_run_per_group(),
                         ids=lambda path: str(path.relative_to(ROOT / "results")))
def test_a_committed_robust_evaluation_recomputes_exactly(run):
    from cpgmlp.evaluation.robust import evaluate_run

    record = RunRecord.load(run)
    again = evaluate_run(record)
    stored = record.robust
    assert again["values"] == stored["values"]
    assert (again["metrics"], again["marks"]) == (stored["metrics"], stored["marks"])


def test_a_fresh_clone_reports_on_the_results_without_training(tmp_path):
    clone = tmp_path / "elsewhere" / "cpgmlp"
    subprocess.run(["git", "clone", "-q", str(ROOT), str(clone)], check=True)
    assert list((clone / "results").glob(f"**/{SUMMARY}")), "results/ is not committed"
    # forced from the aggregation on: a clone's checkout times decide whether it is due anyway
    result = subprocess.run([SNAKEMAKE, "-n", "--quiet", "rules", "--forcerun", "aggregate",
                             "report", "--configfile", "config/results.yaml"], cwd=clone,
                            capture_output=True, text=True, check=False)
    assert result.returncode == 0, result.stderr[-2000:]
    table = (result.stdout + result.stderr).split("Job stats:")[-1]
    jobs = dict(re.findall(r"^(\w+)\s+(\d+)\s*$", table, re.M))
    assert "report" in jobs and "aggregate" in jobs, table
    assert not [job for job in jobs if job.startswith("train_")], table


def test_a_champion_replayed_on_its_own_servo_set_scores_its_recorded_value():
    from cpgmlp.evaluation.calibration_runs import load_calibration_runs, transfer

    runs = load_calibration_runs(ROOT / "results" / "calibration")
    cell = runs[(runs["servo"] == "legacy") & (runs["arch"] == "cpg-6")
                & (runs["reward"] == "speed")]
    assert len(cell), "no committed legacy c6 run on R_s"
    (row,) = transfer(cell, ("legacy", "early")).to_dict("records")
    assert row["on legacy"] == pytest.approx(cell["speed"].median(), abs=1e-12)
    assert row["on early"] != row["on legacy"]


STUDIES = ("paper", "corrected", "results", "extended", "smoke")


@pytest.mark.parametrize("name", STUDIES)
def test_every_study_runs_all_its_groups_on_the_identifications_one_robot(name):
    from cpgmlp.analysis.calibration import identification
    from cpgmlp.evaluation.calibration_runs import load_calibration_runs
    from cpgmlp.robot import DEFAULT_SERVO
    from cpgmlp.training.configs import load_config

    outcome = identification(load_calibration_runs(ROOT / "results" / "calibration"))[2]
    config = load_config(ROOT / "config" / f"{name}.yaml")
    assert isinstance(config["servo"], str), f"{name}: a servo setting per group"
    assert config["servo"] == outcome.study_servo, (name, outcome)
    assert outcome.study_servo == DEFAULT_SERVO  # what a reviewer's `cpgmlp train` uses


@pytest.mark.parametrize("name", ["results", "legacy", "early"])
def test_a_report_reads_every_identification_run_from_the_calibration_and_trains_the_others_beside(
        name):
    from cpgmlp import workflow as wf
    from cpgmlp.training.configs import load_config

    config = load_config(ROOT / "config" / f"{name}.yaml")
    runs = {(run.reward, run.condition, run.seed): run for run in wf.check_config(config)}
    for reward, condition in {(reward, condition) for reward, condition, _ in runs}:
        if condition.trainer != "cma":
            continue
        servo = run_list.servo_of(config["servo"], condition)
        identified = ROOT / config["calibration_root"] / servo / "runs" / reward / condition.name
        folder = ROOT / config["data_root"] / "runs" / reward / condition.name
        for seed in identified.glob("seed-*[0-9]"):
            run = runs[reward, condition, int(seed.name.removeprefix("seed-"))]
            assert ROOT / run.folder(config["data_root"]) == seed, f"{seed} is not read (fitted)"
        for run in folder.glob("seed-*[0-9]"):
            assert not run.is_symlink() and not (identified / run.name).exists(), (
                f"{run}: a fresh run with the seed of an identification run")


def test_every_generated_block_of_the_readme_and_the_docs_is_current():
    import importlib.util

    spec = importlib.util.spec_from_file_location("update_readme",
                                                  ROOT / "scripts" / "update-readme.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert set().union(*module.FILES.values()) == set(module.BLOCKS)
    for relative, names in module.FILES.items():
        text = (ROOT / relative).read_text()
        for name in names:
            block = module.block(name).search(text)
            assert block, f"{relative} lacks the <!-- {name} --> block"
            assert block[0] == block[1] + module.BLOCKS[name](ROOT) + block[2], (
                f"{relative}'s {name} block is stale: "
                "run .venv/bin/python scripts/update-readme.py")


def test_the_calibration_command_gives_the_report_s_nine_cells_on_the_same_seeds():
    import pandas as pd

    printed = subprocess.run(
        [str(Path(sys.executable).with_name("cpgmlp")), "calibration", "--study",
         "config/results.yaml"], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    last = printed.rsplit("without the study's fitted runs:\n", 1)[1].splitlines()
    rows = [[cell.strip() for cell in line.strip("|").split("|")] for line in last[2:] if line]
    shown = pd.DataFrame(rows, columns=[cell.strip() for cell in last[0].strip("|").split("|")])
    report = pd.read_csv(ROOT / "report" / "results" / "tables" / "robot_shared_seeds.csv")
    assert shown["cells holding ×1"].astype(int).tolist() == report["cells holding ×1"].tolist()
    assert shown["outcome"].tolist() == report["outcome"].tolist()
