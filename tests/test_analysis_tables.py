"""Run table, Parameter Impact, champions, Table 2, its tests, the paper comparison and the table
files of cpgmlp.analysis, on small run tables made by hand."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from cpgmlp.analysis import (
    CROSS_COLUMNS,
    RUN_COLUMNS,
    SUMMARY_COLUMNS,
    add_impact,
    champions,
    compare_with_paper,
    group_tests,
    load_runs,
    paper_label,
    paper_table2,
    table2,
    write_tables,
)
from cpgmlp.analysis.labels import arch_key, display_label, present
from cpgmlp.analysis.table2 import column_cells

R_S, R_G, I_S = SUMMARY_COLUMNS[0], SUMMARY_COLUMNS[1], SUMMARY_COLUMNS[3]
RS_RG = CROSS_COLUMNS[0]
TRAINER = {"CMA/CPG": "cma", "CMA/MLP": "cma", "PPO/MLP": "ppo"}


def subgroup(group: str, arch: str) -> str:
    if group == "CMA/CPG":
        return "CC"
    return f"{group[0]}M{arch.split('-')[1]}"


def runs_of(group: str, arch: str, values: Sequence[float], reward: str = "speed",
            metric: str | None = None, params: int = 10) -> list[dict]:
    """One row per value: ``metric`` (default: the training reward) holds it, others are 0."""
    rows = []
    for seed, value in enumerate(values, start=1):
        row = {
            "reward": reward, "trainer": TRAINER[group], "arch": arch,
            "condition": f"{TRAINER[group]}-{arch}", "group": group,
            "subgroup": subgroup(group, arch), "seed": seed, "params": params,
            "speed": 0.0, "gym": 0.0, "kernels": 0.0, "wall_time_s": 1.0,
            "quirk_set": "paper", "servo": "legacy", "flags": "", "fitted": False,
            "run": f"{reward}/{TRAINER[group]}-{arch}/seed-{seed}",
        }
        row[metric or reward] = float(value)
        rows.append(row)
    return rows


def table(*groups: list[dict]) -> pd.DataFrame:
    return pd.DataFrame([row for rows in groups for row in rows], columns=list(RUN_COLUMNS))


# ------------------------------------------------------------------------------------ labels


@pytest.mark.parametrize(
    ("arch", "label"),
    [("cpg-4", "c4"), ("cpg-0", "c0"), ("mlp-0-0", "m0_0"), ("mlp-2-8", "m2_8"),
     ("mlp-1-128", "m1_128")],
)
def test_paper_label(arch: str, label: str) -> None:
    assert paper_label(arch) == label


def test_architecture_order_is_cpgs_then_mlps_by_depth_then_width() -> None:
    archs = ["mlp-2-1", "mlp-1-16", "cpg-6", "mlp-0-0", "cpg-0", "mlp-1-2"]
    assert sorted(archs, key=arch_key) == ["cpg-0", "cpg-6", "mlp-0-0", "mlp-1-2", "mlp-1-16",
                                           "mlp-2-1"]
    with pytest.raises(ValueError, match="'lstm-3'"):
        arch_key("lstm-3")


# -------------------------------------------------------------------------------- load_runs


def test_load_runs_reads_a_valid_table(tmp_path: Path) -> None:
    frame = table(runs_of("CMA/CPG", "cpg-4", [0.1, 0.2]))
    frame.to_csv(tmp_path / "runs.csv", index=False)
    loaded = load_runs(tmp_path / "runs.csv")
    assert list(loaded.columns) == list(RUN_COLUMNS)
    assert loaded["speed"].tolist() == [0.1, 0.2]


def test_load_runs_names_a_missing_column(tmp_path: Path) -> None:
    table(runs_of("CMA/CPG", "cpg-4", [0.1])).drop(columns="params").to_csv(
        tmp_path / "runs.csv", index=False)
    with pytest.raises(ValueError, match="lacks column 'params'"):
        load_runs(tmp_path / "runs.csv")


def test_load_runs_checks_types_and_names(tmp_path: Path) -> None:
    frame = table(runs_of("CMA/CPG", "cpg-4", [0.1]))
    frame.assign(params=10.5).to_csv(tmp_path / "float.csv", index=False)
    with pytest.raises(ValueError, match="'params' must hold integers"):
        load_runs(tmp_path / "float.csv")
    frame.assign(speed="fast").to_csv(tmp_path / "text.csv", index=False)
    with pytest.raises(ValueError, match="'speed' must be numeric"):
        load_runs(tmp_path / "text.csv")
    frame.assign(group="CMA/LSTM").to_csv(tmp_path / "group.csv", index=False)
    with pytest.raises(ValueError, match="unknown group 'CMA/LSTM'"):
        load_runs(tmp_path / "group.csv")


# ----------------------------------------------------------------------- Parameter Impact


def test_normalisation_and_impact_on_four_runs() -> None:
    runs = table(
        runs_of("CMA/CPG", "cpg-0", [0.2], params=10),
        runs_of("CMA/CPG", "cpg-2", [0.6], params=100),
        runs_of("CMA/MLP", "mlp-1-8", [0.3], params=1000),
        runs_of("PPO/MLP", "mlp-2-8", [0.5], params=10000),
    ).assign(gym=[1.0, 2.0, 3.0, 4.0])
    out = add_impact(runs)
    # min 0.2, max 0.6: (0.2, 0.6, 0.3, 0.5) -> (0, 1, 0.25, 0.75); / log10 p = (1, 2, 3, 4).
    np.testing.assert_allclose(out["norm_speed"], [0.0, 1.0, 0.25, 0.75])
    np.testing.assert_allclose(out["impact_speed"], [0.0, 0.5, 0.25 / 3, 0.75 / 4])
    # No run was trained on gym or kernels: their columns are undefined everywhere.
    for name in ("norm_gym", "impact_gym", "norm_kernels", "impact_kernels"):
        assert out[name].isna().all()
    assert "impact_speed" not in runs.columns


def test_runs_beyond_the_paper_never_enter_the_normalisation() -> None:
    """The min and max are the paper's groups' alone: a run beyond the paper (sepCMA's near-zero
    R_s, say) is placed on that scale, outside [0, 1] if it falls outside the paper's range."""
    beyond = runs_of("CMA/MLP", "mlp-2-64", [1e-11, 0.9], params=100)
    for row in beyond:
        row.update(trainer="sepcma", condition="sepcma-mlp-2-64", group="sepCMA/MLP",
                   subgroup="sM2")
    paper = table(runs_of("CMA/CPG", "cpg-0", [0.2], params=10),
                  runs_of("CMA/MLP", "mlp-1-8", [0.6], params=1000))
    out = add_impact(pd.concat([paper, table(beyond)], ignore_index=True))
    # min 0.2 and max 0.6 come from the paper's two runs only.
    np.testing.assert_allclose(out["norm_speed"], [0.0, 1.0, (1e-11 - 0.2) / 0.4, 1.75])
    np.testing.assert_allclose(add_impact(paper)["norm_speed"], out["norm_speed"][:2])


