"""``python -m cpgmlp.report REPORT_DIR``: check that a rendered report is complete."""

import sys

from cpgmlp.report.page import main

sys.exit(main())
