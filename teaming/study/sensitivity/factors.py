"""The factors of a sensitivity analysis: a declared table of config keys, each with its range, unit
and source, and how a value in that range is written into an experiment.

A factor is a dotted key into the experiment (``human.switch_prob``, ``tracker.latency_s``).
A ``[human]`` trait is a spread across people, not one number; the factor moves the
spread's centre and keeps its shape: the ``mean`` of a normal or beta spread, the
midpoint of a uniform one (its width kept), the ``value`` of a fixed one. A switch
(a categorical factor) has ``choices`` and the unit interval [0, 1] as its range:
``[0, 1)`` is cut into equal parts, one per choice, and 1 is the last choice.

Every value goes into the experiment through its own loader
(``teaming.config.experiment_from_dict``), so a factor range that the config's
checks refuse fails in :func:`check_factors`, before any study runs.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from teaming.human.spread import did_you_mean


class FactorError(ValueError):
    """A factor that is badly declared, unknown, or whose range the config refuses (one line)."""


@dataclass(frozen=True)
class Factor:
    """One factor: ``key`` (``"section.field"``) varied over ``[low, high]`` (``unit``), with its ``source``.

    ``source`` is ``"[prior]"`` (an educated guess) with a note on the range, or a
    citation for the range. ``choices`` makes it a switch: the range is then
    [0, 1] and a value picks one choice (:meth:`level`).
    """

    name: str
    key: str
    low: float
    high: float
    unit: str
    source: str
    choices: tuple[Any, ...] = ()

    def __post_init__(self) -> None:
        section, _, field = self.key.partition(".")
        if not section or not field or "." in field:
            raise FactorError(f"factor {self.name!r}: key = {self.key!r}: expected 'section.field'")
        if self.choices:
            if (self.low, self.high) != (0.0, 1.0) or len(self.choices) < 2:
                raise FactorError(f"factor {self.name!r}: a switch has low = 0, high = 1 and at least two "
                                  f"choices, got [{self.low}, {self.high}] and {list(self.choices)!r}")
        elif not (math.isfinite(self.low) and math.isfinite(self.high) and self.low < self.high):
            raise FactorError(f"factor {self.name!r}: range [{self.low}, {self.high}]: expected finite "
                              "numbers with low < high")
        if not self.source.strip():
            raise FactorError(f"factor {self.name!r}: source = '': expected '[prior]' or a citation")

    @property
    def section(self) -> str:
        """The config section of the key (``"human"``)."""
        return self.key.partition(".")[0]

    @property
    def field(self) -> str:
        """The field of the key within its section (``"switch_prob"``)."""
        return self.key.partition(".")[2]

    @property
    def is_switch(self) -> bool:
        """Whether the factor is categorical (a switch between ``choices``)."""
        return bool(self.choices)

    def level(self, x: float) -> Any:
        """The setting of the factor at ``x`` in its range: ``x`` itself, or for a switch the choice
        whose part of [0, 1) holds ``x`` (1 is the last choice)."""
        if not self.is_switch:
            return float(x)
        index = min(int(math.floor(float(x) * len(self.choices))), len(self.choices) - 1)
        return self.choices[max(index, 0)]

    def range_text(self) -> str:
        """The range as ``--list-factors`` prints it: ``[0.15, 0.8] probability`` or ``{a|b|c}``."""
        if self.is_switch:
            return "{" + "|".join(str(c) for c in self.choices) + "}"
        unit = f" {self.unit}" if self.unit else ""
        return f"[{self.low:g}, {self.high:g}]{unit}"


def _centred(spread: Mapping[str, Any], value: Any, factor: Factor) -> dict[str, Any]:
    """A ``[human]`` spread (plain data) with its centre moved to ``value``, its shape kept."""
    dist = spread.get("dist")
    if factor.is_switch or dist == "fixed":
        return {"dist": "fixed", "value": value}
    if dist in ("normal", "beta"):
        return {**spread, "mean": value}
    if dist == "uniform":
        half = (spread["high"] - spread["low"]) / 2
        return {**spread, "low": value - half, "high": value + half}
    raise FactorError(f"factor {factor.name!r}: [human] {factor.field} is a {dist} spread, which has no "
                      "centre to move; declare it as a switch with choices")


def what_moves(factor: Factor, config: Any) -> str:
    """Which number of ``config`` the factor sets: ``"mean of the beta spread"``, ``"value"``..."""
    if factor.section == "operator" and factor.field.endswith("_mean") and not factor.is_switch:
        # [operator] draws each participant from a normal per parameter (teaming.teleop.operator_population)
        return "population mean (SD kept; an operator kind's scale multiplies both)"
    if factor.section != "human":
        return "value"
    spread = config.human.spread(factor.field)
    if factor.is_switch or spread.dist == "fixed":
        return "value (everyone)"
    return {"normal": "mean of the truncated normal spread", "beta": "mean of the beta spread",
            "uniform": "midpoint of the uniform spread (width kept)"}.get(spread.dist, spread.dist)


def _plain_config(config: Any) -> dict[str, Any]:
    import json

    from teaming.config import experiment_to_dict

    return json.loads(json.dumps(experiment_to_dict(config)))


def apply_factors(config: Any, factors: Sequence[Factor], row: Sequence[float]) -> Any:
    """``config`` (an ExperimentConfig) with every factor set to its value in ``row`` (one per factor).

    Goes through the config's loader, so each value meets the same checks as in a
    TOML file; FactorError (one line naming the factor) if the config refuses one.
    """
    from teaming.config import ConfigError, experiment_from_dict

    if len(row) != len(factors):
        raise FactorError(f"a sample row has {len(row)} values for {len(factors)} factors")
    data = _plain_config(config)
    for factor, x in zip(factors, row):
        table = data.get(factor.section)
        if not isinstance(table, dict) or factor.field not in table:
            known = list(table) if isinstance(table, dict) else list(data)
            raise FactorError(f"factor {factor.name!r}: key = {factor.key!r}: the experiment has no such key"
                              + did_you_mean(factor.field if isinstance(table, dict) else factor.section, known))
        value = factor.level(x)
        current = table[factor.field]
        if factor.section == "human":
            table[factor.field] = _centred(current, value, factor)
        elif isinstance(current, int) and not isinstance(current, bool) and not factor.is_switch:
            table[factor.field] = int(round(value))
        else:
            table[factor.field] = value
    try:
        return experiment_from_dict(data, source="the factor table")
    except ConfigError as exc:
        raise FactorError(str(exc)) from None


def _ends(factor: Factor) -> list[float]:
    """The settings of ``factor`` that :func:`check_factors` tries: its two ends, or the middle of
    each choice's part of [0, 1]."""
    if factor.is_switch:
        return [(i + 0.5) / len(factor.choices) for i in range(len(factor.choices))]
    return [factor.low, factor.high]


