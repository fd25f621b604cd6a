"""The SLURM profile (profiles/slurm) against a real SLURM: sbatch, a tiny workflow through
Snakemake's slurm executor, and a cancelled job that Snakemake retries.

The SLURM tests run if SLURM answers (``sinfo`` works), or with ``CPGMLP_SLURM=1``, which starts a
local single-node SLURM with ``scripts/local-slurm.sh`` (root, Debian) for the session and stops it
afterwards (unless it was already running). Otherwise they are skipped. About 1.5 minutes.

    CPGMLP_SLURM=1 .venv/bin/pytest tests/test_slurm.py
"""

import contextlib
import json
import os
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
import yaml

from cpgmlp.training.configs import load_config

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


def tiny_study(folder: Path, budget: int) -> Path:
    """A config of one CMA-ES run of ``budget`` evaluations writing into ``folder``."""
    smoke = load_config(REPO / "config" / "smoke.yaml")
    config = {**smoke, "name": "tiny", "rewards": ["speed"], "conditions": ["cma-cpg-0"],
              "seeds": [1], "budgets": {**smoke["budgets"], "cma": budget},
              "data_root": str(folder / "data"), "report_root": str(folder / "report")}
    path = folder / "tiny.yaml"
    path.write_text(yaml.safe_dump(config))
    return path


def study_command(folder: Path, config: Path) -> list[str]:
    return [sys.executable, "-m", "snakemake", "--profile", str(PROFILE), "--directory",
            str(folder), "--snakefile", str(REPO / "Snakefile"), "--configfile", str(config),
            "--jobs", "2", *FAST_POLLING, "runs"]


def wait_until(condition, timeout: float, what: str) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            pytest.fail(f"timed out after {timeout} s waiting for {what}")
        time.sleep(0.5)


def _read(path: Path) -> str:
    return path.read_text() if path.is_file() else ""


def squeue_names(env) -> list[str]:
    done = subprocess.run(["squeue", "-h", "-o", "%j"], env=env, capture_output=True,
                          text=True, timeout=30, check=False)
    return done.stdout.split()


CHECKPOINTED_BUDGET = 120
"""Evaluations of a CMA/CPG c0 run (population 10) that checkpoints once before it ends: at
generation 10 of 12."""


@pytest.mark.slow  # ~1.5 minutes: one run trained through SLURM, a reference run, three starts
def test_a_killed_workflow_neither_duplicates_nor_loses_its_running_job(slurm_env, tmp_path,
                                                                        paused_holder):
    """SIGKILL of the main snakemake while its SLURM job trains: the job goes on; the restarted
    workflow's job of the same run waits for the holder (one line naming it) and touches none
    of its files; the holder finishes the run with an uninterrupted run's metrics, its own log
    and notebook; the waiting job then succeeds with nothing to do, and so does the next start."""
    budget = CHECKPOINTED_BUDGET
    config = tiny_study(tmp_path, budget=budget)
    command = study_command(tmp_path, config)
    run = tmp_path / "data" / "runs" / "speed" / "cma-cpg-0" / "seed-1"
    claim = run.with_name("seed-1.claim")
    # Paused from its first checkpoint until the new job has seen it, the holder cannot finish
    # the run before.
    with contextlib.ExitStack() as paused:
        with open(tmp_path / "first.log", "w") as log:
            main = subprocess.Popen(command, env=slurm_env, stdout=log,
                                    stderr=subprocess.STDOUT, start_new_session=True)
            try:
                wait_until(lambda: (run.with_name("seed-1.partial") / "checkpoint.pkl").is_file()
                           and "SLURM job" in _read(claim),
                           300, "the run in training in a SLURM job")
                holder = paused.enter_context(paused_holder(claim))
            finally:
                os.killpg(main.pid, signal.SIGKILL)
                main.wait(60)
        assert not run.exists(), "the holder finished before it was paused: raise the budget"
        with open(tmp_path / "second.log", "w") as second_log:
            second = subprocess.Popen([*command, "--slurm-keep-successful-logs"], env=slurm_env,
                                      stdout=second_log, stderr=subprocess.STDOUT)
        job_logs = tmp_path / ".snakemake" / "slurm_logs"
        waiting = f"is being trained by {holder.claim}; waiting for it to end"
        wait_until(lambda: any(waiting in _read(path) for path in job_logs.rglob("*.log")),
                   300, "the new job waiting for the holder")
    reference = tmp_path / "reference"
    uninterrupted = subprocess.Popen(
        [str(Path(sys.executable).with_name("cpgmlp")), "train", "--reward", "speed",
         "--trainer", "cma", "--arch", "cpg-0", "--seed", "1", "--budget", str(budget),
         "--servo", yaml.safe_load(config.read_text())["servo"], "--out", str(reference)],
        env=slurm_env, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    assert second.wait(600) == 0, _read(tmp_path / "second.log")[-3000:]
    wait_until(lambda: (run / "summary.json").is_file() and (run / "train.ipynb").is_file(),
               600, "the holder to finish the run")
    wait_until(lambda: not squeue_names(slurm_env), 120, "an empty queue")

    assert uninterrupted.wait(600) == 0
    summary = json.loads((run / "summary.json").read_text())
    expected = json.loads((reference / "summary.json").read_text())
    assert summary["metrics"] == expected["metrics"]
    assert "is being trained by" not in (run / "train.log").read_text()
    assert "training cma-cpg-0 on speed" in (run / "train.log").read_text()
    assert "is being trained by" not in (run / "train.ipynb").read_text()
    assert not list(run.parent.glob("seed-1.train.*ipynb"))
    stamp = {path.name: path.stat().st_mtime_ns for path in run.iterdir()}

    third = subprocess.run(command, env=slurm_env, capture_output=True, text=True,
                           check=False, timeout=600)
    assert third.returncode == 0, third.stderr[-3000:]
    assert {path.name: path.stat().st_mtime_ns for path in run.iterdir()} == stamp


@pytest.mark.slow  # ~2 minutes: one run trained through SLURM, two starts
def test_a_run_finished_while_the_workflow_was_dead_is_kept(slurm_env, tmp_path):
    """SIGKILL of the main snakemake while its SLURM job trains, and the job finishes before
    the workflow is started again: Snakemake's metadata still calls the run incomplete, but a
    run folder is published only when finished, so the restart keeps it and trains nothing."""
    config = tiny_study(tmp_path, budget=100)
    command = study_command(tmp_path, config)
    run = tmp_path / "data" / "runs" / "speed" / "cma-cpg-0" / "seed-1"
    with open(tmp_path / "first.log", "w") as log:
        main = subprocess.Popen(command, env=slurm_env, stdout=log, stderr=subprocess.STDOUT,
                                start_new_session=True)
        try:
            wait_until(lambda: "SLURM job" in _read(run.with_name("seed-1.claim")), 300,
                       "the run in training in a SLURM job")
        finally:
            os.killpg(main.pid, signal.SIGKILL)
            main.wait(60)
    wait_until(lambda: (run / "train.ipynb").is_file() and not squeue_names(slurm_env), 300,
               "the job to finish the run")
    stamp = {path.name: path.stat().st_mtime_ns for path in run.iterdir()}

    again = subprocess.run(command, env=slurm_env, capture_output=True, text=True,
                           check=False, timeout=600)
    assert again.returncode == 0, again.stderr[-3000:]
    assert {path.name: path.stat().st_mtime_ns for path in run.iterdir()} == stamp
    assert "rule train_cma" not in again.stderr