def test_impact_is_defined_only_on_runs_trained_on_its_reward() -> None:
    runs = table(runs_of("CMA/CPG", "cpg-0", [0.0, 1.0]),
                 runs_of("CMA/CPG", "cpg-0", [5.0, 7.0], reward="gym")).assign(speed=[0, 1, 9, 9])
    out = add_impact(runs)
    assert out["norm_speed"].tolist()[:2] == [0.0, 1.0]
    assert out["norm_speed"][2:].isna().all()
    assert out["norm_gym"][:2].isna().all()
    np.testing.assert_allclose(out["norm_gym"][2:], [0.0, 1.0])


def test_a_constant_reward_is_not_normalised() -> None:
    runs = table(runs_of("CMA/CPG", "cpg-0", [0.3, 0.3]))
    with pytest.warns(UserWarning, match="'speed'"):
        out = add_impact(runs)
    assert out["impact_speed"].isna().all()


def test_impact_needs_more_than_one_parameter() -> None:
    with pytest.raises(ValueError, match="params"):
        add_impact(table(runs_of("CMA/CPG", "cpg-0", [0.3, 0.4], params=1)))


# ----------------------------------------------------------------------------- champions


def test_champion_is_the_highest_median_and_ties_go_to_the_first_architecture() -> None:
    runs = table(
        runs_of("CMA/CPG", "cpg-4", [2, 2, 5]),  # median 2 (listed first)
        runs_of("CMA/CPG", "cpg-2", [1, 2, 3]),  # median 2: tie, cpg-2 comes first in arch order
        runs_of("CMA/CPG", "cpg-0", [0, 9, 0]),  # mean 3 but median 0
        runs_of("CMA/MLP", "mlp-1-16", [4, 5, 6]),  # median 5
        runs_of("CMA/MLP", "mlp-2-1", [5, 5, 4]),  # median 5: tie, depth 1 < depth 2
        runs_of("CMA/MLP", "mlp-0-0", [1, 7, 1]),
        runs_of("PPO/MLP", "mlp-1-8", [3, 4]),  # median 3.5
    )
    best = champions(runs, R_S)
    assert best["group"].tolist() == ["CMA/CPG", "CMA/MLP", "PPO/MLP"]
    assert best["arch"].tolist() == ["cpg-2", "mlp-1-16", "mlp-1-8"]
    assert best["median"].tolist() == [2, 5, 3.5]
    assert best["n"].tolist() == [3, 3, 2]


