"""Helpers of the Snakemake workflow and its notebooks: the run list, the file layout, resource
estimates, the report's provenance and the check that a rendered report is complete.

The Snakefile (``rules/common.smk``) and the notebooks both call these, so the folders a rule
declares and the folders a notebook reads are the same by construction. Layout under a config's
``data_root`` and ``report_root``::

    <data_root>/runs/<reward>/<trainer>-<arch>/seed-<n>/        one run (cpgmlp.runs.run_dir)
    <data_root>/aggregate/{runs.csv, gait.csv, provenance.json}
    <data_root>/workflow/{logs, benchmarks, notebooks}/           what the workflow keeps
    <report_root>/{index.html, tables/, figures/}

``python -m cpgmlp.workflow check-report [REPORT_ROOT]`` (default ``report/smoke``) exits 1
naming every table or figure missing from a rendered report.
"""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from cpgmlp import trainers
from cpgmlp.conditions import Condition
from cpgmlp.conditions import runs as grid_runs
from cpgmlp.runs import default_budget, make_spec, read_summary, run_dir

SMOKE_BUDGETS = {name: trainers.get(name).smoke_budget for name in trainers.TRAINERS}
"""The smoke budgets per trainer: the train notebook's default and ``config/smoke.yaml``'s."""

PAPER_SEEDS = tuple(range(1, 11))

# ------------------------------------------------------------------------------ the run list


@dataclass(frozen=True)
class Run:
    """One training job of the workflow."""

    reward: str
    condition: Condition
    seed: int

    @property
    def trainer(self) -> str:
        return self.condition.trainer

    @property
    def arch(self) -> str:
        return self.condition.arch

    def folder(self, data_root: str | Path) -> Path:
        return run_folder(data_root, self.reward, self.trainer, self.arch, self.seed)

    def benchmark(self, data_root: str | Path) -> Path:
        return benchmark_file(data_root, self.reward, self.trainer, self.arch, self.seed)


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


def expand_runs(rewards: Iterable[str], conditions: ConditionsByReward,
                seeds: Iterable[int]) -> list[Run]:
    """Every (reward, condition, seed) of a config, reward-major; ``ValueError`` naming a bad
    reward, condition or seed."""
    seeds = list(seeds)
    return [Run(reward, condition, seed)
            for reward, names in conditions_of(rewards, conditions).items()
            for reward, condition, seed in grid_runs(seeds, rewards=[reward], conditions=names)]


def check_config(config: Mapping[str, Any]) -> list[Run]:
    """The runs of a schema-validated config, after checking what the schema cannot: every
    condition parses, seeds are distinct, and each condition's budget is at least one generation
    (cma) or one rollout (ppo) with the config's profile and servo set. ``ValueError`` naming the
    first bad value, prefixed by the config's name."""
    name = config.get("name", "?")
    try:
        runs = expand_runs(config["rewards"], config["conditions"], config["seeds"])
        for run in runs:
            make_spec(run.reward, run.trainer, run.arch, run.seed,
                      budget=config["budgets"][run.trainer],
                      profile_name=config["profile"], servo=config["servo"])
    except ValueError as error:
        raise ValueError(f"config {name!r}: {error}") from None
    return runs


def finished_runs(runs: Iterable[Run], data_root: str | Path) -> list[Run]:
    """The runs whose folder under ``data_root`` holds a finished run."""
    from cpgmlp.runs import is_finished

    return [run for run in runs if is_finished(run.folder(data_root))]


def expected_summary(run: Run, profile: str, servo: str,
                     budgets: Mapping[str, int]) -> dict[str, Any]:
    """What the summary of ``run`` must hold under a config: its own reward, trainer,
    architecture and seed, and the config's profile, servo set and budget."""
    return {"reward": run.reward, "trainer": run.trainer, "arch": run.arch, "seed": run.seed,
            "profile": profile, "servo": servo, "budget": budgets[run.trainer]}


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


def log_file(data_root: str | Path, reward: str, trainer: str, arch: str, seed: int | str) -> Path:
    """The log of a training job (papermill's output; copied into the finished run folder)."""
    return _workflow_file(data_root, "logs", reward, trainer, arch, seed, ".log")


def executed_notebook(data_root: str | Path, name: str) -> Path:
    """Where the workflow keeps an analysis notebook as executed."""
    return Path(data_root) / "workflow" / "notebooks" / f"{name}.ipynb"


def pending_notebook(folder: str | Path) -> Path:
    """The executed train notebook while papermill writes it: a sibling of the run folder, so
    that nothing writes into ``<run>`` or ``<run>.partial`` while ``train_run`` works."""
    folder = Path(folder)
    return folder.with_name(folder.name + ".train.ipynb")


