"""The claim on a run folder (cpgmlp.training.claim): a job waits for the holder, which it names,
and goes
on when the holder ends, however it ends."""

import signal
import subprocess
import sys
import textwrap
import time

from cpgmlp.training import claim

WAIT = [sys.executable, "-m", "cpgmlp.training.claim"]


def test_nobody_to_wait_for_returns_at_once_and_creates_nothing(tmp_path):
    out = tmp_path / "run"
    assert claim.wait_for_holder(out) is None
    assert not claim.claim_file(out).exists() and not out.exists()
    with claim.claimed(out):
        pass
    assert not claim.claim_file(out).exists()
    assert claim.wait_for_holder(out) is None


def test_a_job_waits_for_the_holder_and_names_it(tmp_path):
    out = tmp_path / "run"
    with claim.claimed(out):
        named = claim.claim_file(out).read_text().strip()
        waiter = subprocess.Popen([*WAIT, str(out)], stderr=subprocess.PIPE, text=True)
        first = waiter.stderr.readline()  # said before the job blocks (or as it ends)
        time.sleep(0.5)
        assert waiter.poll() is None, "the job did not wait for the holder"
    _, rest = waiter.communicate(timeout=60)
    assert waiter.returncode == 0
    (second,) = rest.strip().splitlines()
    assert f"run folder {str(out)!r} is being trained by {named}; waiting" in first
    assert named in second and "has ended" in second


def test_a_holder_killed_hard_ends_the_wait(tmp_path):
    out = tmp_path / "run"
    hold = textwrap.dedent(f"""
        import time
        from pathlib import Path
        from cpgmlp.training.claim import claimed
        with claimed(Path({str(out)!r})):
            print("held", flush=True)
            time.sleep(600)
    """)
    holder = subprocess.Popen([sys.executable, "-c", hold], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        announced = []
        waiter = subprocess.Popen([*WAIT, str(out)], stderr=subprocess.PIPE, text=True)
        first = waiter.stderr.readline()  # said before the job blocks (or as it ends)
        time.sleep(0.5)
        assert waiter.poll() is None
    finally:
        holder.send_signal(signal.SIGKILL)
        holder.wait()
    waiter.communicate(timeout=60)
    assert waiter.returncode == 0 and f"is being trained by process {holder.pid} on " in first
    assert claim.claim_file(out).is_file()  # left by the killed holder, released by the kernel
    assert claim.wait_for_holder(out, announced.append) is None and not announced


def test_a_bad_command_line_is_a_usage_error(tmp_path):
    done = subprocess.run(WAIT, capture_output=True, text=True, check=False)
    assert done.returncode == 2
    assert "usage: python -m cpgmlp.training.claim <run folder>" in done.stderr
