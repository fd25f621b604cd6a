"""The wall time of the training jobs, from Snakemake's benchmark files: one row per finished
run's job (:func:`training_jobs`) and per group (:func:`wall_time_by_group`)."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from cpgmlp.training.run_folder import RunRecord

JOB_COLUMNS = ("reward", "condition", "group", "seed", "attempts", "benchmarked", "s", "cpu_time")
"""A job's run, its ``attempts`` (a resumed job's benchmark times its last attempt only),
whether it has a benchmark file (runs made outside the workflow have none) and Snakemake's wall
seconds ``s`` and ``cpu_time`` of its last attempt."""


def training_jobs(runs: pd.DataFrame, benchmarks: list[str | Path]) -> pd.DataFrame:
    """One row per run of ``runs`` (a run table: ``reward, condition, group, seed, run``, the
    run's folder) with :data:`JOB_COLUMNS`; ``benchmarks`` holds each run's benchmark file, in
    the order of ``runs``."""
    rows = []
    for run, path in zip(runs.itertuples(index=False), map(Path, benchmarks), strict=True):
        timed = pd.read_csv(path, sep="\t").iloc[-1] if path.is_file() else None
        rows.append({"reward": run.reward, "condition": run.condition, "group": run.group,
                     "seed": run.seed,
                     "attempts": RunRecord.load(run.run).attempts,
                     "benchmarked": timed is not None,
                     "s": float("nan") if timed is None else timed["s"],
                     "cpu_time": float("nan") if timed is None else timed["cpu_time"]})
    return pd.DataFrame(rows, columns=list(JOB_COLUMNS))


def wall_time_by_group(jobs: pd.DataFrame) -> pd.DataFrame:
    """Per group (and in total) the number of benchmarked training jobs of ``jobs``
    (:func:`training_jobs`) and their wall and CPU time: total hours, median and maximum minutes
    per job."""
    timed = jobs[jobs["benchmarked"].astype(bool)]

    def summary(frame: pd.DataFrame) -> dict[str, float]:
        return {"jobs": len(frame), "wall_h": frame["s"].sum() / 3600,
                "cpu_h": frame["cpu_time"].sum() / 3600,
                "median_min": frame["s"].median() / 60, "max_min": frame["s"].max() / 60}

    rows = [{"group": group, **summary(frame)}
            for group, frame in timed.groupby("group", sort=True)]
    rows.append({"group": "all", **summary(timed)})
    return pd.DataFrame(rows)
