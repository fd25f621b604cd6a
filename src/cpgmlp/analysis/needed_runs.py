"""The claims these runs cannot test, the runs each needs and their cost (docs/methods.md §7.10).

A claim is *tested here* unless its verdict, on the robust values or on the recorded metrics, is
"not decidable" or "not comparable" while runs it needs are missing: the conditions
:meth:`~cpgmlp.analysis.claims.Claim.needs` names, each at the paper's
:data:`~cpgmlp.analysis.claims.PAPER_SEEDS` seeds. A missing run costs the median training wall
time (``wall_time_s`` of ``summary.json``) of the runs made here of its class, the same trainer
and controller kind (a CMA-ES CPG, a CMA-ES MLP, a PPO MLP); a class without a run costs its
trainer's planning rate times the paper's budget. Each training run uses one core, so its hours
are core-hours.
"""

from __future__ import annotations

import pandas as pd

from cpgmlp.analysis.claims import (
    CLAIMS,
    NOT_COMPARABLE,
    PAPER_SEEDS,
    ROBUST_VERDICT,
    UNDECIDABLE,
    Claim,
)
from cpgmlp.analysis.labels import REWARD_SUFFIX, paper_label
from cpgmlp.training import trainers
from cpgmlp.training.conditions import GRID, parse_condition

SEEDS = tuple(range(1, PAPER_SEEDS + 1))
"""The seeds every cell of the paper has."""
UNTESTABLE = (UNDECIDABLE, NOT_COMPARABLE)
TOGETHER = "all of the above"
"""The ``id`` of the last row: every run the claims need, each counted once."""
NEEDED_COLUMNS = ("id", "statement", ROBUST_VERDICT, "verdict", "conditions missing", "seeds",
                  "runs", "core-hours")


def run_class(condition: str) -> str:
    """A condition's cost class: its trainer and controller kind (``cma-cpg``, ``ppo-mlp``)."""
    parsed = parse_condition(condition)
    return f"{parsed.trainer}-{parsed.kind}"


def class_hours(runs: pd.DataFrame) -> pd.DataFrame:
    """Per cost class of :data:`~cpgmlp.training.conditions.GRID` (index ``class``), the ``hours``
    of
    one run: the median ``wall_time_s`` of the ``runs`` (how many) of that class, else (``runs``
    0) the trainer's planning rate times the paper's budget."""
    timed = runs.dropna(subset=["wall_time_s"])
    classes = (timed["trainer"] + "-" + timed["arch"]).map(run_class)
    measured = timed["wall_time_s"].groupby(classes).agg(["median", "size"])
    rows = {}
    for cls in dict.fromkeys(run_class(condition.name) for condition in GRID):
        trainer = trainers.get(cls.split("-")[0])
        rows[cls] = ((measured.loc[cls, "median"] / 3600, int(measured.loc[cls, "size"]))
                     if cls in measured.index
                     else (trainer.seconds_per_unit * trainer.default_budget / 3600, 0))
    return pd.DataFrame.from_dict(rows, orient="index", columns=["hours", "runs"]).rename_axis(
        "class")


def missing_runs(claim: Claim, runs: pd.DataFrame) -> pd.DataFrame:
    """The runs ``claim`` needs that ``runs`` lack: ``reward, condition, seed``, one row each."""
    have = set(zip(runs["reward"], runs["trainer"] + "-" + runs["arch"], runs["seed"],
                   strict=True))
    rows = [(reward, condition, seed) for reward, condition in claim.needs() for seed in SEEDS
            if (reward, condition, seed) not in have]
    return pd.DataFrame(rows, columns=["reward", "condition", "seed"])


def _seeds_text(seeds: pd.Series) -> str:
    """Seeds as runs of consecutive numbers: ``1–10``, ``3, 6–10``."""
    values = sorted(set(int(seed) for seed in seeds))
    parts, start = [], values[0]
    for previous, current in zip(values, [*values[1:], None], strict=True):
        if current != previous + 1:
            parts.append(f"{start}" if start == previous else f"{start}–{previous}")
            start = current
    return ", ".join(parts)


