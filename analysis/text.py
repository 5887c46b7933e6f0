"""How numbers are written in the analysis output: p-values, F tests, means (SD), stars."""

from __future__ import annotations

import math


def number(x: float) -> str:
    """``x`` with about three significant digits and no exponent for everyday sizes; NaN -> "-"."""
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    x = float(x)
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    size = abs(x)
    if size == 0:
        return "0"
    if size >= 1000:
        return f"{x:.0f}"
    if size >= 10:
        return f"{x:.1f}"
    if size >= 1:
        return f"{x:.2f}"
    if size >= 0.001:
        return f"{x:.3f}".rstrip("0").rstrip(".")
    return f"{x:.2g}"


def p_value(p: float) -> str:
    """``"p = 0.035"``, ``"p < 0.001"``, or ``"p = -"`` for a missing p."""
    if p is None or math.isnan(p):
        return "p = -"
    return "p < 0.001" if p < 0.001 else f"p = {p:.3f}"


def p_cell(p: float) -> str:
    """A p-value for a table cell: ``"0.035"``, ``"< 0.001"``, or ``"-"``."""
    if p is None or math.isnan(p):
        return "-"
    return "< 0.001" if p < 0.001 else f"{p:.3f}"


def dof(x: float) -> str:
    """A degree of freedom as the paper writes it: ``2`` or ``2.33``."""
    return f"{x:.0f}" if float(x).is_integer() else f"{x:.2f}"


def f_test(df1: float, df2: float, f: float, p: float) -> str:
    """``"F(2, 40) = 1.405, p = 0.257"``."""
    f_text = "inf" if math.isinf(f) else f"{f:.3f}"
    return f"F({dof(df1)}, {dof(df2)}) = {f_text}, {p_value(p)}"


def mean_sd(mean: float, sd: float) -> str:
    """``"46.4 (3.50)"``: the mean and, in brackets, the SD."""
    return f"{number(mean)} ({number(sd)})"


def stars(p: float) -> str:
    """``"***"`` for p < 0.001, ``"**"`` for p < 0.01, ``"*"`` otherwise (call only for significant p)."""
    if p < 0.001:
        return "***"
    if p < 0.01:
        return "**"
    return "*"
