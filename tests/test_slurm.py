"""The SLURM profile (profiles/slurm) against a real SLURM: sbatch, a tiny workflow through
Snakemake's slurm executor, and a cancelled job that Snakemake retries.

The SLURM tests run if SLURM answers (``sinfo`` works), or with ``CPGMLP_SLURM=1``, which starts a
local single-node SLURM with ``scripts/local-slurm.sh`` (root, Debian) for the session and stops it
afterwards (unless it was already running). Otherwise they are skipped. About 1.5 minutes.

    CPGMLP_SLURM=1 .venv/bin/pytest tests/test_slurm.py
"""

import os
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SCRIPT = REPO / "scripts" / "local-slurm.sh"
PROFILE = REPO / "profiles" / "slurm"
STATE = Path(os.environ.get("LOCAL_SLURM_DIR", "/tmp/cpgmlp-slurm"))
DAEMONS = ("munged", "slurmctld", "slurmd")

# Options the tests add to the profile: the local SLURM has no accounting database (sacct cannot
# answer, squeue can: MinJobAge=600), and the first status poll comes after 2 s instead of 40 s.
FAST_POLLING = ["--slurm-status-command", "squeue",
                "--slurm-init-seconds-before-status-checks", "2", "--latency-wait", "5"]


def _sinfo_works(env):
    if shutil.which("sinfo") is None:
        return False, "sinfo is not installed"
    try:
        done = subprocess.run(["sinfo", "-h", "-o", "%P %a"], env=env, capture_output=True,
                              text=True, timeout=20, check=False)
    except subprocess.TimeoutExpired:
        return False, "sinfo timed out"
    if done.returncode != 0:
        return False, f"sinfo failed: {done.stderr.strip().splitlines()[-1:]}"
    return True, ""


def _recorded_pids():
    pids = {}
    for name in DAEMONS:
        file = STATE / f"{name}.pid"
        if file.is_file() and file.read_text().strip().isdigit():
            pids[name] = int(file.read_text().strip())
    return pids


def _alive(pid, name):
    try:
        return Path(f"/proc/{pid}/comm").read_text().strip() == name
    except OSError:
        return False


@pytest.fixture(scope="session")
def slurm_env():
    """The environment for SLURM clients; starts (and at the end stops) the local SLURM if
    CPGMLP_SLURM=1 and it is not already running."""
    env = dict(os.environ)
    started = False
    if os.environ.get("CPGMLP_SLURM") == "1":
        if not SCRIPT.is_file():
            pytest.fail(f"{SCRIPT} is missing")
        running = subprocess.run(["bash", str(SCRIPT), "status"], capture_output=True,
                                 check=False).returncode == 0
        done = subprocess.run(["bash", str(SCRIPT), "start"], capture_output=True, text=True,
                              check=False, timeout=900)
        if done.returncode != 0:
            pytest.fail(f"scripts/local-slurm.sh start failed:\n{done.stderr}")
        started = not running
        env["SLURM_CONF"] = str(STATE / "slurm.conf")
    elif "SLURM_CONF" not in env and _alive(_recorded_pids().get("slurmctld"), "slurmctld"):
        env["SLURM_CONF"] = str(STATE / "slurm.conf")  # a local SLURM started by hand
    ok, why = _sinfo_works(env)
    if not ok:
        pytest.skip(f"no SLURM ({why}); set CPGMLP_SLURM=1 to start a local one with "
                    "scripts/local-slurm.sh (needs root and Debian's slurm-wlm)")
    yield env
    if started:
        pids = _recorded_pids()
        done = subprocess.run(["bash", str(SCRIPT), "stop"], capture_output=True, text=True,
                              check=False, timeout=120)
        assert done.returncode == 0, done.stderr
        left = {name: pid for name, pid in pids.items() if _alive(pid, name)}
        assert not left, f"daemons still running after stop: {left}"


def snakemake(workdir, *args, env):
    """The snakemake command line for a workflow in ``workdir`` with the SLURM profile."""
    return ([sys.executable, "-m", "snakemake", "--profile", str(PROFILE),
             "--directory", str(workdir), "--snakefile", str(workdir / "Snakefile"),
             "--jobs", "2", *FAST_POLLING, *args], env)


def interrupt(process):
    """Stop Snakemake the way Ctrl-C does, so that it cancels the SLURM jobs it submitted."""
    if process.poll() is None:
        process.send_signal(signal.SIGINT)
        try:
            process.wait(timeout=60)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()


def wait_or_interrupt(process, timeout):
    """Snakemake's exit status; past the timeout, interrupt it and fail."""
    try:
        return process.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        interrupt(process)
        pytest.fail(f"snakemake did not finish within {timeout} s (busy cluster?)")


def run_snakemake(workdir, *args, env, timeout=300):
    command, env = snakemake(workdir, *args, env=env)
    with open(workdir / "snakemake.log", "w") as log:
        process = subprocess.Popen(command, env=env, stdout=log, stderr=subprocess.STDOUT)
        returncode = wait_or_interrupt(process, timeout)
    output = (workdir / "snakemake.log").read_text()
    assert returncode == 0, output[-5000:]
    return output