def reviewer_out(reward: str, trainer: str, arch: str, seed: int, budget: int, profile: str,
                 servo: str, root: str | Path = "data/reviewer") -> Path:
    """The train notebook's default run folder: ``<root>/<profile>-<servo>-<budget>/`` then the
    usual ``<reward>/<trainer>-<arch>/seed-<n>``."""
    return run_dir(Path(root) / f"{profile}-{servo}-{budget}", reward, trainer, arch, seed)


def notebook_command(notebook: str, **parameters: Any) -> str:
    """How a notebook run is recorded: papermill with the notebook and its parameters."""
    return " ".join(["papermill", notebook,
                     *(f"-p {name} {value}" for name, value in parameters.items())])


def notebook_budget(trainer: str, budget: int | None) -> int:
    """The train notebook's budget: ``budget``, or the smoke budget of the trainer if None."""
    return trainers.get(trainer).smoke_budget if budget is None else budget


# ------------------------------------------------------------------------- resources of a job

STARTUP_MINUTES = 5
MEM_MB = {name: trainers.get(name).memory_mb for name in trainers.TRAINERS}
"""Memory estimates per training job (:attr:`cpgmlp.trainers.Trainer.memory_mb`)."""


def runtime_minutes(trainer: str, budget: int, threads: int = 1) -> int:
    """Estimated wall minutes of a training job (Snakemake's ``runtime`` resource)."""
    seconds = trainers.get(trainer).runtime_seconds(budget, threads)
    return STARTUP_MINUTES + math.ceil(seconds / 60)


# ---------------------------------------------------------------------------- report contents

REPORT_TABLES = ("table1", "table2_summary", "table2_cross", "tests", "tests_exact",
                 "paper_comparison", "cross_performance", "gait_pca")
"""Tables in ``<report_root>/tables/``, each as ``.csv`` and ``.tex``."""
REPORT_FIGURES = ("robot", "performance_vs_params", "impact_vs_params", "violins",
                  "diversity_pca")
"""Figures in ``<report_root>/figures/``, each as ``.png`` and ``.pdf``."""
REPORT_SECTIONS = ("config", "table-1", "table-2-left", "table-2-right", "table-tests",
                   "physics-checks",
                   "fig-robot", "fig-performance", "fig-impact", "fig-violins", "fig-diversity",
                   "table-gait-pca", "table-cross-performance", "quirks", "errata", "provenance",
                   "wall-time")
"""The ``id`` of every section ``index.html`` must hold."""


def physics_check_summary(runs: pd.DataFrame) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Per group, how many runs' champions raise a physics flag (or were never checked), and
    the flagged runs themselves."""
    from cpgmlp.runs import UNCHECKED

    flagged = runs["flags"].fillna("").ne("") & runs["flags"].ne(UNCHECKED)
    counts = runs.assign(flagged=flagged, unchecked=runs["flags"].eq(UNCHECKED)).groupby(
        "group", sort=False).agg(runs=("run", "size"), flagged=("flagged", "sum"),
                                 unchecked=("unchecked", "sum")).reset_index()
    columns = ["reward", "group", "arch", "seed", "speed", "gym", "kernels", "flags"]
    return counts, runs.loc[flagged, columns].reset_index(drop=True)


def report_files(report_root: str | Path) -> list[Path]:
    """Every file a finished report consists of."""
    root = Path(report_root)
    return [root / "index.html",
            *(root / "tables" / f"{name}{suffix}" for name in REPORT_TABLES
              for suffix in (".csv", ".tex")),
            *(root / "figures" / f"{name}{suffix}" for name in REPORT_FIGURES
              for suffix in (".png", ".pdf"))]


def check_report(report_root: str | Path) -> list[str]:
    """What a rendered report lacks: missing or empty files, and section ids absent from
    ``index.html``. An empty list means complete."""
    problems = [f"missing {path}" for path in report_files(report_root)
                if not path.is_file() or path.stat().st_size == 0]
    index = Path(report_root) / "index.html"
    if index.is_file():
        html = index.read_text(errors="replace")
        problems += [f"{index} lacks section id {name!r}" for name in REPORT_SECTIONS
                     if f'id="{name}"' not in html]
        if 'class="jp-InputArea' in html:
            problems.append(f"{index} shows code cells (render with --no-input)")
    return problems




ERRATA = (
    "The z kernel's c is 2000, not .002 (with .002 it would be a constant).",
    "The gym control term penalises the change of action, not its magnitude, and both penalties "
    "are squared sums, not L2 norms.",
    "R_s is a mean speed Δx/T in m/s, not a sum; R_k is the sum of step rewards divided by T.",
    "CMA-ES is not run with pure defaults: x0 = 0.5, σ0 = 0.5, tolfun = 0, tolflatfitness = 10.",
    "The CPG neighbourhoods follow module-tree distance (Table 1's 18/30/36 parameters), not "
    "Figure 2b's drawing (which would give 16/26/32).",
    "Table 2's caption says column A/B is metric B of the runs trained on A; its numbers are "
    "metric A of the runs trained on B, which is what we report.",
)
"""Paper errata where we follow the released code or the paper's own Table 1 (docs/methods.md
§3.5, §7)."""


def is_smoke(config: Mapping[str, Any]) -> bool:
    """Whether a config's numbers are not results: flagged smoke, or budgets or seeds below the
    paper's."""
    below = any(budget < default_budget(name) for name, budget in config["budgets"].items())
    return bool(config.get("smoke")) or below or len(config["seeds"]) < len(PAPER_SEEDS)


