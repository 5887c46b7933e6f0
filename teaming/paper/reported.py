"""How the paper reports a test: its significance level, F tests and post-hoc pairs, as plain data."""

from __future__ import annotations

from dataclasses import dataclass

ALPHA = 0.05
"""Significance level of every test in the paper (Sec. 5.1.6)."""


@dataclass(frozen=True)
class ReportedAnova:
    """A reported F test: ``F(df1, df2) = f, p = p`` (``p_is_bound``: the paper wrote ``p < p``)."""

    df1: float
    df2: float
    f: float
    p: float
    p_is_bound: bool = False

    def text(self) -> str:
        """The test as the paper writes it, e.g. ``"F(2, 50) = 79.653, p < 0.001"``."""
        relation = "<" if self.p_is_bound else "="
        if float(self.df1).is_integer() and float(self.df2).is_integer():
            dfs = f"{self.df1:.0f}, {self.df2:.0f}"
        else:  # corrected degrees of freedom, both to two decimals as the paper writes them
            dfs = f"{self.df1:.2f}, {self.df2:.2f}"
        return f"F({dfs}) = {self.f:g}, p {relation} {self.p:g}"


@dataclass(frozen=True)
class ReportedPair:
    """A post-hoc pair the paper found significant: ``lower`` had the smaller mean than ``higher``."""

    lower: str
    higher: str
    p: float
    p_is_bound: bool = False

    def text(self) -> str:
        """E.g. ``"policy < plan (p = 0.027)"``."""
        relation = "<" if self.p_is_bound else "="
        return f"{self.lower} < {self.higher} (p {relation} {self.p:g})"
