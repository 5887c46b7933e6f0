"""The paper's reported results as plain data, and checks of a study against them.

Javdani et al., "Shared Autonomy via Hindsight Optimization for Teleoperation and
Teaming" (IJRR 2018). Section numbers follow the paper's LaTeX source (its label in
brackets): the teaming study is Sec. 5.1 [sec:experiment_iros_2016], its results
Sec. 5.1.6 [sec:results_iros_2016]; the teleoperation studies are Sec. 4.1.5
(grasping) and Sec. 4.2.5 (feeding). No I/O, and no import of the rest of
``teaming``: ``teaming.run`` prints these beside a study's numbers and ``analysis``
judges a study with :data:`OUTCOMES`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Callable, Literal, Mapping

TEAMING_SECTION = "Sec. 5.1.6 [sec:results_iros_2016]"
SUBJECTIVE_TABLE = "Table 'Subjective ratings' [tab:subjective], Sec. 5.1.6"

TEAMING_CONDITIONS: tuple[str, ...] = ("fixed", "plan", "policy")
"""The three robot methods of the teaming study (Sec. 5.1)."""

PAPER_METRICS: tuple[str, ...] = (
    "min_distance_m",
    "collision_pct",
    "human_duration_s",
    "robot_duration_s",
    "total_duration_s",
    "idle_s",
    "idle_pct",
)
"""The teaming metrics the paper tests with a repeated-measures ANOVA (Sec. 5.1.1)."""

BEYOND_PAPER_METRICS: tuple[str, ...] = (
    "min_clearance_m",
    "robot_idle_s",
    "concurrent_motion_pct",
    "prediction_accuracy",
)
"""Metrics this simulator reports beyond the paper's (Lasota & Shah 2015 and the predictor)."""

ALPHA = 0.05
"""Significance level of every test in the paper (Sec. 5.1.6)."""

COLLISION_THRESHOLD_M = 0.08
"""Hand to end-effector distance under which the paper counts a collision (Sec. 5.1.1)."""

RECRUITED = 28
EXCLUDED_NONCOMPLIANCE = 2
N_PARTICIPANTS = 26
"""Participants in every analysis but fluency (Sec. 5.1.5 / 5.1.6)."""
N_FLUENCY = 21
"""Participants in the fluency analyses (min distance, % in collision): 5 lost to Kinect tracking (Sec. 5.1.6)."""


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


@dataclass(frozen=True)
class ReportedMetric:
    """One teaming metric as the paper reports it.

    ``mean_sd`` maps a condition to (mean, SD) in ``unit``, only where the paper
    gives numbers (several metrics are shown in figures alone).
    """

    metric: str
    label: str
    unit: str
    section: str
    n_participants: int
    anova: ReportedAnova
    mean_sd: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    significant_pairs: tuple[ReportedPair, ...] = ()
    posthoc_correction: str = "Holm-Bonferroni"
    note: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "mean_sd", MappingProxyType(dict(self.mean_sd)))

    @property
    def significant(self) -> bool:
        """Whether the paper found a significant main effect of the method (alpha 0.05)."""
        return self.anova.p < ALPHA


def _metric(**kwargs) -> ReportedMetric:
    return ReportedMetric(section=TEAMING_SECTION, **kwargs)


