"""Fill the generated blocks of README.md, docs/results.md and results/README.md from the
committed runs and their report: ``<!-- cpgmlp calibration -->`` … ``<!-- end cpgmlp calibration
-->`` holds the report's servo identification tables as ``cpgmlp calibration`` prints them,
``<!-- claims -->`` the verdicts of ``report/results/tables/claims.csv``, ``<!-- robots -->``
the verdicts on every servo setting,
``<!-- untrained -->`` its champions against the untrained robot (``against_untrained.csv``),
``<!-- outcome -->`` the README's five lines of the report's answer (``answer.csv``) and
``<!-- runs -->`` one row per committed ``summary.json``. ``FILES`` names the blocks each file
holds.

    .venv/bin/python scripts/update-readme.py

``tests/test_results.py`` checks that every file of ``FILES`` holds what this writes.
"""

from __future__ import annotations

import re
from itertools import combinations
from pathlib import Path

import pandas as pd

from cpgmlp.analysis.claims import ALPHA, ROBUST_VERDICT, min_p, verdict_counts
from cpgmlp.analysis.columns import PERFORMANCE_COLUMNS
from cpgmlp.analysis.formats import markdown_table, number, p_value
from cpgmlp.analysis.labels import GROUPS, STILL
from cpgmlp.analysis.robots import DEPENDS, OPEN, SAME, reading_counts, split_readings
from cpgmlp.analysis.screen import markdown, read_identification
from cpgmlp.analysis.untrained import LEGEND
from cpgmlp.training.run_folder import SUMMARY, RunRecord

ROOT = Path(__file__).resolve().parents[1]


def block(name: str) -> re.Pattern[str]:
    """The generated block ``<!-- name -->`` … ``<!-- end name -->``."""
    return re.compile(rf"(<!-- {name} -->\n).*?(<!-- end {name} -->)", re.S)


def calibration_block(root: Path = ROOT) -> str:
    """The identification of ``results/calibration`` in the report on the committed runs, as
    ``cpgmlp calibration`` prints it."""
    return markdown(read_identification(root / "report" / "results" / "tables")) + "\n"


def claims_block(root: Path = ROOT) -> str:
    """Each claim's statement and verdicts in the report on the committed runs, on the robust
    values and on the recorded metrics, the seeds its cells have and the smallest corrected p
    that the best- and the least-seeded pair of groups on one reward allow."""
    claims = pd.read_csv(root / "report" / "results" / "tables" / "claims.csv")
    table = claims[["id", "section", "statement", ROBUST_VERDICT, "verdict"]].rename(
        columns={"verdict": "recorded verdict"})
    counts = (f"robust {verdict_counts(claims[ROBUST_VERDICT])}; recorded "
              f"{verdict_counts(claims['verdict'])}")
    summary = pd.read_csv(root / "report" / "results" / "tables" / "table2_summary.csv")
    trained = [column.name for column in PERFORMANCE_COLUMNS]
    champions = summary[(summary["table"] == "summary") & summary["group"].isin(GROUPS)
                        & summary["column"].isin(trained)]
    fewest, most = int(champions["n"].min()), int(champions["n"].max())
    have = f"{fewest} seed{'s' * (fewest != 1)} each" if fewest == most else (
        f"{fewest} to {most} seeds")
    present = set(zip(champions["group"], champions["column"], strict=True))
    missing = [f"{group} {column}" for group in GROUPS for column in trained
               if (group, column) not in present]
    unrun = f"; not run yet: {', '.join(missing)}" if missing else ""
    bounds = sorted({(min_p(*pair, "exact", pairs=3), pair)
                     for _, cells in champions.groupby("column")
                     for pair in combinations(sorted(cells["n"].astype(int), reverse=True), 2)})
    (best, (a, b)), (worst, (c, d)) = bounds[0], bounds[-1]
    allow = (f"{p_value(best)}, with {a} vs {b} seeds in every pair" if (a, b) == (c, d) else
             f"{p_value(best)} in the best-seeded pair ({a} vs {b} seeds) and {p_value(worst)} "
             f"in the least-seeded ({c} vs {d})")
    return (f"{table.to_markdown(index=False)}\n\nIn all: {counts}. Of the paper's "
            f"{len(GROUPS) * len(trained)} champion cells, {len(present)} have runs, with {have}"
            f"{unrun}. Between two groups on one reward the seeds allow no corrected p "
            f"(exact Mann-Whitney, ×3 Bonferroni) below {allow}. Each verdict is at "
            f"α = {ALPHA:g} on its own, not corrected across the claims.\n")


