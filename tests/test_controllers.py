"""Tests of cpgmlp.controllers against values worked out by hand from docs/methods.md §4."""

from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np
import pytest

from cpgmlp.controllers import CPG, MLP, architecture
from cpgmlp.training.trainers.ppo_policy import ppo_num_params, ppo_policy_kwargs

S = math.sqrt(2) / 2
H = 0.05
WIDTHS = (1, 2, 4, 8, 16, 32, 64, 128)


# ------------------------------------------------------------------------------------------- CPG


def spec_distance(i: int, j: int) -> int:
    """Module-tree distance of docs/methods.md §4 (hinge 2l is leg l's hip, 2l + 1 its knee)."""
    (leg_i, knee_i), (leg_j, knee_j) = divmod(i, 2), divmod(j, 2)
    if not knee_i and not knee_j:
        return 2
    if knee_i and knee_j:
        return 6
    return 2 if leg_i == leg_j else 4


def spec_pairs(k: int) -> list[tuple[int, int]]:
    return [(i, j) for i in range(8) for j in range(i + 1, 8) if spec_distance(i, j) <= k]


def hand_rk4_pair(wa: float, wb: float, c: float, state: tuple[float, ...]) -> tuple[float, ...]:
    """One RK4 step (h = 0.05) of two hinges a < b coupled by w_ab = c, state (xa, ya, xb, yb)."""

    def f(xa: float, ya: float, xb: float, yb: float) -> tuple[float, ...]:
        return (wa * ya + c * xb, -wa * xa, wb * yb - c * xa, -wb * xb)

    k1 = f(*state)
    k2 = f(*(s + H / 2 * d for s, d in zip(state, k1, strict=True)))
    k3 = f(*(s + H / 2 * d for s, d in zip(state, k2, strict=True)))
    k4 = f(*(s + H * d for s, d in zip(state, k3, strict=True)))
    return tuple(
        s + H / 6 * (d1 + 2 * d2 + 2 * d3 + d4)
        for s, d1, d2, d3, d4 in zip(state, k1, k2, k3, k4, strict=True)
    )


def clip(values: tuple[float, ...]) -> tuple[float, ...]:
    return tuple(min(1.0, max(-1.0, v)) for v in values)


@pytest.mark.parametrize(
    ("k", "pairs", "params"), [(0, 0, 8), (2, 10, 18), (4, 22, 30), (6, 28, 36)]
)
def test_cpg_pair_and_parameter_counts(k: int, pairs: int, params: int) -> None:
    cpg = CPG(k)
    assert len(cpg.pairs) == pairs
    assert cpg.num_params == params


@pytest.mark.parametrize("k", [0, 2, 4, 6])
def test_cpg_pairs_follow_spec_distances_in_row_major_order(k: int) -> None:
    assert CPG(k).pairs == spec_pairs(k)


def test_cpg_2_pairs_are_hip_knee_of_a_leg_and_hip_hip() -> None:
    expected = [(0, 1), (0, 2), (0, 4), (0, 6), (2, 3), (2, 4), (2, 6), (4, 5), (4, 6), (6, 7)]
    assert CPG(2).pairs == expected


@pytest.mark.parametrize("k", [1, 3, 5, 8, -2])
def test_cpg_rejects_other_neighbourhoods(k: int) -> None:
    with pytest.raises(ValueError, match=f"neighbourhood {k} "):
        CPG(k)


def test_cpg_gene_order() -> None:
    cpg = CPG(4)
    w, coupling = cpg.coupling(np.arange(1.0, 31.0))
    np.testing.assert_array_equal(w, np.arange(1.0, 9.0))
    expected = np.zeros((8, 8))
    for index, (i, j) in enumerate(spec_pairs(4)):
        expected[i, j], expected[j, i] = 9 + index, -(9 + index)
    np.testing.assert_array_equal(coupling, expected)
    assert (
        coupling[0, 1] == 9 and coupling[0, 3] == 11 and coupling[1, 2] == 16
    )  # hinge 0 pairs with all 7 others


def test_cpg_coupling_is_antisymmetric_and_genome_inverts_it() -> None:
    cpg = CPG(6)
    genome = np.random.default_rng(3).normal(size=36)
    w, coupling = cpg.coupling(genome)
    np.testing.assert_array_equal(coupling, -coupling.T)
    np.testing.assert_array_equal(cpg.genome(w, coupling), genome)


