"""The teaming study's reported results (Sec. 5.1.6): methods, metrics, tests, collided trials, ratings.

Javdani et al., "Shared Autonomy via Hindsight Optimization for Teleoperation and
Teaming" (IJRR 2018), Sec. 5.1 [sec:experiment_iros_2016], results Sec. 5.1.6
[sec:results_iros_2016] and its subjective table [tab:subjective].
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping

from teaming.paper.reported import ALPHA, ReportedAnova, ReportedPair

TEAMING_SECTION = "Sec. 5.1.6 [sec:results_iros_2016]"
SUBJECTIVE_TABLE = "Table 'Subjective ratings' [tab:subjective], Sec. 5.1.6"

TEAMING_CONDITIONS: tuple[str, ...] = ("fixed", "plan", "policy")
"""The three robot methods of the teaming study (Sec. 5.1)."""

ANOVA_METRICS: tuple[str, ...] = (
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

COLLISION_THRESHOLD_M = 0.08
"""Hand to end-effector distance under which the paper counts a collision (Sec. 5.1.1).
``teaming.metrics.MetricsConfig.collision_threshold_m`` defaults to it."""
COLLISION_THRESHOLD_CM = round(100 * COLLISION_THRESHOLD_M, 6)
""":data:`COLLISION_THRESHOLD_M` in centimetres, as the paper's text gives it (8)."""

RECRUITED = 28
EXCLUDED_NONCOMPLIANCE = 2
N_PARTICIPANTS = 26
"""Participants in every analysis but fluency (Sec. 5.1.5 / 5.1.6)."""
N_FLUENCY = 21
"""Participants in the fluency analyses (min distance, % in collision): 5 lost to Kinect tracking (Sec. 5.1.6)."""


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
                label=f"trial time in collision (< {COLLISION_THRESHOLD_CM:g} cm)",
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
