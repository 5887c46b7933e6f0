"""The paper's seven teaming outcomes, each with a machine check over a study's plain-data summary.

A study (``analysis.protocol``) hands in a :class:`StudySummary` of the paper's three
conditions on one measure set (:mod:`teaming.paper.measures`); :func:`judge` says,
outcome by outcome, whether the study agrees with the paper (Sec. 5.1.6 and its
subjective table), disagrees, is not significant where the paper found no effect
but cannot show there is none (an equivalence test fails), or cannot be compared, and why.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Literal, Mapping

from teaming.paper.measures import MEASURE_SETS
from teaming.paper.reported import ALPHA
from teaming.paper.teaming_study import COLLISION_THRESHOLD_CM, SUBJECTIVE_TABLE, TEAMING_CONDITIONS, TEAMING_SECTION

VerdictText = Literal["agrees", "disagrees", "not significant", "not testable"]
"""A null outcome that is neither significant nor shown equivalent is "not significant", never "agrees"."""


@dataclass(frozen=True)
class StudySummary:
    """What a study must provide for :data:`OUTCOMES` to judge it (plain data).

    ``mean`` / ``maximum``: (metric, condition) -> over the analysed participants;
    ``main_effect_p``: metric -> rm-ANOVA p (Greenhouse-Geisser corrected where
    applied); a metric absent here had no test (too few participants, missing);
    ``constant_metrics``: metrics with one value in every trial (no F exists);
    ``pair_p``: (metric, a, b) -> Holm-corrected post-hoc p, either order;
    ``collided_trials`` / ``trials``: condition -> counts (on the measure set's collided column);
    ``measures``: the name of the measure set (:data:`teaming.paper.measures.MEASURE_SETS`);
    ``equivalence_p``: (metric, a, b) -> the paired TOST p of ``a`` vs ``b`` at
    ``equivalence_margin[metric]`` (same units as the metric); ``power``: metric ->
    the power the study had to find a difference the size of the margin.
    """

    alpha: float = ALPHA
    measures: str = "exact"
    mean: Mapping[tuple[str, str], float] = field(default_factory=dict)
    maximum: Mapping[tuple[str, str], float] = field(default_factory=dict)
    main_effect_p: Mapping[str, float] = field(default_factory=dict)
    constant_metrics: frozenset[str] = frozenset()
    pair_p: Mapping[tuple[str, str, str], float] = field(default_factory=dict)
    collided_trials: Mapping[str, int] = field(default_factory=dict)
    trials: Mapping[str, int] = field(default_factory=dict)
    equivalence_p: Mapping[tuple[str, str, str], float] = field(default_factory=dict)
    equivalence_margin: Mapping[str, float] = field(default_factory=dict)
    power: Mapping[str, float] = field(default_factory=dict)

    def pair(self, metric: str, a: str, b: str) -> float | None:
        """The post-hoc p of ``a`` vs ``b`` on ``metric`` (None: not computed)."""
        p = self.pair_p.get((metric, a, b), self.pair_p.get((metric, b, a)))
        return None if p is None or math.isnan(p) else float(p)


@dataclass(frozen=True)
class Verdict:
    """How a study compares with one of the paper's outcomes, and why."""

    outcome_id: int
    verdict: VerdictText
    reason: str
    measures: str = "exact"
    metric: str = ""
    power: float | None = None

    @property
    def label(self) -> str:
        """The verdict as a report shows it: "not significant (power 0.42)" for a null not shown equivalent."""
        if self.verdict == "not significant" and self.power is not None and not math.isnan(self.power):
            return f"not significant (power {self.power:.2f})"
        return self.verdict


@dataclass(frozen=True)
class Outcome:
    """One of the paper's teaming outcomes, with a machine check over a :class:`StudySummary`."""

    id: int
    metric: str
    sentence: str
    paper: str
    section: str
    check: Callable[[StudySummary, str], tuple[VerdictText, str]] = field(repr=False, compare=False)

    def column(self, measures: str) -> str:
        """The ``episodes.csv`` column this outcome is judged on in the measure set ``measures``."""
        return MEASURE_SETS[measures].column(self.metric)

    def judge(self, summary: StudySummary) -> Verdict:
        """This outcome's verdict on ``summary``, on the column its measure set names."""
        column = self.column(summary.measures)
        verdict, reason = self.check(summary, column)
        power = summary.power.get(column) if verdict == "not significant" else None
        return Verdict(self.id, verdict, f"[{column}] {reason}", summary.measures, column, power)


def _p(p: float) -> str:
    return "p < 0.001" if p < 0.001 else f"p = {p:.3f}"


def _means(s: StudySummary, metric: str, *conditions: str) -> tuple[list[float], str]:
    missing = [c for c in conditions if (metric, c) not in s.mean or math.isnan(s.mean[(metric, c)])]
    if missing:
        return [], f"no {metric} for {', '.join(missing)}"
    return [float(s.mean[(metric, c)]) for c in conditions], ""


def _lower(s: StudySummary, metric: str, lower: str, higher: str) -> tuple[VerdictText, str]:
    """The paper's claim: ``lower`` < ``higher`` on ``metric``, significantly (main effect and Holm pair)."""
    means_found, missing = _means(s, metric, lower, higher)
    if missing:
        return "not testable", missing
    m_lo, m_hi = means_found
    means = f"{lower} {m_lo:.3g} vs {higher} {m_hi:.3g}"
    if metric in s.constant_metrics:
        return "disagrees", f"{metric} is constant across conditions: no difference ({means})"
    if metric not in s.main_effect_p:
        return "not testable", f"no rm-ANOVA for {metric} ({means})"
    if m_lo == m_hi:
        return "disagrees", f"no difference: {means}"
    if not m_lo < m_hi:
        return "disagrees", f"direction reversed: {means}"
    main_p = s.main_effect_p[metric]
    if not main_p < s.alpha:
        return "disagrees", f"same direction ({means}) but no significant main effect ({_p(main_p)})"
    pair_p = s.pair(metric, lower, higher)
    if pair_p is None or not pair_p < s.alpha:
        shown = "not computed" if pair_p is None else _p(pair_p)
        return "disagrees", f"same direction ({means}), main effect {_p(main_p)}, but the pair is n.s. ({shown})"
    return "agrees", f"{means}; main effect {_p(main_p)}, pair {_p(pair_p)}"


def _with_unit(value: float, metric: str) -> str:
    """``value`` with the unit the metric's name ends in (``_s``, ``_m``, ``_pct``)."""
    for suffix, unit in (("_s", " s"), ("_m", " m"), ("_pct", " %")):
        if metric.endswith(suffix):
            return f"{value:g}{unit}"
    return f"{value:g}"


def _null(s: StudySummary, metric: str) -> tuple[VerdictText, str]:
    """The paper's claim: no effect of method on ``metric``. It agrees only when no effect is
    significant and every pair of the three conditions is equivalent (TOST p < alpha at the margin)."""
    if metric in s.constant_metrics:
        return "agrees", f"{metric} is constant across conditions: no effect"
    if metric not in s.main_effect_p:
        return "not testable", f"no rm-ANOVA for {metric}"
    p = s.main_effect_p[metric]
    if p < s.alpha:
        return "disagrees", f"significant effect of method ({_p(p)})"
    pairs = [(a, b) for i, a in enumerate(TEAMING_CONDITIONS) for b in TEAMING_CONDITIONS[i + 1:]]
    tost = [s.equivalence_p.get((metric, a, b), s.equivalence_p.get((metric, b, a))) for a, b in pairs]
    margin = s.equivalence_margin.get(metric)
    power = s.power.get(metric)
    power_text = "power not computed" if power is None or math.isnan(power) else f"power {power:.2f}"
    if margin is None or any(t is None or math.isnan(t) for t in tost):
        return "not significant", f"no significant effect of method ({_p(p)}); no equivalence test ({power_text})"
    worst = max(float(t) for t in tost)
    margin_text = _with_unit(margin, metric)
    if worst < s.alpha:
        return "agrees", f"no significant effect ({_p(p)}); every pair equivalent within +/-{margin_text} (TOST, largest {_p(worst)})"
    return "not significant", (f"not significant ({power_text} at a difference of {margin_text}): {_p(p)}, "
                               f"but not shown equivalent within +/-{margin_text} (TOST, largest {_p(worst)})")


def _check_collision(s: StudySummary, metric: str) -> tuple[VerdictText, str]:
    if (metric, "policy") not in s.maximum:
        return "not testable", f"no {metric} for policy"
    worst = float(s.maximum[(metric, "policy")])
    if worst > 0:
        return "disagrees", f"the policy came under {COLLISION_THRESHOLD_CM:g} cm (up to {worst:.3g}% of a trial)"
    verdict, reason = _lower(s, metric, "policy", "plan")
    return verdict, f"policy never under {COLLISION_THRESHOLD_CM:g} cm; {reason}"


def _check_collided_trials(s: StudySummary, metric: str) -> tuple[VerdictText, str]:
    missing = [c for c in TEAMING_CONDITIONS if c not in s.collided_trials]
    if missing:
        return "not testable", f"no {metric} trials for {', '.join(missing)}"
    n = {c: int(s.collided_trials[c]) for c in TEAMING_CONDITIONS}
    counts = ", ".join(f"{c} {n[c]}/{s.trials.get(c, '?')}" for c in TEAMING_CONDITIONS)
    # Ties allowed (policy and plan may both have none) but not "all the same".
    ordered = n["policy"] <= n["plan"] <= n["fixed"] and n["policy"] < n["fixed"]
    if ordered:
        return "agrees", f"collided trials {counts}"
    return "disagrees", f"collided trials {counts}: not policy fewest and fixed most"


def _check_total(s: StudySummary, metric: str) -> tuple[VerdictText, str]:
    means, missing = _means(s, metric, "fixed", "plan")
    if missing:
        return "not testable", missing
    fixed, plan = means
    text = f"fixed {fixed:.3g} s vs plan {plan:.3g} s"
    return ("agrees", text) if fixed <= plan else ("disagrees", f"fixed slower than plan: {text}")


OUTCOMES: tuple[Outcome, ...] = (
    Outcome(
        1,
        "collision_pct",
        f"The policy never came under the {COLLISION_THRESHOLD_CM:g} cm collision threshold, and spent significantly less "
        "trial time in collision than plan.",
        "policy 0.0% (SD 0) < plan 0.44% (SD 0.7); F(2, 40) = 3.639, p = 0.035; pair p = 0.027",
        TEAMING_SECTION,
        _check_collision,
    ),
    Outcome(
        2,
        "collided",
        "Trials with a collision: policy the fewest, fixed the most.",
        "fixed 12/26, plan 8/26, policy 0/26",
        SUBJECTIVE_TABLE,
        _check_collided_trials,
    ),
    Outcome(
        3,
        "robot_duration_s",
        "The robot finished significantly sooner with fixed than with plan.",
        "fixed 46.4 s (3.5) < plan 56.7 s (6.0); F(2, 50) = 79.653, p < 0.001; pair p < 0.001",
        TEAMING_SECTION,
        lambda s, metric: _lower(s, metric, "fixed", "plan"),
    ),
    Outcome(
        4,
        "idle_s",
        "The person idled significantly less with the policy than with fixed.",
        "policy 0.46 s (0.93) < fixed 1.62 s (2.1); F(2, 50) = 3.809, p = 0.029; pair p = 0.048",
        TEAMING_SECTION,
        lambda s, metric: _lower(s, metric, "policy", "fixed"),
    ),
    Outcome(
        5,
        "human_duration_s",
        "The person's task duration did not depend on the method.",
        "F(2, 50) = 2.259, p = 0.115, n.s.",
        TEAMING_SECTION,
        _null,
    ),
    Outcome(
        6,
        "min_distance_m",
        "The minimum hand-robot distance did not depend on the method.",
        "F(2, 40) = 1.405, p = 0.257, n.s.",
        TEAMING_SECTION,
        _null,
    ),
    Outcome(
        7,
        "total_duration_s",
        "The whole task took no longer with fixed than with plan.",
        "fixed 58.6 s (14.1) <= plan 60.6 s (7.1); this pair n.s.",
        TEAMING_SECTION,
        _check_total,
    ),
)
"""The paper's seven teaming outcomes, in the order of the lead's list; ``metric`` is the paper's
metric, which :meth:`Outcome.column` maps to the column of a measure set."""


def judge(summary: StudySummary) -> tuple[Verdict, ...]:
    """The verdict of every outcome of :data:`OUTCOMES` on ``summary``, in order."""
    return tuple(outcome.judge(summary) for outcome in OUTCOMES)


def _all_lower(*pairs: tuple[str, str]) -> Callable[[StudySummary, str], tuple[VerdictText, str]]:
    """A check that every pair ``(lower, higher)`` is significantly in the paper's direction
    (:func:`_lower` on each): it agrees when all do, is not testable when any is, else disagrees."""

    def check(s: StudySummary, metric: str) -> tuple[VerdictText, str]:
        found = [_lower(s, metric, lower, higher) for lower, higher in pairs]
        reasons = "; ".join(reason for _, reason in found)
        for kind in ("not testable", "disagrees"):
            if any(verdict == kind for verdict, _ in found):
                return kind, reasons
        return "agrees", reasons

    return check


FURTHER_FINDINGS: tuple[Outcome, ...] = (
    Outcome(
        8,
        "total_duration_s",
        "The whole task took significantly longer with the policy than with fixed and than with plan.",
        "fixed 58.6 s (14.1), plan 60.6 s (7.1) < policy 65.9 s (6.3); F(2, 50) = 4.887, p = 0.012; "
        "pairs p = 0.026, 0.032",
        TEAMING_SECTION,
        _all_lower(("fixed", "policy"), ("plan", "policy")),
    ),
    Outcome(
        9,
        "robot_duration_s",
        "The robot was slowest with the policy: fixed < plan < policy, every pair significant.",
        "fixed 46.4 s (3.5) < plan 56.7 s (6.0) < policy 64.6 s (5.3); F(2, 50) = 79.653, p < 0.001; "
        "all pairs p < 0.001",
        TEAMING_SECTION,
        _all_lower(("fixed", "plan"), ("plan", "policy"), ("fixed", "policy")),
    ),
)
"""Two significant results of the paper's Sec. 5.1.6 that its list of seven outcomes leaves out
(PAPER_NOTES: "a simulator should also be judged on" them), judged like the seven but reported
apart from them, so that the seven keep their numbers."""


def judge_further(summary: StudySummary) -> tuple[Verdict, ...]:
    """The verdict of every finding of :data:`FURTHER_FINDINGS` on ``summary``, in order."""
    return tuple(finding.judge(summary) for finding in FURTHER_FINDINGS)