def test_cpg_genome_rejects_couplings_it_cannot_encode() -> None:
    cpg = CPG(2)
    w, coupling = cpg.coupling(np.ones(18))
    coupling[1, 3] = 0.5  # knee-knee: distance 6, outside c2
    with pytest.raises(ValueError, match="antisymmetric"):
        cpg.genome(w, coupling)
    coupling[1, 3], coupling[0, 1] = 0.0, 2.0  # W[1, 0] is still -1
    with pytest.raises(ValueError, match="antisymmetric"):
        cpg.genome(w, coupling)


def test_cpg_genome_length_is_checked() -> None:
    with pytest.raises(ValueError, match=r"\(29,\).*30 genes"):
        CPG(4).actions(np.zeros(29))
    with pytest.raises(ValueError, match="30 genes"):
        CPG(4).actions_batch(np.zeros((3, 18)))


def test_cpg_first_command_is_the_start_state() -> None:
    genome = np.random.default_rng(0).normal(scale=10, size=36)
    actions = CPG(6).actions(genome)
    assert actions.shape == (200, 8)
    assert actions.dtype == np.float64
    np.testing.assert_array_equal(actions[0], np.full(8, S))


def test_cpg_rk4_steps_match_hand_computation() -> None:
    # c2 with w_0 = 1.5, w_1 = -2, w_2 = 0.3, w_01 = 0.7 (gene 8), w_23 = -0.4 (gene 12).
    genome = np.zeros(18)
    genome[[0, 1, 2, 8, 12]] = [1.5, -2.0, 0.3, 0.7, -0.4]
    actions = CPG(2).actions(genome, steps=3)
    legs = [hand_rk4_pair(1.5, -2.0, 0.7, (S, -S, S, -S))]
    legs.append(hand_rk4_pair(0.3, 0.0, -0.4, (S, -S, S, -S)))
    for step in (1, 2):
        x = [legs[0][0], legs[0][2], legs[1][0], legs[1][2], S, S, S, S]
        np.testing.assert_allclose(actions[step], x, rtol=1e-14, atol=1e-15)
        legs = [hand_rk4_pair(1.5, -2.0, 0.7, legs[0]), hand_rk4_pair(0.3, 0.0, -0.4, legs[1])]


def test_cpg_one_step_closed_form() -> None:
    # Uncoupled oscillator, theta = h·w: RK4 multiplies (x, y) by
    # [[c, s], [-s, c]] with c = 1 - θ²/2 + θ⁴/24, s = θ - θ³/6.
    theta = 0.05 * 3.0
    c, s = 1 - theta**2 / 2 + theta**4 / 24, theta - theta**3 / 6
    genome = np.zeros(8)
    genome[0] = 3.0
    x1 = CPG(0).actions(genome, steps=2)[1, 0]
    assert x1 == pytest.approx(S * c - S * s, rel=1e-14)


def test_cpg_x_is_clipped() -> None:
    # w = 80 gives θ = 4: c = 11/3, s = -20/3, so one step sends x = S to S·(c - s) = 7.31 -> 1.
    assert hand_rk4_pair(80.0, 0.0, 0.0, (S, -S, S, -S))[0] == pytest.approx(S * 31 / 3)
    genome = np.zeros(8)
    genome[0] = 80.0
    assert CPG(0).actions(genome, steps=2)[1, 0] == 1.0
    assert np.abs(CPG(6).actions(np.full(36, 50.0))).max() <= 1.0


def test_cpg_y_is_clipped_too() -> None:
    # w = 70 gives θ = 3.5: c = 1.1276, s = -3.6458 and (x, y) -> (c·x + s·y, c·y - s·x).
    # Clipping x and y, the state goes (S, -S) -> (1, 1) -> (-1, 1) -> (-1, -1) -> (1, -1).
    # Clipping x only, y goes 1.78, 5.65, 2.73 and x_4 = -c + s·2.73 = -11.1 -> -1.
    genome = np.zeros(8)
    genome[0] = 70.0
    actions = CPG(0).actions(genome, steps=5)
    np.testing.assert_array_equal(actions[1:, 0], [1.0, -1.0, -1.0, 1.0])
    state = (S, -S, S, -S)
    for step in range(1, 5):
        state = clip(hand_rk4_pair(70.0, 0.0, 0.0, state))
        assert actions[step, 0] == state[0]


