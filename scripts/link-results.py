"""Link the servo identification's runs of the study's servo setting into the data root of a
train-nothing config (config/results.yaml), one link per run and per benchmark file, so that
its data root holds the identification's runs (fitted: they chose the setting) beside the runs
trained for the report itself (fresh), without copying them:

    <data_root>/runs/<reward>/<condition>/seed-<n>  ->  <calibration_root>/<setting>/runs/...

Links are relative (a clone elsewhere keeps them); running it again replaces links, never a
real folder or file (the runs trained into the data root itself). A condition folder that is
still one link to a calibration folder (the older layout) becomes a real folder of links.

    .venv/bin/python scripts/link-results.py [CONFIG]
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import yaml

from cpgmlp import workflow as wf


def link(source: Path, at: Path) -> None:
    """Make ``at`` a relative link to ``source``, replacing a link, never a real file or folder."""
    if at.is_symlink():
        at.unlink()
    elif at.exists():
        raise SystemExit(f"{at} is a real {'folder' if at.is_dir() else 'file'}, not a link: "
                         "not replaced")
    at.parent.mkdir(parents=True, exist_ok=True)
    at.symlink_to(os.path.relpath(source, at.parent), target_is_directory=source.is_dir())


def real_folder(folder: Path) -> Path:
    """``folder`` as a real folder: a link to a folder (the older layout) is replaced by one."""
    if folder.is_symlink():
        folder.unlink()
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def main(config_path: Path) -> None:
    config = yaml.safe_load(config_path.read_text())
    data, calibration = Path(config["data_root"]), Path(config["calibration_root"])
    runs = wf.expand_runs(config["rewards"], config["conditions"], config["seeds"])
    benchmarks = Path("workflow") / "benchmarks" / "train"
    for reward, condition in dict.fromkeys((run.reward, run.condition) for run in runs):
        if condition.trainer != "cma":
            continue
        servo = wf.servo_of(config["servo"], condition)
        folder = Path(reward) / condition.name
        seeds = sorted((calibration / servo / "runs" / folder).glob("seed-*[0-9]"))
        if not seeds:
            print(f"{data / 'runs' / folder}: no {servo} calibration runs")
            continue
        real_folder(data / "runs" / folder)
        real_folder(data / benchmarks / folder)
        for seed in seeds:
            link(seed, data / "runs" / folder / seed.name)
            benchmark = calibration / servo / benchmarks / folder / f"{seed.name}.tsv"
            if benchmark.is_file():
                link(benchmark, data / benchmarks / folder / benchmark.name)
        print(f"{data / 'runs' / folder}: {', '.join(seed.name for seed in seeds)} -> {servo}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("config/results.yaml"))
