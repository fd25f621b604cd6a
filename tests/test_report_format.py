"""How the report page writes numbers, verdicts and tables (cpgmlp.report.page, its number format
from cpgmlp.analysis.formats)."""

import re

import numpy as np
import pandas as pd
import pytest

from cpgmlp.analysis import formats
from cpgmlp.report import page as report

NBSP = "\u00a0"


@pytest.mark.parametrize(("value", "text"), [
    (0.5298312605436419, "0.530"),  # three significant digits, the trailing zero kept
    (82.51215180047505, "82.5"),
    (119.7, "120"),
    (11.176873341175387, "11.2"),
    (-1.002167215589873, "-1.00"),
    (0.0024929985007672044, "0.00249"),
    (0.001, "0.00100"),  # 10⁻³ is still fixed point
    (3.986044606906466e-11, f"3.99{NBSP}×{NBSP}10⁻¹¹"),
    (-0.0004751028632722896, f"-4.75{NBSP}×{NBSP}10⁻⁴"),
    (0.99996, "1.00"),  # rounding carries into the next power of ten
    (99.96, "100"),
    (10065, "10065"),  # a count
    (np.int64(7), "7"),
    (36.0, "36"),  # a count read back from CSV as a float
    (0.0, "0"),
    (-0.0, "0"),
    (float("nan"), "–"),
    (None, "–"),
])
def test_a_number_has_three_significant_digits_and_a_count_none(value, text):
    assert report.number(value) == text


@pytest.mark.parametrize(("value", "text"), [
    (0.04205783134187986, "0.042"),
    (0.47267559351158717, "0.47"),
    (0.0009765625, f"9.8{NBSP}×{NBSP}10⁻⁴"),
    (3.247526467340709e-05, f"3.2{NBSP}×{NBSP}10⁻⁵"),
    (1.0, "1"),
])
def test_a_p_value_has_two_significant_digits(value, text):
    assert report.p_value(value) == text


def test_ratios_and_the_paper_s_numbers():
    assert report.ratio(0.8410020008629236) == "×0.84"
    assert formats.ratio(1.0381, "") == "1.04"  # an end of a ratio's interval
    assert report.paper_value(117.34) == "117.34" and report.paper_value(0.6) == "0.60"
    assert report.ratio(float("nan")) == report.paper_value(None) == "–"


def test_the_page_s_number_format_is_the_analysis_layer_s():
    for name in ("SIGNIFICANT", "P_SIGNIFICANT", "SMALLEST_FIXED", "number", "p_value",
                 "ratio", "paper_value", "number_format", "signed"):
        assert getattr(report, name) is getattr(formats, name), name


@pytest.mark.parametrize(("value", "text"), [
    (1.2, "+1.20"), (-0.5, "-0.500"), (0.0, "0"), (float("nan"), "–"),
    (0.000123, f"+1.23{NBSP}×{NBSP}10⁻⁴")])
def test_a_difference_carries_its_sign(value, text):
    assert formats.signed(value) == text


@pytest.mark.parametrize(("value", "sign", "text"), [
    (0.4123, False, "41.2%"), (0.0273, True, "+2.73%"), (-0.08, True, "-8%"),
    (0.0531, False, "5.31%"), (None, True, "–")])
def test_a_percentage_has_three_significant_digits(value, sign, text):
    assert formats.percent(value, sign=sign) == text


@pytest.mark.parametrize(("value", "text"), [
    (0.05, "0.05"), (4.0, "4"), (0.002, "0.002"), (1.361234, "1.36"), (0.5, "0.5"),
    (0.0004, f"4{NBSP}×{NBSP}10⁻⁴"), (float("nan"), "–")])
def test_a_setting_is_written_as_documented_without_trailing_zeros(value, text):
    assert formats.setting(value) == text
    assert formats.number_format("kv") is formats.setting


def test_a_markdown_table_writes_each_column_by_its_quantity_and_aligns_numbers_right():
    frame = pd.DataFrame({"servo": ["a", "b"], "kp": [4.0, 1.361234], "n": [3, 10],
                          "median": [0.5298312605436419, float("nan")],
                          "p": [3.247526467340709e-05, 0.47267559351158717],
                          "× paper": [0.8410020008629236, 1.2], "ok": [True, False]})
    assert formats.written(frame).iloc[0].tolist() == [
        "a", "4", "3", "0.530", f"3.2{NBSP}×{NBSP}10⁻⁵", "×0.84", True]
    lines = formats.markdown_table(frame).splitlines()
    assert lines[1] == "|:--------|-----:|----:|---------:|-----------:|----------:|:------|"
    assert lines[3] == "| b       | 1.36 |  10 |        – |       0.47 |     ×1.20 | False |"


