"""Training a run into its folder: one entry point and its defaults, validation, atomic
completion, the episode table and aggregation."""

import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import nbformat
import numpy as np
import pytest

from cpgmlp import train
from cpgmlp.analysis import RUN_COLUMNS, UNCHECKED, collect_runs
from cpgmlp.evaluation import champion
from cpgmlp.robot import DEFAULT_SERVO
from cpgmlp.simulation.physics import SpiderSim
from cpgmlp.simulation.rewards import episodic_all
from cpgmlp.simulation.rollout import rollout
from cpgmlp.training import claim, run_folder
from cpgmlp.training.atomic import write_json_atomic

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory):
    root = tmp_path_factory.mktemp("runs")
    spec = train.make_spec("gym", "cma", "cpg-0", seed=2, budget=10)
    out = run_folder.run_dir(root, "gym", "cma", "cpg-0", 2)
    train.train_run(spec, out)
    return out


SLOW_KERNEL_INFO = """\
import time

kernel = get_ipython().kernel
answer = kernel.shell_handlers["kernel_info_request"]


async def slow_kernel_info_request(*args):
    await answer(*args)
    time.sleep(1)  # still answering papermill's last request when papermill shuts it down


kernel.shell_handlers["kernel_info_request"] = slow_kernel_info_request
"""
"""A first cell that makes a kernel hit every time what papermill's shutdown hits by chance
(about one run in ten): papermill shuts the kernel down, SIGINT first, as soon as the reply to
its last request (``kernel_info``) arrives, while the kernel may still be handling it."""


def papermill(notebook, tmp_path, *parameters):
    return subprocess.run([sys.executable, "-m", "papermill", "--kernel", "python3",
                           str(notebook), str(tmp_path / "executed.ipynb"), *parameters],
                          capture_output=True, text=True, check=False, cwd=tmp_path)


def slow_to_answer(notebook, to):
    """``notebook`` with :data:`SLOW_KERNEL_INFO` first, written to ``to``."""
    notebook.cells.insert(0, nbformat.v4.new_code_cell(SLOW_KERNEL_INFO))
    nbformat.write(notebook, to)
    return to


def test_papermills_shutdown_interrupts_a_kernel_still_answering_it(tmp_path):
    """What :func:`cpgmlp.workflow.kernel_info_ignores_interrupts` is for: without it, the
    kernel logs a KeyboardInterrupt after a successful run."""
    notebook = nbformat.v4.new_notebook(metadata={"kernelspec": {
        "name": "python3", "display_name": "Python 3", "language": "python"}})
    result = papermill(slow_to_answer(notebook, tmp_path / "slow.ipynb"), tmp_path)
    assert result.returncode == 0, result.stderr
    assert "ERROR | KeyboardInterrupt caught in kernel" in result.stderr, result.stderr


@pytest.mark.slow  # ~30 s: one tiny training through papermill
def test_the_train_notebook_logs_no_error_and_publishes_no_checkpoint(tmp_path):
    notebook = slow_to_answer(nbformat.read(ROOT / "notebooks" / "train.ipynb", as_version=4),
                              tmp_path / "train.ipynb")
    out = tmp_path / "run"
    result = papermill(notebook, tmp_path, "-p", "trainer", "cma", "-p", "arch", "cpg-0",
                       "-p", "budget", "10", "-p", "out", str(out))
    assert result.returncode == 0, result.stderr
    assert "ERROR" not in result.stderr, result.stderr
    assert {path.name for path in out.iterdir()} == {
        run_folder.SUMMARY, run_folder.CURVE, run_folder.FINAL_EPISODE, "champion.npy"}
    record = run_folder.RunRecord.load(out)  # the entry point's defaults, not the notebook's
    defaults = train.make_spec("speed", "cma", "cpg-0", 1)
    assert (record.quirk_set, record.servo) == (defaults.quirk_set.name, defaults.servo)