def report_title(config: Mapping[str, Any]) -> str:
    """The report's title: the config's name, and for a smoke config that its numbers are not
    results."""
    title = f"cpgmlp reproduction report: config {config['name']!r} (profile {config['profile']})"
    if is_smoke(config):
        title = f"SMOKE TEST, numbers are not results. {title}"
    return title


# --------------------------------------------------------------------------------- provenance


def run_provenance(folders: Sequence[str | Path]) -> dict[str, Any]:
    """What the runs were made with, from their ``summary.json``: the distinct package versions,
    git commits, hosts, profiles, servo sets, budgets and stop reasons (with counts)."""

    def tally(values: Iterable[Any]) -> dict[str, int]:
        counts: dict[str, int] = {}
        for value in values:
            key = value if isinstance(value, str) else json.dumps(value, sort_keys=True)
            counts[key] = counts.get(key, 0) + 1
        return dict(sorted(counts.items()))

    summaries = [read_summary(Path(folder)) for folder in folders]
    return {
        "runs": len(summaries),
        "versions": tally(s.get("versions") for s in summaries),
        "git_commit": tally(str(s.get("git_commit")) for s in summaries),
        "host": tally(str(s.get("host")) for s in summaries),
        "profile": tally(s["profile"] for s in summaries),
        "servo": tally(s["servo"] for s in summaries),
        "budget": tally(f"{s['trainer']} {s['budget']} {s['budget_unit']}" for s in summaries),
        "stop_reason": tally(f"{s['trainer']}: {s['stop_reason']}" for s in summaries),
        "wall_time_s": sum(float(s.get("wall_time_s", 0.0)) for s in summaries),
    }


def read_benchmarks(runs: Sequence[Run], data_root: str | Path) -> tuple[pd.DataFrame, list[str]]:
    """One row per training job with a benchmark file: reward, condition, group, seed and
    Snakemake's benchmark columns (``s`` wall seconds, ``cpu_time``, ``max_rss`` MB, …); and the
    missing files (runs made outside the workflow have none)."""
    rows, missing = [], []
    for run in runs:
        path = run.benchmark(data_root)
        if not path.is_file():
            missing.append(str(path))
            continue
        table = pd.read_csv(path, sep="\t")
        rows.append({"reward": run.reward, "condition": run.condition.name,
                     "group": run.condition.group, "seed": run.seed,
                     **table.iloc[-1].to_dict()})
    return pd.DataFrame(rows), missing


def wall_time_by_group(benchmarks: pd.DataFrame) -> pd.DataFrame:
    """Per group (and in total) the number of training jobs and their wall and CPU time:
    total hours, median and maximum minutes per job."""
    def summary(frame: pd.DataFrame) -> dict[str, float]:
        return {"jobs": len(frame), "wall_h": frame["s"].sum() / 3600,
                "cpu_h": frame["cpu_time"].sum() / 3600,
                "median_min": frame["s"].median() / 60, "max_min": frame["s"].max() / 60}

    rows = [{"group": group, **summary(frame)}
            for group, frame in benchmarks.groupby("group", sort=True)]
    rows.append({"group": "all", **summary(benchmarks)})
    return pd.DataFrame(rows)


# ----------------------------------------------------------------------- presentation helpers


def side_by_side(comparison: pd.DataFrame, table: str, digits: int = 2) -> pd.DataFrame:
    """One half of Table 2 with each cell ours beside the paper's, for the report (HTML).

    ``comparison`` is :func:`cpgmlp.analysis.compare_with_paper`. Rows: per group ``median``,
    ``arch`` and ``n`` (our runs; the paper's 10 seeds); columns: per Table 2 column ``ours`` and
    ``paper``. A bold cell is ``<b>…</b>``, a starred median ends in ``*``, a cell we have no
    run of says ``not run``.
    """
    part = comparison[comparison["table"] == table]
    columns = list(dict.fromkeys(part["column"]))
    groups = list(dict.fromkeys(part["group"]))
    index = pd.MultiIndex.from_product([groups, ["median", "arch", "n"]])
    header = pd.MultiIndex.from_product([columns, ["ours", "paper"]])
    frame = pd.DataFrame("–", index=index, columns=header)
    for cell in part.itertuples():
        frame.loc[(cell.group, "n"), (cell.column, "paper")] = str(len(PAPER_SEEDS))
        frame.loc[(cell.group, "n"), (cell.column, "ours")] = str(cell.n_ours)
        if not cell.n_ours:
            frame.loc[(cell.group, "median"), (cell.column, "ours")] = "not run"
        for side in ("ours", "paper"):
            value = getattr(cell, f"value_{side}")
            if value is None or (isinstance(value, float) and math.isnan(value)):
                continue
            bold = bool(getattr(cell, f"bold_{side}"))
            star = "*" if bool(getattr(cell, f"star_{side}")) else ""
            frame.loc[(cell.group, "median"), (cell.column, side)] = \
                _bold(f"{value:.{digits}f}{star}", bold)
            frame.loc[(cell.group, "arch"), (cell.column, side)] = \
                _bold(str(getattr(cell, f"arch_{side}")), bold)
    return frame