@pytest.mark.parametrize(("column", "write"), [
    ("p", report.p_value), ("p_raw", report.p_value), ("p_corrected_robust", report.p_value),
    ("p_still", report.p_value), ("p_improvement", report.number), ("a12", report.number),
    ("median", report.number), ("× paper", report.ratio), ("paper", report.paper_value),
    (("R_s", "paper"), report.paper_value), ("speed", report.number),
])
def test_a_column_s_name_says_how_its_numbers_are_written(column, write):
    assert report.number_format(column) is write


def test_a_verdict_is_a_badge_that_carries_its_word():
    for verdict, tone in report.VERDICT_TONES.items():
        assert report.badge(verdict) == (f'<span class="verdict verdict-{tone}">{verdict}'
                                          "</span>")
    assert set(report.VERDICT_TONES.values()) == {"good", "bad", "open", "none"}
    for tone in ("good", "bad", "open", "none"):  # every tone is styled, on screen and paper
        assert f".verdict-{tone} {{" in report.STYLE
    with pytest.raises(KeyError):
        report.badge("maybe")


def _cells(table: str) -> list[str]:
    return re.findall(r"<td>(.*?)</td>", table, re.S)


def test_a_table_writes_each_column_by_its_quantity_and_badges_its_verdicts():
    frame = pd.DataFrame({"n": [10, 3], "median": [0.5298312605436419, 82.51215180047505],
                          "p_corrected": [0.0009742579402022126, 1.0],
                          "verdict": ["does not hold", "holds"], "note": ["a < b", None]})
    table = report.plain_table(frame)
    assert _cells(table) == [
        "10", "0.530", f"9.7{NBSP}×{NBSP}10⁻⁴", report.badge("does not hold"), "a &lt; b",
        "3", "82.5", "1", report.badge("holds"), "–"]
    assert "<th>p_<wbr>corrected</th>" in table  # a header may break after "_", not inside a word


def test_a_table_of_html_cells_is_not_escaped_but_still_badged():
    frame = pd.DataFrame({"cell": ["<b>0.530*</b>", "not run"]})
    assert _cells(report.plain_table(frame, escape=False)) == ["<b>0.530*</b>",
                                                               report.badge("not run")]


def test_a_long_table_folds_under_its_title_and_row_count():
    short = pd.DataFrame({"x": range(report.LONG_TABLE)})
    assert "<details>" not in report.plain_table(short, title="Short")
    long = pd.DataFrame({"x": range(report.LONG_TABLE + 1)})
    folded = report.plain_table(long, title="Tests")
    assert folded.startswith(f"<details><summary>Tests: {report.LONG_TABLE + 1} rows</summary>"
                             "<table")
    assert folded.endswith("</table></details>")
    assert f"<summary>Show all {report.LONG_TABLE + 1} rows</summary>" in report.plain_table(long)
    section = report.table_html(long, "tests", "Tests", "caption").html
    assert f"<summary>Tests: {report.LONG_TABLE + 1} rows</summary>" in section


def test_a_wide_short_table_is_shown_one_row_per_column():
    columns = [f"loading_{k}" for k in range(report.WIDE_TABLE + 1)]
    frame = pd.DataFrame([["PC1", *[0.5] * len(columns)], ["PC2", *[-0.25] * len(columns)]],
                         columns=["component", *columns])
    table = report.plain_table(frame)
    rows = re.findall(r"<tr>\s*<th>(.*?)</th>\s*<td>(.*?)</td>\s*<td>(.*?)</td>", table, re.S)
    assert rows[0] == ("loading_<wbr>0", "0.500", "-0.250") and len(rows) == len(columns)
    assert re.findall(r"<th>(PC\d)</th>", table) == ["PC1", "PC2"]
    wide = pd.DataFrame([[0.5] * len(columns)] * 4, columns=columns)
    assert 'class="dataframe wide"' in report.plain_table(wide)  # printed smaller, not turned
    assert report.plain_table(wide.iloc[:0]).count("<th>") == len(columns)  # empty: as it is

