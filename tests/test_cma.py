"""The CMA-ES trainer on tiny budgets."""

import cma as pycma
import numpy as np
import pytest

from cpgmlp.controllers import architecture
from cpgmlp.robot import DEFAULT_SERVO, build_model
from cpgmlp.simulation.quirks import quirk_set
from cpgmlp.simulation.rewards import episodic, episodic_all
from cpgmlp.training import trainers
from cpgmlp.training.checkpoint import read_state
from cpgmlp.training.trainers import cma
from cpgmlp.training.trainers.base import RunSpec, popsize


def spec(arch="cpg-0", budget=20, seed=1, reward="speed", workers=1, checkpoint_every=10):
    return RunSpec(reward, "cma", arch, seed, budget, quirk_set("paper"), DEFAULT_SERVO, workers,
                   checkpoint_every)


@pytest.mark.parametrize("arch", ["cpg-0", "cpg-6", "mlp-0-0", "mlp-2-32"])
def test_popsize_is_pycmas_own_default(arch):
    n = architecture(arch).num_params
    es = pycma.CMAEvolutionStrategy(np.zeros(n), 0.5, {"verbose": -9})
    assert popsize(n) == es.popsize


def test_cma_learns_and_would_not_with_its_sign_flipped(tmp_path, monkeypatch):
    """After 6 generations the champion walks forward, while the initial mean stands still; with
    pycma told +fitness instead of -fitness the same test fails."""
    run = spec("cpg-0", budget=60)
    model = build_model()
    genome = np.full(8, cma.X0)
    standing = episodic("speed", cma.evaluate_genomes(architecture("cpg-0"), genome, model)[0])

    def champion_speed(workdir):
        return episodic("speed", cma.train(run, workdir).final_episode)

    assert champion_speed(tmp_path / "right") > standing + 0.01
    monkeypatch.setattr(cma, "episodic", lambda reward, record: -episodic(reward, record))
    assert champion_speed(tmp_path / "flipped") < standing


def test_same_seed_same_champion_and_budget_rule(tmp_path):
    first = cma.train(spec(budget=25), tmp_path / "a")
    second = cma.train(spec(budget=25), tmp_path / "b")
    np.testing.assert_array_equal(first.champion, second.champion)
    # checked before each generation: 3 generations of 10 reach 30 >= 25 (overshoot <= 9)
    assert first.used == 30
    assert [row["evaluations"] for row in first.curve] == [10, 20, 30]
    assert first.stop_reason == "budget"
    other = cma.train(spec(budget=25, seed=2), tmp_path / "c")
    assert not np.array_equal(first.champion, other.champion)


def test_champion_is_best_ever_and_replays_exactly(tmp_path):
    result = cma.train(spec(arch="mlp-0-0", budget=32, reward="gym"), tmp_path)
    assert result.extra["champion_fitness"] == max(r["generation_best"] for r in result.curve)
    assert episodic("gym", result.final_episode) == result.extra["champion_fitness"]
    model = build_model()
    replay = cma.evaluate_genomes(architecture("mlp-0-0"), result.champion, model)[0]
    assert episodic_all(replay) == episodic_all(result.final_episode)


def test_pycma_sees_spec_x0_sigma_and_seed(tmp_path, monkeypatch):
    seen = {}
    original = pycma.CMAEvolutionStrategy

    def spy(x0, sigma0, options):
        seen.update(x0=np.array(x0), sigma0=sigma0, options=dict(options))
        return original(x0, sigma0, options)

    monkeypatch.setattr(cma.cma, "CMAEvolutionStrategy", spy)
    cma.train(spec(arch="cpg-2", budget=13, seed=7), tmp_path)
    np.testing.assert_array_equal(seen["x0"], np.full(18, 0.5))
    assert seen["sigma0"] == 0.5
    assert seen["options"]["seed"] == 7
    assert seen["options"]["tolfun"] == 0 and seen["options"]["tolflatfitness"] == 10
    assert "popsize" not in seen["options"] and "bounds" not in seen["options"]


@pytest.mark.parametrize("arch", ["cpg-4", "mlp-1-2"])
def test_worker_count_does_not_change_the_champion(tmp_path, arch):
    one = cma.train(spec(arch=arch, budget=15, workers=1), tmp_path / "1")
    two = cma.train(spec(arch=arch, budget=15, workers=2), tmp_path / "2")
    np.testing.assert_array_equal(one.champion, two.champion)
    assert one.curve == two.curve


def test_resume_after_interruption_gives_the_same_champion(tmp_path, interrupt):
    uninterrupted = cma.train(spec(budget=50, checkpoint_every=2), tmp_path / "full")

    interrupt.at_evaluation(4)
    with pytest.raises(KeyboardInterrupt):
        cma.train(spec(budget=50, checkpoint_every=2), tmp_path / "killed")
    state = read_state(tmp_path / "killed" / cma.CHECKPOINT)
    assert state.es.countiter == 2  # the last checkpoint before the kill
    interrupt.off()
    np.random.seed(12345)  # a fresh process would not share the killed one's random state
    resumed = cma.train(spec(budget=50, checkpoint_every=2), tmp_path / "killed")
    np.testing.assert_array_equal(resumed.champion, uninterrupted.champion)
    assert resumed.curve == uninterrupted.curve


def test_checkpoint_of_another_run_is_refused(tmp_path):
    cma.train(spec(budget=10), tmp_path)
    with pytest.raises(ValueError, match="another run"):
        cma.train(spec(budget=20, seed=2), tmp_path)


def test_seed_zero_and_small_budget_refused(tmp_path):
    with pytest.raises(ValueError, match=r"seed 0 is invalid.*time-based"):
        trainers.CMA.train(spec(seed=0), tmp_path)
    with pytest.raises(ValueError, match=r"budget 9 is below 10 evaluations \(one generation\)"):
        trainers.CMA.train(spec(budget=9), tmp_path)


def test_a_cma_es_run_never_imports_torch(tmp_path):
    import subprocess
    import sys

    code = ("import sys\n"
            "from cpgmlp.train import make_spec, train_run\n"
            "spec = make_spec(reward='speed', trainer='cma', arch='cpg-0', seed=1, budget=10)\n"
            f"train_run(spec, {str(tmp_path / 'run')!r})\n"
            "print('torch' in sys.modules)\n")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            check=True)
    assert result.stdout.strip() == "False"
