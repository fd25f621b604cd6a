"""Link each CMA-ES condition of a train-nothing config (config/results.yaml) to the servo
calibration's runs of its group's servo set, so that its data root holds the runs the
calibration chose for each group without copying them:

    <data_root>/runs/<reward>/<condition>  ->  <calibration_root>/<set>/runs/<reward>/<condition>

and the same for the benchmark folders. Links are relative (a clone elsewhere keeps them);
running it again replaces links, never a real folder (where runs trained into the data root
itself, e.g. PPO's, live).

    .venv/bin/python scripts/link-results.py [CONFIG]
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import yaml

from cpgmlp import workflow as wf


def link(source: Path, at: Path) -> bool:
    """Make ``at`` a relative link to the folder ``source``; False if ``source`` does not exist."""
    if not source.is_dir():
        return False
    if at.is_symlink():
        at.unlink()
    elif at.exists():
        raise SystemExit(f"{at} is a real folder, not a link: not replaced")
    at.parent.mkdir(parents=True, exist_ok=True)
    at.symlink_to(os.path.relpath(source, at.parent), target_is_directory=True)
    return True


def main(config_path: Path) -> None:
    config = yaml.safe_load(config_path.read_text())
    data, calibration = Path(config["data_root"]), Path(config["calibration_root"])
    runs = wf.expand_runs(config["rewards"], config["conditions"], config["seeds"])
    for reward, condition in dict.fromkeys((run.reward, run.condition) for run in runs):
        if condition.trainer != "cma":
            continue
        servo = wf.servo_of(config["servo"], condition)
        source = calibration / servo
        folder = Path(reward) / condition.name
        if link(source / "runs" / folder, data / "runs" / folder):
            benchmarks = Path("workflow") / "benchmarks" / "train" / folder
            link(source / benchmarks, data / benchmarks)
            print(f"{data / 'runs' / folder} -> {servo}")
        else:
            print(f"{data / 'runs' / folder}: no {servo} calibration runs")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("config/results.yaml"))
