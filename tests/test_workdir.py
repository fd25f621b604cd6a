"""A working directory left locked by a workflow killed hard: recovered only when no other
workflow runs there (:mod:`cpgmlp.workdir`)."""

import subprocess
import sys

from cpgmlp.workdir import LIVENESS, SNAKEMAKE_LOCKS, recover_stale_locks, recovery_message


def stale_locks(directory):
    locks = directory / SNAKEMAKE_LOCKS
    locks.mkdir(parents=True)
    for name in ("0.input.lock", "0.output.lock"):
        (locks / name).write_text("data/runs/speed/cma-cpg-0/seed-1\n")
    return sorted(locks.glob("*.lock"))


def test_the_locks_of_a_killed_workflow_are_removed_when_no_other_runs(tmp_path):
    locks = stale_locks(tmp_path)
    assert recover_stale_locks(tmp_path) == locks
    assert not (tmp_path / SNAKEMAKE_LOCKS).exists()
    assert "removed 2 lock file(s)" in recovery_message(locks, tmp_path)


def test_the_locks_of_a_running_workflow_are_left_alone(tmp_path):
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys, time\n"
         "from cpgmlp.workdir import recover_stale_locks\n"
         f"recover_stale_locks({str(tmp_path)!r}); print('holding', flush=True); "
         "time.sleep(60)"], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "holding"
        locks = stale_locks(tmp_path)
        assert recover_stale_locks(tmp_path) == []
        assert sorted((tmp_path / SNAKEMAKE_LOCKS).glob("*.lock")) == locks
    finally:
        holder.kill()
        holder.wait()
    assert (tmp_path / LIVENESS).is_file()
