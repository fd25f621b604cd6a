"""The PPO/CPG policy (docs/methods.md §5.4): a CPG as the Gaussian mean of an SB3 actor-critic.

:class:`StepObservation` appends the control step to the observation; :class:`CPGMean` is the
actor's mean, the CPG of ``cpgmlp.controllers.CPG`` integrated differentiably in torch (float64,
the same RK4 formulas) for its genome θ, indexed by that step; :class:`CPGPolicy` is SB3's
``ActorCriticPolicy`` with this mean, its state-independent log-std and a linear critic on the
observation and the step.
"""

from __future__ import annotations

import functools
import math
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3.common.policies import ActorCriticPolicy

from cpgmlp.controllers import CPG
from cpgmlp.simulation.episode import CONTROL_PERIOD, EPISODE_STEPS, NUM_HINGES
from cpgmlp.training import trainers

X0 = 0.5
"""Every gene of the initial genome, as CMA-ES's x0 (docs/methods.md §5.1)."""
_CPG_START = (math.sqrt(2) / 2, -math.sqrt(2) / 2)


class StepObservation(gym.Wrapper):
    """An env whose observation gets a last entry k / 200, k the control steps taken (0–200).

    The action of control step k + 1 is the CPG's command k (``CPG.actions(θ)[k]``), so the
    observation before it carries k.
    """

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.observation_space = observation_space()

    def reset(self, **kwargs: Any) -> tuple[np.ndarray, dict[str, Any]]:
        observation, info = self.env.reset(**kwargs)
        return _with_step(observation, info), info

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        observation, reward, terminated, truncated, info = self.env.step(action)
        return _with_step(observation, info), reward, terminated, truncated, info


def _with_step(observation: np.ndarray, info: dict[str, Any]) -> np.ndarray:
    return np.append(observation, info["step"] / EPISODE_STEPS).astype(np.float32)


def step_index(observation: torch.Tensor) -> torch.Tensor:
    """The control step k (int64) of each :class:`StepObservation` row of ``observation``."""
    return torch.round(observation[..., -1] * EPISODE_STEPS).long().clamp(0, EPISODE_STEPS)


def cpg_trajectory(cpg: CPG, genome: torch.Tensor, steps: int = EPISODE_STEPS + 1) -> torch.Tensor:
    """The commands ``(steps, 8)`` of ``genome`` (float64, differentiable), equal to
    ``cpg.actions(genome, steps)`` to rounding: the same RK4 step, clipped, from the same start.
    """
    start = np.repeat(_CPG_START, NUM_HINGES)
    return _ClippedRecurrence.apply(rk4_map(cpg, genome), start, steps)[:, :NUM_HINGES]


def rk4_map(cpg: CPG, genome: torch.Tensor) -> torch.Tensor:
    """The classic RK4 step of h = 0.05 s of the CPG equations as the matrix ``M`` (16, 16) of
    state (x, y) to next state: the equations are linear, ds/dt = A s, so the four stages
    give M = I + hA + (hA)²/2 + (hA)³/6 + (hA)⁴/24."""
    rows, cols = torch.tensor(cpg.pairs, dtype=torch.long).reshape(-1, 2).T
    upper = torch.zeros(NUM_HINGES, NUM_HINGES, dtype=genome.dtype).index_put(
        (rows, cols), genome[NUM_HINGES:]
    )
    w = torch.diag(genome[:NUM_HINGES])
    system = torch.cat([torch.cat([upper - upper.T, w], 1),
                        torch.cat([-w, torch.zeros_like(w)], 1)]) * CONTROL_PERIOD
    square = system @ system
    identity = torch.eye(2 * NUM_HINGES, dtype=genome.dtype)
    return identity + system + square / 2 + square @ system / 6 + square @ square / 24


