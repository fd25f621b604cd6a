"""Print the Markdown table of results/README.md: one row per summary.json under results/.

    .venv/bin/python scripts/results-table.py [RESULTS_DIR]
"""

from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd

from cpgmlp.run_folder import SUMMARY, read_summary, used


def rows(root: Path) -> list[dict[str, object]]:
    table = []
    for path in sorted(root.glob(f"**/{SUMMARY}")):
        summary = read_summary(path.parent)
        metrics = summary["metrics"]
        table.append({
            "run": f"`{path.parent.relative_to(root)}`", "servo": summary["servo"],
            "trained on": summary["reward"], "condition": summary["condition"],
            "seed": summary["seed"],
            "used": f'{used(summary):,} {summary["budget_unit"]}',
            "stop": summary["stop_reason"], "R_s": f"{metrics['speed']:.3f}",
            "R_g": f"{metrics['gym']:.2f}", "R_k": f"{metrics['kernels']:.2f}",
            "minutes": round(summary["wall_time_s"] / 60),
            "physics flags": ", ".join(summary["physics_checks"]["flags"]) or "–",
            "commit": str(summary["git_commit"])[:7]})
    return table


def main() -> None:
    root = Path(sys.argv[1] if len(sys.argv) > 1 else "results")
    print(pd.DataFrame(rows(root)).to_markdown(index=False))


if __name__ == "__main__":
    main()