def test_champion_reads_only_the_runs_trained_on_the_column_reward() -> None:
    runs = table(runs_of("CMA/CPG", "cpg-2", [1, 1]),
                 runs_of("CMA/CPG", "cpg-4", [9, 9], reward="gym", metric="speed"))
    assert champions(runs, R_S)["arch"].tolist() == ["cpg-2"]
    assert champions(runs, RS_RG)["arch"].tolist() == ["cpg-4"]  # Rs/Rg: speed of gym runs
    assert champions(runs, RS_RG)["median"].tolist() == [9]


# ------------------------------------------------------------------------------- Table 2


def separated_runs() -> pd.DataFrame:
    """CMA/CPG's champion (21…30) beats both other groups' champions outright."""
    return table(
        runs_of("CMA/CPG", "cpg-4", np.arange(21, 31)),
        runs_of("CMA/CPG", "cpg-0", np.arange(0, 10)),  # not the champion: must not be tested
        runs_of("CMA/MLP", "mlp-1-8", np.arange(1, 11)),
        runs_of("PPO/MLP", "mlp-2-8", np.arange(1, 11) + 0.5),
    )


def test_fully_separated_group_is_bold_and_starred() -> None:
    cells = column_cells(separated_runs(), R_S).set_index("group")
    assert cells.loc["CMA/CPG", "arch"] == "cpg-4"
    assert cells["value"].tolist() == [25.5, 5.5, 6.0]
    assert cells["bold"].tolist() == [True, False, False]
    assert cells["star"].tolist() == [True, False, False]


def test_tests_of_a_fully_separated_group() -> None:
    tests = group_tests(separated_runs(), columns=[R_S]).set_index(["group_a", "group_b"])
    p = math.erfc((50 - 0.5) / math.sqrt(175) / math.sqrt(2))  # 10 vs 10, U = 100
    for other in ("CMA/MLP", "PPO/MLP"):
        test = tests.loc[("CMA/CPG", other)]
        assert (test["arch_a"], test["n_a"], test["n_b"], test["u"]) == ("cpg-4", 10, 10, 100)
        assert test["p_raw"] == pytest.approx(p)
        assert test["p_corrected"] == pytest.approx(3 * p)
        assert test["stars"] == "***"
        assert test["a12"] == 1.0
    # 1.5…10.5 against 1…10: each x + 0.5 beats the i values up to it: U = 1 + … + 10 = 55.
    last = tests.loc[("CMA/MLP", "PPO/MLP")]
    assert last["u"] == 45  # U of CMA/MLP = 100 - 55
    assert last["a12"] == pytest.approx(0.45)
    assert last["p_corrected"] == 1.0  # 3 × 0.73, capped
    assert last["stars"] == "ns"
    assert set(tests["method"]) == {"asymptotic"}
    assert list(tests.reset_index().columns) == [
        "group_a", "group_b", "column", "arch_a", "arch_b", "n_a", "n_b", "u", "p_raw",
        "p_corrected", "stars", "a12", "method"]


def test_the_exact_method_is_recorded_and_used() -> None:
    tests = group_tests(separated_runs(), columns=[R_S], method="exact")
    assert set(tests["method"]) == {"exact"}
    assert tests["p_raw"].iloc[0] == pytest.approx(2 / math.comb(20, 10))