class _ClippedRecurrence(torch.autograd.Function):
    """States s_0 = start, s_k = clip(M s_{k-1}, -1, 1), ``(steps, 16)``, differentiable in M.

    A numpy loop forward and backward: autograd over 200 tiny torch steps costs ten times more.
    """

    @staticmethod
    def forward(ctx: Any, step_map: torch.Tensor, start: np.ndarray, steps: int) -> torch.Tensor:
        matrix = step_map.detach().numpy()
        states = np.empty((steps, len(start)))
        before = np.empty((steps - 1, len(start)))
        states[0] = start
        for k in range(1, steps):
            np.dot(matrix, states[k - 1], out=before[k - 1])
            np.minimum(np.maximum(before[k - 1], -1.0), 1.0, out=states[k])
        ctx.matrix, ctx.states, ctx.inside = matrix, states, np.abs(before) <= 1.0
        return torch.from_numpy(states.copy())

    @staticmethod
    def backward(ctx: Any, grad: torch.Tensor) -> tuple[torch.Tensor, None, None]:
        grad_states = grad.numpy().copy()
        grad_before = np.empty(ctx.inside.shape)
        transposed = np.ascontiguousarray(ctx.matrix.T)
        for k in range(len(grad_states) - 1, 0, -1):
            np.multiply(grad_states[k], ctx.inside[k - 1], out=grad_before[k - 1])
            grad_states[k - 1] += transposed @ grad_before[k - 1]
        return torch.from_numpy(grad_before.T @ ctx.states[:-1]), None, None


class CPGMean(torch.nn.Module):
    """The actor's mean: command k of the CPG trajectory of the trainable genome θ (float64),
    k read from the observation's last entry (the actor reads nothing else)."""

    def __init__(self, neighbourhood: int) -> None:
        super().__init__()
        self.cpg = CPG(neighbourhood)
        self.genome = torch.nn.Parameter(torch.full((self.cpg.num_params,), X0,
                                                    dtype=torch.float64))

    def forward(self, observation: torch.Tensor) -> torch.Tensor:
        """The mean actions ``(B, 8)`` of observations ``(B, 9)``: one trajectory, indexed."""
        commands = cpg_trajectory(self.cpg, self.genome)
        return commands[step_index(observation)].to(observation.dtype)


class CPGPolicy(ActorCriticPolicy):
    """SB3's actor-critic with a :class:`CPGMean` actor for the CPG c``neighbourhood``.

    ``net_arch`` is empty for both heads: the actor's latent is the observation itself (read
    only for its step), the critic is linear on the observation and the step.
    """

    def __init__(self, *args: Any, neighbourhood: int, **kwargs: Any) -> None:
        self.neighbourhood = neighbourhood
        super().__init__(*args, **kwargs)

    def _build(self, lr_schedule: Any) -> None:
        super()._build(lr_schedule)
        self.action_net = CPGMean(self.neighbourhood)
        self.optimizer = self.optimizer_class(self.parameters(), lr=lr_schedule(1),
                                              **self.optimizer_kwargs)

    def genome(self) -> np.ndarray:
        """The CPG genome θ, a float64 copy: the deterministic policy is this open-loop CPG."""
        return self.action_net.genome.detach().numpy().copy()


def policy_kwargs(arch: str) -> dict[str, Any]:
    """``policy_kwargs`` of :class:`CPGPolicy` for ``cpg-<k>``: tanh, orthogonal init (the
    critic), log-std 0, as the paper's PPO (docs/methods.md §4.3)."""
    return {
        "neighbourhood": trainers.PPOCPG.controller(arch).neighbourhood,
        "net_arch": {"pi": [], "vf": []},
        "activation_fn": torch.nn.Tanh,
        "ortho_init": True,
        "log_std_init": 0.0,
    }


def observation_space() -> gym.spaces.Box:
    """The observation space of :class:`StepObservation`: ``SpiderEnv``'s and k / 200."""
    low = np.append(np.full(NUM_HINGES, -1.0, np.float32), np.float32(0.0))
    return gym.spaces.Box(low, np.ones(NUM_HINGES + 1, np.float32), dtype=np.float32)


def make_policy(arch: str) -> CPGPolicy:
    """A fresh :class:`CPGPolicy` of ``arch``, leaving torch's global random state untouched."""
    action_space = gym.spaces.Box(-1.0, 1.0, (NUM_HINGES,), np.float32)
    with torch.random.fork_rng(devices=[]):
        return CPGPolicy(observation_space(), action_space, lambda _: 0.0, **policy_kwargs(arch))


@functools.cache
def num_params(arch: str) -> int:
    """Parameters of the PPO/CPG policy of ``arch``: genome θ, log-std and critic (Table 1)."""
    return sum(parameter.numel() for parameter in make_policy(arch).parameters())