def test_make_spec_defaults_are_the_papers():
    cma = train.make_spec("speed", "cma", "cpg-4", 1)
    assert cma.budget == 10_000 and cma.quirk_set.name == "paper"
    assert cma.servo == DEFAULT_SERVO == "kp5-kv0.5-arm0.002"  # the study's robot
    assert set(cma.quirk_set.quirks) == {"gym-reward-stall", "timeout-as-terminal", "reward-lag"}
    ppo = train.make_spec("speed", "ppo", "mlp-1-8", 1, quirk_set="corrected", servo="optuna")
    assert ppo.budget == 2_000_000 and ppo.quirk_set.quirks == () and ppo.servo == "optuna"


def test_the_cli_and_the_train_notebook_share_one_entry_point_and_its_defaults():
    import ast

    spec, out = train.prepare_run("speed", "cma", "cpg-4", 1)
    assert (spec.budget, spec.quirk_set.name, spec.servo) == (10_000, "paper", DEFAULT_SERVO)
    assert (spec.workers, spec.checkpoint_every) == (1, 10)
    assert out == Path("data/reviewer/paper-kp5-kv0.5-arm0.002-10000/speed/cma-cpg-4/seed-1")
    notebook = json.loads((ROOT / "notebooks" / "train.ipynb").read_text())
    code = "".join(notebook["cells"][0]["source"])
    defaults = {node.targets[0].id: ast.literal_eval(node.value)
                for node in ast.parse(code).body if isinstance(node, ast.Assign)}
    # every default but the cell the notebook opens on is left to prepare_run
    assert {name: defaults[name] for name in ("budget", "quirk_set", "servo", "workers", "out")} \
        == {"budget": None, "quirk_set": None, "servo": None, "workers": None, "out": ""}


def test_the_cli_trains_the_run_and_folder_that_prepare_run_gives(tmp_path, monkeypatch):
    from cpgmlp.cli import main

    prepared, trained, prepare_run = [], [], train.prepare_run

    def prepare(*args, **kwargs):
        prepared.append(prepare_run(*args, **kwargs))
        return prepared[-1]

    monkeypatch.setattr(train, "prepare_run", prepare)
    monkeypatch.setattr(train, "train_run",
                        lambda spec, out, progress: trained.append((spec, out)) or out)
    assert main(["train", "--reward", "speed", "--trainer", "cma", "--arch", "cpg-4",
                 "--seed", "1", "--out", str(tmp_path / "run")]) == 0
    assert trained == prepared == [(train.make_spec("speed", "cma", "cpg-4", 1),
                                    tmp_path / "run")]


@pytest.mark.parametrize(("trainer", "arch", "options", "match"), [
    ("ppo", "mlp-1-2", {"workers": 2}, "workers only applies to trainer cma or sepcma or vkd"),
    ("ppo", "mlp-1-2", {"checkpoint_every": 5}, "checkpoint_every only applies to trainer cma"),
    ("cma", "cpg-4", {"worker": 2}, "unknown training option 'worker'"),
])
def test_an_option_the_trainer_does_not_read_is_refused(trainer, arch, options, match):
    with pytest.raises(ValueError, match=match):
        train.prepare_run("speed", trainer, arch, 1, **options)
    assert train.prepare_run("speed", trainer, arch, 1, workers=None)[0].workers == 1


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"reward": "fast"}, "'fast'"),
        ({"trainer": "sgd"}, "'sgd'"),
        ({"arch": "cpg-5"}, "5"),
        ({"seed": 0}, "seed 0"),
        ({"seed": -3}, "seed -3"),
        ({"budget": 0}, "budget 0"),
        ({"quirk_set": "papr"}, "'papr'"),
        ({"servo": "fast"}, "'fast'"),
        ({"workers": 0}, "got 0"),
    ],
)
def test_make_spec_names_the_bad_value(kwargs, match):
    arguments = {"reward": "speed", "trainer": "cma", "arch": "cpg-4", "seed": 1, **kwargs}
    with pytest.raises(ValueError, match=match):
        train.make_spec(**arguments)


