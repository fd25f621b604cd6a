"""PPO's settings and its policy for an architecture m^d_w: the hyperparameters, the SB3
``policy_kwargs`` and the parameter count (actor, critic and log-std, as the paper's Table 1
counts them). torch is imported only when these are called, so that the grid, its budgets and
Table 1 need no torch to be named."""

from __future__ import annotations

import functools
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from cpgmlp.controllers import check_mlp_shape
from cpgmlp.simulation.episode import NUM_HINGES


@dataclass(frozen=True)
class PPOHyperparameters:
    """The PPO settings of docs/methods.md §5; ``n_envs`` environments step together."""

    n_envs: int = 8
    n_steps: int = 256
    batch_size: int = 32
    n_epochs: int = 10
    learning_rate: float = 2.5e-4
    gamma: float = 0.99
    gae_lambda: float = 0.95
    clip_range: float = 0.2
    ent_coef: float = 0.0
    vf_coef: float = 0.5
    max_grad_norm: float = 0.5
    normalize_advantage: bool = True
    device: str = "cpu"

    @property
    def rollout_size(self) -> int:
        """Timesteps collected between two policy updates."""
        return self.n_envs * self.n_steps

    def ppo_kwargs(self) -> dict[str, Any]:
        """Keyword arguments of ``stable_baselines3.PPO`` (all fields but ``n_envs``)."""
        kwargs = asdict(self)
        del kwargs["n_envs"]
        return kwargs


HYPERPARAMETERS = PPOHyperparameters()


def ppo_policy_kwargs(depth: int, width: int) -> dict[str, Any]:
    """``policy_kwargs`` of SB3's ``MlpPolicy`` for m^d_w: tanh, orthogonal init, log-std 0."""
    import torch

    check_mlp_shape(depth, width)
    return {
        "net_arch": {"pi": [width] * depth, "vf": [width] * depth},
        "activation_fn": torch.nn.Tanh,
        "ortho_init": True,
        "log_std_init": 0.0,
    }


@functools.cache
def ppo_num_params(depth: int, width: int) -> int:
    """Parameters of a real SB3 ``ActorCriticPolicy`` for m^d_w: actor, critic and log-std.

    Building it leaves torch's global random state untouched, so seeded runs stay reproducible.
    """
    import gymnasium
    import torch
    from stable_baselines3.common.policies import ActorCriticPolicy

    space = gymnasium.spaces.Box(-1.0, 1.0, (NUM_HINGES,), np.float32)
    with torch.random.fork_rng(devices=[]):
        policy = ActorCriticPolicy(space, space, lambda _: 0.0, **ppo_policy_kwargs(depth, width))
    return sum(parameter.numel() for parameter in policy.parameters())
