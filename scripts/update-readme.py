"""Fill the README's generated blocks from the committed runs: between ``<!-- cpgmlp calibration
-->`` and ``<!-- end cpgmlp calibration -->``, what ``cpgmlp calibration`` prints.

    .venv/bin/python scripts/update-readme.py

``tests/test_results.py`` checks that the README holds what this writes.
"""

from __future__ import annotations

import re
from pathlib import Path

from cpgmlp.analysis.calibration import load_calibration_runs, markdown

ROOT = Path(__file__).resolve().parents[1]
BLOCK = re.compile(r"(<!-- cpgmlp calibration -->\n).*?(<!-- end cpgmlp calibration -->)", re.S)


def calibration_block(root: Path = ROOT) -> str:
    """The block's content: the identification on ``results/calibration``."""
    return markdown(load_calibration_runs(root / "results" / "calibration")) + "\n"


def main() -> None:
    readme = ROOT / "README.md"
    text = readme.read_text()
    if not BLOCK.search(text):
        raise SystemExit("README.md has no <!-- cpgmlp calibration --> block")
    block = calibration_block()
    readme.write_text(BLOCK.sub(lambda match: match[1] + block + match[2], text))
    print("README.md: calibration block updated")


if __name__ == "__main__":
    main()
