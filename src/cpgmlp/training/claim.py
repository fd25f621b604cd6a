"""The claim of the one process training a run folder, and the wait of a job for its holder.

While a process trains ``<run>``, it holds an exclusive ``flock`` on ``<run>.claim`` beside it
(:func:`claimed`), a file that names it; the kernel releases the lock when that process dies,
however it dies. A second training of the folder refuses (:class:`RunClaimedError`).

A workflow job of a run that another process trains (a workflow restarted while the jobs of
its killed predecessor go on, as on a cluster) waits for the holder instead
(``python -m cpgmlp.training.claim <run>``, :func:`wait_for_holder`): a failed job would have
Snakemake
remove its output, which is the folder the holder publishes. Once the holder has ended, the
job has nothing to do if the run is finished, and resumes it if not.
"""

from __future__ import annotations

import fcntl
import os
import platform
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import IO


class RunClaimedError(RuntimeError):
    """Another process trains the run folder."""


def claim_file(out: Path) -> Path:
    """The file whose ``flock`` claims the training of ``out``: ``<run>.claim`` beside it."""
    return out.with_name(out.name + ".claim")


def _named(handle: IO[str]) -> str:
    """The holder a claim file names, read from its start."""
    handle.seek(0)
    return handle.read().strip() or "another process"


def holder() -> str:
    """This process as a claim names it: process, host, SLURM job where there is one, start."""
    job = os.environ.get("SLURM_JOB_ID")
    return (f"process {os.getpid()} on {platform.node()}"
            f"{f' (SLURM job {job})' if job else ''} since "
            f"{time.strftime('%Y-%m-%d %H:%M:%S %Z')}")


@contextmanager
def claimed(out: Path) -> Iterator[None]:
    """Hold the exclusive claim on training ``out`` while inside; :class:`RunClaimedError`
    naming the holder if another process holds it. The claim file is removed on the way out,
    while still held, so that a later claim always locks the file in place."""
    path = claim_file(Path(out))
    path.parent.mkdir(parents=True, exist_ok=True)
    while True:
        handle = open(path, "a+")  # noqa: SIM115 (held open: it is the claim)
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            named = _named(handle)
            handle.close()
            raise RunClaimedError(f"run folder {str(out)!r} is being trained by {named}; "
                                  "it is not trained twice at once") from None
        if path.exists() and os.stat(path).st_ino == os.fstat(handle.fileno()).st_ino:
            break
        handle.close()  # a claim removed between open and lock: claim the file in place
    try:
        handle.truncate(0)
        handle.write(holder() + "\n")
        handle.flush()
        yield
    finally:
        path.unlink(missing_ok=True)
        handle.close()


def wait_for_holder(out: Path, announce: Callable[[str], None] = lambda named: None) -> str | None:
    """Block while another process holds the claim on training ``out``, calling ``announce``
    with its name first; returns that name, or ``None`` at once if nobody holds the claim.
    Nothing is created or changed."""
    try:
        handle = open(claim_file(Path(out)))  # noqa: SIM115 (closed below)
    except FileNotFoundError:
        return None
    with handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_SH | fcntl.LOCK_NB)
            return None
        except BlockingIOError:
            named = _named(handle)
        announce(named)
        fcntl.flock(handle, fcntl.LOCK_SH)  # released when the holder ends, however it ends
    return named


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m cpgmlp.training.claim <run>``: wait while another process trains ``<run>``."""
    args = sys.argv[1:] if argv is None else list(argv)
    if len(args) != 1:
        print("usage: python -m cpgmlp.training.claim <run folder>", file=sys.stderr)
        return 2
    run = args[0]

    def announce(named: str) -> None:
        print(f"cpgmlp: run folder {run!r} is being trained by {named}; waiting for it to end "
              "(a run folder is never trained twice at once)", file=sys.stderr, flush=True)

    if (named := wait_for_holder(Path(run), announce)) is not None:
        print(f"cpgmlp: {named} has ended; a finished run is kept, an unfinished one resumes",
              file=sys.stderr, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
