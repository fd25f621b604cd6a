"""Large-scale CMA-ES for the MLPs too big for full CMA-ES (docs/methods.md §5.5, beyond the
paper): sep-CMA-ES, a diagonal covariance (pycma's ``CMA_diagonal``), and VkD-CMA-ES, a diagonal
plus k adapted directions (pycma's restricted Gaussian sampler ``GaussVkDSampler``), as the paper's
§4.1 suggests after Varelas et al. (2018).

Everything else is the full CMA-ES of :mod:`cpgmlp.training.trainers.cma`: x0 = 0.5, σ0 = 0.5, its
stopping options, the budget, the checkpoints, the champion file and the batch engine that
evaluates and replays the genomes.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from cma.restricted_gaussian_sampler import GaussVkDSampler

from cpgmlp.training.trainers import cma
from cpgmlp.training.trainers.base import RunSpec, TrainingResult

VARIANTS: dict[str, dict[str, Any]] = {
    "sepcma": {"CMA_diagonal": True},
    "vkd": GaussVkDSampler.extend_cma_options({}),
}
"""Per trainer name, the pycma options of its covariance model (VkD: pycma's own set, which
also switches off active CMA and lets the sampler adapt the step size)."""

save_champion = cma.save_champion
load_policy = cma.load_policy
load_genome = cma.load_genome
replay = cma.replay


def train(spec: RunSpec, workdir: Path, progress: bool = False) -> TrainingResult:
    """Run (or resume) one large-scale CMA-ES training: :func:`cpgmlp.training.trainers.cma.train`
    with
    the variant of ``spec.trainer``."""
    return cma.train(spec, workdir, progress, variant=VARIANTS[spec.trainer])