def check_factors(factors: Sequence[Factor], config: Any) -> None:
    """FactorError (one line) unless every factor's names are unique and each end of its range (each
    choice of a switch) is a valid setting of ``config``, the others left as they are.

    The config's checks are intervals, so the ends passing means the whole range does. The
    ends are tried together first (the loader is not free); a failure is pinned on one factor.
    """
    seen: set[str] = set()
    for factor in factors:
        if factor.name in seen:
            raise FactorError(f"factor {factor.name!r} is declared twice")
        seen.add(factor.name)
    ends = [_ends(f) for f in factors]
    for j in range(max((len(e) for e in ends), default=0)):
        try:
            apply_factors(config, factors, [e[min(j, len(e) - 1)] for e in ends])
            continue
        except FactorError:
            pass
        for factor, end in zip(factors, ends):
            x = end[min(j, len(end) - 1)]
            try:
                apply_factors(config, [factor], [x])
            except FactorError as exc:
                if str(exc).startswith(f"factor {factor.name!r}"):
                    raise
                raise FactorError(f"factor {factor.name!r} = {factor.level(x)!r} (range {factor.range_text()}): "
                                  f"{exc}") from None
        raise FactorError("the factors' ends are each valid but not together: "
                          + ", ".join(f"{f.name} = {f.level(e[min(j, len(e) - 1)])!r}" for f, e in zip(factors, ends)))


def select_factors(factors: Sequence[Factor], names: Sequence[str] | None) -> tuple[Factor, ...]:
    """The factors named in ``names`` (in that order), or all of them for None; FactorError for an
    unknown or repeated name."""
    if names is None:
        return tuple(factors)
    by_name = {f.name: f for f in factors}
    chosen = []
    for name in names:
        if name not in by_name:
            raise FactorError(f"--factors: {name!r} is not a declared factor{did_you_mean(name, by_name)}; "
                              "see --list-factors")
        if by_name[name] in chosen:
            raise FactorError(f"--factors: {name!r} is named twice")
        chosen.append(by_name[name])
    return tuple(chosen)


def factor_record(factor: Factor, config: Any) -> dict[str, Any]:
    """Plain data of a factor for ``design.json``: its fields and what it moves in ``config``."""
    return {"name": factor.name, "key": factor.key, "low": factor.low, "high": factor.high, "unit": factor.unit,
            "source": factor.source, "choices": list(factor.choices), "moves": what_moves(factor, config)}
