"""Test set-up shared by every module."""

import contextlib
import itertools
import os
import re
import signal
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import NamedTuple

# One thread per test process for torch, OpenMP and BLAS, as the workflow gives each training
# job: pytest-xdist already runs a process per core, and more threads than cores make SB3's
# small networks many times slower (set before torch or numpy load; subprocesses inherit it).
for _variable in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

import pytest  # noqa: E402

import cpgmlp  # noqa: E402, F401  (chooses MuJoCo's GL backend before any test imports MuJoCo)


class Interruptions:
    """Stops a training partway with ``KeyboardInterrupt`` (Ctrl-C), until :meth:`off` (or the
    test's end)."""

    def __init__(self) -> None:
        self._patches = pytest.MonkeyPatch()

    def at_evaluation(self, n: int) -> None:
        """At CMA-ES's ``n``-th evaluation of a population."""
        from cpgmlp.training.trainers import cma

        evaluate = cma.evaluate_genomes
        calls = itertools.count(1)

        def evaluate_or_stop(*args, **kwargs):
            if next(calls) == n:
                raise KeyboardInterrupt
            return evaluate(*args, **kwargs)

        self._patches.setattr(cma, "evaluate_genomes", evaluate_or_stop)

    def after_first_checkpoint(self, recorder: type) -> None:
        """Right after the first checkpoint of a PPO curve recorder class."""
        record = recorder._record_if_due

        def record_then_stop(callback) -> None:
            record(callback)
            if callback.curve:
                raise KeyboardInterrupt

        self._patches.setattr(recorder, "_record_if_due", record_then_stop)

    def off(self) -> None:
        """Train normally again."""
        self._patches.undo()


@pytest.fixture
def interrupt() -> Iterator[Interruptions]:
    interruptions = Interruptions()
    yield interruptions
    interruptions.off()


class Holder(NamedTuple):
    """The process a run's claim file names."""

    pid: int
    claim: str


@contextlib.contextmanager
def _paused_holder(claim: Path) -> Iterator[Holder]:
    text = claim.read_text().strip()
    match = re.match(r"process (\d+) on ", text)
    assert match, f"{claim} names no process: {text!r}"
    holder = Holder(int(match.group(1)), text)
    os.kill(holder.pid, signal.SIGSTOP)
    try:
        yield holder
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.kill(holder.pid, signal.SIGCONT)


@pytest.fixture
def paused_holder() -> Callable[[Path], contextlib.AbstractContextManager[Holder]]:
    """``with paused_holder(claim) as holder:`` the process training a run, as the run's claim
    file names it (a process of this machine), stopped (SIGSTOP) inside and continued on the
    way out: it keeps its claim and cannot finish the run meanwhile."""
    return _paused_holder