def test_overlapping_best_group_is_bold_but_not_starred() -> None:
    runs = table(
        runs_of("CMA/CPG", "cpg-6", np.arange(1, 11) + 0.5),
        runs_of("CMA/MLP", "mlp-0-0", np.arange(1, 11)),
        runs_of("PPO/MLP", "mlp-1-1", -np.arange(1, 11)),
    )
    cells = column_cells(runs, R_S).set_index("group")
    assert cells["bold"].tolist() == [True, False, False]
    assert not cells["star"].any()
    tests = group_tests(runs, columns=[R_S]).set_index(["group_a", "group_b"])
    assert tests.loc[("CMA/CPG", "CMA/MLP"), "u"] == 55
    assert tests.loc[("CMA/CPG", "PPO/MLP"), "stars"] == "***"


def test_a_group_significantly_worse_than_the_bold_one_gets_no_star() -> None:
    # PPO/MLP is significantly below both, but only the bold (best) group can be starred.
    runs = table(
        runs_of("CMA/CPG", "cpg-6", np.arange(11, 21) + 0.5),
        runs_of("CMA/MLP", "mlp-0-0", np.arange(11, 21)),
        runs_of("PPO/MLP", "mlp-1-1", np.arange(1, 11)),
    )
    assert column_cells(runs, R_S)["star"].tolist() == [False, False, False]


def test_table2_has_both_halves_in_table2_csv_order() -> None:
    runs = add_impact(table(
        runs_of("CMA/CPG", "cpg-4", [0.5, 0.7], params=30),
        runs_of("CMA/MLP", "mlp-0-0", [0.6, 0.9], params=72),
        runs_of("CMA/CPG", "cpg-4", [50, 60], reward="gym", params=30),
        runs_of("CMA/MLP", "mlp-0-0", [70, 80], reward="gym", params=72),
    ))
    cells = table2(runs)
    assert list(cells.columns) == ["table", "group", "column", "value", "arch", "n", "flagged",
                                   "bold", "star"]
    # No run was trained on kernels: no R_k, I_k, Rs/Rk, Rg/Rk; its metric is read on the others.
    assert cells["column"].unique().tolist() == [
        "R_s", "R_g", "I_s", "I_g", "Rs/Rg", "Rg/Rs", "Rk/Rs", "Rk/Rg"]
    cell = cells.set_index(["column", "group"])
    assert cell.loc[("R_s", "CMA/MLP"), "value"] == 0.75
    assert cell.loc[("R_s", "CMA/MLP"), "bold"]
    # I_s: normalised over speed runs (0.5…0.9): CPG median 0.25/log10(30), MLP 0.625/log10(72).
    assert cell.loc[("I_s", "CMA/CPG"), "value"] == pytest.approx(0.25 / math.log10(30))
    assert cell.loc[("I_s", "CMA/MLP"), "value"] == pytest.approx(0.625 / math.log10(72))
    # Cross Rs/Rg: speed of the gym runs (all 0 here): a tie, both bold, never a star.
    assert cell.loc[("Rs/Rg", "CMA/CPG"), "bold"] and cell.loc[("Rs/Rg", "CMA/MLP"), "bold"]
    assert not cells.loc[cells["table"] == "cross", "star"].any()


def test_table2_counts_flagged_runs_and_without_them_chooses_again() -> None:
    from cpgmlp.analysis.aggregate import flagged
    from cpgmlp.report.page import FLAG_MARK, side_by_side

    exploit = runs_of("CMA/MLP", "mlp-1-1", [2.0, 2.2, 0.1])
    for row in exploit[:2]:
        row["flags"] = "timestep"
    runs = add_impact(table(runs_of("CMA/CPG", "cpg-4", [0.5, 0.6, 0.7], params=30),
                            runs_of("CMA/MLP", "mlp-0-0", [0.6, 0.8, 0.9], params=72), exploit))
    cell = table2(runs).set_index(["column", "group"]).loc[("R_s", "CMA/MLP")]
    assert (cell["arch"], cell["value"], cell["flagged"]) == ("mlp-1-1", 2.0, 2)
    clean = table2(runs[~flagged(runs)]).set_index(["column", "group"]).loc[("R_s", "CMA/MLP")]
    assert (clean["arch"], clean["value"], clean["flagged"]) == ("mlp-0-0", 0.8, 0)
    frame = side_by_side(compare_with_paper(table2(runs)), "summary")
    assert frame.loc[("CMA/MLP", "median"), ("R_s", "recorded")].endswith(FLAG_MARK + "</b>")
    assert frame.loc[("CMA/MLP", "n"), ("R_s", "recorded")] == "3 (2 flagged)"


