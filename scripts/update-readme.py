"""Fill the README's generated blocks from the committed runs and their report: between
``<!-- cpgmlp calibration -->`` and ``<!-- end cpgmlp calibration -->``, what ``cpgmlp
calibration`` prints; between ``<!-- claims -->`` and ``<!-- end claims -->``, the verdicts of
``report/results/tables/claims.csv``.

    .venv/bin/python scripts/update-readme.py

``tests/test_results.py`` checks that the README holds what this writes.
"""

from __future__ import annotations

import re
from pathlib import Path

import pandas as pd

from cpgmlp.analysis.calibration import load_calibration_runs, markdown

ROOT = Path(__file__).resolve().parents[1]
def block(name: str) -> re.Pattern[str]:
    """The README block ``<!-- name -->`` … ``<!-- end name -->``."""
    return re.compile(rf"(<!-- {name} -->\n).*?(<!-- end {name} -->)", re.S)


def calibration_block(root: Path = ROOT) -> str:
    """The identification on ``results/calibration``."""
    return markdown(load_calibration_runs(root / "results" / "calibration")) + "\n"


def claims_block(root: Path = ROOT) -> str:
    """Each claim's verdict in the report on the committed runs, with and without the
    physics-flagged runs."""
    claims = pd.read_csv(root / "report" / "results" / "tables" / "claims.csv")
    table = claims[["id", "section", "verdict", "verdict without flagged runs"]]
    counts = ", ".join(f"{n} {verdict}" for verdict, n in claims["verdict"].value_counts().items())
    return f"{table.to_markdown(index=False)}\n\nIn all: {counts}.\n"


BLOCKS = {"cpgmlp calibration": calibration_block, "claims": claims_block}
"""Each generated block of the README and what writes it."""


def main() -> None:
    readme = ROOT / "README.md"
    text = readme.read_text()
    for name, content in BLOCKS.items():
        pattern = block(name)
        if not pattern.search(text):
            raise SystemExit(f"README.md has no <!-- {name} --> block")
        made = content()
        text = pattern.sub(lambda match, made=made: match[1] + made + match[2], text)
    readme.write_text(text)
    print(f"README.md: {', '.join(BLOCKS)} blocks updated")


if __name__ == "__main__":
    main()