TEAMING_METRICS: Mapping[str, ReportedMetric] = MappingProxyType(
    {
        m.metric: m
        for m in (
            _metric(
                metric="min_distance_m",
                label="minimum hand-robot distance",
                unit="m",
                n_participants=N_FLUENCY,
                anova=ReportedAnova(2, 40, 1.405, 0.257),
                note="means shown in a figure only",
            ),
            _metric(
                metric="collision_pct",
                label="trial time in collision (< 8 cm)",
                unit="%",
                n_participants=N_FLUENCY,
                anova=ReportedAnova(2, 40, 3.639, 0.035),
                mean_sd={"plan": (0.44, 0.7), "policy": (0.0, 0.0)},
                significant_pairs=(ReportedPair("policy", "plan", 0.027),),
                note="the policy never came under the collision threshold",
            ),
            _metric(
                metric="human_duration_s",
                label="human task duration",
                unit="s",
                n_participants=N_PARTICIPANTS,
                anova=ReportedAnova(2, 50, 2.259, 0.115),
                note="means shown in a figure only",
            ),
            _metric(
                metric="robot_duration_s",
                label="robot task duration",
                unit="s",
                n_participants=N_PARTICIPANTS,
                anova=ReportedAnova(2, 50, 79.653, 0.001, p_is_bound=True),
                mean_sd={"fixed": (46.4, 3.5), "plan": (56.7, 6.0), "policy": (64.6, 5.3)},
                significant_pairs=(
                    ReportedPair("fixed", "plan", 0.001, p_is_bound=True),
                    ReportedPair("fixed", "policy", 0.001, p_is_bound=True),
                    ReportedPair("plan", "policy", 0.001, p_is_bound=True),
                ),
                posthoc_correction="Bonferroni",
            ),
            _metric(
                metric="total_duration_s",
                label="total task duration (the later of human and robot)",
                unit="s",
                n_participants=N_PARTICIPANTS,
                anova=ReportedAnova(2, 50, 4.887, 0.012),
                mean_sd={"fixed": (58.6, 14.1), "plan": (60.6, 7.1), "policy": (65.9, 6.3)},
                significant_pairs=(
                    ReportedPair("fixed", "policy", 0.026),
                    ReportedPair("plan", "policy", 0.032),
                ),
            ),
            _metric(
                metric="idle_s",
                label="human idle time (while the robot works)",
                unit="s",
                n_participants=N_PARTICIPANTS,
                anova=ReportedAnova(2, 50, 3.809, 0.029),
                mean_sd={"fixed": (1.62, 2.1), "policy": (0.46, 0.93)},
                significant_pairs=(ReportedPair("policy", "fixed", 0.048),),
                posthoc_correction="Bonferroni",
            ),
            _metric(
                metric="idle_pct",
                label="human idle time / human trial duration",
                unit="%",
                n_participants=N_PARTICIPANTS,
                anova=ReportedAnova(2, 50, 3.258, 0.047),
                note="no pair significant after Holm-Bonferroni",
            ),
        )
    }
)
"""The seven teaming metrics of Sec. 5.1.6, keyed by this project's column name."""

COLLIDED_TRIALS: Mapping[str, int] = MappingProxyType({"fixed": 12, "plan": 8, "policy": 0})
"""Trials with at least one collision per condition, out of :data:`TRIALS_PER_CONDITION` (the N column of the subjective table)."""
TRIALS_PER_CONDITION = 26

SUBJECTIVE_RATINGS: Mapping[tuple[str, bool], tuple[float, float, int]] = MappingProxyType(
    {
        ("fixed", False): (5.625, 1.28, 14),
        ("fixed", True): (4.448, 1.23, 12),
        ("plan", False): (5.389, 1.05, 18),
        ("plan", True): (4.875, 1.28, 8),
        ("policy", False): (5.308, 0.94, 26),
    }
)
"""(condition, collided) -> (mean rating, SD, N) on the 7-point scale, from the subjective table.

Linear mixed model (Sec. 5.1.6): collision F(1, 47.933) = 6.055, p = 0.018; method
F(1, 47.933) = 0.312, p = 0.733; no interaction. Cronbach's alpha 0.849 over 8 items.
"""


# --- the seven outcomes and their checks -------------------------------------------

VerdictText = Literal["agrees", "disagrees", "not testable"]


@dataclass(frozen=True)
class StudySummary:
    """What a study must provide for :data:`OUTCOMES` to judge it (plain data).

    ``mean`` / ``maximum``: (metric, condition) -> over the analysed participants;
    ``main_effect_p``: metric -> rm-ANOVA p (Greenhouse-Geisser corrected where
    applied); a metric absent here had no test (too few participants, missing);
    ``constant_metrics``: metrics with one value in every trial (no F exists);
    ``pair_p``: (metric, a, b) -> Holm-corrected post-hoc p, either order;
    ``collided_trials`` / ``trials``: condition -> counts.
    """

    alpha: float = ALPHA
    mean: Mapping[tuple[str, str], float] = field(default_factory=dict)
    maximum: Mapping[tuple[str, str], float] = field(default_factory=dict)
    main_effect_p: Mapping[str, float] = field(default_factory=dict)
    constant_metrics: frozenset[str] = frozenset()
    pair_p: Mapping[tuple[str, str, str], float] = field(default_factory=dict)
    collided_trials: Mapping[str, int] = field(default_factory=dict)
    trials: Mapping[str, int] = field(default_factory=dict)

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


