"""What a sensitivity analysis of a teleop study measures at each sample point: one continuous effect
per finding of :mod:`analysis.teleop_findings`, a few beyond-paper levels, and whether each finding
was reproduced there.

Every effect is taken over the participants with a trial under each of the task's methods
(``TELEOPERATION[study].conditions``), as :func:`analysis.teleop_findings.judge_study` takes
them, on the trial metrics of ``episodes.csv`` (means over a trial's episodes). A "lower"
finding (``a`` below ``b``) is measured as mean ``b`` - mean ``a``, so a positive value is
the paper's direction; a null finding as the absolute difference of the two means (0 when
the methods agree); the "exceeds" finding as ``a``'s ``column`` minus ``b``'s ``versus``,
per participant with both, averaged (positive: the paper's way). The definitions are here
and nowhere else; docs/sensitivity.md restates them.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from analysis.load import FINISHED_STATUS, ResultsError, load_results
from analysis.study_analysis import complete_participants
from analysis.teleop_findings import FINDINGS, TeleopFinding, judge_study
from teaming.paper.teleoperation import TELEOPERATION

UNITS = {"total_time_s": "s", "total_input": "deflection x s", "mode_switches": "presses per episode",
         "success_rate": "share of episodes", "assisted_pct": "% of ticks", "time_to_first_assist_s": "s",
         "assistance_ratio": "ratio"}
"""The unit of each trial metric an effect is taken on."""


@dataclass(frozen=True)
class TeleopEffect:
    """One number measured on a point's trials: its name (a column of ``outcomes.csv``), the finding
    it stands for (None beyond the paper), its unit and its definition."""

    name: str
    finding: str | None
    unit: str
    definition: str
    measure: Callable[[pd.DataFrame], float]
    directional: bool = False
    """Whether a positive value is the paper's direction (a "lower" or "exceeds" finding)."""


def _mean(trials: pd.DataFrame, condition: str, column: str) -> float:
    """Mean ``column`` of ``condition``'s trials (NaN values left out; NaN without any)."""
    values = trials.loc[trials["condition"] == condition, column].astype(float).dropna()
    return float(values.mean()) if len(values) else math.nan


def _paired_excess(trials: pd.DataFrame, finding: TeleopFinding) -> float:
    """Mean over the participants with both of ``a``'s ``column`` - ``b``'s ``versus``."""
    a = trials[trials["condition"] == finding.a].set_index("participant")[finding.column].astype(float)
    b = trials[trials["condition"] == finding.b].set_index("participant")[finding.versus].astype(float)
    pair = pd.concat([a, b], axis=1, keys=["a", "b"]).dropna()
    return float((pair["a"] - pair["b"]).mean()) if len(pair) else math.nan


def _finding_effect(finding: TeleopFinding) -> TeleopEffect:
    name = f"{finding.id.lower()}_{finding.column}"
    unit = UNITS[finding.column]
    a, b, column = finding.a, finding.b, finding.column
    if finding.kind == "lower":
        return TeleopEffect(name, finding.id, unit, f"{b} - {a} mean {column}",
                            lambda t: _mean(t, b, column) - _mean(t, a, column), directional=True)
    if finding.kind == "null":
        return TeleopEffect(name, finding.id, unit, f"|{a} - {b}| mean {column} (0: no difference)",
                            lambda t: abs(_mean(t, a, column) - _mean(t, b, column)))
    if finding.kind == "exceeds":
        return TeleopEffect(name, finding.id, unit, f"{a} {column} - {b} {finding.versus}, mean over participants",
                            lambda t: _paired_excess(t, finding), directional=True)
    raise ValueError(f"finding {finding.id}: kind = {finding.kind!r}: expected lower, null or exceeds")


def _level(condition: str, column: str, goal: str) -> TeleopEffect:
    return TeleopEffect(f"{condition}_{column}", None, UNITS[column], f"{condition} mean {column} ({goal})",
                        lambda t: _mean(t, condition, column))


BEYOND_PAPER: dict[str, tuple[TeleopEffect, ...]] = {
    "grasping": (_level("policy", "success_rate", "goal: 1"),),
    "feeding": (_level("policy", "success_rate", "goal: 1"),
                _level("autonomy", "success_rate", "the paper: 8 of 22 users saw autonomy fail at least once"),
                _level("policy", "mode_switches", "the paper: 8 of 22 users never switched under policy")),
}
"""The levels measured beside the findings' effects, per study."""


def teleop_effects(study: str) -> tuple[TeleopEffect, ...]:
    """The effects of ``study`` ("grasping" or "feeding"): one per finding, in FINDINGS' order, then
    the beyond-paper levels."""
    return (*(_finding_effect(f) for f in FINDINGS if f.study == study), *BEYOND_PAPER[study])


def reproduced_names(study: str) -> tuple[str, ...]:
    """The ``reproduced_<finding>`` columns of ``study``: 1 where judge_study says "agrees", 0 for
    "disagrees" or "not significant", NaN for "not testable"."""
    return tuple(f"reproduced_{f.id}" for f in FINDINGS if f.study == study)


def outcome_names(study: str) -> tuple[str, ...]:
    """Every column :func:`episode_outcomes` returns for ``study``, in order."""
    return (*(e.name for e in teleop_effects(study)), *reproduced_names(study))


def task_trials(episodes: pd.DataFrame, study: str) -> pd.DataFrame:
    """The trials of ``study``'s methods, of the participants with a trial under every one of them."""
    conditions = TELEOPERATION[study].conditions
    frame = episodes[episodes["condition"].isin(conditions)]
    counts = frame.groupby("participant")["condition"].nunique()
    return frame[frame["participant"].isin(counts.index[counts == len(conditions)])]


def episode_outcomes(episodes: pd.DataFrame, study: str) -> dict[str, float]:
    """Every effect of :func:`teleop_effects` and every ``reproduced_<finding>`` of one study's
    ``episodes`` (one row per participant and method)."""
    trials = task_trials(episodes, study)
    out: dict[str, float] = {}
    for effect in teleop_effects(study):
        try:
            value = float(effect.measure(trials))
        except KeyError:
            value = math.nan
        out[effect.name] = value if math.isfinite(value) else math.nan
    verdicts = {str(r["finding"]): str(r["verdict"]) for r in judge_study(episodes, study)} if len(trials) else {}
    for finding, column in zip((f for f in FINDINGS if f.study == study), reproduced_names(study)):
        kind = verdicts.get(finding.id, "not testable")
        out[column] = math.nan if kind == "not testable" else float(kind == "agrees")
    return out


def point_outcomes(folder: Path, study: str) -> dict[str, float]:
    """:func:`episode_outcomes` of a point's results folder (its participants with every method, as
    ``analysis.replicate`` keeps them); every value NaN unless its study is complete."""
    missing = {name: math.nan for name in outcome_names(study)}
    try:
        results = load_results(folder)
    except ResultsError:
        return missing
    if results.manifest.get("status") != FINISHED_STATUS:
        return missing
    kept, _ = complete_participants(results.episodes, results.conditions, results.failed_trials)
    return episode_outcomes(kept, study)
