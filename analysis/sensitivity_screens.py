"""Which factors a sensitivity analysis screens and which outcomes it measures, by the config's
``[study] scenario``: the gift-wrap table and the paper's teaming outcomes, or a teleop task's
operator table and its findings' effects.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import partial
from pathlib import Path

from analysis import sensitivity_effects, sensitivity_teleop
from analysis.protocol import PAPER_CONDITIONS
from analysis.teleop_findings import SCENARIO_STUDY
from teaming.paper.teleoperation import TELEOPERATION
from teaming.study.sensitivity import DEFAULT_FACTORS, Factor, FactorError
from teaming.study.sensitivity.operator_table import OPERATOR_FACTORS

GIFT_WRAP = "gift_wrap"


@dataclass(frozen=True)
class Screen:
    """A scenario's screen: its factor table, the conditions its outcomes need, its effects (name ->
    (unit, definition)), every outcome column, and the function measuring them on a point's folder."""

    scenario: str
    factors: tuple[Factor, ...]
    conditions: tuple[str, ...]
    effects: dict[str, tuple[str, str]]
    outcome_names: tuple[str, ...]
    point_outcomes: Callable[[Path], dict[str, float]]
    reproduced: str
    """What a ``reproduced_<id>`` column is of: "outcome" (the paper's teaming outcomes) or "finding"."""
    directional: frozenset[str] = frozenset()
    """The effects whose positive values are the paper's direction."""

    def describe(self, outcome: str) -> tuple[str, str]:
        """(unit, definition) of an outcome column, for its tornado figure."""
        return self.effects.get(outcome, ("0/1", f"the paper's {self.reproduced} "
                                                 f"{outcome.rpartition('_')[2]} reproduced"))


def _gift_wrap() -> Screen:
    effects = {e.name: (e.unit, e.definition) for e in sensitivity_effects.EFFECTS}
    return Screen(GIFT_WRAP, DEFAULT_FACTORS, PAPER_CONDITIONS, effects, sensitivity_effects.OUTCOME_NAMES,
                  sensitivity_effects.point_outcomes, "outcome",
                  frozenset(e.name for e in sensitivity_effects.EFFECTS if e.directional))


def _teleop(scenario: str) -> Screen:
    study = SCENARIO_STUDY[scenario]
    measured = sensitivity_teleop.teleop_effects(study)
    effects = {e.name: (e.unit, e.definition) for e in measured}
    return Screen(scenario, OPERATOR_FACTORS[scenario], TELEOPERATION[study].conditions, effects,
                  sensitivity_teleop.outcome_names(study), partial(sensitivity_teleop.point_outcomes, study=study),
                  "finding", frozenset(e.name for e in measured if e.directional))


def scenarios() -> tuple[str, ...]:
    """The scenarios a sensitivity analysis knows."""
    return (GIFT_WRAP, *OPERATOR_FACTORS)


def screen_for(scenario: str) -> Screen:
    """The screen of ``scenario``; ValueError (one line) for one without a screen."""
    if scenario == GIFT_WRAP:
        return _gift_wrap()
    if scenario in OPERATOR_FACTORS and scenario in SCENARIO_STUDY:
        return _teleop(scenario)
    raise ValueError(f"[study] scenario = {scenario!r}: expected one with a sensitivity screen "
                     f"({', '.join(scenarios())})")


def check_names(screen: Screen, names: Sequence[str] | None) -> None:
    """FactorError (one line) for a ``--factors`` name that another scenario's table declares but
    ``screen``'s does not (a gift-wrap factor given for a teleop config, a feeding factor for grasping)."""
    own = {f.name for f in screen.factors}
    tables = {GIFT_WRAP: DEFAULT_FACTORS, **OPERATOR_FACTORS}
    for name in names or ():
        if name in own:
            continue
        other = next((s for s, table in tables.items() if any(f.name == name for f in table)), None)
        if other is not None:
            raise FactorError(f"--factors: {name!r} is a factor of scenario {other!r}, not of "
                              f"{screen.scenario!r} (the config's [study] scenario); see --list-factors")