@dataclass(frozen=True)
class Outcome:
    """One of the paper's teaming outcomes, with a machine check over a :class:`StudySummary`."""

    id: int
    metric: str
    sentence: str
    paper: str
    section: str
    check: Callable[[StudySummary], tuple[VerdictText, str]] = field(repr=False, compare=False)

    def judge(self, summary: StudySummary) -> Verdict:
        """This outcome's verdict on ``summary``."""
        verdict, reason = self.check(summary)
        return Verdict(self.id, verdict, reason)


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


def _null(s: StudySummary, metric: str) -> tuple[VerdictText, str]:
    """The paper's claim: no effect of method on ``metric``."""
    if metric in s.constant_metrics:
        return "agrees", f"{metric} is constant across conditions: no effect"
    if metric not in s.main_effect_p:
        return "not testable", f"no rm-ANOVA for {metric}"
    p = s.main_effect_p[metric]
    if p < s.alpha:
        return "disagrees", f"significant effect of method ({_p(p)})"
    return "agrees", f"no significant effect of method ({_p(p)})"


def _check_collision(s: StudySummary) -> tuple[VerdictText, str]:
    if ("collision_pct", "policy") not in s.maximum:
        return "not testable", "no collision_pct for policy"
    worst = float(s.maximum[("collision_pct", "policy")])
    if worst > 0:
        return "disagrees", f"the policy came under 8 cm (up to {worst:.3g}% of a trial)"
    verdict, reason = _lower(s, "collision_pct", "policy", "plan")
    return verdict, f"policy never under 8 cm; {reason}"


def _check_collided_trials(s: StudySummary) -> tuple[VerdictText, str]:
    missing = [c for c in TEAMING_CONDITIONS if c not in s.collided_trials]
    if missing:
        return "not testable", f"no trials for {', '.join(missing)}"
    n = {c: int(s.collided_trials[c]) for c in TEAMING_CONDITIONS}
    counts = ", ".join(f"{c} {n[c]}/{s.trials.get(c, '?')}" for c in TEAMING_CONDITIONS)
    # Ties allowed (policy and plan may both have none) but not "all the same".
    ordered = n["policy"] <= n["plan"] <= n["fixed"] and n["policy"] < n["fixed"]
    if ordered:
        return "agrees", f"collided trials {counts}"
    return "disagrees", f"collided trials {counts}: not policy fewest and fixed most"


def _check_total(s: StudySummary) -> tuple[VerdictText, str]:
    means, missing = _means(s, "total_duration_s", "fixed", "plan")
    if missing:
        return "not testable", missing
    fixed, plan = means
    text = f"fixed {fixed:.3g} s vs plan {plan:.3g} s"
    return ("agrees", text) if fixed <= plan else ("disagrees", f"fixed slower than plan: {text}")