def test_finished_run_folder(finished_run):
    summary = json.loads((finished_run / run_folder.SUMMARY).read_text())
    for key in ("reward", "trainer", "arch", "depth", "width", "neighbourhood", "seed", "params",
                "budget", "used", "stop_reason", "quirk_set", "quirks", "metrics",
                "wall_time_s", "versions", "git_commit", "host", "dispatch", "command"):
        assert key in summary, key
    assert summary["versions"]["mujoco"] == "4.0.1"
    assert summary["used"] == 10 and summary["params"] == 8
    assert not run_folder.partial_dir(finished_run).exists()
    # the checkpoint was only for resuming: a finished run folder keeps none
    assert {path.name for path in finished_run.iterdir()} == {
        run_folder.SUMMARY, run_folder.CURVE, run_folder.FINAL_EPISODE, "champion.npy"}
    with pytest.raises(run_folder.RunExistsError, match="already holds a finished run"):
        train.train_run(train.make_spec("gym", "cma", "cpg-0", seed=2, budget=10),
                           finished_run)


def test_episode_table_round_trips_exactly(tmp_path):
    record = rollout(np.sin(np.arange(200)[:, None] * 0.3 + np.arange(8)), SpiderSim())
    run_folder.write_episode(record, tmp_path / "e.csv")
    back = run_folder.read_episode(tmp_path / "e.csv")
    for field in ("time", "core_pos", "action", "contact", "feet"):
        np.testing.assert_array_equal(getattr(back, field), getattr(record, field))


def test_collect_runs_names_missing_and_corrupt_runs(finished_run, tmp_path):
    table = collect_runs([finished_run])
    assert list(table.columns) == list(RUN_COLUMNS)
    assert table.loc[0, "condition"] == "cma-cpg-0" and table.loc[0, "group"] == "CMA/CPG"
    corrupt = tmp_path / "corrupt"
    corrupt.mkdir()
    (corrupt / run_folder.SUMMARY).write_text("{not json")
    missing = tmp_path / "missing"
    with pytest.raises(ValueError, match="2 unusable") as error:
        collect_runs([finished_run, corrupt, missing])
    assert "corrupt" in str(error.value) and "missing" in str(error.value)


def test_unfinished_folder_is_never_published(tmp_path):
    partial = tmp_path / "run.partial"
    partial.mkdir()
    with pytest.raises(RuntimeError, match=r"summary\.json"):
        run_folder.finish(partial, tmp_path / "run")
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize("stopped_in", ["finish", "unlink"])
def test_a_run_ended_before_it_was_published_is_published_by_the_next_attempt(tmp_path,
                                                                              stopped_in):
    """Ended (as by a kill) between writing its summary and removing its checkpoint, or between
    removing it and the rename: the ``.partial`` folder is a finished run, which the next
    attempt publishes as it is, without training, and without the checkpoint."""
    spec = train.make_spec("speed", "cma", "cpg-0", seed=1, budget=10)
    out = tmp_path / "run"
    partial = run_folder.partial_dir(out)
    with pytest.MonkeyPatch.context() as patches:
        if stopped_in == "finish":
            patches.setattr(train, "finish", stop)
        else:
            unlink = Path.unlink

            def unlink_then_stop(path, missing_ok=False):
                unlink(path, missing_ok=missing_ok)
                if path.name == run_folder.CHECKPOINT:
                    stop()

            patches.setattr(Path, "unlink", unlink_then_stop)
        with pytest.raises(KeyboardInterrupt):
            train.train_run(spec, out)
    assert not out.exists() and run_folder.is_finished(partial)
    assert (partial / run_folder.CHECKPOINT).exists() is (stopped_in == "finish")
    summary = (partial / run_folder.SUMMARY).read_bytes()
    assert train.train_run(spec, out) == out
    assert (out / run_folder.SUMMARY).read_bytes() == summary  # not trained again
    assert not (out / run_folder.CHECKPOINT).exists() and not partial.exists()
    assert not (out / train.ATTEMPTS).exists()


def stored(folder):
    """The summary of the run in ``folder`` as it is written."""
    return run_folder.RunRecord.load(folder).stored


def stop(*args):
    raise KeyboardInterrupt


