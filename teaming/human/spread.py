"""How one trait of the simulated participants varies across people: fixed, truncated normal,
uniform, beta or a weighted choice, drawn by quantile so one uniform number picks the value.

A ``Spread`` is plain data (what a ``[human]`` table in an experiment TOML says);
``teaming.human.population`` gives each participant trait one.
"""

from __future__ import annotations

import difflib
import math
import types
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from scipy import stats


def is_finite_number(value: Any) -> bool:
    """True for an int or float (not a bool) that is finite."""
    return isinstance(value, (int, float, np.floating, np.integer)) and not isinstance(value, bool) \
        and math.isfinite(value)


def did_you_mean(word: Any, choices: Any) -> str:
    """`` (did you mean 'x'?)`` for the closest of ``choices`` to ``word``, or an empty string."""
    close = difflib.get_close_matches(str(word), list(choices), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


SpreadKind = Literal["fixed", "normal", "uniform", "beta", "choice"]
SPREAD_PARAMETERS: dict[str, tuple[str, ...]] = {
    "fixed": ("value",),
    "normal": ("mean", "sd", "low", "high"),
    "uniform": ("low", "high"),
    "beta": ("mean", "sd"),
    "choice": ("weights",),
}
SPREAD_KEYS: tuple[str, ...] = ("dist", "value", "mean", "sd", "low", "high", "weights")


@dataclass(frozen=True)
class Spread:
    """How one trait varies across people.

    - ``fixed``: everyone has ``value``;
    - ``normal``: a normal of ``mean``, ``sd`` truncated to ``[low, high]``;
    - ``uniform``: uniform on ``[low, high]``;
    - ``beta``: a beta of ``mean`` and ``sd`` on [0, 1] (for probabilities);
    - ``choice``: one of the names in ``weights`` with probability proportional to its weight.

    Parameters the kind does not use are dropped (so ``dataclasses.replace`` can
    change ``dist`` and leave the old kind's parameters behind).
    """

    dist: SpreadKind = "fixed"
    value: float | str | tuple[float, ...] | None = None
    mean: float | None = None
    sd: float | None = None
    low: float | None = None
    high: float | None = None
    weights: Mapping[str, float] | None = None

    def __post_init__(self) -> None:
        if self.dist not in SPREAD_PARAMETERS:
            raise ValueError(f"Spread.dist = {self.dist!r}: expected one of "
                             f"{', '.join(repr(k) for k in SPREAD_PARAMETERS)}{did_you_mean(self.dist, SPREAD_PARAMETERS)}")
        used = SPREAD_PARAMETERS[self.dist]
        for name in ("value", "mean", "sd", "low", "high", "weights"):
            if name not in used:
                object.__setattr__(self, name, None)
        for name in used:
            if getattr(self, name) is None:
                raise ValueError(f"Spread.{name} = None: expected a value for a {self.dist} spread")
        if isinstance(self.value, list):
            object.__setattr__(self, "value", tuple(self.value))
        for name in ("mean", "sd", "low", "high"):
            value = getattr(self, name)
            if value is not None and not is_finite_number(value):
                raise ValueError(f"Spread.{name} = {value!r}: expected a finite number")
        if self.dist == "normal":
            if self.sd < 0:
                raise ValueError(f"Spread.sd = {self.sd!r}: expected a standard deviation >= 0")
            if not self.low <= self.mean <= self.high:
                raise ValueError(f"Spread.mean = {self.mean!r}: expected low <= mean <= high "
                                 f"(low = {self.low!r}, high = {self.high!r})")
        elif self.dist == "uniform":
            if not self.low <= self.high:
                raise ValueError(f"Spread.high = {self.high!r}: expected high >= low = {self.low!r}")
        elif self.dist == "beta":
            if not 0 < self.mean < 1:
                raise ValueError(f"Spread.mean = {self.mean!r}: expected a mean in (0, 1) for a beta spread")
            if not 0 < self.sd**2 < self.mean * (1 - self.mean):
                raise ValueError(f"Spread.sd = {self.sd!r}: expected 0 < sd < sqrt(mean (1 - mean)) = "
                                 f"{math.sqrt(self.mean * (1 - self.mean)):.4g} for a beta spread")
        elif self.dist == "choice":
            if not isinstance(self.weights, Mapping) or not self.weights:
                raise ValueError(f"Spread.weights = {self.weights!r}: expected a table of name = weight")
            if not all(is_finite_number(w) and w >= 0 for w in self.weights.values()) \
                    or sum(self.weights.values()) <= 0:
                raise ValueError(f"Spread.weights = {dict(self.weights)!r}: expected weights >= 0, "
                                 "not all zero")
            object.__setattr__(self, "weights", types.MappingProxyType(
                {str(k): float(w) for k, w in self.weights.items()}))

    def __reduce__(self) -> tuple[Any, ...]:
        # The read-only weights view does not pickle; rebuild from a plain dict (worker processes).
        weights = dict(self.weights) if self.weights is not None else None
        return (type(self), (self.dist, self.value, self.mean, self.sd, self.low, self.high, weights))

    def __hash__(self) -> int:
        weights = tuple(self.weights.items()) if self.weights is not None else None
        return hash((self.dist, self.value, self.mean, self.sd, self.low, self.high, weights))

    def extremes(self) -> tuple[Any, ...]:
        """Every value this spread can give at its edges: bounds, or each possible choice."""
        if self.dist == "fixed":
            return (self.value,)
        if self.dist in ("normal", "uniform"):
            return (float(self.low), float(self.high))
        if self.dist == "beta":
            return (0.0, 1.0)
        return tuple(k for k, w in self.weights.items() if w > 0)

    def quantile(self, u: float) -> Any:
        """The value at quantile ``u`` in [0, 1) (a uniform ``u`` gives a draw from the spread)."""
        if self.dist == "fixed":
            return self.value
        if self.dist == "uniform":
            return float(self.low + u * (self.high - self.low))
        if self.dist == "normal":
            if self.sd == 0 or self.low == self.high:
                return float(self.mean)
            a, b = (self.low - self.mean) / self.sd, (self.high - self.mean) / self.sd
            return float(np.clip(stats.truncnorm.ppf(u, a, b, loc=self.mean, scale=self.sd),
                                 self.low, self.high))
        if self.dist == "beta":
            k = self.mean * (1 - self.mean) / self.sd**2 - 1
            return float(stats.beta.ppf(u, self.mean * k, (1 - self.mean) * k))
        names = list(self.weights)
        cumulative = np.cumsum([self.weights[n] for n in names])
        index = int(np.searchsorted(cumulative, u * cumulative[-1], side="right"))
        return names[min(index, len(names) - 1)]

    def text(self) -> str:
        """A one-line description, e.g. ``normal(mean=12.8, sd=1.6, low=8.0, high=20.0)``."""
        if self.dist == "fixed":
            return f"fixed({self.value!r})"
        if self.dist == "choice":
            inner = ", ".join(f"{k}={w:g}" for k, w in self.weights.items())
        else:
            inner = ", ".join(f"{k}={getattr(self, k)!r}" for k in SPREAD_PARAMETERS[self.dist])
        return f"{self.dist}({inner})"

    def as_mapping(self) -> dict[str, Any]:
        """Plain TOML/JSON data: ``{"dist": ..., <its parameters>}``."""
        out: dict[str, Any] = {"dist": self.dist}
        for name in SPREAD_PARAMETERS[self.dist]:
            value = getattr(self, name)
            out[name] = dict(value) if name == "weights" else list(value) if isinstance(value, tuple) else value
        return out


def fixed(value: Any) -> Spread:
    """Everyone has ``value``."""
    return Spread("fixed", value=value)


def normal(mean: float, sd: float, low: float, high: float) -> Spread:
    """A normal of ``mean``, ``sd`` truncated to ``[low, high]``."""
    return Spread("normal", mean=mean, sd=sd, low=low, high=high)


def uniform(low: float, high: float) -> Spread:
    """Uniform on ``[low, high]``."""
    return Spread("uniform", low=low, high=high)


def beta(mean: float, sd: float) -> Spread:
    """A beta of ``mean`` and ``sd`` on [0, 1]."""
    return Spread("beta", mean=mean, sd=sd)


def choice(**weights: float) -> Spread:
    """One of the given names, with probability proportional to its weight."""
    return Spread("choice", weights=weights)


def as_spread(value: Any) -> Spread:
    """``value`` as a Spread: a Spread, a mapping of its fields, or a plain value (fixed)."""
    if isinstance(value, Spread):
        return value
    if isinstance(value, Mapping):
        return Spread(**value)
    return fixed(tuple(value) if isinstance(value, list) else value)
