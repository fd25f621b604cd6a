"""CMA-ES training of CPG and MLP genomes with pycma (docs/methods.md §5).

x0 = 0.5 for every gene, sigma0 = 0.5, no bounds, ``tolfun = 0`` and ``tolflatfitness = 10``,
every other option pycma's default (pycma's screen and file output are switched off, which does
not change the search). pycma minimises, so it is told ``-fitness``. The budget in evaluations
is checked before each generation; the champion is the best genome ever evaluated. Each
generation is evaluated as one ``mujoco.batch.Batch`` on ``workers`` threads, which does not
change any result.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import cma
import mujoco
import numpy as np
from tqdm.auto import tqdm

from cpgmlp.controllers import CPG, MLP, architecture
from cpgmlp.robot import build_model
from cpgmlp.simulation.episode import EpisodeRecord
from cpgmlp.simulation.rewards import episodic, needs_contact
from cpgmlp.simulation.rollout import Controller, rollout_many
from cpgmlp.training.checkpoint import load_checkpoint, save_checkpoint
from cpgmlp.training.run_folder import CHECKPOINT, damaged
from cpgmlp.training.trainers.base import RunSpec, TrainingResult

X0 = 0.5
SIGMA0 = 0.5
OPTIONS: dict[str, Any] = {"tolfun": 0, "tolflatfitness": 10}
"""The options docs/methods.md §5 sets; all others are pycma's defaults."""
QUIET = {"verbose": -9, "verb_disp": 0, "verb_log": 0}
"""Output-only options: no screen output, no ``outcmaes/`` files."""


def evaluate_genomes(
    controller: CPG | MLP,
    genomes: np.ndarray,
    model: mujoco.MjModel,
    workers: int = 1,
    contact: bool = True,
) -> list[EpisodeRecord]:
    """One episode per genome (rows of ``genomes``), stepped as one batch."""
    genomes = np.atleast_2d(np.asarray(genomes, dtype=float))
    return rollout_many(controller.population_policy(genomes), len(genomes), model=model,
                        workers=workers, contact=contact)


@dataclass
class _State:
    """Everything needed to continue a run exactly: pickled as the checkpoint of the run
    :func:`_run_key` names (:mod:`cpgmlp.training.checkpoint`)."""

    es: cma.CMAEvolutionStrategy
    numpy_random: tuple
    champion: np.ndarray | None = None
    champion_fitness: float = -np.inf
    curve: list[dict[str, float]] = field(default_factory=list)


def _run_key(spec: RunSpec) -> dict[str, Any]:
    return {"trainer": spec.trainer, "reward": spec.reward, "arch": spec.arch, "seed": spec.seed,
            "quirk_set": spec.quirk_set.name, "servo": spec.servo}


def _fresh(spec: RunSpec, num_params: int, variant: Mapping[str, Any]) -> _State:
    options = {**OPTIONS, **variant, **QUIET, "seed": spec.seed}
    es = cma.CMAEvolutionStrategy(np.full(num_params, X0), SIGMA0, options)
    return _State(es=es, numpy_random=np.random.get_state())


def _save(spec: RunSpec, state: _State, path: Path) -> None:
    state.numpy_random = np.random.get_state()
    save_checkpoint(path, _run_key(spec), state)


def _load(spec: RunSpec, path: Path) -> _State | None:
    """The state checkpointed at ``path``, numpy's random state restored; None if there is
    none, or if it could not be loaded and was set aside (:func:`load_checkpoint`)."""
    return load_checkpoint(path, _run_key(spec), _restored)


def _restored(state: Any) -> _State:
    """``state`` if it is a whole :class:`_State`, with numpy's random state set from it."""
    if not isinstance(state, _State):
        raise TypeError(f"the state is a {type(state).__name__}, not a CMA-ES state")
    missing = [item.name for item in fields(_State) if not hasattr(state, item.name)]
    if missing:
        raise TypeError(f"the CMA-ES state lacks {', '.join(missing)}")
    np.random.set_state(state.numpy_random)
    return state


def _stop_reason(es: cma.CMAEvolutionStrategy) -> str:
    """The pycma stop criteria that fired, or "budget"."""
    fired = es.stop()
    return ", ".join(sorted(fired)) if fired else "budget"


