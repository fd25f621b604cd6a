"""The wall time of the training jobs from Snakemake's benchmark files (cpgmlp.analysis.
wall_time), as the stats rule reads them."""

import json
from pathlib import Path

import pandas as pd
import pytest

from cpgmlp.training import run_list

COMMITTED_SUMMARY = (Path(__file__).resolve().parents[1]
                     / "results/paper/runs/kernels/cma-cpg-6/seed-2/summary.json")


def _summary(**changes):
    """A committed run's summary with ``changes`` (None removes a key)."""
    summary = {**json.loads(COMMITTED_SUMMARY.read_text()), **changes}
    return json.dumps({key: value for key, value in summary.items() if value is not None})


def _jobs(runs, root):
    """The run table of ``runs`` under ``root`` and their benchmark files, as the stats rule
    passes them to :func:`cpgmlp.analysis.wall_time.training_jobs`."""
    table = pd.DataFrame({"reward": [run.reward for run in runs],
                          "condition": [run.condition.name for run in runs],
                          "group": [run.condition.group for run in runs],
                          "seed": [run.seed for run in runs],
                          "run": [str(run.folder(root)) for run in runs]})
    return table, [run.benchmark(root) for run in runs]


def test_benchmarks_and_wall_time_per_group(tmp_path):
    from cpgmlp.analysis.wall_time import training_jobs, wall_time_by_group

    runs = run_list.expand_runs(["speed"], ["cma-cpg-0", "ppo-mlp-0-0"], [1, 2])
    header = "s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"
    for k, run in enumerate(runs):
        run.folder(tmp_path).mkdir(parents=True)
        (run.folder(tmp_path) / "summary.json").write_text(_summary(attempts=k + 1))
    for k, run in enumerate(runs[:3]):
        path = run.benchmark(tmp_path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(header + f"{60 * (k + 1)}\t0:01:00\t1\t1\t1\t1\t0\t0\t50\t{30 * (k + 1)}\n")
    jobs = training_jobs(*_jobs(runs, tmp_path))
    assert jobs["benchmarked"].tolist() == [True, True, True, False]
    assert jobs["attempts"].tolist() == [1, 2, 3, 4]
    wall = wall_time_by_group(jobs).set_index("group")
    assert wall.loc["CMA/CPG", "jobs"] == 2 and wall.loc["all", "jobs"] == 3
    assert wall.loc["all", "wall_h"] == pytest.approx(360 / 3600)
    assert wall.loc["CMA/CPG", "max_min"] == pytest.approx(2.0)


def test_no_benchmark_file_gives_an_empty_wall_time_table(tmp_path):
    from cpgmlp.analysis.wall_time import training_jobs, wall_time_by_group

    runs = run_list.expand_runs(["speed"], ["cma-cpg-0"], [1])
    runs[0].folder(tmp_path).mkdir(parents=True)
    (runs[0].folder(tmp_path) / "summary.json").write_text(_summary(attempts=None))
    jobs = training_jobs(*_jobs(runs, tmp_path))
    assert not jobs["benchmarked"].any() and jobs["attempts"].tolist() == [1]
    wall = wall_time_by_group(jobs).set_index("group")
    assert wall.index.tolist() == ["all"] and wall.loc["all", "jobs"] == 0
