"""The gait files of a run and the table that lists them (``gaits/gaits.csv``): written by the
gaits rule (:mod:`cpgmlp.evaluation.gait_media`), read by the report."""

GAIT_MEDIA = ("video", "filmstrip", "feet")
"""The gait files of a run: its video, its filmstrip and its feet figure."""
REPORT_MEDIA = (*GAIT_MEDIA, "poster")
"""The gait files of a report's run (``gaits/``): :data:`GAIT_MEDIA` and the video's poster."""
GAIT_COLUMNS = ("reward", "group", "arch", "seed", "value", "robust", "flags", "marks", "run",
                *REPORT_MEDIA)
"""``gaits/gaits.csv``: per (reward, group) the run shown
(:func:`cpgmlp.evaluation.gait_media.watched_runs`), its recorded and robust values, its physics
flags and robust marks (``;``-joined, empty if none) and its gait files (names in the folder)."""
