"""A working directory that a workflow killed hard leaves locked, recovered by the next start.

Snakemake locks the files a workflow will write with lock files under ``.snakemake/locks/``
and removes them when it ends. A workflow killed hard (SIGKILL, a lost login session, a power
loss) cannot, and the next start then stops until ``snakemake --unlock``. cpgmlp's workflows
also hold an ``fcntl.flock`` on :data:`LIVENESS` for as long as their main process lives; the
kernel releases it when that process dies, however it dies. A start that can take it
exclusively has proved that no other cpgmlp workflow runs in the directory, so every Snakemake
lock it finds is stale: it removes them (what ``--unlock`` does), says so in one line, and
then holds the lock shared like every running workflow. A start that cannot take it leaves the
locks to Snakemake, which refuses only a workflow whose files overlap a running one's.
"""

from __future__ import annotations

import fcntl
import os
import shutil
from pathlib import Path
from typing import IO

LIVENESS = Path(".snakemake") / "cpgmlp-workflows.flock"
"""The file every running workflow's main process holds a shared ``flock`` on."""
SNAKEMAKE_LOCKS = Path(".snakemake") / "locks"
"""Where Snakemake keeps its lock files."""

_held: list[IO[str]] = []
"""The open liveness file of this process (its lock lasts as long as the file is open)."""


def recover_stale_locks(directory: str | Path = ".") -> list[Path]:
    """Hold this process's share of ``directory``'s :data:`LIVENESS` lock; if no other
    workflow held it, remove the Snakemake locks left by a killed one first. Returns the
    lock files removed (empty if none, or if another workflow runs in ``directory``)."""
    directory = Path(directory)
    (directory / LIVENESS).parent.mkdir(parents=True, exist_ok=True)
    handle = open(directory / LIVENESS, "a")  # noqa: SIM115 (held open: it is the lock)
    removed: list[Path] = []
    try:
        fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        pass  # another workflow is alive: its locks are not stale
    else:
        locks = directory / SNAKEMAKE_LOCKS
        removed = sorted(locks.glob("*.lock")) if locks.is_dir() else []
        if removed:
            shutil.rmtree(locks)
    fcntl.flock(handle, fcntl.LOCK_SH)
    _held.append(handle)
    return removed


def recovery_message(removed: list[Path], directory: str | Path = ".") -> str:
    """The one line a start prints when it removed a killed workflow's locks."""
    where = os.path.abspath(directory)
    return (f"cpgmlp: removed {len(removed)} lock file(s) left in {where} by a workflow that was "
            "killed (no other workflow runs there); its finished runs are kept and its "
            "interrupted runs resume")
