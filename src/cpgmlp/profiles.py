"""Named profiles: which quirks of the released code (docs/methods.md §8) and which servo set a
run uses."""

from __future__ import annotations

from dataclasses import dataclass

from cpgmlp.rewards import QUIRKS
from cpgmlp.robot import DEFAULT_SERVO, servo_set


@dataclass(frozen=True)
class Profile:
    """A named bundle of quirk switches and the servo constants set."""

    name: str
    quirks: tuple[str, ...]
    servo: str = DEFAULT_SERVO


PROFILES: dict[str, Profile] = {
    "paper": Profile("paper", quirks=QUIRKS),
    "corrected": Profile("corrected", quirks=()),
}


def profile(name: str, servo: str | None = None) -> Profile:
    """The named profile, optionally with another servo set; ``ValueError`` naming a bad name."""
    if name not in PROFILES:
        raise ValueError(f"unknown profile {name!r}; expected one of {', '.join(PROFILES)}")
    base = PROFILES[name]
    if servo is None:
        return base
    servo_set(servo)
    return Profile(base.name, base.quirks, servo)
