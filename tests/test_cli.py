"""The ``cpgmlp`` command: outputs and one-line errors with exit status 2."""

import json
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest

from cpgmlp.cli import main
from cpgmlp.simulation.physics import SpiderSim
from cpgmlp.simulation.rewards import episodic_all
from cpgmlp.simulation.rollout import rollout


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "cpgmlp.cli", *args],
                          capture_output=True, text=True, check=False)


def one_line_error(capsys, *args, match):
    assert main(list(args)) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert match in err, err
    return err


def test_robot_writes_loadable_mjcf(tmp_path, capsys):
    assert main(["robot", "--xml", str(tmp_path / "spider.xml")]) == 0
    model = mujoco.MjModel.from_xml_path(str(tmp_path / "spider.xml"))
    assert model.nbody == 36 and model.nu == 8


def test_evaluate_actions_prints_the_three_rewards(tmp_path, capsys):
    actions = np.sin(np.arange(200)[:, None] * 0.2 + np.arange(8)[None, :])
    np.save(tmp_path / "a.npy", actions)
    assert main(["evaluate", "--actions", str(tmp_path / "a.npy"), "--json"]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed == episodic_all(rollout(actions, SpiderSim()))


def test_evaluate_bad_actions(tmp_path, capsys):
    np.save(tmp_path / "short.npy", np.zeros((10, 8)))
    one_line_error(capsys, "evaluate", "--actions", str(tmp_path / "short.npy"), "--json",
                   match="shape (10, 8), expected (200, 8)")
    bad = np.zeros((200, 8))
    bad[7, 2] = np.inf
    np.save(tmp_path / "inf.npy", bad)
    one_line_error(capsys, "evaluate", "--actions", str(tmp_path / "inf.npy"),
                   match="non-finite value at index (7, 2)")
    np.save(tmp_path / "ok.npy", np.zeros((200, 8)))
    one_line_error(capsys, "evaluate", "--actions", str(tmp_path / "ok.npy"), "--reward", "fast",
                   match="invalid choice: 'fast'")
    one_line_error(capsys, "evaluate", "--actions", str(tmp_path / "missing.npy"),
                   match="missing.npy")


def test_params_json_lists_every_condition(capsys):
    assert main(["params", "--json"]) == 0
    conditions = json.loads(capsys.readouterr().out)
    assert len(conditions) == 35
    counts = {c["name"]: c["params"] for c in conditions}
    assert counts["cma-cpg-6"] == 36
    assert counts["cma-mlp-2-32"] == 32 * 32 + 18 * 32 + 8
    assert counts["ppo-mlp-2-128"] == 2 * 128**2 + 29 * 128 + 17
    assert main(["params"]) == 0
    assert "c6" in capsys.readouterr().out


def test_train_cma_then_evaluate_the_run_folder(tmp_path, capsys):
    out = tmp_path / "run"
    args = ["train", "--reward", "kernels", "--trainer", "cma", "--arch", "cpg-2",
            "--seed", "3", "--budget", "13", "--out", str(out)]
    assert main(args) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["used"] == 24 and summary["budget"] == 13  # 2 generations of 12
    assert summary["params"] == 18 and summary["neighbourhood"] == 2
    assert summary["quirk_set"] == "paper" and summary["servo"] == "kp5-kv0.5-arm0.002"
    for name in ("curve.csv", "final_episode.csv", "champion.npy"):
        assert (out / name).is_file()
    assert not (tmp_path / "run.partial").exists()
    capsys.readouterr()
    assert main(["evaluate", str(out), "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == summary["metrics"]

    genome = out / "champion.npy"
    assert main(["evaluate", "--arch", "cpg-2", "--genome", str(genome), "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == summary["metrics"]

    before = (out / "summary.json").read_bytes()
    one_line_error(capsys, *args, match="already holds a finished run")
    assert (out / "summary.json").read_bytes() == before


@pytest.mark.parametrize(
    ("change", "match"),
    [
        ({"--reward": "fast"}, "invalid choice: 'fast'"),
        ({"--trainer": "sgd"}, "'sgd'"),
        ({"--arch": "mlp-3-8"}, "'mlp-3-8'"),
        ({"--trainer": "ppo", "--arch": "cpg-4"}, "PPO"),
        ({"--seed": "0"}, "seed 0 is invalid: seeds are integers >= 1"),
        ({"--budget": "5"}, "budget 5 is below 14"),
        ({"--budget": "100", "--trainer": "ppo", "--arch": "mlp-1-8"}, "budget 100 is below"),
    ],
)
def test_train_rejects_bad_input_before_any_work(tmp_path, capsys, change, match):
    options = {"--reward": "speed", "--trainer": "cma", "--arch": "cpg-4", "--seed": "1",
               "--out": str(tmp_path / "run"), **change}
    one_line_error(capsys, "train", *[x for kv in options.items() for x in kv], match=match)
    assert not (tmp_path / "run").exists() and not (tmp_path / "run.partial").exists()


def test_console_entry_point_exit_status():
    result = run_cli("evaluate", "--actions", "/nonexistent.npy")
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1


def test_train_ppo_then_evaluate_the_run_folder(tmp_path, capsys):
    out = tmp_path / "ppo"
    assert main(["train", "--reward", "speed", "--trainer", "ppo", "--arch", "mlp-1-2",
                 "--seed", "1", "--budget", "2048", "--quirk-set", "corrected",
                 "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["used"] == 2048 and summary["params"] == 27 * 2 + 17
    assert summary["quirks"] == [] and (out / "model.zip").is_file()
    options = summary["trainer_options"]  # the resolved hyperparameters (docs/methods.md §5)
    assert (options["n_envs"], options["n_steps"], options["batch_size"]) == (8, 256, 32)
    assert options["policy_kwargs"]["net_arch"] == {"pi": [2], "vf": [2]}
    assert options["policy_kwargs"]["activation_fn"] == "torch.nn.modules.activation.Tanh"
    capsys.readouterr()
    assert main(["evaluate", str(out), "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == summary["metrics"]


@pytest.mark.parametrize("option", [("--workers", "2"), ("--checkpoint-every", "5")])
def test_train_rejects_options_that_do_not_apply_to_the_trainer(tmp_path, capsys, option):
    name = option[0].removeprefix("--").replace("-", "_")
    one_line_error(capsys, "train", "--reward", "speed", "--trainer", "ppo", "--arch", "mlp-1-2",
                   "--seed", "1", "--out", str(tmp_path / "run"), *option,
                   match=f"{name} only applies to trainer cma or sepcma or vkd, not ppo")
    assert not (tmp_path / "run").exists()


def test_missing_champion_is_the_same_error_for_both_trainers(tmp_path, capsys):
    for trainer, arch, budget, champion in (("cma", "cpg-0", "10", "champion.npy"),
                                            ("ppo", "mlp-0-0", "2048", "model.zip")):
        out = tmp_path / trainer
        assert main(["train", "--reward", "speed", "--trainer", trainer, "--arch", arch,
                     "--seed", "1", "--budget", budget, "--out", str(out)]) == 0
        (out / champion).unlink()
        capsys.readouterr()
        one_line_error(capsys, "evaluate", str(out),
                       match=f"run folder {str(out)!r} has no champion file {champion}")


def test_evaluate_on_another_servo_set_warns_that_it_changes_the_physics(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["train", "--reward", "speed", "--trainer", "cma", "--arch", "cpg-0",
                 "--seed", "1", "--budget", "10", "--out", str(out)]) == 0
    capsys.readouterr()
    assert main(["evaluate", str(out), "--servo", "early", "--json"]) == 0
    captured = capsys.readouterr()
    assert "--servo early changes the physics" in captured.err
    assert "'kp5-kv0.5-arm0.002'" in captured.err
    assert main(["evaluate", str(out), "--servo", "kp5-kv0.5-arm0.002", "--json"]) == 0
    assert capsys.readouterr().err == ""


def test_an_internal_error_keeps_its_traceback_and_exits_1(tmp_path):
    out = tmp_path / "run"
    assert main(["train", "--reward", "speed", "--trainer", "cma", "--arch", "cpg-0",
                 "--seed", "1", "--budget", "10", "--out", str(out)]) == 0
    script = ("import sys, cpgmlp.training.trainers.cma as cma\n"
              "cma.load_genome = lambda path, arch: 1 / 0\n"
              "from cpgmlp.cli import main\n"
              f"sys.exit(main(['evaluate', {str(out)!r}]))\n")
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                            check=False)
    assert result.returncode == 1
    assert "Traceback" in result.stderr and "ZeroDivisionError" in result.stderr


def test_robust_evaluates_a_committed_champion_and_names_a_bad_run(capsys, tmp_path):
    run = Path(__file__).resolve().parents[1] / "results/paper/runs/speed/cma-cpg-6/seed-2"
    assert main(["robust", str(run)]) == 0
    line = capsys.readouterr().out
    assert line.startswith(f"{run}: speed recorded 0.6163, robust ") and line.strip().endswith(
        "robust")
    assert main(["robust", str(tmp_path / "nowhere")]) == 2
    assert "nowhere" in capsys.readouterr().err
