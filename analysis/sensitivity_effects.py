"""What a sensitivity analysis measures at each sample point: one continuous effect per paper outcome,
the beyond-paper goals, and whether each outcome was reproduced there.

Every effect is on the paper's measures (:data:`teaming.paper.MEASURE_SETS` ``"paper"``:
the Kinect-like distances on the participants the tracker kept, ``contact`` for a
collided trial), over the participants with a trial in each of the paper's three
conditions (:func:`analysis.protocol.protocol_episodes`), except the two ``_exact`` ones:
outcomes 1 and 6 on the exact measures, every participant, which stay measurable where the
tracker excludes everyone. The directional effects are signed so that a positive value is
the paper's direction; the nulls (5, 6) are the largest absolute difference of condition
means, 0 when the methods agree.
The definitions are here and nowhere else; docs/sensitivity.md restates them.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from analysis.load import FINISHED_STATUS, ResultsError, load_results
from analysis.protocol import PAPER_CONDITIONS, fluency_exclusions, judge_measures, protocol_episodes
from teaming import paper

MEASURES = "paper"
"""The measure set every effect is taken on."""


@dataclass(frozen=True)
class Trials:
    """One point's trials: all with the paper's three conditions, and those the fluency measures keep."""

    all: pd.DataFrame
    fluent: pd.DataFrame


def _column(outcome: int, measures: str = MEASURES) -> str:
    return paper.OUTCOMES[outcome - 1].column(measures)


def _frame(trials: Trials, outcome: int, measures: str = MEASURES) -> pd.DataFrame:
    metric = paper.OUTCOMES[outcome - 1].metric
    return trials.fluent if paper.MEASURE_SETS[measures].excludes(metric) else trials.all


def _mean(trials: Trials, outcome: int, condition: str, measures: str = MEASURES) -> float:
    frame = _frame(trials, outcome, measures)
    values = frame.loc[frame["condition"] == condition, _column(outcome, measures)].astype(float).dropna()
    return float(values.mean()) if len(values) else math.nan


def _share(trials: Trials, outcome: int, condition: str) -> float:
    """The share of ``condition``'s trials whose true/false column of ``outcome`` is true."""
    frame = _frame(trials, outcome)
    values = frame.loc[frame["condition"] == condition, _column(outcome)].dropna()
    return float(values.astype(bool).mean()) if len(values) else math.nan


def _spread(trials: Trials, outcome: int, measures: str = MEASURES) -> float:
    """The largest |difference| of two of the three conditions' means."""
    means = [_mean(trials, outcome, c, measures) for c in PAPER_CONDITIONS]
    return max(abs(a - b) for a, b in itertools.combinations(means, 2))


@dataclass(frozen=True)
class Effect:
    """One number measured on a point's trials: its name (a column of ``outcomes.csv``), the paper
    outcome it stands for (None beyond the paper), its unit and its definition."""

    name: str
    outcome: int | None
    unit: str
    definition: str
    measure: Callable[[Trials], float]
    directional: bool = False
    """Whether a positive value is the paper's direction (False for a null's |difference| and beyond the paper)."""


EFFECTS: tuple[Effect, ...] = (
    Effect("o1_collision_pct", 1, "% of trial time",
           "plan - policy mean kinect_collision_pct (fluency participants)",
           lambda t: _mean(t, 1, "plan") - _mean(t, 1, "policy"), directional=True),
    Effect("o2_contact_share", 2, "share of trials",
           "share of fixed trials with contact - share of policy trials with contact",
           lambda t: _share(t, 2, "fixed") - _share(t, 2, "policy"), directional=True),
    Effect("o3_robot_duration_s", 3, "s", "plan - fixed mean robot_duration_s",
           lambda t: _mean(t, 3, "plan") - _mean(t, 3, "fixed"), directional=True),
    Effect("o4_idle_s", 4, "s", "fixed - policy mean idle_s",
           lambda t: _mean(t, 4, "fixed") - _mean(t, 4, "policy"), directional=True),
    Effect("o5_human_duration_s", 5, "s", "largest |difference| of the three methods' mean human_duration_s",
           lambda t: _spread(t, 5)),
    Effect("o6_min_distance_m", 6, "m",
           "largest |difference| of the three methods' mean kinect_min_distance_m (fluency participants)",
           lambda t: _spread(t, 6)),
    Effect("o7_total_duration_s", 7, "s", "plan - fixed mean total_duration_s",
           lambda t: _mean(t, 7, "plan") - _mean(t, 7, "fixed"), directional=True),
    Effect("o1_collision_pct_exact", 1, "% of trial time",
           "plan - policy mean collision_pct (exact measure, every participant)",
           lambda t: _mean(t, 1, "plan", "exact") - _mean(t, 1, "policy", "exact"), directional=True),
    Effect("o6_min_distance_m_exact", 6, "m",
           "largest |difference| of the three methods' mean min_distance_m (exact measure, every participant)",
           lambda t: _spread(t, 6, "exact")),
    Effect("policy_contact_share", None, "share of trials", "share of policy trials with contact (goal: 0)",
           lambda t: _share(t, 2, "policy")),
    Effect("policy_robot_time_ratio", None, "ratio",
           "policy mean robot_duration_s / fixed mean robot_duration_s (goal: at most 1)",
           lambda t: _mean(t, 3, "policy") / _mean(t, 3, "fixed")),
)
"""The effects measured at every point, the paper's seven outcomes first."""

REPRODUCED: tuple[str, ...] = tuple(f"reproduced_{o.id}" for o in paper.OUTCOMES)
"""Columns of ``outcomes.csv``: 1 where analysis.protocol's verdict on the paper's measures is
"agrees", 0 where it is "disagrees" or "not significant", NaN where "not testable"."""

OUTCOME_NAMES: tuple[str, ...] = (*(e.name for e in EFFECTS), *REPRODUCED)
"""Every column ``point_outcomes`` returns, in order."""


def trials_of(episodes: pd.DataFrame) -> Trials:
    """The point's trials of the paper's three conditions, and the subset the fluency measures keep."""
    three = protocol_episodes(episodes)
    excluded = fluency_exclusions(three, MEASURES)["participant"]
    return Trials(three, three[~three["participant"].isin(excluded)])


def episode_outcomes(episodes: pd.DataFrame) -> dict[str, float]:
    """Every effect of :data:`EFFECTS` and every ``reproduced_<id>`` of one study's ``episodes``."""
    trials = trials_of(episodes)
    out = {}
    for effect in EFFECTS:
        try:
            value = float(effect.measure(trials))
        except (KeyError, ZeroDivisionError):
            value = math.nan
        out[effect.name] = value if math.isfinite(value) else math.nan
    verdicts = judge_measures(episodes, MEASURES).verdicts if len(trials.all) else ()
    kinds = {v.outcome_id: v.verdict for v in verdicts}
    for outcome, column in zip(paper.OUTCOMES, REPRODUCED):
        kind = kinds.get(outcome.id, "not testable")
        out[column] = math.nan if kind == "not testable" else float(kind == "agrees")
    return out


def point_outcomes(folder: Path) -> dict[str, float]:
    """:func:`episode_outcomes` of a point's results folder; every value NaN unless its study is complete."""
    try:
        results = load_results(folder)
    except ResultsError:
        return {name: math.nan for name in OUTCOME_NAMES}
    if results.manifest.get("status") != FINISHED_STATUS:
        return {name: math.nan for name in OUTCOME_NAMES}
    return episode_outcomes(results.episodes)
