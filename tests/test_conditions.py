"""Tests of cpgmlp.training.conditions: the grid of docs/methods.md §6, names, runs and Table 1."""

from __future__ import annotations

import json

import numpy as np
import pytest

from cpgmlp.training.conditions import (
    GRID,
    Condition,
    cells,
    check_seeds,
    conditions_json,
    format_table1,
    paper_label,
    parse_condition,
    table1,
)

WIDTHS = (1, 2, 4, 8, 16, 32, 64, 128)
CMA_MLP = ["mlp-0-0", *[f"mlp-1-{w}" for w in WIDTHS[:7]], *[f"mlp-2-{w}" for w in WIDTHS[:6]]]
PPO_MLP = ["mlp-0-0", *[f"mlp-1-{w}" for w in WIDTHS], *[f"mlp-2-{w}" for w in WIDTHS]]


def spec_params(trainer: str, arch: str) -> int:
    """docs/methods.md §4's parameter counts, written out."""
    kind, *numbers = arch.split("-")
    if kind == "cpg":
        return {0: 8, 2: 18, 4: 30, 6: 36}[int(numbers[0])]
    depth, w = map(int, numbers)
    if trainer == "cma":
        return {0: 72, 1: 17 * w + 8, 2: w * w + 18 * w + 8}[depth]
    return {0: 89, 1: 27 * w + 17, 2: 2 * w * w + 29 * w + 17}[depth]


def test_grid_has_the_35_conditions_of_spec_in_order() -> None:
    expected = [
        *[f"cma-cpg-{k}" for k in (0, 2, 4, 6)],
        *[f"cma-{arch}" for arch in CMA_MLP],
        *[f"ppo-{arch}" for arch in PPO_MLP],
    ]
    assert len(expected) == 4 + 14 + 17 == 35
    assert [c.name for c in GRID] == expected


def test_grid_excludes_the_three_large_cma_mlps() -> None:
    names = {c.name for c in GRID}
    for arch in ("mlp-1-128", "mlp-2-64", "mlp-2-128"):
        assert f"cma-{arch}" not in names
        assert f"ppo-{arch}" in names


def test_grid_names_are_unique_and_round_trip() -> None:
    assert len({c.name for c in GRID}) == 35
    for condition in GRID:
        assert parse_condition(condition.name) == condition


@pytest.mark.parametrize("condition", GRID, ids=lambda c: c.name)
def test_parameter_counts_follow_spec(condition: Condition) -> None:
    assert condition.num_params == spec_params(condition.trainer, condition.arch)


def test_parameter_counts_of_some_conditions_by_value() -> None:
    counts = {c.name: c.num_params for c in GRID}
    assert counts["cma-cpg-4"] == 30
    assert counts["cma-mlp-2-8"] == 216
    assert counts["ppo-mlp-0-0"] == 89
    assert counts["ppo-mlp-2-128"] == 36497
    assert counts["ppo-mlp-1-128"] == 3473


def test_groups_and_subgroups() -> None:
    groups = [c.group for c in GRID]
    assert groups == ["CMA/CPG"] * 4 + ["CMA/MLP"] * 14 + ["PPO/MLP"] * 17
    subgroups = [c.subgroup for c in GRID]
    cma = ["CC"] * 4 + ["CM0"] + ["CM1"] * 7 + ["CM2"] * 6
    assert subgroups == cma + ["PM0"] + ["PM1"] * 8 + ["PM2"] * 8


def test_condition_properties() -> None:
    cpg = parse_condition("cma-cpg-4")
    assert (cpg.trainer, cpg.arch, cpg.kind) == ("cma", "cpg-4", "cpg")
    assert (cpg.neighbourhood, cpg.depth, cpg.width) == (4, None, None)
    perceptron = parse_condition("ppo-mlp-0-0")
    assert (perceptron.kind, perceptron.neighbourhood) == ("mlp", None)
    assert (perceptron.depth, perceptron.width) == (0, 0)
    mlp = parse_condition("cma-mlp-2-16")
    assert (mlp.depth, mlp.width, mlp.group, mlp.subgroup) == (2, 16, "CMA/MLP", "CM2")


@pytest.mark.parametrize(
    ("arch", "label"),
    [
        ("cpg-4", "c4"),
        ("cpg-0", "c0"),
        ("mlp-0-0", "m0_0"),
        ("mlp-2-8", "m2_8"),
        ("mlp-1-16", "m1_16"),
    ],
)
def test_paper_labels_use_table2_spelling(arch: str, label: str) -> None:
    assert paper_label(arch) == label
    assert Condition("cma", arch).label == label


def test_widths_outside_the_grid_are_allowed_for_mlps() -> None:
    assert parse_condition("cma-mlp-1-3").num_params == 17 * 3 + 8
    assert parse_condition("ppo-mlp-2-5").num_params == 2 * 25 + 29 * 5 + 17