def test_a_missing_impact_column_is_named() -> None:
    with pytest.raises(ValueError, match=r"'impact_speed'.*add_impact"):
        table2(table(runs_of("CMA/CPG", "cpg-4", [0.5, 0.7])))


# ---------------------------------------------------------------------- paper comparison


def test_packaged_paper_table() -> None:
    paper = paper_table2()
    assert len(paper) == 36
    assert paper.groupby("table").size().to_dict() == {"cross": 18, "summary": 18}
    starred = paper[paper["star"]]
    assert starred[["group", "column", "arch"]].values.tolist() == [
        ["CMA/CPG", "R_g", "c4"], ["CMA/CPG", "I_g", "c4"]]
    assert paper.set_index(["table", "group", "column"]).loc[
        ("cross", "PPO/MLP", "Rs/Rk"), "value"] == 0.31


def test_compare_with_paper_joins_cell_by_cell() -> None:
    ours = pd.DataFrame([{"table": "summary", "group": "CMA/CPG", "column": "R_g",
                          "value": 100.0, "arch": "cpg-4", "n": 10, "bold": True, "star": False}])
    joined = compare_with_paper(ours)
    assert len(joined) == 36
    row = joined.set_index(["table", "group", "column"]).loc[("summary", "CMA/CPG", "R_g")]
    assert (row["value_ours"], row["arch_ours"], row["value_paper"], row["arch_paper"]) == (
        100.0, "c4", 117.34, "c4")
    assert (row["bold_ours"], row["star_ours"], row["bold_paper"], row["star_paper"]) == (
        True, False, True, True)
    assert row["same_arch"]
    assert joined["value_ours"].isna().sum() == 35


# --------------------------------------------------------------------------- table files


def test_write_tables_writes_csv_and_latex(tmp_path: Path) -> None:
    runs = add_impact(separated_runs().assign(params=30))
    cells, tests = table2(runs), group_tests(runs)
    paths = write_tables(cells, tests, tmp_path, comparison=compare_with_paper(cells))
    names = sorted(path.name for path in paths)
    assert names == sorted(f"{stem}.{ext}" for stem in (
        "table2_summary", "table2_cross", "tests", "paper_comparison") for ext in ("csv", "tex"))
    summary = pd.read_csv(tmp_path / "table2_summary.csv")
    assert len(summary) == 6 and summary["star"].sum() == 2  # R_s and I_s
    latex = (tmp_path / "table2_summary.tex").read_text()
    assert r"\textbf{25.50}*" in latex
    assert r"\textbf{c$_{4}$}" in latex
    assert "asymptotic" in latex
    assert pd.read_csv(tmp_path / "tests.csv")["method"].eq("asymptotic").all()
    assert r"p\_corrected" in (tmp_path / "tests.tex").read_text()


def test_tables_are_presented_in_the_papers_names():
    frame = pd.DataFrame({"group": ["CMA/MLP", "PPO/MLP", "CMA/CPG"],
                          "condition": ["cma-mlp-1-2", "ppo-mlp-1-2", "cma-cpg-6"],
                          "arch": ["mlp-1-2", "mlp-1-2", "c6"],
                          "arch_a": ["mlp-0-0", None, "cpg-0"]})
    shown = present(frame)
    assert shown["condition"].tolist() == ["CMA/MLP m1_2", "PPO/MLP m1_2", "CMA/CPG c6"]
    assert shown["arch"].tolist() == ["m1_2", "m1_2", "c6"]
    assert shown["arch_a"].fillna("").tolist() == ["m0_0", "", "c0"]
    assert frame["arch"].tolist() == ["mlp-1-2", "mlp-1-2", "c6"]  # the input is unchanged
    assert display_label("mlp-2-64") == "m2_64" and display_label("m2_64") == "m2_64"
