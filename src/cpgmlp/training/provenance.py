"""What a run was made with: package versions, the source tree's commit, host, CPU and BLAS."""

from __future__ import annotations

import platform
import subprocess
import sys
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

from cpgmlp.training import dispatch

PACKAGES = ("cpgmlp", "numpy", "scipy", "mujoco", "gymnasium", "cma", "stable-baselines3", "torch")


def versions() -> dict[str, str]:
    """Installed versions of the packages a result depends on, and Python's."""
    found = {"python": platform.python_version()}
    for package in PACKAGES:
        try:
            found[package] = metadata.version(package)
        except metadata.PackageNotFoundError:
            found[package] = "not installed"
    return found


SOURCE_PATHS = ("src", "notebooks", "rules", "Snakefile", "config", "pyproject.toml",
                "environment.lock")
"""What a result depends on in the checkout; a change there, untracked files included, makes
the commit ``-dirty``."""


def git_commit() -> str | None:
    """The source tree's commit, with ``-dirty`` if a file of :data:`SOURCE_PATHS` is modified
    or untracked; None outside a checkout."""
    here = Path(__file__).resolve().parent
    try:
        top = subprocess.run(["git", "rev-parse", "--show-toplevel"], cwd=here,
                             capture_output=True, text=True, check=True).stdout.strip()
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=top, capture_output=True,
                                text=True, check=True).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=all", "--", *SOURCE_PATHS],
            cwd=top, capture_output=True, text=True, check=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return None
    return commit + ("-dirty" if dirty else "")


def cpu_model() -> str:
    """The CPU's model name (from /proc/cpuinfo on Linux), else what ``platform`` knows."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def blas() -> str:
    """numpy's BLAS library and version."""
    info = np.show_config(mode="dicts")["Build Dependencies"]["blas"]
    return f"{info.get('name', '?')} {info.get('version', '?')}"


def current(wall_time: float, attempts: int = 1, command: str | None = None) -> dict[str, Any]:
    """Where, when and with what this process made a run; ``wall_time`` sums its
    ``attempts``, ``command`` is what made it (default: this process's command line)."""
    return {
        "wall_time_s": wall_time,
        "attempts": attempts,
        "versions": versions(),
        "git_commit": git_commit(),
        "host": platform.node(),
        "cpu": cpu_model(),
        "blas": blas(),
        "dispatch": dispatch.active(),
        "command": command or " ".join([Path(sys.argv[0]).name, *sys.argv[1:]]),
    }
