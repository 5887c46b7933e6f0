"""``sensitivity.md``: a sensitivity analysis read as text, per outcome.

For each outcome of a screen (an effect or a ``reproduced_<id>`` verdict) it gives how the outcome
spread over the Morris points (its range, and for a signed effect the share of points in the
paper's direction), then the factors that move it most: mu* with its bootstrap half-width, the
signed mu, sigma, and S1 / ST where Sobol ran. The numbers are those of ``sensitivity.csv`` and
``morris/outcomes.csv``; nothing here judges them. The tornado figures are linked, not redrawn.
"""

from __future__ import annotations

import pandas as pd

from analysis.sensitivity_screens import Screen

TOP_ROWS = 6
"""How many factors the per-outcome table lists (the tornado figure has them all)."""


def _number(value: float, digits: int = 3) -> str:
    return "-" if pd.isna(value) else f"{value:.{digits}g}"


def outcome_spread(values: pd.Series, signed: bool, verdict: bool = False) -> str:
    """One line on an outcome over the design's points: its range and median, and where ``signed``
    (a positive value is the paper's direction) the share of points above 0; for a 0/1 ``verdict``
    the share of points where it holds."""
    finite = values.astype(float).dropna()
    if finite.empty:
        return "not measured at any point (not testable there)."
    low, mid, high = finite.min(), finite.median(), finite.max()
    text = f"over {len(finite)} points: from {_number(low)} to {_number(high)}, median {_number(mid)}"
    if verdict:
        return text + f"; holds at {int(finite.sum())} of {len(finite)} points."
    if signed:
        above = int((finite > 0).sum())
        return text + f"; in the paper's direction (> 0) at {above} of {len(finite)} points."
    return text + "."


def factor_rows(table: pd.DataFrame, outcome: str, rows: int = TOP_ROWS) -> pd.DataFrame:
    """The ``rows`` factors with the largest mu* on ``outcome``, largest first; where Morris has no
    whole trajectory for it (every mu* NaN), the factors Sobol ran on, by ST (none if it did not)."""
    part = table[table["outcome"] == outcome]
    if part["mu_star"].isna().all():
        return part[part["ST"].notna()].sort_values("ST", ascending=False).head(rows)
    return part.sort_values("mu_star", ascending=False, na_position="last").head(rows)


def _table(rows: pd.DataFrame) -> list[str]:
    lines = ["| factor | mu* (95 %) | mu | sigma | S1 | ST |", "| --- | --- | --- | --- | --- | --- |"]
    for _, row in rows.iterrows():
        conf = row["mu_star_conf"]
        star = _number(row["mu_star"]) + ("" if pd.isna(conf) else f" +- {_number(conf, 2)}")
        s1 = "-" if pd.isna(row["S1"]) else f"{_number(row['S1'], 2)} +- {_number(row['S1_conf'], 2)}"
        st = "-" if pd.isna(row["ST"]) else f"{_number(row['ST'], 2)} +- {_number(row['ST_conf'], 2)}"
        lines.append(f"| `{row['factor']}` | {star} | {_number(row['mu'])} | {_number(row['sigma'])} | {s1} | {st} |")
    return lines


def report(table: pd.DataFrame, morris_outcomes: pd.DataFrame, screen: Screen, heading: str,
           design_line: str) -> str:
    """The Markdown text of ``screen``'s outcomes. ``table`` is ``sensitivity.csv``; ``morris_outcomes``
    the Morris stage's outcomes, one column per outcome (a row per point)."""
    lines = [f"# {heading}", "", design_line, "",
             "mu* is the mean absolute elementary effect of a factor, the outcome's change per whole range of "
             "the factor, in the outcome's unit (a Morris step is 2/3 of the range, so for a 0/1 verdict mu* is "
             "1.5 x the share of steps that flip it); mu is its signed mean; a "
             "sigma near or above mu* means the effect depends on the other factors. S1 and ST (first and "
             "total order Sobol indices) are shares of the outcome's variance, for the factors Sobol ran on.", ""]
    for name in screen.outcome_names:
        unit, definition = screen.describe(name)
        values = morris_outcomes[name] if name in morris_outcomes else pd.Series(dtype=float)
        spread = outcome_spread(values, name in screen.directional, verdict=name not in screen.effects)
        rows = factor_rows(table, name)
        blocks = table.loc[table["outcome"] == name, "blocks"]
        if len(blocks) and not blocks.fillna(0).any():
            spread += (" No Morris trajectory has the outcome at all its points, so Morris ranks no factor for it"
                       + (" (the rows below are Sobol's)." if len(rows) else "."))
        lines += [f"## `{name}`", "", f"{definition} ({unit}). Morris: {spread}", "", *_table(rows), "",
                  f"![tornado](figures/tornado-{name}.png)", ""]
    return "\n".join(lines) + "\n"
