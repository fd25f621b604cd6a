"""Helpers of the Snakemake workflow and its notebooks: the run list, the file layout, resource
estimates and the runs' provenance.

The Snakefile (``rules/common.smk``) and the notebooks both call these, so the folders a rule
declares and the folders a notebook reads are the same by construction. Layout under a config's
``data_root`` and ``report_root``::

    <data_root>/runs/<reward>/<trainer>-<arch>/seed-<n>/        one run (cpgmlp.run_folder.run_dir)
    <data_root>/aggregate/{runs.csv, gait.csv, provenance.json}
    <data_root>/workflow/{logs, benchmarks, notebooks}/           what the workflow keeps
    <report_root>/{index.html, tables/, figures/}

The report's page and its check live in :mod:`cpgmlp.report`.
"""

from __future__ import annotations

import inspect
import json
import math
import signal
import sys
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from cpgmlp import trainers
from cpgmlp.conditions import Condition, cells
from cpgmlp.configs import load_config, setting_configs
from cpgmlp.run_folder import RunRecord, run_dir
from cpgmlp.training import make_spec

PAPER_SEEDS = tuple(range(1, 11))


# ------------------------------------------------------------------------------ the run list


@dataclass(frozen=True)
class Run:
    """One training job of the workflow."""

    reward: str
    condition: Condition
    seed: int
    identified_in: Path | None = None
    """For a run that the config's ``fitted`` names, the data root of the servo identification
    that trained it (``<calibration_root>/<servo setting>``): it is read there, not under the
    config's data root."""

    @property
    def trainer(self) -> str:
        return self.condition.trainer

    @property
    def arch(self) -> str:
        return self.condition.arch

    def folder(self, data_root: str | Path) -> Path:
        return run_folder(self.identified_in or data_root, self.reward, self.trainer, self.arch,
                          self.seed)

    def benchmark(self, data_root: str | Path) -> Path:
        return benchmark_file(self.identified_in or data_root, self.reward, self.trainer,
                              self.arch, self.seed)


ConditionsByReward = Sequence[str] | Mapping[str, Sequence[str]]
"""A config's ``conditions``: one list trained on every reward, or a list per reward."""


def conditions_of(rewards: Iterable[str], conditions: ConditionsByReward) -> dict[str, list[str]]:
    """The conditions trained on each reward; ``ValueError`` naming a reward of ``conditions``
    that is not among ``rewards``."""
    rewards = list(rewards)
    if not isinstance(conditions, Mapping):
        return {reward: list(conditions) for reward in rewards}
    unknown = [reward for reward in conditions if reward not in rewards]
    if unknown:
        raise ValueError(f"conditions are given for {', '.join(map(repr, unknown))}, "
                         f"which is not among the rewards {rewards}")
    return {reward: list(conditions.get(reward, [])) for reward in rewards}


def conditions_text(config: Mapping[str, Any]) -> str:
    """A config's conditions as the report lists them (per reward when they differ)."""
    per_reward = conditions_of(config["rewards"], config["conditions"])
    if not isinstance(config["conditions"], Mapping):
        names = next(iter(per_reward.values()))
        return f"{len(names)}: " + ", ".join(names)
    return "; ".join(f"{reward}: " + ", ".join(names) for reward, names in per_reward.items())


ServoSetting = str | Mapping[str, str]
"""A config's ``servo``: one servo set for every group, or a set per group (``CMA/CPG: legacy``)."""


def servo_of(servo: ServoSetting, condition: Condition) -> str:
    """The servo set the runs of ``condition`` use under a config's ``servo``; ``ValueError``
    naming the group a per-group setting lacks."""
    if isinstance(servo, str):
        return servo
    if condition.group not in servo:
        raise ValueError(f"servo names no set for the group {condition.group!r} of "
                         f"{condition.name!r} (it names {', '.join(map(repr, servo))})")
    return servo[condition.group]


def servo_sets(servo: ServoSetting) -> list[str]:
    """The distinct servo sets of a config's ``servo``, in their order."""
    return [servo] if isinstance(servo, str) else list(dict.fromkeys(servo.values()))


def servo_text(servo: ServoSetting) -> str:
    """A config's ``servo`` as the report states it: ``legacy``, or ``CMA/CPG: legacy, ...``."""
    if isinstance(servo, str):
        return servo
    return ", ".join(f"{group}: {name}" for group, name in servo.items())


def expand_runs(rewards: Iterable[str], conditions: ConditionsByReward,
                seeds: Iterable[int]) -> list[Run]:
    """Every (reward, condition, seed) of a config, reward-major; ``ValueError`` naming a bad
    reward, condition or seed."""
    seeds = list(seeds)
    return [Run(reward, condition, seed)
            for reward, names in conditions_of(rewards, conditions).items()
            for reward, condition, seed in cells(seeds, rewards=[reward], conditions=names)]


