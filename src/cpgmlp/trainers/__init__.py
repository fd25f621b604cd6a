"""Trainers: CMA-ES (pycma) and PPO (stable-baselines3), one run each (paper, Section 2.3).

Each trainer is one module defining a :class:`~cpgmlp.trainers.base.Trainer` as ``TRAINER``;
:func:`get` imports it on first use (PPO imports torch).
"""

from __future__ import annotations

import importlib

from cpgmlp.trainers.base import MissingChampionError, Trainer

_MODULES = {"cma": "cpgmlp.trainers.cma", "ppo": "cpgmlp.trainers.ppo"}
TRAINERS = tuple(_MODULES)
"""Trainer names: CMA-ES (pycma) and PPO (stable-baselines3)."""


def get(name: str) -> Trainer:
    """The trainer called ``name``; ``ValueError`` naming it if there is none."""
    if name not in _MODULES:
        raise ValueError(f"unknown trainer {name!r}; valid trainers: {', '.join(TRAINERS)}")
    return importlib.import_module(_MODULES[name]).TRAINER


__all__ = ["TRAINERS", "MissingChampionError", "Trainer", "get"]