def cross_performance_matrix(runs: pd.DataFrame) -> pd.DataFrame:
    """Every condition's median over seeds of each metric, per reward it was trained on.

    One row per (trained_on, condition): ``trained_on, group, subgroup, condition, arch, params,
    n`` (runs) and the median ``speed``, ``gym``, ``kernels`` of its runs' final episodes. Column
    ``speed`` of the rows trained on ``gym`` is Table 2's cross-performance Rs/Rg of every
    condition, not only of each group's champion.
    """
    from cpgmlp.analysis import GROUPS, arch_key
    from cpgmlp.rewards import REWARDS

    keys = ["reward", "group", "subgroup", "condition", "arch", "params"]
    table = runs.groupby(keys, sort=False)[list(REWARDS)].median()
    table.insert(0, "n", runs.groupby(keys, sort=False).size())
    table = table.reset_index().rename(columns={"reward": "trained_on"})
    order = table.apply(lambda row: (list(REWARDS).index(row["trained_on"]),
                                     GROUPS.index(row["group"]), arch_key(row["arch"])), axis=1)
    return table.loc[order.sort_values().index].reset_index(drop=True)


def align_gait(runs: pd.DataFrame, gait: pd.DataFrame) -> pd.DataFrame:
    """The 16 gait values of ``gait.csv`` (column ``run`` plus :data:`FEATURES`) in the order and
    with the index of ``runs``; ``ValueError`` naming a run without gait values."""
    from cpgmlp.analysis import FEATURES

    by_run = gait.set_index("run")
    missing = [run for run in runs["run"] if run not in by_run.index]
    if missing:
        raise ValueError(f"{len(missing)} run(s) lack gait values, e.g. {missing[0]!r}")
    features = by_run.loc[runs["run"], list(FEATURES)]
    features.index = runs.index
    return features


def table_html(frame: pd.DataFrame, section: str, title: str, caption: str = "",
               index: bool = False, escape: bool = True) -> str:
    """A report section holding one table: ``<section id=…><h2>…</h2><table>…<p>caption</p>``."""
    table = frame.to_html(index=index, escape=escape, border=0, na_rep="–",
                          float_format=_number)
    note = f"<p>{caption}</p>" if caption else ""
    return f'<section id="{section}"><h2>{title}</h2>{table}{note}</section>'


def _number(value: float) -> str:
    """A whole number as such (Int64 columns read back as float), else 4 significant digits."""
    return f"{value:.0f}" if float(value).is_integer() else f"{value:.4g}"


def figure_html(png: str | Path, section: str, title: str, caption: str = "") -> str:
    """A report section holding one figure, the PNG embedded (the page is self-contained)."""
    import base64

    data = base64.b64encode(Path(png).read_bytes()).decode("ascii")
    return (f'<section id="{section}"><h2>{title}</h2><figure>'
            f'<img src="data:image/png;base64,{data}" alt="{title}" style="max-width:100%"/>'
            f"<figcaption>{caption} (files: {Path(png).name}, "
            f"{Path(png).with_suffix('.pdf').name})</figcaption></figure></section>")


def _bold(text: str, bold: bool) -> str:
    return f"<b>{text}</b>" if bold else text


def main(argv: Sequence[str] | None = None) -> int:
    """``check-report [REPORT_ROOT]``: print what a report lacks; exit 1 if anything."""
    args = list(sys.argv[1:] if argv is None else argv)
    if not args or args[0] != "check-report" or len(args) > 2:
        print("usage: python -m cpgmlp.workflow check-report [REPORT_ROOT]", file=sys.stderr)
        return 2
    root = args[1] if len(args) == 2 else "report/smoke"
    problems = check_report(root)
    for problem in problems:
        print(problem, file=sys.stderr)
    if not problems:
        print(f"{root}: complete ({len(report_files(root))} files, "
              f"{len(REPORT_SECTIONS)} sections)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