Fitted = Mapping[str, Any]
"""A config's ``fitted``: the ``config`` of the servo identification (one with settings,
config/calibration.yaml) and the ``seeds`` of its runs that are among this config's runs, fitted
(they chose the robot)."""


def with_fitted(runs: Iterable[Run], fitted: Fitted | None, servo: ServoSetting) -> list[Run]:
    """``runs`` with each that ``fitted`` names (a run of the identification's setting of its
    servo set, at one of its seeds) read from that setting's data root (all of them as they
    are without ``fitted``)."""
    if not fitted:
        return list(runs)
    identified = {(setting, run.reward, run.condition, run.seed): Path(study["data_root"])
                  for setting, study in setting_configs(load_config(fitted["config"])).items()
                  for run in expand_runs(study["rewards"], study["conditions"], study["seeds"])
                  if run.seed in fitted["seeds"]}
    return [replace(run, identified_in=root) if (root := identified.get(
                (servo_of(servo, run.condition), run.reward, run.condition, run.seed))) else run
            for run in runs]


def config_runs(config: Mapping[str, Any]) -> list[Run]:
    """Every run of a config, those it names ``fitted`` read from the identification's."""
    return with_fitted(expand_runs(config["rewards"], config["conditions"], config["seeds"]),
                       config.get("fitted"), config["servo"])


def check_config(config: Mapping[str, Any]) -> list[Run]:
    """The runs of a schema-validated config, after checking what the schema cannot: every
    condition parses, seeds are distinct, a per-group servo setting names only groups and a set
    for every group of the grid, and each condition's budget is at least one generation (cma)
    or one rollout (ppo) with the config's quirk set and its servo set. ``ValueError`` naming the
    first bad value, prefixed by the config's name."""
    name = config.get("name", "?")
    try:
        runs = config_runs(config)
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
                      quirk_set=config["quirk_set"], servo=servo_of(servo, run.condition))
    except ValueError as error:
        raise ValueError(f"config {name!r}: {error}") from None
    return runs


def finished_runs(runs: Iterable[Run], data_root: str | Path) -> list[Run]:
    """The runs whose folder under ``data_root`` holds a finished run."""
    from cpgmlp.run_folder import is_finished

    return [run for run in runs if is_finished(run.folder(data_root))]


def expected_summary(run: Run, quirk_set: str, servo: ServoSetting,
                     budgets: Mapping[str, int]) -> dict[str, Any]:
    """What the summary of ``run`` must hold under a config: its own reward, trainer,
    architecture and seed, and the config's quirk set, servo set (of the run's group) and
    budget."""
    return {"reward": run.reward, "trainer": run.trainer, "arch": run.arch, "seed": run.seed,
            "quirk_set": quirk_set, "servo": servo_of(servo, run.condition),
            "budget": budgets[run.trainer]}


def run_folder(data_root: str | Path, reward: str, trainer: str, arch: str,
               seed: int | str) -> Path:
    """``<data_root>/runs/<reward>/<trainer>-<arch>/seed-<seed>`` (also a wildcard pattern)."""
    return run_dir(Path(data_root) / "runs", reward, trainer, arch, seed)


def _workflow_file(data_root: str | Path, kind: str, reward: str, trainer: str, arch: str,
                   seed: int | str, suffix: str) -> Path:
    return Path(data_root) / "workflow" / kind / "train" / reward / f"{trainer}-{arch}" / \
        f"seed-{seed}{suffix}"


def benchmark_file(data_root: str | Path, reward: str, trainer: str, arch: str,
                   seed: int | str) -> Path:
    """The Snakemake benchmark TSV of a training job."""
    return _workflow_file(data_root, "benchmarks", reward, trainer, arch, seed, ".tsv")


def benchmark_of(folder: str | Path) -> Path:
    """The benchmark TSV of the training job that made the run folder ``folder``
    (``<data_root>/runs/<reward>/<trainer>-<arch>/seed-<n>``), under the data root that holds
    it: a fitted run's is under its servo identification's."""
    folder = Path(folder)
    return (folder.parents[3] / "workflow" / "benchmarks" / "train" / folder.parents[1].name
            / folder.parent.name / f"{folder.name}.tsv")


def log_file(data_root: str | Path, reward: str, trainer: str, arch: str, seed: int | str) -> Path:
    """The log of a training job (papermill's output; copied into the finished run folder)."""
    return _workflow_file(data_root, "logs", reward, trainer, arch, seed, ".log")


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
    (:attr:`cpgmlp.trainers.Trainer.options`): ``workers``, the job's threads."""
    return f"-p workers {threads}" if "workers" in trainers.get(trainer).options else ""


# ------------------------------------------------------------------------- resources of a job

STARTUP_MINUTES = 5
MEM_MB = {name: trainers.get(name).memory_mb for name in trainers.TRAINERS}
"""Memory estimates per training job (:attr:`cpgmlp.trainers.Trainer.memory_mb`)."""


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
