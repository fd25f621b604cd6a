"""Faults a long study meets: a killed job, a full or read-only disk, a corrupt run record, a
damaged or outdated checkpoint or record of attempts, a damaged champion."""

import json
import os
import pickle
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from cpgmlp import train
from cpgmlp.training import checkpoint
from cpgmlp.training.run_folder import CHECKPOINT, partial_dir
from cpgmlp.training.trainers import cma, ppo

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
    assert not (out / CHECKPOINT).exists() and not (reference / CHECKPOINT).exists()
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
    assert "train the run again" in result.stderr


# ------------------------------------------------- damaged or outdated files of a run folder

RUNS = {
    # CMA-ES, 4 generations of 10, checkpointed after the 2nd and the 4th.
    "cma": ("speed", "cma", "cpg-0", 4, 40, {"checkpoint_every": 2}),
    # PPO, 2 rollouts, checkpointed after the 1st and the 2nd.
    "ppo": ("gym", "ppo", "mlp-0-0", 3, 2 * ppo.HYPERPARAMETERS.rollout_size, {}),
}
MODULES = {"cma": cma, "ppo": ppo}
RENAMED = {"cma": ("_State", "_Stale"), "ppo": ("SpiderEnv", "SpiderEnx")}
"""Per trainer, a class its checkpoint pickles, and a name of the same length it does not have."""
OLDER = {"cpgmlp": "0.0.1", "commit": "0123456789abcdef0123456789abcdef01234567"}


def train_args(trainer):
    reward, trainer, arch, seed, budget, options = RUNS[trainer]
    return ["train", "--reward", reward, "--trainer", trainer, "--arch", arch, "--seed",
            str(seed), "--budget", str(budget),
            *(f"--{name.replace('_', '-')}={value}" for name, value in options.items())]


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    """``trained(trainer)``: a run folder trained uninterrupted, and the ``.partial`` folder of
    the same run stopped right after its first checkpoint (as by a kill), trained once."""
    root, made = tmp_path_factory.mktemp("trained"), {}

    def train_once(trainer):
        if trainer not in made:
            reward, trainer_, arch, seed, budget, options = RUNS[trainer]
            spec = train.make_spec(reward, trainer_, arch, seed, budget, **options)
            reference = train.train_run(spec, root / f"{trainer}-reference")
            stopped = root / f"{trainer}-stopped"
            module = MODULES[trainer]
            save = module.save_checkpoint

            def save_then_stop(*args):
                save(*args)
                raise KeyboardInterrupt

            with pytest.MonkeyPatch.context() as patches:
                patches.setattr(module, "save_checkpoint", save_then_stop)
                with pytest.raises(KeyboardInterrupt):
                    train.train_run(spec, stopped)
            made[trainer] = reference, partial_dir(stopped)
        return made[trainer]

    return train_once


def truncated(path):
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])


def class_gone(trainer):
    """Damage: the checkpoint's pickled class renamed since, by a version of its own."""

    def damage(path):
        header, payload = checkpoint.unpack(path.read_bytes())
        old, new = (name.encode() for name in RENAMED[trainer])
        pickled = (b"\x8c" + bytes([len(old)]) + old, b"\x8c" + bytes([len(new)]) + new)
        assert pickled[0] in payload
        path.write_bytes(checkpoint.pack(header["run"], payload.replace(*pickled), OLDER))

    return damage


def old_format(path):
    """The checkpoint as written before checkpoints recorded their version: the bare pickle."""
    path.write_bytes(pickle.dumps(checkpoint.read_state(path)))


def assert_same_run(out, reference, trainer):
    """``out`` is the run ``reference`` is, bit for bit: champion, curve, final episode; neither
    keeps its checkpoint, which was only for resuming."""
    assert not (out / CHECKPOINT).exists() and not (reference / CHECKPOINT).exists()
    first, second = (json.loads((d / "summary.json").read_text()) for d in (reference, out))
    assert second["metrics"] == first["metrics"] and second["used"] == first["used"]
    for name in ("curve.csv", "final_episode.csv"):
        assert (out / name).read_text() == (reference / name).read_text(), name
    if trainer == "cma":
        np.testing.assert_array_equal(np.load(out / "champion.npy"),
                                      np.load(reference / "champion.npy"))
    else:
        np.testing.assert_array_equal(*(ppo.load_genome(d / ppo.MODEL_FILE, "mlp-0-0")
                                        for d in (out, reference)))