def test_a_finished_partial_folder_of_another_run_is_refused(tmp_path):
    out = tmp_path / "run"
    with pytest.MonkeyPatch.context() as patches:
        patches.setattr(train, "finish", stop)
        with pytest.raises(KeyboardInterrupt):
            train.train_run(train.make_spec("speed", "cma", "cpg-0", seed=1, budget=10), out)
    other = train.make_spec("speed", "cma", "cpg-0", seed=2, budget=10)
    with pytest.raises(run_folder.RunFolderError, match=r"holds the finished run .*'seed': 1"):
        train.train_run(other, out)
    assert not out.exists() and run_folder.is_finished(run_folder.partial_dir(out))


def test_summary_holds_the_champions_physics_checks(finished_run):
    summary = stored(finished_run)
    checks = summary["physics_checks"]
    assert checks["flags"] == [] and checks["mujoco_warnings"] == {}
    assert set(checks["non_finite_terms"]) == {"speed", "gym", "kernels"}
    assert collect_runs([finished_run]).loc[0, "flags"] == ""


def copy_run(run, to):
    to.mkdir()
    for path in run.iterdir():
        (to / path.name).write_bytes(path.read_bytes())
    return to


def test_physics_checks_are_added_to_an_older_summary_only_if_it_replays(finished_run, tmp_path):
    old = copy_run(finished_run, tmp_path / "old")
    summary = stored(old)
    checks = summary.pop("physics_checks")
    write_json_atomic(old / run_folder.SUMMARY, summary)
    assert collect_runs([old]).loc[0, "flags"] == UNCHECKED
    assert champion.add_physics_checks(old) == checks
    assert stored(old) == stored(finished_run)
    tampered = {**summary, "metrics": {**summary["metrics"], "gym": 1.0}}
    write_json_atomic(old / run_folder.SUMMARY, tampered)
    with pytest.raises(ValueError, match="physics checks not written"):
        champion.add_physics_checks(old)
    assert stored(old) == tampered


def test_a_reevaluation_rewrites_the_final_episode_and_metrics_and_keeps_the_old(finished_run,
                                                                                  tmp_path):
    old = copy_run(finished_run, tmp_path / "old")
    summary = stored(old)
    stale = {**summary["metrics"], "gym": 1.0}
    write_json_atomic(old / run_folder.SUMMARY, {**summary, "metrics": stale})
    (old / run_folder.FINAL_EPISODE).write_text("stale")
    assert champion.reevaluate(old) == summary["metrics"]
    updated = stored(old)
    assert updated.pop("reevaluated")["previous_metrics"] == stale
    assert updated == summary
    episode = run_folder.FINAL_EPISODE
    assert (old / episode).read_bytes() == (finished_run / episode).read_bytes()


def test_collect_runs_names_a_run_made_otherwise_than_expected(finished_run):
    expected = {"reward": "gym", "trainer": "cma", "arch": "cpg-0", "seed": 2,
                "quirk_set": "paper", "servo": DEFAULT_SERVO, "budget": 10}
    assert len(collect_runs([finished_run], [expected])) == 1
    for key, value in (("servo", "early"), ("budget", 10_000), ("seed", 3), ("arch", "cpg-2")):
        with pytest.raises(ValueError, match=f"has {key} .* instead of {value!r}"):
            collect_runs([finished_run], [{**expected, key: value}])


def test_provenance_names_the_machine_and_every_attempt(finished_run):
    summary = stored(finished_run)
    assert summary["attempts"] == 1 and summary["wall_time_s"] > 0
    assert summary["cpu"] and "blas" in summary and summary["blas"] != "? ?"
    assert not (finished_run / train.ATTEMPTS).exists()


def test_wall_time_sums_the_interrupted_attempts(tmp_path, interrupt):
    spec = train.make_spec("speed", "cma", "cpg-0", seed=1, budget=20, checkpoint_every=1)
    out = tmp_path / "run"
    interrupt.at_evaluation(2)
    with pytest.raises(KeyboardInterrupt):
        train.train_run(spec, out)
    first = json.loads((run_folder.partial_dir(out) / train.ATTEMPTS).read_text())
    assert len(first) == 1 and first[0] > 0
    interrupt.off()
    train.train_run(spec, out, command="papermill notebooks/train.ipynb -p seed 1")
    summary = stored(out)
    assert summary["attempts"] == 2 and summary["wall_time_s"] > first[0]
    assert summary["command"] == "papermill notebooks/train.ipynb -p seed 1"


