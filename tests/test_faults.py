"""Faults a long study meets: a killed job, a full or read-only disk, a corrupt run record."""

import json
import os
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from cpgmlp.trainers import cma

TRAIN = ["train", "--reward", "speed", "--trainer", "cma", "--arch", "cpg-0", "--seed", "4",
         "--budget", "40", "--checkpoint-every", "2"]


def cpgmlp(*args, **kwargs):
    return subprocess.run([sys.executable, "-m", "cpgmlp.cli", *args], capture_output=True,
                          text=True, check=False, **kwargs)


def test_killed_cma_run_resumes_to_the_same_champion(tmp_path):
    reference = tmp_path / "reference"
    assert cpgmlp(*TRAIN, "--out", str(reference)).returncode == 0

    out = tmp_path / "killed"
    checkpoint = tmp_path / "killed.partial" / cma.CHECKPOINT
    job = subprocess.Popen([sys.executable, "-m", "cpgmlp.cli", *TRAIN, "--out", str(out)],
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while not checkpoint.exists() and job.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    job.send_signal(signal.SIGKILL)
    job.wait()
    assert checkpoint.exists() and not out.exists()  # killed mid-run: nothing published

    resumed = cpgmlp(*TRAIN, "--out", str(out))
    assert resumed.returncode == 0, resumed.stderr
    np.testing.assert_array_equal(np.load(out / "champion.npy"),
                                  np.load(reference / "champion.npy"))
    first, second = (json.loads((d / "summary.json").read_text()) for d in (reference, out))
    assert first["metrics"] == second["metrics"]


def test_corrupt_summary_is_named(tmp_path):
    run = tmp_path / "run"
    run.mkdir()
    (run / "summary.json").write_text('{"reward": ')
    result = cpgmlp("evaluate", str(run), "--json")
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and str(run / "summary.json") in result.stderr


@pytest.fixture
def tiny_mount(tmp_path):
    """Mount a tmpfs (root only): yields a function mounting one with the given options."""
    if os.geteuid() != 0 or shutil.which("mount") is None:
        pytest.skip("mounting a tmpfs needs root")
    mounted = []

    def mount(name, options):
        point = tmp_path / name
        point.mkdir()
        result = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(point)],
                                capture_output=True, text=True, check=False)
        if result.returncode != 0:
            pytest.skip(f"cannot mount a tmpfs here: {result.stderr.strip()}")
        mounted.append(point)
        return point

    yield mount
    for point in mounted:
        subprocess.run(["umount", str(point)], check=False)


def test_full_disk_gives_one_line_naming_the_path(tiny_mount, tmp_path):
    disk = tiny_mount("full", "size=16k")
    neighbour = tmp_path / "neighbour"
    neighbour.mkdir()
    (neighbour / "summary.json").write_text("{}")
    result = cpgmlp(*TRAIN[:-4], "--budget", "10", "--out", str(disk / "run"))
    assert result.returncode == 1
    assert result.stderr.count("\n") == 1, result.stderr
    assert "No space left on device" in result.stderr and str(disk) in result.stderr
    assert not (disk / "run").exists()  # nothing that looks finished
    assert (neighbour / "summary.json").read_text() == "{}"


def test_read_only_folder_gives_one_line_naming_the_path(tiny_mount):
    disk = tiny_mount("readonly", "ro,size=1m")
    result = cpgmlp(*TRAIN[:-4], "--budget", "10", "--out", str(disk / "run"))
    assert result.returncode == 1
    assert result.stderr.count("\n") == 1, result.stderr
    assert "Read-only file system" in result.stderr and str(disk) in result.stderr