@pytest.mark.parametrize(("trainer", "damage", "why", "reason"), [
    ("cma", truncated, "damaged", "damaged (truncated: "),
    ("cma", class_gone("cma"), "other-version", "written by another version (cpgmlp 0.0.1 at "
                                                "commit 0123456789abcdef"),
    ("cma", old_format, "other-version", "written by another version (one from before "),
    ("ppo", truncated, "damaged", "damaged (truncated: "),
    ("ppo", class_gone("ppo"), "other-version", "written by another version (cpgmlp 0.0.1 at "
                                                "commit 0123456789abcdef"),
], ids=["cma-truncated", "cma-class-gone", "cma-old-format", "ppo-truncated", "ppo-class-gone"])
def test_an_unreadable_checkpoint_is_set_aside_and_the_run_trains_as_an_uninterrupted_one(
        trained, tmp_path, trainer, damage, why, reason):
    """``cpgmlp train`` on a ``.partial`` folder whose checkpoint it cannot load says so in one
    line naming the file and why, keeps the file aside and ends with the champion of an
    uninterrupted run (training is deterministic)."""
    reference, stopped = trained(trainer)
    out = tmp_path / "run"
    shutil.copytree(stopped, partial_dir(out))
    path = partial_dir(out) / "checkpoint.pkl"
    damage(path)
    damaged = path.read_bytes()
    result = cpgmlp(*train_args(trainer), "--out", str(out))
    assert result.returncode == 0, result.stderr
    (line,) = result.stderr.splitlines()  # one line, no traceback
    assert line.startswith(f"cpgmlp: set aside the checkpoint {path}: ") and reason in line
    assert line.endswith(f"kept as checkpoint.{why}.pkl, the run trains from its beginning")
    assert (out / f"checkpoint.{why}.pkl").read_bytes() == damaged
    assert_same_run(out, reference, trainer)
    assert json.loads((out / "summary.json").read_text())["attempts"] == 2


def test_a_truncated_ppo_model_in_a_partial_folder_is_not_needed_to_resume(trained, tmp_path):
    """The checkpoint holds the model: the one ``model.zip`` of the ``.partial`` folder, which
    the next checkpoint rewrites, is never read."""
    reference, stopped = trained("ppo")
    out = tmp_path / "run"
    shutil.copytree(stopped, partial_dir(out))
    truncated(partial_dir(out) / ppo.MODEL_FILE)
    result = cpgmlp(*train_args("ppo"), "--out", str(out))
    assert result.returncode == 0 and result.stderr == "", result.stderr
    assert_same_run(out, reference, "ppo")


@pytest.mark.parametrize(("content", "reason"), [
    ("[12.5, {\"started\": ", "not valid JSON"),
    ('[{"begun": 1}]', "not a list of attempts"),
])
def test_a_damaged_record_of_attempts_is_set_aside_and_the_run_resumes(trained, tmp_path,
                                                                       content, reason):
    reference, stopped = trained("cma")
    out = tmp_path / "run"
    shutil.copytree(stopped, partial_dir(out))
    ledger = partial_dir(out) / train.ATTEMPTS
    ledger.write_text(content)
    result = cpgmlp(*train_args("cma"), "--out", str(out))
    assert result.returncode == 0, result.stderr
    (line,) = result.stderr.splitlines()
    assert line.startswith(f"cpgmlp: set aside the record of attempts {ledger}: damaged, ")
    assert reason in line and line.endswith(
        "kept as attempts.damaged.json, the wall time of the run's earlier attempts is not "
        "counted")
    assert (out / "attempts.damaged.json").read_text() == content
    assert_same_run(out, reference, "cma")  # resumed from its checkpoint
    assert json.loads((out / "summary.json").read_text())["attempts"] == 1


def test_a_checkpoint_of_another_run_is_refused_in_one_line_naming_it(trained, tmp_path):
    _, stopped = trained("cma")
    out = tmp_path / "run"
    shutil.copytree(stopped, partial_dir(out))
    path = partial_dir(out) / "checkpoint.pkl"
    before = path.read_bytes()
    args = train_args("cma")
    args[args.index("--seed") + 1] = "5"
    result = cpgmlp(*args, "--out", str(out))
    assert result.returncode == 2
    (line,) = result.stderr.splitlines()
    assert f"{str(path)!r} holds a checkpoint of another run" in line
    assert "move the checkpoint away" in line and path.read_bytes() == before


def test_a_garbage_claim_file_does_not_stop_a_run(tmp_path):
    out = tmp_path / "run"
    out.with_name("run.claim").write_bytes(b"\x00\xffnot a claim\n" * 10)
    result = cpgmlp(*TRAIN[:-4], "--budget", "10", "--out", str(out))
    assert result.returncode == 0 and result.stderr == "", result.stderr
    assert (out / "summary.json").is_file() and not out.with_name("run.claim").exists()


@pytest.mark.parametrize(("trainer", "name", "damage"), [
    ("cma", "champion.npy", truncated),
    ("cma", "final_episode.csv", lambda path: path.write_text(path.read_text()[:-40])),
    ("ppo", ppo.MODEL_FILE, truncated),
])
def test_a_damaged_file_of_a_finished_run_is_named_with_what_to_do(trained, tmp_path, trainer,
                                                                   name, damage):
    reference, _ = trained(trainer)
    run = tmp_path / "run"
    shutil.copytree(reference, run)
    damage(run / name)
    result = cpgmlp("evaluate", str(run), "--json")
    assert result.returncode == 2 and result.stdout == ""
    (line,) = result.stderr.splitlines()  # one line, no traceback
    assert line.startswith(f"cpgmlp evaluate: error: cannot read {str(run / name)!r}: ")
    assert line.endswith("copy the run folder again from where it was trained, or move it away "
                         "and train the run again")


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
