"""The report: its declared artefacts, its sections and the page (reads files only)."""
