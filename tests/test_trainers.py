"""The trainer registry and the interface its modules implement."""

import dataclasses
import sys
import types

import pytest

from cpgmlp.training import trainers
from cpgmlp.training.trainers.base import (
    IMPLEMENTATION_FUNCTIONS,
    TrainerImplementation,
    check_implementation,
)


@pytest.mark.parametrize("name", trainers.TRAINERS)
def test_every_registered_module_implements_the_interface(name):
    implementation = trainers.get(name).implementation
    assert isinstance(implementation, TrainerImplementation)
    assert implementation.__name__ == trainers.get(name).module


def test_a_module_missing_functions_is_refused_naming_them(monkeypatch, tmp_path):
    module = types.ModuleType("cpgmlp_half_a_trainer")
    module.train = lambda spec, workdir, progress=False: None
    module.save_champion = lambda champion, path: None
    monkeypatch.setitem(sys.modules, module.__name__, module)
    trainer = dataclasses.replace(trainers.CMA, module=module.__name__)
    with pytest.raises(TypeError, match=r"'cpgmlp_half_a_trainer' does not define "
                                        r"load_policy, load_genome, replay \("):
        trainer.champion_policy(tmp_path, "cpg-4")


def test_a_non_callable_attribute_is_not_a_function():
    module = types.ModuleType("cpgmlp_not_callable")
    for name in IMPLEMENTATION_FUNCTIONS:
        setattr(module, name, print)
    module.replay = "not a function"
    with pytest.raises(TypeError, match=r"does not define replay \("):
        check_implementation(module)


@pytest.mark.parametrize(("trainer", "arch", "message"), [
    (trainers.PPO, "cpg-4", "PPO trains MLPs only, not the architecture 'cpg-4'"),
    (trainers.PPOCPG, "mlp-0-0", "PPO trains CPGs only, not the architecture 'mlp-0-0'"),
])
def test_a_trainer_refuses_a_controller_of_another_kind(trainer, arch, message):
    with pytest.raises(ValueError, match=message):
        trainer.controller(arch)


def test_a_trainer_gives_the_controllers_it_trains():
    assert trainers.CMA.controller("cpg-4").kind == "cpg"
    assert trainers.CMA.controller("mlp-2-8").kind == "mlp"
    assert trainers.CMA.trains == "CPGs and MLPs"
