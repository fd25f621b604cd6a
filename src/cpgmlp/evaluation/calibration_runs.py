"""The servo identification's runs (docs/methods.md §11): loading them from their folders, and
replaying each champion on every documented servo set. The statistics on the loaded run table
are :mod:`cpgmlp.analysis.calibration`'s; the replay simulates, so it lives here, beside the
champions' other replays (:mod:`cpgmlp.evaluation.champion`)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from cpgmlp.analysis.aggregate import collect_runs
from cpgmlp.analysis.calibration import setting_order
from cpgmlp.analysis.labels import paper_label
from cpgmlp.evaluation.champion import replay
from cpgmlp.robot import SERVO_SETS
from cpgmlp.simulation.rewards import episodic
from cpgmlp.training.run_folder import SUMMARY, RunRecord

TRANSFER_SETS = tuple(sorted(SERVO_SETS, key=setting_order))
"""Every documented servo set (:data:`cpgmlp.robot.SERVO_SETS`), in the identification's order:
the sets each calibration champion is replayed on by :func:`transfer`."""


def load_calibration_runs(root: str | Path) -> pd.DataFrame:
    """The run table of every servo setting's calibration runs under ``root``
    (``<root>/<setting>/runs/...``), one row per finished run."""
    folders = sorted(path.parent for path in Path(root).glob(f"*/runs/*/*/seed-*/{SUMMARY}"))
    if not folders:
        raise ValueError(f"no finished calibration runs under {str(root)!r}")
    return collect_runs(folders)


def transfer(runs: pd.DataFrame, servos: tuple[str, ...] = TRANSFER_SETS) -> pd.DataFrame:
    """Each calibration champion's final episode replayed on every setting of ``servos``: per
    (setting trained on, group, architecture, reward trained on), the median over seeds of
    the trained reward's value on each setting (column ``on <setting>``). A gait that holds only
    on the physics it was trained on points to that physics, not to the controller."""
    rows = []
    keys = ["servo", "group", "arch", "reward"]
    for (servo, group, arch, reward), chosen in runs.groupby(keys, sort=False):
        row = {"trained with": servo, "group": group, "arch": paper_label(arch),
               "trained on": reward, "n": len(chosen)}
        records = [RunRecord.load(run) for run in chosen["run"]]
        for other in servos:
            values = [episodic(reward, replay(record, other)) for record in records]
            row[f"on {other}"] = float(np.median(values))
        rows.append(row)
    table = pd.DataFrame(rows)
    order = table["trained with"].map(setting_order)
    return table.assign(_order=order).sort_values(["_order", "group", "trained on"]).drop(
        columns="_order").reset_index(drop=True)