OUTCOMES: tuple[Outcome, ...] = (
    Outcome(
        1,
        "collision_pct",
        "The policy never came under the 8 cm collision threshold, and spent significantly less "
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
        lambda s: _lower(s, "robot_duration_s", "fixed", "plan"),
    ),
    Outcome(
        4,
        "idle_s",
        "The person idled significantly less with the policy than with fixed.",
        "policy 0.46 s (0.93) < fixed 1.62 s (2.1); F(2, 50) = 3.809, p = 0.029; pair p = 0.048",
        TEAMING_SECTION,
        lambda s: _lower(s, "idle_s", "policy", "fixed"),
    ),
    Outcome(
        5,
        "human_duration_s",
        "The person's task duration did not depend on the method.",
        "F(2, 50) = 2.259, p = 0.115, n.s.",
        TEAMING_SECTION,
        lambda s: _null(s, "human_duration_s"),
    ),
    Outcome(
        6,
        "min_distance_m",
        "The minimum hand-robot distance did not depend on the method.",
        "F(2, 40) = 1.405, p = 0.257, n.s.",
        TEAMING_SECTION,
        lambda s: _null(s, "min_distance_m"),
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
"""The paper's seven teaming outcomes, in the order of the lead's list."""


def judge(summary: StudySummary) -> tuple[Verdict, ...]:
    """The verdict of every outcome of :data:`OUTCOMES` on ``summary``, in order."""
    return tuple(outcome.judge(summary) for outcome in OUTCOMES)


# --- the teleoperation half (later scope) -------------------------------------------


@dataclass(frozen=True)
class TeleopStudy:
    """A teleoperation study of the paper: conditions, people, and its reported tests.

    ``anova``: measure -> reported F test; ``pairs``: measure -> significant
    post-hoc pairs (``lower`` had the smaller mean); ``figures``: other reported
    numbers by name.
    """

    name: str
    section: str
    conditions: tuple[str, ...]
    n_participants: int
    anova: Mapping[str, ReportedAnova]
    pairs: Mapping[str, tuple[ReportedPair, ...]] = field(default_factory=dict)
    figures: Mapping[str, float] = field(default_factory=dict)
    note: str = ""

    def __post_init__(self) -> None:
        for name in ("anova", "pairs", "figures"):
            object.__setattr__(self, name, MappingProxyType(dict(getattr(self, name))))


_LT = 0.001  # the paper's "p < 0.001"

TELEOPERATION: Mapping[str, TeleopStudy] = MappingProxyType(
    {
        "grasping": TeleopStudy(
            name="grasping",
            section="Sec. 4.1.5 [sec:experiment_rss_2015]",
            conditions=("blend", "policy"),
            n_participants=10,
            anova={
                "execution_time_s": ReportedAnova(1, 9, 12.98, 0.006),
                "joystick_input": ReportedAnova(1, 9, 7.76, 0.021),
            },
            pairs={
                "execution_time_s": (ReportedPair("policy", "blend", 0.006),),
                "joystick_input": (ReportedPair("policy", "blend", 0.021),),
            },
            figures={
                "like_blend_mean": 4.90,
                "like_blend_sd": 1.58,
                "like_policy_mean": 4.10,
                "like_policy_sd": 1.64,
                "prefer_mean": 2.90,  # 1 = blend, 7 = policy, 4 neutral; n.s. (Wilcoxon)
                "prefer_sd": 1.76,
                "control_z": -2.687,  # Wilcoxon: more feeling of control with blend
                "control_p": 0.007,
            },
            note="two-factor rm-ANOVA (method x object); 3 objects, each grasped once per method",
        ),
        "feeding": TeleopStudy(
            name="feeding",
            section="Sec. 4.2.5 [sec:results_feeding], Table [tab:eating_p_val_results]",
            conditions=("direct", "blend", "policy", "autonomy"),
            n_participants=22,
            anova={
                "success_rate": ReportedAnova(2.33, 49.00, 4.57, 0.011),
                "execution_time_s": ReportedAnova(1.89, 39.73, 43.55, _LT, p_is_bound=True),
                "mode_switches": ReportedAnova(2.30, 48.39, 65.16, _LT, p_is_bound=True),
                "joystick_input": ReportedAnova(1.67, 35.14, 65.35, _LT, p_is_bound=True),
            },
            pairs={
                # success: higher is better, so "lower" is the worse method here
                "success_rate": (
                    ReportedPair("blend", "policy", 0.050),
                    ReportedPair("direct", "policy", 0.021),
                ),
                "execution_time_s": tuple(
                    ReportedPair(lo, hi, _LT, p_is_bound=True)
                    for lo, hi in (
                        ("autonomy", "policy"),
                        ("autonomy", "blend"),
                        ("autonomy", "direct"),
                        ("policy", "blend"),
                        ("policy", "direct"),
                    )
                ),
                "mode_switches": tuple(
                    ReportedPair(lo, hi, _LT, p_is_bound=True)
                    for lo, hi in (
                        ("autonomy", "blend"),
                        ("autonomy", "direct"),
                        ("policy", "blend"),
                        ("policy", "direct"),
                    )
                ),
                "joystick_input": (
                    *(
                        ReportedPair(lo, hi, _LT, p_is_bound=True)
                        for lo, hi in (
                            ("autonomy", "policy"),
                            ("autonomy", "blend"),
                            ("autonomy", "direct"),
                            ("policy", "blend"),
                            ("policy", "direct"),
                        )
                    ),
                    ReportedPair("blend", "direct", 0.004),
                ),
            },
            figures={
                "blend_assist_fraction": 0.31,  # Sec. 1: blend assisted 31% of the time
                "blend_first_confidence_s": 29.4,  # Sec. 6: mean time before blend first assisted
                "policy_mean_trial_s": 18.5,  # Sec. 6: policy's mean total time
            },
            note=(
                "23 recruited, 1 excluded; Kinova MICO, 2-DOF joystick with 3 control modes; "
                "5 trials per method averaged per person. Blend vs direct on joystick input: "
                "the text gives p = 0.026, the table 0.004 (the table is used here)."
            ),
        ),
    }
)
"""The teleoperation studies' reported numbers (later scope: not judged by this project yet)."""
