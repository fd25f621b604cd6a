"""How a number is written wherever a reader sees it (the report page, its figures, the analysis
tables' evidence and the README's and docs' generated blocks): measured values to
:data:`SIGNIFICANT` significant digits, p-values to :data:`P_SIGNIFICANT`, counts as integers,
magnitudes below 10⁻³ as a power of ten, ratios as ``×0.84`` and the paper's numbers as the
paper prints them. The CSV files keep full precision."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
import pandas as pd

SIGNIFICANT, P_SIGNIFICANT = 3, 2
"""Significant digits of a measured value (a metric, a median, an interval's end, an effect
size) and of a p-value."""
SMALLEST_FIXED = -3
"""The smallest power of ten written in fixed point: a smaller magnitude reads ``3.1 × 10⁻⁴``."""
_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def is_missing(value: Any) -> bool:
    """Whether a cell holds no value (None, NA or NaN)."""
    return value is None or value is pd.NA or (isinstance(value, float) and math.isnan(value))


def is_number(value: Any) -> bool:
    """Whether a cell holds a number (not a boolean)."""
    return (isinstance(value, int | float | np.number)
            and not isinstance(value, bool | np.bool_))


def number(value: Any, significant: int = SIGNIFICANT) -> str:
    """A number as a reader sees it: a whole number as an integer (a count, or a float column
    read back from CSV), otherwise ``significant`` digits, in fixed point (``0.530``, ``82.5``)
    down to 10⁻³ and as a power of ten below (``3.99 × 10⁻¹¹``, no-break spaces); ``–`` for a
    missing value."""
    if is_missing(value):
        return "–"
    value = float(value)
    if not math.isfinite(value):
        return str(value)
    if value.is_integer():
        return f"{value:.0f}" if value else "0"
    mantissa, exponent = f"{value:.{significant - 1}e}".split("e")
    power = int(exponent)
    if power < SMALLEST_FIXED:
        return f"{mantissa}\u00a0×\u00a010{str(power).translate(_SUPERSCRIPT)}"
    return f"{value:.{max(0, significant - 1 - power)}f}"


def p_value(value: Any) -> str:
    """A p-value: :data:`P_SIGNIFICANT` significant digits (``0.034``, ``3.1 × 10⁻⁴``)."""
    return number(value, P_SIGNIFICANT)


def signed(value: Any) -> str:
    """A difference by :func:`number` with its sign: ``+1.20``, ``-0.500``, ``0``."""
    text = number(value)
    return text if text.startswith(("-", "–")) or text == "0" else f"+{text}"


def span(values: pd.Series) -> str:
    """Counts ``values`` as a span: ``10`` when every value is the same, else ``min–max``."""
    low, high = int(values.min()), int(values.max())
    return f"{low}" if low == high else f"{low}–{high}"


def percent(value: Any, sign: bool = False) -> str:
    """A fraction as a percentage by :func:`number` (``0.412`` → ``41.2%``), with its sign if
    ``sign`` (a gain: ``+3.05%``)."""
    if is_missing(value):
        return "–"
    return f"{(signed if sign else number)(100 * float(value))}%"


def ratio(value: Any, sign: str = "×") -> str:
    """A ratio to a reference (ours over the paper's) to two decimals: ``×0.84``; ``sign=""``
    for the ends of its interval (``0.68–1.04``)."""
    return "–" if is_missing(value) else f"{sign}{float(value):.2f}"


def paper_value(value: Any) -> str:
    """A number of the paper's tables as the paper prints it: two decimals."""
    return "–" if is_missing(value) else f"{float(value):.2f}"


def setting(value: Any) -> str:
    """A constant chosen, not measured (a servo setting's kp, kv or armature): as
    :func:`number` without trailing zeros, as documented (``0.05``, ``4``, ``1.36``)."""
    mantissa, times, power = number(value).partition("\u00a0×")
    if "." in mantissa:
        mantissa = mantissa.rstrip("0").removesuffix(".")
    return mantissa + times + power


SETTING_COLUMNS = ("kp", "kv", "armature")
"""The table columns of constants, written by :func:`setting`."""


def number_format(column: Any) -> Callable[[Any], str]:
    """How a table column's numbers are written, from the column's name: ``p`` and ``p_…``
    (but ``p_improvement``, a probability) as p-values, ``× …`` as ratios, ``paper`` as the
    paper prints it, :data:`SETTING_COLUMNS` as settings, every other number by
    :func:`number` (counts as integers)."""
    name = str(column[-1] if isinstance(column, tuple) else column)
    if name == "p" or (name.startswith("p_") and name != "p_improvement"):
        return p_value
    if name.startswith("×"):
        return ratio
    if name in SETTING_COLUMNS:
        return setting
    return paper_value if name == "paper" else number


def written(frame: pd.DataFrame) -> pd.DataFrame:
    """``frame`` with every number written by its column's :func:`number_format` and every
    missing value as ``–`` (text as it is)."""
    def column(values: pd.Series) -> pd.Series:
        write = number_format(values.name)
        return values.map(lambda value: write(value) if is_number(value) or is_missing(value)
                          else value)
    return frame.apply(column)


def markdown_table(frame: pd.DataFrame) -> str:
    """``frame`` as a Markdown table without its index, its numbers :func:`written` (not read
    back as numbers by ``tabulate``) and its numeric columns aligned right."""
    align = ["right" if pd.api.types.is_numeric_dtype(dtype)
             and not pd.api.types.is_bool_dtype(dtype) else "left" for dtype in frame.dtypes]
    return written(frame).to_markdown(index=False, disable_numparse=True, colalign=align)
