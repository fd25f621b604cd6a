"""Trainers: CMA-ES (pycma) and PPO (stable-baselines3), one run each (paper, Section 2.3).

Each trainer is one module of functions and one :class:`~cpgmlp.training.trainers.base.Trainer`
below,
which says what the rest of the package needs to know of it; :func:`get` finds it by name. The
module is imported only when a run is trained or replayed (PPO imports torch).
"""

from __future__ import annotations

from cpgmlp.controllers import architecture
from cpgmlp.training.trainers.base import DEFAULT_BUDGETS, MissingChampionError, Trainer, popsize
from cpgmlp.training.trainers.ppo_policy import HYPERPARAMETERS, ppo_num_params


def _ppo_params(arch: str) -> int:
    controller = architecture(arch)
    return ppo_num_params(controller.depth, controller.width)


def _one_generation(arch: str) -> int:
    return popsize(architecture(arch).num_params)


def _one_rollout(arch: str) -> int:
    return HYPERPARAMETERS.rollout_size


def _ppo_cpg_params(arch: str) -> int:
    from cpgmlp.training.trainers.ppo_cpg_policy import num_params

    return num_params(arch)


CMA = Trainer(
    name="cma", label="CMA", kinds=("cpg", "mlp"), unit="evaluations",
    default_budget=DEFAULT_BUDGETS["cma"], smoke_budget=30, minimum_unit="one generation",
    champion_file="champion.npy", count_params=lambda arch: architecture(arch).num_params,
    minimum_budget=_one_generation,
    # measured ≈ 0.16 s per evaluation on a loaded 2-core machine (200 × 25 physics steps)
    seconds_per_unit=0.3, memory_mb=1000, threaded=True, options=("workers", "checkpoint_every"),
    module="cpgmlp.training.trainers.cma",
)
PPO = Trainer(
    name="ppo", label="PPO", kinds=("mlp",), unit="timesteps",
    default_budget=DEFAULT_BUDGETS["ppo"], smoke_budget=2048,
    minimum_unit="one rollout of the 8 environments", champion_file="model.zip",
    count_params=_ppo_params, minimum_budget=_one_rollout,
    # measured ≈ 670 timesteps/s for mlp-2-32 on a loaded 2-core machine; mlp-2-128 is slower
    seconds_per_unit=1 / 300, memory_mb=2000, threaded=False, options=(),
    module="cpgmlp.training.trainers.ppo",
)
"""The smoke budgets are 2–3 CMA-ES generations and one PPO rollout; the memory estimates are
about twice the measured peak (≈ 260 MB cma, 480 MB ppo) plus the papermill kernel."""
PPOCPG = Trainer(
    name="ppocpg", label="PPO", kinds=("cpg",), unit="timesteps",
    default_budget=DEFAULT_BUDGETS["ppo"], smoke_budget=PPO.smoke_budget,
    minimum_unit=PPO.minimum_unit, champion_file="champion.npy", count_params=_ppo_cpg_params,
    minimum_budget=PPO.minimum_budget,
    # measured ≈ 200 timesteps/s for cpg-4 on a loaded 2-core machine (a trajectory per minibatch)
    seconds_per_unit=1 / 100, memory_mb=PPO.memory_mb, threaded=False, options=(),
    module="cpgmlp.training.trainers.ppo_cpg",
)
"""PPO training CPGs (:mod:`cpgmlp.training.trainers.ppo_cpg`), beyond the paper: its group is
PPO/CPG."""


def _large_cma(name: str, label: str) -> Trainer:
    """A large-scale CMA-ES variant (beyond the paper): CMA-ES's budget, genome and files."""
    return Trainer(
        name=name, label=label, kinds=("cpg", "mlp"), unit="evaluations",
        default_budget=DEFAULT_BUDGETS["cma"], smoke_budget=CMA.smoke_budget,
        minimum_unit="one generation", champion_file=CMA.champion_file,
        count_params=CMA.count_params, minimum_budget=CMA.minimum_budget,
        seconds_per_unit=CMA.seconds_per_unit,
        # the covariance model is O(n) (sep) or O(kn) (VkD): ≈ 100 MB at n = 36,497 (bench/)
        memory_mb=CMA.memory_mb, threaded=True, options=CMA.options,
        module="cpgmlp.training.trainers.large_cma",
    )


SEPCMA = _large_cma("sepcma", "sepCMA")
VKD = _large_cma("vkd", "VkD")
"""sep-CMA-ES and VkD-CMA-ES (:mod:`cpgmlp.training.trainers.large_cma`), beyond the paper."""

_BY_NAME = {trainer.name: trainer for trainer in (CMA, PPO, SEPCMA, VKD, PPOCPG)}
TRAINERS = tuple(_BY_NAME)
"""Trainer names: CMA-ES (pycma) and PPO (stable-baselines3), the paper's; then the ones
beyond it."""
PAPER_TRAINERS = ("cma", "ppo")
"""The paper's trainers: the others make the groups beyond the paper."""


def get(name: str) -> Trainer:
    """The trainer called ``name``; ``ValueError`` naming it if there is none."""
    if name not in _BY_NAME:
        raise ValueError(f"unknown trainer {name!r}; valid trainers: {', '.join(TRAINERS)}")
    return _BY_NAME[name]


__all__ = ["CMA", "PAPER_TRAINERS", "PPO", "PPOCPG", "SEPCMA", "TRAINERS", "VKD",
           "MissingChampionError", "Trainer", "get"]