def test_an_attempt_killed_without_notice_counts_up_to_its_last_checkpoint(tmp_path):
    spec = train.make_spec("speed", "cma", "cpg-0", seed=1, budget=10)
    out = tmp_path / "run"
    partial = run_folder.partial_dir(out)
    partial.mkdir(parents=True)
    started = time.time() - 100.0
    (partial / train.ATTEMPTS).write_text(json.dumps([{"started": started}]))
    last_write = partial / "log.txt"
    last_write.write_text("the killed attempt's last write\n")
    os.utime(last_write, (started + 60.0, started + 60.0))
    train.train_run(spec, out)
    summary = stored(out)
    assert summary["attempts"] == 2
    assert 60.0 < summary["wall_time_s"] < 90.0


def test_a_run_records_its_servo_constants_and_replays_on_them(tmp_path):
    spec = train.make_spec("speed", "cma", "cpg-0", seed=1, budget=10, servo="kp5-kv0.5-arm0.1")
    out = train.train_run(spec, run_folder.run_dir(tmp_path, "speed", "cma", "cpg-0", 1))
    summary = stored(out)
    assert summary["servo"] == "kp5-kv0.5-arm0.1"
    assert summary["servo_constants"] == {"kp": 5.0, "kv": 0.5, "armature": 0.1}
    record = run_folder.RunRecord.load(out)
    assert episodic_all(champion.replay(record)) == summary["metrics"]
    assert collect_runs([out]).loc[0, "servo"] == "kp5-kv0.5-arm0.1"
    # The numbers, not the name, are the physics a run replays on.
    renamed = copy_run(out, tmp_path / "renamed")
    write_json_atomic(renamed / run_folder.SUMMARY, {**summary, "servo": "legacy"})
    assert episodic_all(champion.replay(run_folder.RunRecord.load(renamed))) == summary["metrics"]
    assert episodic_all(champion.replay(record, "legacy")) != summary["metrics"]


def test_a_run_that_records_only_a_name_replays_on_that_sets_constants(finished_run, tmp_path):
    named = copy_run(finished_run, tmp_path / "named")
    write_json_atomic(named / run_folder.SUMMARY, {key: value for key, value
                                                   in stored(finished_run).items()
                                                   if key != "servo_constants"})
    record = run_folder.RunRecord.load(named)
    assert record.servo_constants == run_folder.RunRecord.load(finished_run).servo_constants
    assert episodic_all(champion.verified_replay(record)) == record.metrics


def test_a_run_linked_from_the_identifications_runs_is_fitted_and_no_other(finished_run, tmp_path):
    identification = finished_run.parent
    linked = tmp_path / "study" / "seed-1"
    linked.parent.mkdir()
    linked.symlink_to(finished_run, target_is_directory=True)
    assert collect_runs([linked], identification_root=identification).loc[0, "fitted"]
    assert not collect_runs([linked], identification_root=tmp_path / "study").loc[0, "fitted"]
    assert not collect_runs([linked]).loc[0, "fitted"]


def test_a_run_records_the_trainers_resolved_options(finished_run):
    summary = stored(finished_run)
    options = summary["trainer_options"]
    assert options["x0"] == 0.5 and options["sigma0"] == 0.5 and options["bounds"] is None
    assert options["tolfun"] == 0 and options["tolflatfitness"] == 10  # docs/methods.md §5
    assert options["popsize"] == summary["popsize"] and options["seed"] == summary["seed"]
    assert run_folder.RunRecord.load(finished_run).used == summary["used"]


def test_an_older_summary_loads_with_what_it_lacks_read_the_old_way(finished_run, tmp_path):
    """Summaries made before ``used``, ``attempts``, ``physics_checks`` and ``robust`` existed
    (committed ones among them) keep loading: ``used`` under the budget's unit."""
    older = copy_run(finished_run, tmp_path / "older")
    summary = stored(finished_run)
    lacking = ("used", "attempts", "physics_checks", "robust", "trainer_options", "dispatch")
    write_json_atomic(older / run_folder.SUMMARY,
                      {**{key: value for key, value in summary.items() if key not in lacking},
                       "evaluations": 28})
    record = run_folder.RunRecord.load(older)
    assert (record.used, record.attempts) == (28, 1)
    assert record.physics_checks is None and record.robust is None
    assert collect_runs([older]).loc[0, "flags"] == UNCHECKED


