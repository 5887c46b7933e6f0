"""The seven outcomes over K replicated studies: how often each is reproduced, with its interval.

One study per seed that agrees or not says little; K independent studies of the
same design (``python -m teaming.run --replicates K``) say how probable each of the
paper's outcomes is under the simulator, with a Wilson 95 % interval on that
probability, and how large the effects are beside the paper's. :func:`study_record`
judges one study on both measure sets (:mod:`analysis.protocol`); :func:`replication_table`
pools the records, one row per (outcome, measure set).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
import pandas as pd

from analysis.load import Results
from analysis.protocol import PAPER_CONDITIONS, judge_measures, other_conditions
from analysis.study_analysis import complete_participants
from teaming import paper

CONFIDENCE = 0.95
"""Level of every interval in the replication tables."""


def wilson_interval(successes: int, trials: int, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion (scipy ``binomtest(...).proportion_ci``);
    (NaN, NaN) for no trials."""
    if trials == 0:
        return math.nan, math.nan
    from scipy.stats import binomtest

    ci = binomtest(int(successes), int(trials)).proportion_ci(confidence_level=confidence, method="wilson")
    return float(ci.low), float(ci.high)


def mean_interval(values: Sequence[float], confidence: float = CONFIDENCE) -> tuple[float, float, float]:
    """(mean, low, high): the mean of ``values`` (NaNs skipped) with its Student-t interval; NaN bounds under 2 values."""
    from scipy.stats import t

    x = np.asarray([v for v in values if not math.isnan(v)], dtype=float)
    if x.size == 0:
        return math.nan, math.nan, math.nan
    mean = float(x.mean())
    if x.size < 2:
        return mean, math.nan, math.nan
    scale = float(x.std(ddof=1)) / math.sqrt(x.size)
    if scale == 0.0:  # every value the same (policy's 0 % under 8 cm): the interval is that value
        return mean, mean, mean
    low, high = t.interval(confidence, x.size - 1, loc=mean, scale=scale)
    return mean, float(low), float(high)


@dataclass(frozen=True)
class StudyRecord:
    """What one study contributes to the replication (plain data).

    ``verdicts``: (measures, outcome id) -> verdict kind; ``means`` / ``variances``:
    (measures, outcome id, condition) -> the study's mean and variance (ddof 1) of the
    outcome's column (for outcome 2 the number of trials with a collision or contact);
    ``tests``: (measures, outcome id) -> (F, p) of the rm-ANOVA over the three
    conditions; ``excluded``: measures -> participants left out of the fluency measures (NaN
    when the study has no exclusion column);
    ``participants``: with all three conditions; ``others``: other-condition comparisons
    on the paper's measures (:func:`analysis.protocol.other_conditions`); ``powers``:
    (measures, outcome id) -> the power the study had to find a difference the size of the
    equivalence margin (the nulls, outcomes 5 and 6, only); ``further``: (measures, finding
    id) -> verdict kind of :data:`teaming.paper.FURTHER_FINDINGS`.
    """

    seed: int | None
    participants: int
    verdicts: dict[tuple[str, int], str]
    means: dict[tuple[str, int, str], float]
    variances: dict[tuple[str, int, str], float]
    tests: dict[tuple[str, int], tuple[float, float]]
    excluded: dict[str, float]
    others: pd.DataFrame
    powers: dict[tuple[str, int], float] = field(default_factory=dict)
    further: dict[tuple[str, int], str] = field(default_factory=dict)