@pytest.mark.parametrize(
    ("name", "fragment"),
    [
        ("sgd-mlp-1-8", "unknown trainer 'sgd'"),
        ("cma-mlp-3-8", "'mlp-3-8'"),
        ("cma-cpg-5", "'cpg-5'"),
        ("cma-mlp-0-8", "'mlp-0-8'"),
        ("cma-cpg-04", "'cpg-04'"),
        ("ppo-cpg-4", "PPO trains MLPs only"),
        ("cmacpg4", "'cmacpg4'"),
        ("cma-", "'cma-'"),
    ],
)
def test_bad_condition_names_are_named(name: str, fragment: str) -> None:
    with pytest.raises(ValueError, match=fragment) as error:
        parse_condition(name)
    assert "\n" not in str(error.value)


def test_conditions_are_validated_when_built_directly() -> None:
    with pytest.raises(ValueError, match=r"PPO trains MLPs only.*'ppo-cpg-4'"):
        Condition("ppo", "cpg-4")
    with pytest.raises(ValueError, match="'sgd'"):
        Condition("sgd", "mlp-1-8")


def test_cells_expand_rewards_conditions_and_seeds() -> None:
    expanded = cells(range(1, 11))
    assert len(expanded) == 3 * 35 * 10 == 1050
    assert len(set(expanded)) == 1050
    assert expanded[0] == ("speed", Condition("cma", "cpg-0"), 1)
    assert expanded[9] == ("speed", Condition("cma", "cpg-0"), 10)
    assert expanded[-1] == ("kernels", Condition("ppo", "mlp-2-128"), 10)
    assert {reward for reward, _, _ in expanded} == {"speed", "gym", "kernels"}
    assert all(type(seed) is int for _, _, seed in expanded)


def test_cells_of_a_sub_grid() -> None:
    expanded = cells([np.int64(3)], rewards=["gym"], conditions=["cma-cpg-4", GRID[-1]])
    assert expanded == [("gym", Condition("cma", "cpg-4"), 3), ("gym", GRID[-1], 3)]
    with pytest.raises(ValueError, match="'walk'"):
        cells([1], rewards=["walk"])


def test_seed_zero_is_refused_as_time_based() -> None:
    with pytest.raises(ValueError, match=r"seed 0 .*time"):
        cells([1, 0])


@pytest.mark.parametrize(
    ("seeds", "fragment"),
    [([-3], "seed -3"), ([1.5], "seed 1.5"), ([True], "seed True"), ([2, 2], "seed 2"), (5, "5")],
)
def test_bad_seeds_are_named(seeds: object, fragment: str) -> None:
    with pytest.raises(ValueError, match=fragment):
        check_seeds(seeds)


def test_table1_values() -> None:
    frame = table1()
    assert list(frame.columns) == ["name", "family", "N", "d", "w", "CMA-ES", "PPO"]
    assert len(frame) == 4 + 17
    rows = frame.set_index("name")
    assert rows.loc[["c0", "c2", "c4", "c6"], "CMA-ES"].tolist() == [8, 18, 30, 36]
    assert rows.loc["c4", "PPO"] is pd_na()
    assert rows.loc["m0_0", ["CMA-ES", "PPO"]].tolist() == [72, 89]
    assert rows.loc["m0_0", "w"] is pd_na()
    assert rows.loc["m1_8", ["d", "w", "CMA-ES", "PPO"]].tolist() == [1, 8, 144, 233]
    assert rows.loc["m2_64", "CMA-ES"] is pd_na()
    assert rows.loc["m2_64", "PPO"] == 2 * 64 * 64 + 29 * 64 + 17
    assert rows.loc["m2_32", "CMA-ES"] == 32 * 32 + 18 * 32 + 8


def pd_na() -> object:
    import pandas

    return pandas.NA


def test_format_table1() -> None:
    text = format_table1()
    lines = text.splitlines()
    assert lines[0].startswith("Table 1a")
    assert lines[1].split() == ["name", "N", "params"]
    assert lines[4].split() == ["c4", "4", "30"]
    assert ["m0_0", "0", "N/A", "72", "89"] in [line.split() for line in lines]
    assert ["m2_128", "2", "128", "-", "36497"] in [line.split() for line in lines]


def test_conditions_json() -> None:
    records = conditions_json()
    assert len(records) == 35
    assert records[2] == {
        "name": "cma-cpg-4",
        "trainer": "cma",
        "arch": "cpg-4",
        "group": "CMA/CPG",
        "subgroup": "CC",
        "label": "c4",
        "params": 30,
    }
    assert json.loads(json.dumps(records)) == records