@pytest.mark.parametrize(("change", "message"), [
    ({"metrics": None}, "metrics is None, not a JSON object"),
    ({"seed": "2"}, "seed is '2', not an integer"),
    ({"seed": True}, "seed is True, not an integer"),
    ({"wall_time_s": "long"}, "wall_time_s is 'long', not a number"),
    ({"servo_constants": {"kp": 5.0}}, "servo_constants {'kp': 5.0}"),
])
def test_a_summary_entry_of_the_wrong_type_is_named_in_one_line(finished_run, tmp_path, change,
                                                                 message):
    bad = copy_run(finished_run, tmp_path / "bad")
    write_json_atomic(bad / run_folder.SUMMARY, {**stored(finished_run), **change})
    with pytest.raises(run_folder.RunFolderError) as error:
        run_folder.RunRecord.load(bad)
    assert str(bad / run_folder.SUMMARY) in str(error.value) and "\n" not in str(error.value)
    assert message in str(error.value)


@pytest.mark.parametrize("key", ["metrics", "reward", "budget_unit", "wall_time_s"])
def test_a_summary_lacking_an_entry_names_the_file_and_the_entry(finished_run, tmp_path, key):
    bad = copy_run(finished_run, tmp_path / "bad")
    write_json_atomic(bad / run_folder.SUMMARY,
                      {name: value for name, value in stored(finished_run).items() if name != key})
    with pytest.raises(run_folder.RunFolderError,
                       match=rf"{re.escape(str(bad / run_folder.SUMMARY))}.*lacks {key!r}"):
        run_folder.RunRecord.load(bad)
    with pytest.raises(ValueError, match=rf"lacks {key!r}"):
        collect_runs([bad])


def test_a_folder_without_a_summary_is_no_finished_run(tmp_path):
    with pytest.raises(ValueError, match=rf"no finished run at {re.escape(repr(str(tmp_path)))}"):
        run_folder.RunRecord.load(tmp_path)


def test_every_committed_summary_loads():
    committed = sorted(ROOT.glob("results/**/seed-*/summary.json"))
    assert committed
    for path in committed:
        record = run_folder.RunRecord.load(path.parent)
        assert record.used > 0 and set(record.metrics) == {"speed", "gym", "kernels"}
        assert record.stored == json.loads(path.read_text())


def test_one_training_per_run_folder_and_a_killed_holders_claim_is_taken_over(tmp_path):
    import signal
    import subprocess
    import sys

    out = tmp_path / "run"
    command = [sys.executable, "-m", "cpgmlp.cli", "train", "--reward", "speed", "--trainer", "cma",
             "--arch", "cpg-0", "--seed", "3", "--budget", "200", "--checkpoint-every", "2",
             "--out", str(out)]
    first = subprocess.Popen(command, start_new_session=True, stderr=subprocess.DEVNULL)
    claim_path = claim.claim_file(out)
    try:
        deadline = time.monotonic() + 600
        while not (claim_path.is_file() and claim_path.read_text().strip()
                   and (run_folder.partial_dir(out) / "checkpoint.pkl").is_file()):
            assert time.monotonic() < deadline and first.poll() is None, "no training under way"
            time.sleep(0.1)
        spec = train.make_spec("speed", "cma", "cpg-0", seed=3, budget=200,
                                  checkpoint_every=2)
        with pytest.raises(claim.RunClaimedError,
                           match=rf"is being trained by process {first.pid} on "):
            train.train_run(spec, out)
        assert not out.exists() and run_folder.partial_dir(out).is_dir()
    finally:
        os.killpg(first.pid, signal.SIGKILL)
        first.wait()
    assert claim_path.is_file()  # a killed holder cannot remove it, but the kernel released it
    finished = train.train_run(spec, out)
    assert stored(finished)["used"] == 200 and not claim_path.exists()