def study_record(results: Results, alpha: float = paper.ALPHA) -> StudyRecord:
    """The :class:`StudyRecord` of one results folder: the seven outcomes on the participants with
    all of the paper's three conditions (a failed trial of another condition drops nobody from
    them), the other conditions' comparisons on the participants with every condition."""
    three = [c for c in results.conditions if c in PAPER_CONDITIONS]
    kept, _ = complete_participants(results.episodes, three, results.failed_trials)
    everyone, _ = complete_participants(results.episodes, results.conditions, results.failed_trials)
    verdicts, means, variances, tests, excluded, powers, further = {}, {}, {}, {}, {}, {}, {}
    participants = 0
    for name in paper.MEASURE_SETS:
        judgement = judge_measures(kept, name, alpha)
        participants = judgement.n_participants
        column = paper.MEASURE_SETS[name].exclusion_column
        excluded[name] = len(judgement.excluded) if column is None or column in kept.columns else math.nan
        descriptive = judgement.descriptive.set_index(["metric", "condition"])
        anova = judgement.anova.set_index("metric")
        summary = judgement.summary
        further.update({(name, v.outcome_id): v.verdict for v in judgement.further})
        for outcome, verdict in zip(paper.OUTCOMES, judgement.verdicts):
            verdicts[(name, outcome.id)] = verdict.verdict
            column = verdict.metric
            for c in PAPER_CONDITIONS:
                if (column, c) in descriptive.index:
                    row = descriptive.loc[(column, c)]
                    means[(name, outcome.id, c)] = float(row["mean"])
                    variances[(name, outcome.id, c)] = float(row["sd"]) ** 2
                elif outcome.metric == "collided" and c in summary.collided_trials:
                    means[(name, outcome.id, c)] = float(summary.collided_trials[c])
            if column in anova.index:
                tests[(name, outcome.id)] = (float(anova.loc[column, "F"]), float(anova.loc[column, "p"]))
            if column in summary.power:
                powers[(name, outcome.id)] = float(summary.power[column])
    others = other_conditions(everyone, results.conditions, "paper", alpha)
    return StudyRecord(results.manifest.get("seed"), participants, verdicts, means, variances, tests, excluded, others,
                       powers, further)


VERDICT_KINDS = ("agrees", "disagrees", "not significant", "not testable")


def _paper_numbers(outcome: paper.Outcome) -> dict[str, float | str]:
    """The paper's means, SDs, F and p of ``outcome`` (NaN where it gives none)."""
    row: dict[str, float | str] = {}
    reported = paper.TEAMING_METRICS.get(outcome.metric)
    for c in PAPER_CONDITIONS:
        if outcome.metric == "collided":
            row[f"paper_mean_{c}"], row[f"paper_sd_{c}"] = float(paper.COLLIDED_TRIALS[c]), math.nan
        elif reported is not None and c in reported.mean_sd:
            row[f"paper_mean_{c}"], row[f"paper_sd_{c}"] = map(float, reported.mean_sd[c])
        else:
            row[f"paper_mean_{c}"], row[f"paper_sd_{c}"] = math.nan, math.nan
    row["paper_test"] = reported.anova.text() if reported is not None else ""
    row["paper_F"] = reported.anova.f if reported is not None else math.nan
    row["paper_p"] = reported.anova.p if reported is not None else math.nan
    return row