def test_profile_resources_dry_run(tmp_path):
    """The profile parses and gives every job mem_mb, runtime and cpus_per_task = threads (no
    SLURM needed: a dry run)."""
    (tmp_path / "Snakefile").write_text(textwrap.dedent("""
        rule all:
            input: "out.txt"

        rule work:
            output: "out.txt"
            threads: 3
            shell: "touch {output}"
    """))
    done = subprocess.run([sys.executable, "-m", "snakemake", "--profile", str(PROFILE), "-n",
                           "--directory", str(tmp_path), "--snakefile",
                           str(tmp_path / "Snakefile"), "--cores", "4"],
                          capture_output=True, text=True, timeout=120, check=False)
    assert done.returncode == 0, done.stderr[-3000:]
    work = done.stdout.split("rule work:")[1].split("\n\n")[0]
    assert "mem_mb=2000" in work and "runtime=30" in work and "cpus_per_task=3" in work, work


def test_sbatch_runs(slurm_env, tmp_path):
    out = tmp_path / "hostname.out"
    name = f"cpgmlp-test-{os.getpid()}"
    try:
        done = subprocess.run(["sbatch", "--wait", "--parsable", "--job-name", name,
                               "--output", str(out), "--time", "2", "--mem", "100",
                               "--wrap", "hostname"],
                              env=slurm_env, capture_output=True, text=True, timeout=300,
                              check=False)
    finally:
        subprocess.run(["scancel", "--name", name], env=slurm_env, check=False, timeout=30)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().split(";")[0].isdigit(), done.stdout
    assert out.read_text().strip(), "the job wrote no hostname"


def test_tiny_workflow_completes_via_slurm(slurm_env, tmp_path):
    (tmp_path / "Snakefile").write_text(textwrap.dedent("""
        rule all:
            input: "b.txt"

        rule a:
            output: "a.txt"
            shell: "echo $SLURM_JOB_ID > {output}"

        rule b:
            input: "a.txt"
            output: "b.txt"
            shell: "cat {input} > {output}; echo $SLURM_JOB_ID >> {output}"
    """))
    run_snakemake(tmp_path, env=slurm_env)
    job_ids = (tmp_path / "b.txt").read_text().split()
    # Both rules ran as SLURM jobs, two different ones.
    assert len(job_ids) == 2 and all(j.isdigit() for j in job_ids), job_ids
    assert job_ids[0] != job_ids[1]


def test_cancelled_job_is_retried(slurm_env, tmp_path):
    """scancel a running job: Snakemake (--retries 1) submits it again and the workflow
    completes."""
    (tmp_path / "Snakefile").write_text(textwrap.dedent("""
        rule all:
            input: "slow.txt"

        rule slow:
            output: "slow.txt"
            resources:
                runtime=5,
                try_number=lambda wildcards, attempt: attempt,
                pause=lambda wildcards, attempt: 120 if attempt == 1 else 1,
            shell:
                "echo $SLURM_JOB_ID > started-{resources.try_number}; "
                "sleep {resources.pause}; "
                "echo {resources.try_number} $SLURM_JOB_ID > {output}"
    """))
    command, env = snakemake(tmp_path, "--retries", "1", env=slurm_env)
    with open(tmp_path / "snakemake.log", "w") as log:
        process = subprocess.Popen(command, env=env, stdout=log, stderr=subprocess.STDOUT)
        started = tmp_path / "started-1"
        deadline = time.monotonic() + 240
        while not (started.is_file() and started.read_text().strip()):
            if process.poll() is not None or time.monotonic() > deadline:
                interrupt(process)
                pytest.fail("the first attempt did not start within 240 s:\n"
                            + (tmp_path / "snakemake.log").read_text()[-3000:])
            time.sleep(0.5)
        first = started.read_text().strip()
        subprocess.run(["scancel", first], env=env, check=True, timeout=30)
        returncode = wait_or_interrupt(process, 300)
    output = (tmp_path / "snakemake.log").read_text()
    assert returncode == 0, output[-5000:]
    attempt, second = (tmp_path / "slow.txt").read_text().split()
    assert attempt == "2" and second != first, (attempt, first, second)
    assert "CANCELLED" in output


def test_local_slurm_start_is_idempotent(slurm_env):
    """A second `start` keeps the running daemons (only for the local SLURM of the script)."""
    before = _recorded_pids()
    if not all(_alive(pid, name) for name, pid in before.items()) or len(before) < 3:
        pytest.skip("SLURM is not the one of scripts/local-slurm.sh")
    done = subprocess.run(["bash", str(SCRIPT), "start"], capture_output=True, text=True,
                          check=False, timeout=120)
    assert done.returncode == 0, done.stderr
    assert _recorded_pids() == before
    assert f"export SLURM_CONF={STATE / 'slurm.conf'}" in done.stdout
    status = subprocess.run(["bash", str(SCRIPT), "status"], capture_output=True, text=True,
                            check=False, timeout=60)
    assert status.returncode == 0 and "idle" in status.stdout, status.stdout
