"""PPO's policy for an architecture m^d_w: its SB3 ``policy_kwargs`` and its parameter count
(actor, critic and log-std, as the paper's Table 1 counts them). torch is imported only when
these are called, so that the grid and Table 1 need no torch to be named."""

from __future__ import annotations

import functools
from typing import Any

import numpy as np

from cpgmlp.controllers import check_mlp_shape
from cpgmlp.episode import NUM_HINGES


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