def robots_block(root: Path = ROOT) -> str:
    """Which verdicts hold on every servo setting: each setting's outcome against the paper's
    nine cells and the claims whose robust verdict is the same on every setting, from the
    report on the committed runs."""
    tables = root / "report" / "results" / "tables"
    outcomes = pd.read_csv(tables / "robot_outcomes.csv")
    by_setting = pd.read_csv(tables / "claims_by_setting.csv")
    robust = outcomes[outcomes["number"] == "robust"]
    settings = "; ".join(f"`{row['servo']}`: {row['outcome']} (cells off the paper's: "
                         f"{row['cells off']})" for row in robust.to_dict("records"))
    paired = pd.read_csv(tables / "robot_shared_seeds.csv")
    pairs = []
    for other, pair in paired[paired["number"] == "robust"].groupby("versus", sort=False):
        held = pair.set_index("servo")["cells holding ×1"]
        pairs.append(f"the study's {held.drop(other).iloc[0]} of 9 cells against `{other}`'s "
                     f"{held[other]} ({pair['runs a cell'].iloc[0]} runs a cell)")
    column = "on every setting (robust)"

    read = split_readings(by_setting[column]).assign(id=by_setting["id"])
    same_listed, depends_listed, open_listed = (
        "; ".join(f"`{claim.id}` ({claim.verdicts})"
                  for claim in read[read["reading"] == reading].itertuples()) or "none"
        for reading in (SAME, DEPENDS, OPEN))
    same, depends, open_ = reading_counts(by_setting[column]).values()
    return (f"Against the paper's nine champion cells (robust values): {settings}. On the "
            f"seeds both settings have run, without the study's fitted runs, cells holding ×1: "
            f"{'; '.join(pairs)}. Robust "
            f"verdicts the same on all {len(robust)} settings ({same} of {len(by_setting)} "
            f"claims): {same_listed}. Depending on the robot (holding on one setting, not on "
            f"another; {depends}): {depends_listed}. Not decided on every setting ({open_}; "
            f"a setting with fewer seeds decides less): {open_listed}.\n")


OUTCOME_ITEMS = {"run": "What was run", "verdicts": "Verdicts", "Table 2": "Table 2",
                 "floors": "Floors", "robot": "The robot"}
"""The answer's items the README's outcome gives, one line each, and their labels."""


def outcome_block(root: Path = ROOT) -> str:
    """The README's outcome: five lines of the answer the report on the committed runs opens
    with (``report/results/tables/answer.csv``), each linking to the report section behind it."""
    answer = pd.read_csv(root / "report" / "results" / "tables" / "answer.csv",
                         keep_default_na=False).set_index("item")
    lines = []
    for item, label in OUTCOME_ITEMS.items():
        row = answer.loc[item]
        link = f" ([report](report/results/index.html#{row['section']}))" if row["section"] else ""
        lines.append(f"- **{label}.** {row['text']}{link}")
    return "\n".join(lines) + "\n"


def untrained_block(root: Path = ROOT) -> str:
    """Each champion cell of the report on the committed runs against the untrained robot."""
    tables = root / "report" / "results" / "tables"
    cells = pd.read_csv(tables / "against_untrained.csv")
    still = pd.read_csv(tables / "baselines.csv").set_index("baseline").loc[[STILL]]
    if len(still) != 1:
        raise SystemExit(f"report/results has baselines on {len(still)} servo sets, not one")
    still = still.iloc[0]
    scores = ", ".join(f"{column.name} {number(still[column.metric])}"
                       for column in PERFORMANCE_COLUMNS)
    nearest = ", ".join(f"{column} {cell.loc[cell['margin_over_still'].idxmin(), 'group']}"
                        for column, cell in cells.groupby("column", sort=False))
    return (f"{markdown_table(cells)}\n\nThe robot that holds its "
            f"spawn pose ({still['servo']}) scores {scores}. {LEGEND}. Smallest margin per "
            f"reward: {nearest}.\n")


def runs_block(root: Path = ROOT) -> str:
    """One row per committed run: where it is, what it trained, its budget used, its recorded
    metrics, the robust value of the trained one and its marks (docs/methods.md §10.4), its
    training minutes, its physics flags and its commit."""
    results = root / "results"
    rows = []
    for path in sorted(results.glob(f"**/{SUMMARY}")):
        run = RunRecord.load(path.parent)
        metrics = run.metrics
        rows.append({
            "run": f"`{path.parent.relative_to(results)}`", "servo": run.servo,
            "trained on": run.reward, "condition": run.condition, "seed": run.seed,
            "used": f"{run.used:,} {run.budget_unit}",
            "stop": run.stop_reason, "R_s": metrics["speed"], "R_g": metrics["gym"],
            "R_k": metrics["kernels"],
            "robust (trained)": run.robust["metrics"][run.reward] if run.robust else None,
            "marks": ", ".join((run.robust or {}).get("marks", [])) or "–",
            "minutes": run.wall_time_s / 60,
            "physics flags": (", ".join(run.physics_checks["flags"]) or "–"
                              if run.physics_checks is not None else "unchecked"),
            "commit": run.git_commit[:7]})
    return markdown_table(pd.DataFrame(rows)) + "\n"


BLOCKS = {"cpgmlp calibration": calibration_block, "claims": claims_block,
          "robots": robots_block, "untrained": untrained_block, "outcome": outcome_block,
          "runs": runs_block}
"""Each generated block and what writes it."""

FILES = {"README.md": ("outcome",),
         "docs/results.md": ("cpgmlp calibration", "claims", "robots", "untrained"),
         "results/README.md": ("runs",)}
"""Each file with generated blocks (relative to the repository) and the blocks it holds."""


def main() -> None:
    made = {name: content() for name, content in BLOCKS.items()}
    for relative, names in FILES.items():
        path = ROOT / relative
        text = path.read_text()
        for name in names:
            pattern = block(name)
            if not pattern.search(text):
                raise SystemExit(f"{relative} has no <!-- {name} --> block")
            text = pattern.sub(lambda match, new=made[name]: match[1] + new + match[2], text)
        path.write_text(text)
        print(f"{relative}: {', '.join(names)} blocks updated")


if __name__ == "__main__":
    main()