def test_cpg_fewer_steps_is_a_prefix() -> None:
    genome = np.random.default_rng(1).normal(size=30)
    np.testing.assert_array_equal(CPG(4).actions(genome, steps=7), CPG(4).actions(genome)[:7])


@pytest.mark.parametrize("k", [0, 2, 4, 6])
def test_cpg_batch_equals_single_bit_for_bit(k: int) -> None:
    cpg = CPG(k)
    genomes = np.random.default_rng(k).normal(scale=5, size=(7, cpg.num_params))
    batch = cpg.actions_batch(genomes)
    assert batch.shape == (7, 200, 8)
    for genome, actions in zip(genomes, batch, strict=True):
        np.testing.assert_array_equal(actions, cpg.actions(genome))


# ------------------------------------------------------------------------------------------- MLP


@pytest.mark.parametrize("width", WIDTHS)
def test_mlp_parameter_counts(width: int) -> None:
    assert MLP(0, 0).num_params == 72
    assert MLP(1, width).num_params == 17 * width + 8
    assert MLP(2, width).num_params == width * width + 18 * width + 8


@pytest.mark.parametrize(("depth", "width"), [(0, 4), (1, 0), (2, -1), (3, 8), (-1, 2)])
def test_mlp_rejects_bad_shapes(depth: int, width: int) -> None:
    with pytest.raises(ValueError, match=str(width if depth in (0, 1, 2) else depth)):
        MLP(depth, width)


def test_mlp_genome_layout() -> None:
    mlp = MLP(1, 2)
    (w1, b1), (w2, b2) = mlp.layers(np.arange(42.0))
    assert w1.shape == (2, 8) and w2.shape == (8, 2)
    assert w1[0, 7] == 7 and w1[1, 0] == 8 and w1[1, 7] == 15
    np.testing.assert_array_equal(b1, [16, 17])
    assert w2[0, 0] == 18 and w2[0, 1] == 19 and w2[1, 0] == 20 and w2[7, 1] == 33
    np.testing.assert_array_equal(b2, np.arange(34.0, 42.0))
    np.testing.assert_array_equal(mlp.genome(mlp.layers(np.arange(42.0))), np.arange(42.0))


def test_perceptron_layout() -> None:
    [(weights, bias)] = MLP(0, 0).layers(np.arange(72.0))
    np.testing.assert_array_equal(weights, np.arange(64.0).reshape(8, 8))
    np.testing.assert_array_equal(bias, np.arange(64.0, 72.0))


def test_mlp_layers_copy_the_genome() -> None:
    genome = np.zeros(72)
    layers = MLP(0, 0).layers(genome)
    genome[:] = 1.0
    assert not layers[0][0].any()


def test_mlp_genome_checks_shapes() -> None:
    with pytest.raises(ValueError, match="expected"):
        MLP(1, 2).genome([(np.zeros((2, 8)), np.zeros(2))])
    with pytest.raises(ValueError, match=r"\(41,\).*42 genes"):
        MLP(1, 2).layers(np.zeros(41))


def hand_forward(genome: list[float], sizes: list[int], obs: list[float]) -> list[float]:
    """Plain-Python forward pass: genome read layer by layer, W row-major then b."""
    signal = [min(1.0, max(-1.0, v)) for v in obs]
    position = 0
    for layer, (n_in, n_out) in enumerate(itertools.pairwise(sizes)):
        weights = [genome[position + r * n_in : position + (r + 1) * n_in] for r in range(n_out)]
        position += n_in * n_out
        bias = genome[position : position + n_out]
        position += n_out
        out = [
            sum(w * s for w, s in zip(row, signal, strict=True)) + b
            for row, b in zip(weights, bias, strict=True)
        ]
        hidden = layer < len(sizes) - 2
        signal = [math.tanh(v) for v in out] if hidden else out
    return [min(1.0, max(-1.0, v)) for v in signal]