def train(spec: RunSpec, workdir: Path, progress: bool = False,
          variant: Mapping[str, Any] | None = None) -> TrainingResult:
    """Run (or resume from ``workdir``) one CMA-ES training and return its champion.

    ``variant``: pycma options that change the covariance model (the large-scale variants of
    :mod:`cpgmlp.training.trainers.large_cma`); None is the full CMA-ES of the paper.

    The state is checkpointed to ``workdir`` every ``spec.checkpoint_every`` generations, with
    numpy's global random state that pycma samples from, so a resumed run ends with the same
    champion as an uninterrupted one.
    """
    controller = architecture(spec.arch)
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    checkpoint = workdir / CHECKPOINT
    state = _load(spec, checkpoint) or _fresh(spec, controller.num_params, variant or {})
    model = build_model(spec.servo)
    es = state.es
    bar = tqdm(total=spec.budget, initial=es.countevals, disable=not progress, unit="eval",
               desc=f"{spec.reward} {spec.trainer}-{spec.arch} seed {spec.seed}")
    while es.countevals < spec.budget and not es.stop():
        genomes = np.array(es.ask())
        records = evaluate_genomes(controller, genomes, model, spec.workers,
                                   contact=needs_contact(spec.reward))
        fitness = np.array([episodic(spec.reward, record) for record in records])
        es.tell(list(genomes), list(-fitness))
        best = int(np.argmax(fitness))
        if fitness[best] > state.champion_fitness:
            state.champion, state.champion_fitness = genomes[best].copy(), float(fitness[best])
        state.curve.append({
            "generation": es.countiter,
            "evaluations": es.countevals,
            "champion": state.champion_fitness,
            "generation_best": float(fitness[best]),
            "generation_median": float(np.median(fitness)),
            "sigma": float(es.sigma),
        })
        bar.update(len(genomes))
        if es.countiter % spec.checkpoint_every == 0:
            _save(spec, state, checkpoint)
    bar.close()
    _save(spec, state, checkpoint)
    final = evaluate_genomes(controller, state.champion, model)[0]
    return TrainingResult(
        champion=state.champion,
        final_episode=final,
        curve=state.curve,
        used=es.countevals,
        stop_reason=_stop_reason(es),
        extra={"popsize": es.popsize, "generations": es.countiter,
               "champion_fitness": state.champion_fitness},
        options={"x0": X0, "sigma0": SIGMA0, "popsize": es.popsize, "seed": spec.seed,
                 "bounds": None, **{key: es.opts[key] for key in (*OPTIONS, *(variant or {}))}},
    )


def genome_policy(arch: str, genome: np.ndarray) -> np.ndarray | Controller:
    """One genome as :func:`cpgmlp.simulation.rollout.rollout` runs it: a CPG's open-loop action
    sequence,
    an MLP's closed-loop controller."""
    return architecture(arch).policy(genome)


def save_champion(genome: np.ndarray, path: Path) -> None:
    np.save(path, genome)


def load_genome(path: Path, arch: str) -> np.ndarray:
    """The genome saved at ``path``; :class:`~cpgmlp.training.run_folder.RunFolderError` naming the
    file
    and what to do if it cannot be read or its shape is not ``arch``'s."""
    try:
        genome = np.load(path, allow_pickle=False)
    except FileNotFoundError:
        raise
    except (OSError, ValueError, EOFError) as error:  # truncated, or not an .npy file
        raise damaged(path, f"not a whole genome ({error})") from None
    expected = (architecture(arch).num_params,)
    if genome.shape != expected:
        raise damaged(path, f"the genome has shape {genome.shape}, expected {expected} for "
                            f"{arch}")
    return genome


def load_policy(path: Path, arch: str) -> np.ndarray | Controller:
    """The genome saved at ``path`` as :func:`cpgmlp.simulation.rollout.rollout` runs it."""
    return genome_policy(arch, load_genome(path, arch))


def replay(path: Path, arch: str, model: mujoco.MjModel) -> EpisodeRecord:
    """The episode of the genome saved at ``path``, on the batch engine CMA-ES evaluates with."""
    return evaluate_genomes(architecture(arch), load_genome(path, arch), model)[0]

