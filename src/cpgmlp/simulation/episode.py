"""Episode timing and the episode record every reward and analysis reads (docs/methods.md §2).

A record holds ``n + 1`` rows: row 0 is the reset state, row ``k`` the state read after control
step ``k``. ``action[0]`` is zero (the action "before" the episode), ``action[k]`` the clipped
action applied during step ``k``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cpgmlp.robot.parts import PHYSICS_TIMESTEP

SUBSTEPS = 25
"""Physics steps per control step (20 Hz control)."""
CONTROL_PERIOD = PHYSICS_TIMESTEP * SUBSTEPS
"""Seconds per control step: 0.05."""
EPISODE_STEPS = 200
"""Control steps per episode."""
EPISODE_DURATION = EPISODE_STEPS * CONTROL_PERIOD
"""Seconds per episode: 10."""
NUM_HINGES = 8
FEET = ("front", "left", "back", "right")


@dataclass(frozen=True)
class EpisodeRecord:
    """Per-control-step samples of one episode (or of one transition: two rows).

    Attributes:
        time: ``(n+1,)`` seconds, ``0.05 k``.
        core_pos: ``(n+1, 3)`` world position of the core body's origin.
        action: ``(n+1, 8)`` applied actions in [-1, 1]; row 0 is zero.
        contact: ``(n+1,)`` contact term F = sum of clip(cfrc_ext, -1, 1)^2 over all bodies, or
            None when the episode was recorded without it (only R_g reads it, and refuses None).
        feet: ``(n+1, 4, 3)`` world positions of the foot points, in ``FEET`` order.
    """

    time: np.ndarray
    core_pos: np.ndarray
    action: np.ndarray
    contact: np.ndarray | None
    feet: np.ndarray

    def __post_init__(self) -> None:
        rows = len(self.time)
        expected = {
            "core_pos": (rows, 3),
            "action": (rows, NUM_HINGES),
            "contact": (rows,),
            "feet": (rows, len(FEET), 3),
        }
        if self.contact is None:
            del expected["contact"]
        for name, shape in expected.items():
            actual = np.shape(getattr(self, name))
            if actual != shape:
                raise ValueError(f"EpisodeRecord.{name} has shape {actual}, expected {shape}")

    @property
    def steps(self) -> int:
        """Number of control steps (rows minus the reset row)."""
        return len(self.time) - 1

    @property
    def duration(self) -> float:
        """Seconds covered by the record."""
        return self.steps * CONTROL_PERIOD

    def rows(self, start: int, stop: int) -> EpisodeRecord:
        """The sub-record of rows ``start`` to ``stop - 1``."""
        return EpisodeRecord(
            self.time[start:stop],
            self.core_pos[start:stop],
            self.action[start:stop],
            None if self.contact is None else self.contact[start:stop],
            self.feet[start:stop],
        )