def _family(group: str, reward: str, archs: list[str]) -> str:
    """``CMA/MLP on R_s: 13 of 14 architectures (all but m2_8)`` or ``CMA/CPG on R_s: c0,
    c2, c4`` (four architectures or fewer)."""
    family = [condition.arch for condition in GRID if condition.group == group]
    where = f"{group} on R_{REWARD_SUFFIX[reward]}"
    if len(archs) <= 4:
        return f"{where}: {', '.join(paper_label(arch) for arch in archs)}"
    run = [paper_label(arch) for arch in family if arch not in archs]
    but = f" (all but {', '.join(run)})" if run else ""
    return f"{where}: {len(archs)} of {len(family)} architectures{but}"


def conditions_text(missing: pd.DataFrame, whole_grid: bool = False) -> str:
    """The conditions of ``missing`` runs in words, per group and reward (the whole grid's in
    one phrase)."""
    pairs = missing[["reward", "condition"]].drop_duplicates()
    if whole_grid:
        return (f"the paper's whole grid: {len(pairs)} of its {len(GRID) * len(REWARD_SUFFIX)} "
                "conditions")
    conditions = pairs["condition"].map(parse_condition)
    frame = pairs.assign(group=[c.group for c in conditions], arch=[c.arch for c in conditions])
    return "; ".join(_family(group, reward, list(part["arch"]))
                     for (reward, group), part in frame.groupby(["reward", "group"], sort=False))


def needing_runs(runs: pd.DataFrame, table: pd.DataFrame) -> pd.DataFrame:
    """The claims of ``table`` (:func:`~cpgmlp.analysis.claims.claim_table` on ``runs``) that
    need runs not made here (columns :data:`NEEDED_COLUMNS`), one row per set of missing runs
    (the claims that need the same runs share a row, their ids and statements joined by "; "):
    the conditions and seeds missing, how many runs and their core-hours; then
    :data:`TOGETHER`, every missing run once."""
    hours = class_hours(runs)["hours"]
    verdicts = table.set_index("id")
    needs: dict[frozenset, list[tuple[Claim, pd.DataFrame]]] = {}
    for claim in CLAIMS:
        row = verdicts.loc[claim.id]
        missing = missing_runs(claim, runs)
        untestable = row["verdict"] in UNTESTABLE or row[ROBUST_VERDICT] in UNTESTABLE
        if untestable and not missing.empty:
            key = frozenset(missing.itertuples(index=False, name=None))
            needs.setdefault(key, []).append((claim, missing))
    rows = []
    for shared in needs.values():
        claims, missing = [claim for claim, _ in shared], shared[0][1]
        rows.append({"id": "; ".join(claim.id for claim in claims),
                     "statement": "; ".join(claim.statement for claim in claims),
                     ROBUST_VERDICT: _joined(verdicts.loc[[c.id for c in claims], ROBUST_VERDICT]),
                     "verdict": _joined(verdicts.loc[[c.id for c in claims], "verdict"]),
                     "conditions missing": conditions_text(missing, claims[0].whole_grid),
                     "seeds": _seeds_text(missing["seed"]), "runs": len(missing),
                     "core-hours": _cost(missing, hours)})
    if needs:
        union = pd.concat([shared[0][1] for shared in needs.values()]).drop_duplicates()
        rows.append({"id": TOGETHER, "statement": "", ROBUST_VERDICT: "", "verdict": "",
                     "conditions missing": conditions_text(union, whole_grid=True),
                     "seeds": _seeds_text(union["seed"]), "runs": len(union),
                     "core-hours": _cost(union, hours)})
    return pd.DataFrame(rows, columns=list(NEEDED_COLUMNS))


def _joined(verdicts: pd.Series) -> str:
    """The distinct verdicts of claims sharing a row, in their order."""
    return ", ".join(dict.fromkeys(verdicts))


def _cost(missing: pd.DataFrame, hours: pd.Series) -> float:
    """The core-hours of ``missing`` runs at ``hours`` per run of each class."""
    return float(missing["condition"].map(run_class).map(hours).sum())


def tested_here(table: pd.DataFrame, needing: pd.DataFrame) -> pd.Series:
    """Per claim of ``table``, whether it is tested on these runs (named in no row of
    ``needing``)."""
    untested = {claim for ids in needing["id"] for claim in ids.split("; ")}
    return ~table["id"].isin(untested)
