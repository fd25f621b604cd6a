"""Helpers of the Snakemake workflow and its notebooks: a config's checks beyond its schema,
where the workflow keeps executed notebooks, the notebook command, resource estimates and the
runs' provenance. The run list and the data root's layout are :mod:`cpgmlp.training.run_list`'s; the
report's page and its check live in :mod:`cpgmlp.report.page`.
"""

from __future__ import annotations

import inspect
import json
import math
import signal
import sys
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from cpgmlp.train import make_spec
from cpgmlp.training import run_list, trainers
from cpgmlp.training.run_folder import RunRecord


def check_config(config: Mapping[str, Any]) -> list[run_list.Run]:
    """The runs of a schema-validated config, after checking what the schema cannot: every
    condition parses, seeds are distinct, a per-group servo setting names only groups and a set
    for every group of the grid, and each condition's budget is at least one generation (cma)
    or one rollout (ppo) with the config's quirk set and its servo set. ``ValueError`` naming the
    first bad value, prefixed by the config's name."""
    name = config.get("name", "?")
    try:
        runs = run_list.config_runs(config)
        servo = config["servo"]
        if not isinstance(servo, str):
            from cpgmlp.analysis.labels import ALL_GROUPS

            unknown = [group for group in servo if group not in ALL_GROUPS]
            if unknown:
                raise ValueError(f"servo names a set for {', '.join(map(repr, unknown))}, which "
                                 f"is no group (the groups: {', '.join(ALL_GROUPS)})")
        for run in runs:
            if run.trainer not in config["budgets"]:
                raise ValueError(f"condition {run.condition.name!r} needs budgets: "
                                 f"{run.trainer}: <{trainers.get(run.trainer).unit}>")
            make_spec(run.reward, run.trainer, run.arch, run.seed,
                      budget=config["budgets"][run.trainer],
                      quirk_set=config["quirk_set"], servo=run_list.servo_of(servo, run.condition))
    except ValueError as error:
        raise ValueError(f"config {name!r}: {error}") from None
    return runs


def executed_notebook(data_root: str | Path, name: str) -> Path:
    """Where the workflow keeps an analysis notebook as executed."""
    return Path(data_root) / "workflow" / "notebooks" / f"{name}.ipynb"


def pending_notebook_stem(folder: str | Path) -> Path:
    """Where a training job's executed notebook is written while papermill runs, without the
    attempt's ``.<pid>.ipynb``: a sibling of the run folder, so that nothing writes into
    ``<run>`` or ``<run>.partial`` while ``train_run`` works, and one file per attempt, so that a
    refused duplicate job never touches the holder's."""
    folder = Path(folder)
    return folder.with_name(folder.name + ".train")


def notebook_command(notebook: str, **parameters: Any) -> str:
    """How a notebook run is recorded: papermill with the notebook and its parameters (those
    that are None are left out: they take the notebook's default)."""
    return " ".join(["papermill", notebook, *(f"-p {name} {value}"
                                              for name, value in parameters.items()
                                              if value is not None)])


def kernel_info_ignores_interrupts() -> None:
    """Make the notebook kernel this runs in answer ``kernel_info`` requests with SIGINT ignored.

    papermill asks the kernel for its ``kernel_info`` after the last cell and shuts it down as
    soon as the reply arrives; jupyter_client's shutdown begins with SIGINT, and ipykernel turns
    SIGINT into ``KeyboardInterrupt`` while it handles any request, so a kernel still returning
    from that reply logged ``[IPKernelApp] ERROR | KeyboardInterrupt caught in kernel.`` after a
    successful run (about one run in ten). An idle kernel ignores SIGINT already, and cells stay
    interruptible. Outside an IPython kernel: nothing.
    """
    ipython = sys.modules.get("IPython")
    kernel = getattr(ipython.get_ipython(), "kernel", None) if ipython else None
    if kernel is None:
        return
    answer = kernel.shell_handlers["kernel_info_request"]

    async def kernel_info_request(*args: Any) -> None:
        # ipykernel puts back its idle handler (SIG_IGN) once the request is handled.
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        reply = answer(*args)
        if inspect.isawaitable(reply):
            await reply

    kernel.shell_handlers["kernel_info_request"] = kernel_info_request


def trainer_parameters(trainer: str, threads: int) -> str:
    """The train notebook's parameters of a job that only some trainers read
    (:attr:`cpgmlp.training.trainers.Trainer.options`): ``workers``, the job's threads."""
    return f"-p workers {threads}" if "workers" in trainers.get(trainer).options else ""


# ------------------------------------------------------------------------- resources of a job

STARTUP_MINUTES = 5
MEM_MB = {name: trainers.get(name).memory_mb for name in trainers.TRAINERS}
"""Memory estimates per training job (:attr:`cpgmlp.training.trainers.Trainer.memory_mb`)."""


def runtime_minutes(trainer: str, budget: int, threads: int = 1) -> int:
    """Estimated wall minutes of a training job (Snakemake's ``runtime`` resource)."""
    seconds = trainers.get(trainer).runtime_seconds(budget, threads)
    return STARTUP_MINUTES + math.ceil(seconds / 60)


# --------------------------------------------------------------------------------- provenance


def run_provenance(folders: Sequence[str | Path]) -> dict[str, Any]:
    """What the runs were made with, from their ``summary.json``: the distinct package versions,
    git commits, hosts, quirk sets, servo sets, budgets, the evaluations or timesteps actually
    used and stop reasons (with counts), and the training wall time summed over the runs."""

    def tally(values: Iterable[Any]) -> dict[str, int]:
        counts: dict[str, int] = {}
        for value in values:
            key = value if isinstance(value, str) else json.dumps(value, sort_keys=True)
            counts[key] = counts.get(key, 0) + 1
        return dict(sorted(counts.items()))

    records = [RunRecord.load(folder) for folder in folders]
    return {
        "runs": len(records),
        "versions": tally(r.versions for r in records),
        "git_commit": tally(r.git_commit for r in records),
        "host": tally(r.host for r in records),
        "quirk_set": tally(r.quirk_set for r in records),
        "servo": tally(r.servo for r in records),
        "budget": tally(f"{r.trainer} {r.budget} {r.budget_unit}" for r in records),
        "used": tally(f"{r.trainer} {r.used} {r.budget_unit}" for r in records),
        "stop_reason": tally(f"{r.trainer}: {r.stop_reason}" for r in records),
        "wall_time_s": sum(r.wall_time_s for r in records),
    }
