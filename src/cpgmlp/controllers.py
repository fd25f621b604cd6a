"""Controllers (docs/methods.md §4): the CPG and the MLP that CMA-ES trains (PPO's policy lives
in ``cpgmlp.training.trainers.ppo_policy``).

A controller maps a flat float64 genome (what CMA-ES optimises) to behaviour. :class:`CPG` is open
loop: a genome gives a fixed ``(steps, 8)`` action sequence. :class:`MLP` is closed loop: a genome
gives a policy from observation to action. Both have batched forms over a population that equal the
per-genome results bit for bit, and the same descriptive attributes (``kind``, ``neighbourhood``,
``depth``, ``width``, None where they do not apply; ``label``, ``sort_key``), so that callers need
not ask which one they hold. :func:`architecture` parses names such as ``cpg-4`` and ``mlp-2-8``.
"""

from __future__ import annotations

import functools
import itertools
import math
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from cpgmlp.simulation.episode import CONTROL_PERIOD, EPISODE_STEPS, NUM_HINGES

NEIGHBOURHOODS = (0, 2, 4, 6)
"""CPG neighbourhood ranges k (module-tree distance), giving c0, c2, c4, c6."""
DEPTHS = (0, 1, 2)
"""MLP depths: 0 is the perceptron m0 (width 0), 1 and 2 are hidden-layer counts."""

Layers = list[tuple[np.ndarray, np.ndarray]]
"""An MLP's ``(W, b)`` per layer, ``W`` of shape ``(out, in)`` (with a leading population axis
when stacked)."""
Policy = Callable[[np.ndarray], np.ndarray]
"""A closed-loop controller: observation(s) to action(s), as :mod:`cpgmlp.simulation.rollout` calls
it."""

_CPG_START = (math.sqrt(2) / 2, -math.sqrt(2) / 2)
_ARCH_FORMS = "cpg-<k> with k in 0, 2, 4, 6; mlp-0-0; mlp-<d>-<w> with d in 1, 2 and w >= 1"


def _as_genome(genome: np.ndarray | Sequence[float], size: int, ndim: int = 1) -> np.ndarray:
    """``genome`` as a new float64 array whose last axis has ``size`` genes, else ``ValueError``."""
    array = np.array(genome, dtype=np.float64)
    if array.ndim != ndim or array.shape[-1] != size:
        expected = f"(P, {size})" if ndim == 2 else f"({size},)"
        raise ValueError(f"genome has shape {array.shape}, expected {expected}: {size} genes")
    if not np.isfinite(array).all():
        where = tuple(int(i) for i in np.argwhere(~np.isfinite(array))[0])
        raise ValueError(f"genome has a non-finite gene at index {where}")
    return array


# --------------------------------------------------------------------------------------------- CPG


@functools.cache
def _connected_pairs(neighbourhood: int) -> tuple[tuple[int, int], ...]:
    """Hinge pairs ``i < j`` within module-tree distance ``neighbourhood``, row-major."""
    from cpgmlp.robot import hinge_distances

    distances = hinge_distances()
    size = len(distances)
    return tuple(
        (i, j) for i in range(size) for j in range(i + 1, size) if distances[i, j] <= neighbourhood
    )


