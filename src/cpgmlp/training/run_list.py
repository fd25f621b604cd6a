"""The runs of a config and where their files live: the run list (reward-major, each run's
folder under its data root, a fitted run's under its servo identification's), the servo setting
of each group, and the layout of a data root::

    <data_root>/runs/<reward>/<trainer>-<arch>/seed-<n>/        one run (run_folder.run_dir)
    <data_root>/aggregate/{runs.csv, gait.csv, provenance.json}
    <data_root>/workflow/{logs, benchmarks, notebooks}/           what the workflow keeps

The workflow (``rules/common.smk``), the notebooks and the report all read these, so the folders
a rule declares and the folders a notebook or the report reads are the same by construction.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from cpgmlp.training.conditions import Condition, cells
from cpgmlp.training.configs import load_config, setting_configs
from cpgmlp.training.run_folder import run_dir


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


def finished_runs(runs: Iterable[Run], data_root: str | Path) -> list[Run]:
    """The runs whose folder under ``data_root`` holds a finished run."""
    from cpgmlp.training.run_folder import is_finished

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
    trainer, arch = folder.parent.name.split("-", 1)
    return benchmark_file(folder.parents[3], folder.parents[1].name, trainer, arch,
                          folder.name.removeprefix("seed-"))


def log_file(data_root: str | Path, reward: str, trainer: str, arch: str, seed: int | str) -> Path:
    """The log of a training job (papermill's output; copied into the finished run folder)."""
    return _workflow_file(data_root, "logs", reward, trainer, arch, seed, ".log")