@pytest.mark.parametrize(("depth", "width"), [(0, 0), (1, 3), (2, 5)])
def test_mlp_forward_matches_hand_computation(depth: int, width: int) -> None:
    mlp = MLP(depth, width)
    rng = np.random.default_rng(depth)
    genome = rng.normal(scale=0.7, size=mlp.num_params)
    obs = rng.uniform(-1.3, 1.3, size=8).astype(np.float32)
    sizes = [8, *[width] * depth, 8]
    expected = hand_forward(genome.tolist(), sizes, obs.astype(float).tolist())
    action = mlp.act(genome, obs)
    assert action.dtype == np.float64
    np.testing.assert_allclose(action, expected, rtol=1e-12, atol=1e-12)
    assert np.abs(action).max() <= 1.0


def test_mlp_hidden_layers_use_tanh_and_the_output_is_linear() -> None:
    # m1_1: hidden = tanh(2·x_0), output_i = 0.5·hidden: tanh(2·0.4) = 0.66404, halved.
    genome = np.zeros(MLP(1, 1).num_params)
    genome[0] = 2.0  # W1[0, 0]
    genome[9:17] = 0.5  # W2[:, 0]
    action = MLP(1, 1).act(genome, np.array([0.4, 0, 0, 0, 0, 0, 0, 0]))
    np.testing.assert_allclose(action, np.full(8, 0.5 * math.tanh(0.8)), rtol=1e-15)


def test_mlp_output_is_clipped() -> None:
    genome = np.zeros(72)
    genome[64:] = [5, -5, 0.25, -0.25, 1, -1, 3, -3]
    action = MLP(0, 0).act(genome, np.zeros(8))
    np.testing.assert_array_equal(action, [1, -1, 0.25, -0.25, 1, -1, 1, -1])


def test_mlp_input_is_clipped() -> None:
    genome = np.zeros(72)
    genome[:64] = (0.5 * np.eye(8)).ravel()
    action = MLP(0, 0).act(genome, np.array([2, -3, 0.5, 1, -1, 0, 1.5, -0.2]))
    np.testing.assert_array_equal(action, [0.5, -0.5, 0.25, 0.5, -0.5, 0, 0.5, -0.1])


@pytest.mark.parametrize(("depth", "width"), [(0, 0), (1, 1), (1, 8), (1, 64), (2, 3), (2, 32)])
def test_mlp_batch_equals_single_bit_for_bit(depth: int, width: int) -> None:
    mlp = MLP(depth, width)
    rng = np.random.default_rng(width)
    genomes = rng.normal(size=(9, mlp.num_params))
    obs = rng.uniform(-1.2, 1.2, size=(9, 8))
    batch = mlp.act_batch(mlp.layers_batch(genomes), obs)
    assert batch.shape == (9, 8)
    for genome, o, action in zip(genomes, obs, batch, strict=True):
        np.testing.assert_array_equal(action, mlp.act(genome, o))


def test_mlp_policy_and_layers_give_the_same_action() -> None:
    mlp = MLP(2, 4)
    genome = np.random.default_rng(5).normal(size=mlp.num_params)
    obs = np.linspace(-1, 1, 8, dtype=np.float32)
    expected = mlp.act(genome, obs)
    np.testing.assert_array_equal(mlp.policy(genome)(obs), expected)
    np.testing.assert_array_equal(mlp.act(mlp.layers(genome), obs), expected)


def test_each_controller_runs_as_rollout_takes_it() -> None:
    cpg, mlp = CPG(2), MLP(1, 3)
    rng = np.random.default_rng(3)
    cpg_genomes = rng.normal(size=(4, cpg.num_params))
    mlp_genomes = rng.normal(size=(4, mlp.num_params))
    obs = rng.uniform(-1, 1, size=(4, 8))
    np.testing.assert_array_equal(cpg.policy(cpg_genomes[0]), cpg.actions(cpg_genomes[0]))
    np.testing.assert_array_equal(cpg.population_policy(cpg_genomes),
                                  cpg.actions_batch(cpg_genomes))
    np.testing.assert_array_equal(mlp.population_policy(mlp_genomes)(obs),
                                  mlp.act_batch(mlp.layers_batch(mlp_genomes), obs))