@dataclass(frozen=True)
class CPG:
    """Central pattern generator (docs/methods.md §4.1), neighbourhood range ``k`` (c0, c2, c4, c6).

    Per hinge: dx_i/dt = w_i·y_i + Σ_{j∈N(i)} w_ij·x_j (w_ji = -w_ij), dy_i/dt = -w_i·x_i, from
    x = √2/2, y = -√2/2. Genome: the 8 w_i, then w_ij per connected pair i < j, row-major.
    """

    neighbourhood: int
    kind: ClassVar[str] = "cpg"
    """The controller family, as :attr:`cpgmlp.training.trainers.base.Trainer.kinds` names it."""
    depth: ClassVar[None] = None
    """Not applicable: a CPG has no layers."""
    width: ClassVar[None] = None
    """Not applicable: a CPG has no layers."""

    def __post_init__(self) -> None:
        if not _is_int(self.neighbourhood) or self.neighbourhood not in NEIGHBOURHOODS:
            raise ValueError(
                f"CPG neighbourhood {self.neighbourhood!r} is not one of "
                f"{', '.join(map(str, NEIGHBOURHOODS))}"
            )

    @property
    def name(self) -> str:
        """Architecture name, e.g. ``cpg-4``."""
        return f"cpg-{self.neighbourhood}"

    @property
    def label(self) -> str:
        """The paper's label, e.g. ``c4``."""
        return f"c{self.neighbourhood}"

    @property
    def sort_key(self) -> tuple[int, int, int]:
        """Table 1's order: CPGs first, by neighbourhood."""
        return (0, self.neighbourhood, 0)

    @property
    def pairs(self) -> list[tuple[int, int]]:
        """Connected hinge pairs ``(i, j)``, ``i < j``, in genome order."""
        return list(_connected_pairs(self.neighbourhood))

    @property
    def num_params(self) -> int:
        """Genome length: 8 intrinsic frequencies plus one weight per connected pair."""
        return NUM_HINGES + len(_connected_pairs(self.neighbourhood))

    def coupling(self, genome: np.ndarray | Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
        """Intrinsic weights ``w`` (8,) and antisymmetric coupling matrix ``W`` (8, 8)."""
        genome = _as_genome(genome, self.num_params)
        w, coupling = self._coupling(genome[None])
        return w[0], coupling[0]

    def genome(self, w: np.ndarray, coupling: np.ndarray) -> np.ndarray:
        """The genome of ``w`` (8,) and ``coupling`` (8, 8); inverse of :meth:`coupling`."""
        w = np.asarray(w, dtype=np.float64)
        coupling = np.asarray(coupling, dtype=np.float64)
        if w.shape != (NUM_HINGES,) or coupling.shape != (NUM_HINGES, NUM_HINGES):
            raise ValueError(f"expected w (8,) and W (8, 8), got {w.shape} and {coupling.shape}")
        rows, cols = self._indices()
        genome = np.concatenate([w, coupling[rows, cols]])
        if not np.array_equal(self._coupling(genome[None])[1][0], coupling):
            raise ValueError(f"W is not antisymmetric with zeros outside the {self.name} pairs")
        return genome

    def actions(
        self, genome: np.ndarray | Sequence[float], steps: int = EPISODE_STEPS
    ) -> np.ndarray:
        """The open-loop action sequence ``(steps, 8)`` of ``genome``."""
        return self.actions_batch(_as_genome(genome, self.num_params)[None], steps)[0]

    def policy(self, genome: np.ndarray | Sequence[float]) -> np.ndarray:
        """What :func:`cpgmlp.simulation.rollout.rollout` runs for ``genome``: its
        :meth:`actions`."""
        return self.actions(genome)

    def population_policy(self, genomes: np.ndarray) -> np.ndarray:
        """What :func:`cpgmlp.simulation.rollout.rollout_many` runs for ``genomes``: their
        :meth:`actions_batch`."""
        return self.actions_batch(genomes)

    def actions_batch(self, genomes: np.ndarray, steps: int = EPISODE_STEPS) -> np.ndarray:
        """Action sequences ``(P, steps, 8)`` of a population of genomes ``(P, num_params)``.

        The first command is the start state (an RK4 step with h = 0 is the identity); each later
        one is the state after one more RK4 step of h = 0.05 s, the whole state clipped to [-1, 1].
        """
        genomes = _as_genome(genomes, self.num_params, ndim=2)
        if not _is_int(steps) or steps < 1:
            raise ValueError(f"steps must be at least 1, got {steps}")
        w, coupling = self._coupling(genomes)
        state = np.empty((len(genomes), 2, NUM_HINGES))
        state[:, 0], state[:, 1] = _CPG_START
        actions = np.empty((len(genomes), steps, NUM_HINGES))
        actions[:, 0] = state[:, 0]
        for k in range(1, steps):
            state = np.clip(_rk4_step(state, w, coupling, CONTROL_PERIOD), -1.0, 1.0)
            actions[:, k] = state[:, 0]
        return actions

    def _indices(self) -> tuple[np.ndarray, np.ndarray]:
        pairs = np.array(_connected_pairs(self.neighbourhood), dtype=int).reshape(-1, 2)
        return pairs[:, 0], pairs[:, 1]

    def _coupling(self, genomes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``w`` (P, 8) and antisymmetric ``W`` (P, 8, 8) of validated genomes (P, N)."""
        rows, cols = self._indices()
        coupling = np.zeros((len(genomes), NUM_HINGES, NUM_HINGES))
        coupling[:, rows, cols] = genomes[:, NUM_HINGES:]
        coupling[:, cols, rows] = -genomes[:, NUM_HINGES:]
        return genomes[:, :NUM_HINGES].copy(), coupling


def _cpg_derivative(state: np.ndarray, w: np.ndarray, coupling: np.ndarray) -> np.ndarray:
    """d(x, y)/dt for states (P, 2, 8), ``w`` (P, 8) and ``coupling`` (P, 8, 8)."""
    x, y = state[:, 0], state[:, 1]
    dx = w * y + np.matmul(coupling, x[..., None])[..., 0]
    return np.stack([dx, -w * x], axis=1)


def _rk4_step(state: np.ndarray, w: np.ndarray, coupling: np.ndarray, h: float) -> np.ndarray:
    """One classic fourth-order Runge-Kutta step of the CPG equations."""
    k1 = _cpg_derivative(state, w, coupling)
    k2 = _cpg_derivative(state + h / 2 * k1, w, coupling)
    k3 = _cpg_derivative(state + h / 2 * k2, w, coupling)
    k4 = _cpg_derivative(state + h * k3, w, coupling)
    return state + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


# --------------------------------------------------------------------------------------------- MLP


def check_mlp_shape(depth: int, width: int) -> None:
    """``ValueError`` unless (depth, width) is m0 (0, 0) or depth 1 or 2 with width >= 1."""
    for label, value in (("depth", depth), ("width", width)):
        if not _is_int(value):
            raise ValueError(f"MLP {label} must be an integer, got {value!r}")
    if depth not in DEPTHS:
        raise ValueError(f"MLP depth {depth} is not one of {', '.join(map(str, DEPTHS))}")
    if depth == 0 and width != 0:
        raise ValueError(f"the perceptron m0 (MLP depth 0) has width 0, got {width}")
    if depth > 0 and width < 1:
        raise ValueError(f"MLP of depth {depth} needs width >= 1, got {width}")


@dataclass(frozen=True)
class MLP:
    """Multi-layer perceptron m^d_w (docs/methods.md §4.2): 8 -> [w]*d -> 8, tanh hidden, output
    clipped.

    Computed in float64. Genome: per layer in order, ``W`` (out x in, row-major) then ``b``.
    """

    depth: int
    width: int
    kind: ClassVar[str] = "mlp"
    """The controller family, as :attr:`cpgmlp.training.trainers.base.Trainer.kinds` names it."""
    neighbourhood: ClassVar[None] = None
    """Not applicable: an MLP has no neighbourhood range."""

    def __post_init__(self) -> None:
        check_mlp_shape(self.depth, self.width)

    @property
    def name(self) -> str:
        """Architecture name, e.g. ``mlp-2-8`` (``mlp-0-0`` for the perceptron)."""
        return f"mlp-{self.depth}-{self.width}"

    @property
    def label(self) -> str:
        """The paper's label, e.g. ``m2_8`` (``m0_0`` for the perceptron)."""
        return f"m{self.depth}_{self.width}"

    @property
    def sort_key(self) -> tuple[int, int, int]:
        """Table 1's order: MLPs after the CPGs, by depth, then width."""
        return (1, self.depth, self.width)

    @property
    def sizes(self) -> tuple[int, ...]:
        """Layer sizes from input to output, e.g. ``(8, 16, 16, 8)``."""
        return (NUM_HINGES, *[self.width] * self.depth, NUM_HINGES)

    @property
    def num_params(self) -> int:
        """Genome length: weights and biases of every layer."""
        return sum((n_in + 1) * n_out for n_in, n_out in self._shapes())

    def _shapes(self) -> list[tuple[int, int]]:
        """``(in, out)`` of each layer."""
        return list(itertools.pairwise(self.sizes))

    def layers(self, genome: np.ndarray | Sequence[float]) -> Layers:
        """The ``(W, b)`` of each layer, unpacked from ``genome`` (copied from it)."""
        stacked = self.layers_batch(_as_genome(genome, self.num_params)[None])
        return [(weights[0], bias[0]) for weights, bias in stacked]

    def layers_batch(self, genomes: np.ndarray) -> Layers:
        """Stacked layers ``[(W (P, out, in), b (P, out)), ...]`` of genomes ``(P, num_params)``."""
        genomes = _as_genome(genomes, self.num_params, ndim=2)
        layers, start = [], 0
        for n_in, n_out in self._shapes():
            weights = genomes[:, start : start + n_out * n_in].reshape(-1, n_out, n_in)
            start += n_out * n_in
            layers.append((weights, genomes[:, start : start + n_out]))
            start += n_out
        return layers

    def genome(self, layers: Layers) -> np.ndarray:
        """The genome of one network's ``layers``; inverse of :meth:`layers`."""
        expected = [((n_out, n_in), (n_out,)) for n_in, n_out in self._shapes()]
        got = [(np.shape(weights), np.shape(bias)) for weights, bias in layers]
        if got != expected:
            raise ValueError(f"{self.name} layers have shapes {got}, expected {expected}")
        parts = [np.ravel(part) for layer in layers for part in layer]
        return np.concatenate(parts).astype(np.float64)

    def act(
        self, genome_or_layers: np.ndarray | Sequence[float] | Layers, obs: np.ndarray
    ) -> np.ndarray:
        """The action (8,) for observation ``obs`` (clipped to [-1, 1] first)."""
        layers = genome_or_layers if _is_layers(genome_or_layers) else self.layers(genome_or_layers)
        signal = np.clip(np.asarray(obs, dtype=np.float64), -1.0, 1.0)
        for index, (weights, bias) in enumerate(layers):
            signal = weights @ signal + bias
            if index < self.depth:
                signal = np.tanh(signal)
        return np.clip(signal, -1.0, 1.0)

    def act_batch(self, stacked_layers: Layers, obs: np.ndarray) -> np.ndarray:
        """Actions (P, 8) of a population's stacked layers, one observation (P, 8) per member."""
        signal = np.clip(np.asarray(obs, dtype=np.float64), -1.0, 1.0)
        for index, (weights, bias) in enumerate(stacked_layers):
            signal = np.matmul(weights, signal[..., None])[..., 0] + bias
            if index < self.depth:
                signal = np.tanh(signal)
        return np.clip(signal, -1.0, 1.0)

    def policy(self, genome: np.ndarray | Sequence[float]) -> Policy:
        """A controller ``obs -> action`` for :func:`cpgmlp.simulation.rollout.rollout` (unpacked
        once)."""
        layers = self.layers(genome)
        return functools.partial(self.act, layers)

    def population_policy(self, genomes: np.ndarray) -> Policy:
        """A population controller ``obs (P, 8) -> actions (P, 8)`` of ``genomes`` for
        :func:`cpgmlp.simulation.rollout.rollout_many` (unpacked once)."""
        return functools.partial(self.act_batch, self.layers_batch(genomes))


def _is_int(value: Any) -> bool:
    return isinstance(value, int | np.integer) and not isinstance(value, bool)


def _is_layers(value: Any) -> bool:
    return isinstance(value, list | tuple) and len(value) > 0 and isinstance(value[0], tuple)


# ------------------------------------------------------------------------------------------- names

_NUMBER = r"(0|[1-9][0-9]*)"
ARCH_PATTERN = rf"cpg-{_NUMBER}|mlp-{_NUMBER}-{_NUMBER}"
"""The grammar of architecture names (no leading zeros): the one regular expression that the
config schema, the workflow's wildcards and :func:`architecture` share."""
_CPG_NAME = re.compile(rf"cpg-{_NUMBER}")
_MLP_NAME = re.compile(rf"mlp-{_NUMBER}-{_NUMBER}")


@functools.cache
def architecture(name: str) -> CPG | MLP:
    """The controller named ``cpg-<k>`` or ``mlp-<d>-<w>``, else a one-line ``ValueError``."""
    cpg = _CPG_NAME.fullmatch(name) if isinstance(name, str) else None
    mlp = _MLP_NAME.fullmatch(name) if isinstance(name, str) else None
    try:
        if cpg:
            return CPG(int(cpg[1]))
        if mlp:
            return MLP(int(mlp[1]), int(mlp[2]))
        reason = "malformed"
    except ValueError as error:
        reason = str(error)
    raise ValueError(f"unknown architecture {name!r}: {reason}; valid forms: {_ARCH_FORMS}")