def replication_table(records: Sequence[StudyRecord], alpha: float = paper.ALPHA) -> pd.DataFrame:
    """One row per (outcome, measure set): how many studies judged it, how many reproduced it (the
    verdict "agrees"), the probability with its Wilson interval, the pooled effect (per condition
    the mean over studies of the study means with a t interval, the pooled SD = root mean
    variance), the median F and p, the median power of a null (outcomes 5, 6: to find a
    difference the size of its margin), the share of studies with p < ``alpha``, and the
    paper's numbers.
    ``studies`` counts the studies where the outcome was testable; ``not_testable`` the rest."""
    rows = []
    for outcome in paper.OUTCOMES:
        for name in paper.MEASURE_SETS:
            kinds = [r.verdicts[(name, outcome.id)] for r in records]
            counts = {k: kinds.count(k) for k in VERDICT_KINDS}
            studies = len(kinds) - counts["not testable"]
            low, high = wilson_interval(counts["agrees"], studies)
            row: dict[str, object] = {
                "outcome": outcome.id, "measures": name, "statement": outcome.sentence,
                "metric": outcome.column(name), "studies": studies, "reproduced": counts["agrees"],
                "probability": counts["agrees"] / studies if studies else math.nan, "ci_low": low, "ci_high": high,
                "disagreed": counts["disagrees"], "not_significant": counts["not significant"],
                "not_testable": counts["not testable"],
            }  # fmt: skip
            for c in PAPER_CONDITIONS:
                mean, m_low, m_high = mean_interval([r.means.get((name, outcome.id, c), math.nan) for r in records])
                variances = [v for r in records if not math.isnan(v := r.variances.get((name, outcome.id, c), math.nan))]
                row.update({f"mean_{c}": mean, f"mean_{c}_ci_low": m_low, f"mean_{c}_ci_high": m_high,
                            f"sd_{c}": math.sqrt(float(np.mean(variances))) if variances else math.nan})
            tests = [r.tests[(name, outcome.id)] for r in records if (name, outcome.id) in r.tests]
            f_values = [f for f, _ in tests if not math.isnan(f)]
            p_values = [p for _, p in tests if not math.isnan(p)]
            powers = [x for r in records if not math.isnan(x := r.powers.get((name, outcome.id), math.nan))]
            row.update(
                median_power=float(np.median(powers)) if powers else math.nan,
                median_F=float(np.median(f_values)) if f_values else math.nan,
                median_p=float(np.median(p_values)) if p_values else math.nan,
                share_p_below_alpha=float(np.mean([p < alpha for p in p_values])) if p_values else math.nan,
                **_paper_numbers(outcome),
            )
            rows.append(row)
    return pd.DataFrame(rows)


def further_table(records: Sequence[StudyRecord]) -> pd.DataFrame:
    """One row per (further finding, measure set) of :data:`teaming.paper.FURTHER_FINDINGS`: the studies
    where it was testable, how many reproduced it, the probability with its Wilson interval."""
    rows = []
    for finding in paper.FURTHER_FINDINGS:
        for name in paper.MEASURE_SETS:
            kinds = [r.further.get((name, finding.id), "not testable") for r in records]
            studies = len(kinds) - kinds.count("not testable")
            reproduced = kinds.count("agrees")
            low, high = wilson_interval(reproduced, studies)
            rows.append({"finding": finding.id, "measures": name, "statement": finding.sentence,
                         "metric": finding.column(name), "paper": finding.paper, "studies": studies,
                         "reproduced": reproduced, "probability": reproduced / studies if studies else math.nan,
                         "ci_low": low, "ci_high": high, "disagreed": kinds.count("disagrees"),
                         "not_testable": kinds.count("not testable")})
    return pd.DataFrame(rows)


def exclusion_summary(records: Sequence[StudyRecord]) -> dict[str, float]:
    """Participants left out of the paper's fluency measures per study: mean, min, max (over the
    studies that have the exclusion column; NaN if none has), the number of those studies, and
    participants per study."""
    excluded = [x for r in records if not math.isnan(x := r.excluded.get("paper", math.nan))]
    participants = float(np.mean([r.participants for r in records])) if records else math.nan
    if not excluded:
        return {"mean": math.nan, "min": math.nan, "max": math.nan, "studies": 0, "participants": participants}
    return {"mean": float(np.mean(excluded)), "min": float(min(excluded)), "max": float(max(excluded)),
            "studies": len(excluded), "participants": participants}


def others_table(records: Sequence[StudyRecord]) -> pd.DataFrame:
    """Per (other condition, column, versus): studies, the mean difference over studies with its t
    interval, and the share of studies where the Holm-corrected paired test was significant."""
    frames = [r.others for r in records if len(r.others)]
    if not frames:
        return pd.DataFrame(columns=["condition", "metric", "versus", "studies", "difference", "ci_low", "ci_high",
                                     "share_significant"])
    rows = []
    for (condition, metric, versus), group in pd.concat(frames).groupby(["condition", "metric", "versus"], sort=False):
        mean, low, high = mean_interval(group["difference"].tolist())
        rows.append({"condition": condition, "metric": metric, "versus": versus, "studies": len(group),
                     "difference": mean, "ci_low": low, "ci_high": high,
                     "share_significant": float(group["significant"].astype(bool).mean())})
    return pd.DataFrame(rows)