# ------------------------------------------------------------------------------------ descriptions


@pytest.mark.parametrize(("arch", "kind", "neighbourhood", "depth", "width", "label"), [
    ("cpg-4", "cpg", 4, None, None, "c4"),
    ("mlp-0-0", "mlp", None, 0, 0, "m0_0"),
    ("mlp-2-8", "mlp", None, 2, 8, "m2_8"),
])
def test_both_controllers_describe_themselves_with_the_same_attributes(
        arch: str, kind: str, neighbourhood: int | None, depth: int | None, width: int | None,
        label: str) -> None:
    controller = architecture(arch)
    assert (controller.kind, controller.neighbourhood, controller.depth, controller.width,
            controller.label) == (kind, neighbourhood, depth, width, label)


def test_the_descriptions_are_not_fields() -> None:
    assert [field.name for field in dataclasses.fields(CPG(0))] == ["neighbourhood"]
    assert [field.name for field in dataclasses.fields(MLP(1, 2))] == ["depth", "width"]
    assert repr(CPG(0)) == "CPG(neighbourhood=0)" and MLP(1, 2) == MLP(1, 2)


def test_sort_key_puts_cpgs_first_then_mlps_by_depth_and_width() -> None:
    archs = ["mlp-2-1", "mlp-1-16", "cpg-6", "mlp-0-0", "mlp-1-2", "cpg-0"]
    ordered = sorted(archs, key=lambda arch: architecture(arch).sort_key)
    assert ordered == ["cpg-0", "cpg-6", "mlp-0-0", "mlp-1-2", "mlp-1-16", "mlp-2-1"]


# ------------------------------------------------------------------------------------------- PPO


@pytest.mark.parametrize("width", WIDTHS)
def test_ppo_parameter_counts_of_the_real_policy(width: int) -> None:
    assert ppo_num_params(0, 0) == 89
    assert ppo_num_params(1, width) == 27 * width + 17
    assert ppo_num_params(2, width) == 2 * width * width + 29 * width + 17


def test_ppo_policy_kwargs() -> None:
    import torch

    kwargs = ppo_policy_kwargs(2, 16)
    assert kwargs == {
        "net_arch": {"pi": [16, 16], "vf": [16, 16]},
        "activation_fn": torch.nn.Tanh,
        "ortho_init": True,
        "log_std_init": 0.0,
    }
    assert ppo_policy_kwargs(0, 0)["net_arch"] == {"pi": [], "vf": []}
    with pytest.raises(ValueError, match="width 0"):
        ppo_policy_kwargs(0, 3)


def test_ppo_count_leaves_torch_random_state_alone() -> None:
    import torch

    torch.manual_seed(7)
    expected = torch.rand(3)
    torch.manual_seed(7)
    assert ppo_num_params(1, 3) == 27 * 3 + 17
    assert torch.equal(torch.rand(3), expected)


def test_ppo_count_matches_a_ppo_model_on_the_spider_env() -> None:
    from stable_baselines3 import PPO

    from cpgmlp.simulation.env import SpiderEnv

    model = PPO("MlpPolicy", SpiderEnv(), policy_kwargs=ppo_policy_kwargs(1, 8), device="cpu")
    assert sum(p.numel() for p in model.policy.parameters()) == ppo_num_params(1, 8) == 233


# ----------------------------------------------------------------------------------------- names


def test_architecture_names() -> None:
    assert architecture("cpg-4") == CPG(4)
    assert architecture("mlp-0-0") == MLP(0, 0)
    assert architecture("mlp-2-8") == MLP(2, 8)
    assert architecture("mlp-1-3").num_params == 17 * 3 + 8
    assert architecture("mlp-2-8").name == "mlp-2-8"
    assert architecture("cpg-6").name == "cpg-6"


@pytest.mark.parametrize(
    "name", ["cpg-5", "mlp-3-8", "mlp-0-4", "mlp-1-0", "cpg", "mlp-2", "cpg-04", "MLP-1-8", "x"]
)
def test_architecture_errors_name_the_value(name: str) -> None:
    with pytest.raises(ValueError, match=f"'{name}'.*valid forms") as error:
        architecture(name)
    assert "\n" not in str(error.value)
