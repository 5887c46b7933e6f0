"""The paper's reported results as plain data, and checks of a study against them.

Javdani et al., "Shared Autonomy via Hindsight Optimization for Teleoperation and
Teaming" (IJRR 2018). Section numbers follow the paper's LaTeX source (its label in
brackets): the teaming study is Sec. 5.1 [sec:experiment_iros_2016], its results
Sec. 5.1.6 [sec:results_iros_2016]; the teleoperation studies are Sec. 4.1.5
(grasping) and Sec. 4.2.5 (feeding). No I/O, and no import of the rest of
``teaming``: ``teaming.run`` prints these beside a study's numbers, ``teaming.metrics``
takes its collision threshold from here, and ``analysis`` judges a study with
:data:`OUTCOMES`.

``reported``: how a test is reported (alpha, F tests, pairs); ``teaming_study``: the
teaming study's numbers; ``measures``: the paper's measures and the exact ones;
``outcomes``: its seven outcomes and their checks, and two further findings;
``teleoperation``: the shared-control studies' numbers. Every public name is here.
"""

from teaming.paper.measures import FLUENCY_METRICS, MEASURE_SETS, MeasureSet
from teaming.paper.outcomes import (
    FURTHER_FINDINGS,
    OUTCOMES,
    Outcome,
    StudySummary,
    Verdict,
    VerdictText,
    judge,
    judge_further,
)
from teaming.paper.reported import ALPHA, ReportedAnova, ReportedPair
from teaming.paper.teaming_study import (
    ANOVA_METRICS,
    BEYOND_PAPER_METRICS,
    COLLIDED_TRIALS,
    COLLISION_THRESHOLD_CM,
    COLLISION_THRESHOLD_M,
    EXCLUDED_NONCOMPLIANCE,
    N_FLUENCY,
    N_PARTICIPANTS,
    RECRUITED,
    SUBJECTIVE_RATINGS,
    SUBJECTIVE_TABLE,
    TEAMING_CONDITIONS,
    TEAMING_METRICS,
    TEAMING_SECTION,
    TRIALS_PER_CONDITION,
    ReportedMetric,
)
from teaming.paper.teleoperation import TELEOPERATION, TeleopStudy

__all__ = [
    "ALPHA", "ANOVA_METRICS", "BEYOND_PAPER_METRICS", "COLLIDED_TRIALS", "COLLISION_THRESHOLD_CM",
    "COLLISION_THRESHOLD_M", "EXCLUDED_NONCOMPLIANCE", "FLUENCY_METRICS", "MEASURE_SETS", "MeasureSet", "N_FLUENCY", "N_PARTICIPANTS", "OUTCOMES", "RECRUITED",
    "SUBJECTIVE_RATINGS", "SUBJECTIVE_TABLE", "TEAMING_CONDITIONS", "TEAMING_METRICS", "TEAMING_SECTION",
    "TELEOPERATION", "TRIALS_PER_CONDITION", "Outcome", "ReportedAnova", "ReportedMetric", "ReportedPair",
    "StudySummary", "TeleopStudy", "Verdict", "VerdictText", "judge", "FURTHER_FINDINGS", "judge_further",
]
