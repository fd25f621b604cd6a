"""The large-scale CMA-ES trainers (sep-CMA-ES, VkD-CMA-ES) on tiny budgets."""

import numpy as np
import pytest
from cma.restricted_gaussian_sampler import GaussVkDSampler

from cpgmlp import train
from cpgmlp.controllers import architecture
from cpgmlp.evaluation import champion
from cpgmlp.simulation.env import SpiderEnv
from cpgmlp.simulation.rewards import episodic_all
from cpgmlp.training import run_folder, trainers
from cpgmlp.training.checkpoint import read_state
from cpgmlp.training.conditions import CMA_EXCLUDED, LARGE_CMA, parse_condition
from cpgmlp.training.trainers import cma, large_cma
from cpgmlp.training.trainers.base import popsize

VARIANTS = ("sepcma", "vkd")


def spec(trainer, arch="mlp-1-2", budget=45, seed=1, checkpoint_every=10):
    return train.make_spec("speed", trainer, arch, seed, budget,
                          checkpoint_every=checkpoint_every)


@pytest.mark.parametrize("trainer", VARIANTS)
def test_a_run_folder_is_complete_and_replays_to_its_metrics(trainer, tmp_path):
    out = train.train_run(spec(trainer), tmp_path / "run")
    record = run_folder.RunRecord.load(out)
    assert record.trainer == trainer
    assert record.group == f"{trainers.get(trainer).label}/MLP"
    assert record.params == architecture("mlp-1-2").num_params  # the genome, as CMA-ES's
    assert {path.name for path in out.iterdir()} >= {"summary.json", "curve.csv",
                                                     "final_episode.csv", "champion.npy"}
    assert episodic_all(champion.replay(record)) == record.metrics


@pytest.mark.parametrize("trainer", VARIANTS)
def test_pycma_runs_the_variants_covariance_model(trainer, tmp_path):
    large_cma.train(spec(trainer, budget=15), tmp_path)
    state = read_state(tmp_path / cma.CHECKPOINT)
    options = state.es.opts
    assert options["tolfun"] == 0 and options["tolflatfitness"] == 10  # the paper's options
    assert state.es.sigma0 == cma.SIGMA0 and np.all(state.es.x0 == cma.X0)
    if trainer == "sepcma":
        assert options["CMA_diagonal"] is True
    else:
        assert isinstance(state.es.sm, GaussVkDSampler)


@pytest.mark.parametrize("trainer", VARIANTS)
def test_a_variant_differs_from_full_cma_es_on_the_same_seed(trainer, tmp_path):
    full = cma.train(train.make_spec("speed", "cma", "mlp-1-2", 1, 45), tmp_path / "cma")
    variant = large_cma.train(spec(trainer), tmp_path / trainer)
    assert not np.array_equal(full.champion, variant.champion)


@pytest.mark.parametrize("trainer", VARIANTS)
def test_resume_after_interruption_gives_the_same_champion(trainer, tmp_path, interrupt):
    uninterrupted = large_cma.train(spec(trainer, checkpoint_every=1), tmp_path / "full")
    interrupt.at_evaluation(3)
    with pytest.raises(KeyboardInterrupt):
        large_cma.train(spec(trainer, checkpoint_every=1), tmp_path / "killed")
    interrupt.off()
    np.random.seed(12345)  # a fresh process would not share the killed one's random state
    resumed = large_cma.train(spec(trainer, checkpoint_every=1), tmp_path / "killed")
    np.testing.assert_array_equal(resumed.champion, uninterrupted.champion)
    assert resumed.curve == uninterrupted.curve


def test_a_full_cma_es_checkpoint_is_not_resumed_by_a_variant(tmp_path):
    cma.train(train.make_spec("speed", "cma", "mlp-1-2", 1, 15), tmp_path)
    with pytest.raises(ValueError, match="another run"):
        large_cma.train(spec("sepcma", budget=15), tmp_path)


def test_the_variants_cover_every_mlp_and_c6():
    for trainer in VARIANTS:
        archs = {c.arch for c in LARGE_CMA if c.trainer == trainer}
        assert archs >= CMA_EXCLUDED and "cpg-6" in archs and len(archs) == 18
    assert all(parse_condition(c.name).beyond_paper for c in LARGE_CMA)
    largest = parse_condition("sepcma-mlp-2-128")
    assert largest.num_params == architecture("mlp-2-128").num_params == 18_696


@pytest.mark.parametrize("trainer", VARIANTS)
def test_the_variants_keep_the_papers_cma_es_budget_and_population(trainer):
    variant = trainers.get(trainer)
    assert variant.default_budget == trainers.CMA.default_budget == 10_000
    assert variant.unit == "evaluations" and variant.champion_file == "champion.npy"
    n = architecture("mlp-2-128").num_params
    assert variant.minimum_budget("mlp-2-128") == popsize(n) == 4 + int(3 * np.log(n))


def _first_generation_actions_at_spawn(arch: str, trainer: str) -> np.ndarray:
    """The actions (popsize, 8) that pycma's first generation of ``trainer`` on ``arch``, seed 1,
    commands from the spawn observation."""
    mlp = architecture(arch)
    state = cma._fresh(spec(trainer, arch), mlp.num_params, large_cma.VARIANTS[trainer])
    genomes = np.array(state.es.ask())
    spawn = SpiderEnv().reset()[0]
    return mlp.act_batch(mlp.layers_batch(genomes), np.tile(spawn, (len(genomes), 1)))


@pytest.mark.parametrize("trainer", VARIANTS)
def test_at_the_papers_x0_every_first_candidate_of_m2_64_holds_every_hinge_at_plus_one(trainer):
    """Why the first look's sep-CMA-ES run on m2_64 stands still (docs/methods.md §5.5): with
    genes around 0.5, the output layer sums 64 saturated units and every output clips at +1."""
    assert np.all(_first_generation_actions_at_spawn("mlp-2-64", trainer) == 1.0)
    assert not np.all(_first_generation_actions_at_spawn("mlp-2-8", trainer) == 1.0)
