"""The quirks of the authors' released code (docs/methods.md §8): their names, what each does,
the named quirk sets that switch them on or off, and what is known but not replicated.

The rewards apply them (:class:`cpgmlp.simulation.rewards.StepRewardQuirks`), the environment
reports the
time limit by them (:func:`ends_as_terminal`), and every run records its quirk set.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

DESCRIPTIONS: dict[str, str] = {
    "gym-reward-stall": "In PPO training with R_g, each environment's reward stops updating after "
                        "its first episode: every later step returns the value of that first "
                        "episode's last step. This starves PPO of signal on R_g and likely "
                        "explains the paper's PPO/R_g value (−0.23).",
    "timeout-as-terminal": "The 10 s time limit is reported as `terminated`, not `truncated`, "
                           "so PPO does not bootstrap the value at the time limit.",
    "reward-lag": "The step reward returned for step k is the one computed for step k − 1; the "
                  "first step of an episode returns the value at rest (0 for speed and gym; for "
                  "kernels the kernels at zero velocity).",
}
"""What each quirk switch does, in the order of :data:`QUIRKS`."""
QUIRKS = tuple(DESCRIPTIONS)
"""Switches replicating the released code's behaviour."""

NOT_REPLICATED = (
    "The released monitors sampled 196 times instead of 200 (floating-point drift of the sampling "
    "clock; the last sample at 9.98 s), so for the same gait our R_g and R_k read about 2–2.5 % "
    "higher than the paper's, and fitted gait frequencies about 2.4 % lower.",
    "The released code read contact forces mid-step; we read them after the step "
    "(after mj_rnePostConstraint).",
    "pycma's seed 0 is time-based; the released code used it. Our seeds are 1–10, passed "
    "unchanged to pycma and to stable-baselines3.",
)
"""Known differences from the released code that no switch replicates."""


def check_quirks(names: Iterable[str]) -> tuple[str, ...]:
    """Return ``names`` as a tuple if every one is a quirk name, else raise ``ValueError``."""
    if isinstance(names, str):
        raise ValueError(f"quirks must be a collection of names, not the string {names!r}")
    names = tuple(names)
    for name in names:
        if name not in QUIRKS:
            raise ValueError(f"unknown quirk {name!r}; valid quirks: {', '.join(QUIRKS)}")
    return names


def ends_as_terminal(quirks: Iterable[str]) -> bool:
    """Whether the episode's time limit is reported as ``terminated`` (``timeout-as-terminal``)."""
    return "timeout-as-terminal" in check_quirks(quirks)


@dataclass(frozen=True)
class QuirkSet:
    """A named bundle of quirk switches."""

    name: str
    quirks: tuple[str, ...]


QUIRK_SETS: dict[str, QuirkSet] = {
    "paper": QuirkSet("paper", quirks=QUIRKS),
    "corrected": QuirkSet("corrected", quirks=()),
}
"""The quirk sets: every quirk on (the paper's numbers), every quirk off."""
DEFAULT_QUIRK_SET = "paper"
"""The quirk set a run trains with unless told otherwise: the released code's."""


def quirk_set(name: str) -> QuirkSet:
    """The named quirk set; ``ValueError`` naming a bad name."""
    if name not in QUIRK_SETS:
        raise ValueError(f"unknown quirk set {name!r}; expected one of {', '.join(QUIRK_SETS)}")
    return QUIRK_SETS[name]
