"""The paper's protocol on one study: its three conditions, its measure set, its exclusion rule.

Sec. 5.1.6: a repeated-measures ANOVA over the methods fixed, plan and policy
(df (2, 2(N-1))), Holm-corrected pairs after a significant main effect, and the
fluency measures on the participants the Kinect tracked well (N = 21 of 26).
:func:`judge_measures` judges the seven outcomes of :data:`teaming.paper.OUTCOMES` on
those three conditions only, whatever else the folder holds, on one measure set of
:data:`teaming.paper.MEASURE_SETS`; :func:`other_conditions` compares every other
condition with each of the three (paired t-tests, Holm over the three comparisons).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Sequence

import pandas as pd

from analysis.anova import NO_EFFECT, TESTED, anova_table, metric_data, pair_rows, posthoc_table, summary_table
from analysis.equivalence import MARGINS, paired_power, tost_pairs
from analysis.load import flags
from teaming import paper

PAPER_CONDITIONS: tuple[str, ...] = paper.TEAMING_CONDITIONS
"""The conditions the seven outcomes are judged on (the paper's three methods)."""


def protocol_episodes(episodes: pd.DataFrame) -> pd.DataFrame:
    """The trials of :data:`PAPER_CONDITIONS` of the participants who have a trial in each of them."""
    three = episodes[episodes["condition"].isin(PAPER_CONDITIONS)]
    has = three.groupby("participant")["condition"].nunique()
    keep = has.index[has == len(PAPER_CONDITIONS)]
    return three[three["participant"].isin(keep)].reset_index(drop=True)


def fluency_exclusions(episodes: pd.DataFrame, measures: str) -> pd.DataFrame:
    """Participants the measure set leaves out of the fluency measures: columns participant, reason.

    The paper's set leaves out everyone with a trial whose ``tracking_excluded`` is True
    (the hand untracked for more than ``[metrics] max_untracked_pct`` of it); the reason
    names those trials and their ``untracked_pct``. Empty for a set without exclusion, or
    when the column is absent.
    """
    column = paper.MEASURE_SETS[measures].exclusion_column
    if column is None or column not in episodes.columns:
        return pd.DataFrame(columns=["participant", "reason"])
    flagged = episodes[flags(episodes[column])]
    rows = []
    for participant, trials in flagged.groupby("participant", sort=True):
        parts = []
        for r in trials.itertuples():
            share = getattr(r, "untracked_pct", math.nan)
            parts.append(f"{r.condition} untracked {share:.1f}%" if not pd.isna(share) else str(r.condition))
        rows.append((int(participant), f"hand lost or inferred too long ({', '.join(parts)})"))
    return pd.DataFrame(rows, columns=["participant", "reason"])


@dataclass(frozen=True)
class MeasureJudgement:
    """The seven outcomes judged on one study and one measure set, with the numbers behind them.

    ``descriptive``: summary_table rows (metric = column) of each outcome column;
    ``anova``: anova_table rows of the same; ``excluded``: participant, reason (out of
    the fluency measures); ``n_participants``: with every one of the three conditions;
    ``missing``: outcome columns the study does not have; ``further``: the verdicts of
    :data:`teaming.paper.FURTHER_FINDINGS` (on columns the seven already test).
    """

    measures: str
    summary: paper.StudySummary
    verdicts: tuple[paper.Verdict, ...]
    descriptive: pd.DataFrame
    anova: pd.DataFrame
    excluded: pd.DataFrame
    n_participants: int
    missing: tuple[str, ...]
    further: tuple[paper.Verdict, ...] = ()


def _counts(frame: pd.DataFrame, column: str) -> tuple[dict[str, int], dict[str, int]]:
    grouped = frame.assign(_hit=flags(frame[column])).groupby("condition")["_hit"]
    return {c: int(v) for c, v in grouped.sum().items()}, {c: int(v) for c, v in grouped.size().items()}


def judge_measures(episodes: pd.DataFrame, measures: str, alpha: float = paper.ALPHA) -> MeasureJudgement:
    """The seven outcomes on ``episodes``' trials of :data:`PAPER_CONDITIONS`, on measure set ``measures``."""
    measure_set = paper.MEASURE_SETS[measures]
    three = protocol_episodes(episodes)
    excluded = fluency_exclusions(three, measures)
    fluent = three[~three["participant"].isin(excluded["participant"])]
    descriptive, anova, posthoc = [], [], []
    collided: dict[str, int] = {}
    trials: dict[str, int] = {}
    equivalence: dict[tuple[str, str, str], float] = {}
    margins: dict[str, float] = {}
    power: dict[str, float] = {}
    missing = []
    for metric in dict.fromkeys(o.metric for o in paper.OUTCOMES):
        column = measure_set.column(metric)
        if column not in three.columns:
            missing.append(column)
            continue
        frame = fluent if measure_set.excludes(metric) else three
        if frame.empty:
            continue
        if pd.api.types.is_bool_dtype(frame[column]) or metric == "collided":
            collided, trials = _counts(frame, column)
            continue
        descriptive.append(summary_table(frame, [column], PAPER_CONDITIONS))
        table = anova_table(frame, [column], alpha, PAPER_CONDITIONS)
        anova.append(table)
        posthoc.append(posthoc_table(frame, table, alpha, PAPER_CONDITIONS))
        if metric in MARGINS:
            wide = metric_data(frame, column, PAPER_CONDITIONS).wide
            margins[column] = MARGINS[metric]
            power[column] = paired_power(wide, MARGINS[metric], alpha)
            equivalence.update({(column, a, b): p for (a, b), p in tost_pairs(wide, MARGINS[metric]).items()})
    descriptive_frame = pd.concat(descriptive, ignore_index=True) if descriptive else summary_table(three, [], PAPER_CONDITIONS)
    anova_frame = pd.concat(anova, ignore_index=True) if anova else anova_table(three, [], alpha, PAPER_CONDITIONS)
    pairs = [p for p in posthoc if len(p)]
    posthoc_frame = pd.concat(pairs, ignore_index=True) if pairs else pd.DataFrame(columns=["metric", "A", "B", "p_corr"])
    shown = descriptive_frame.dropna(subset=["mean"])
    summary = paper.StudySummary(
        alpha=alpha,
        measures=measures,
        mean={(r.metric, r.condition): float(r.mean) for r in shown.itertuples()},
        maximum={(r.metric, r.condition): float(r.max) for r in shown.itertuples()},
        main_effect_p={r.metric: float(r.p) for r in anova_frame.itertuples() if r.status in TESTED},
        constant_metrics=frozenset(anova_frame.loc[anova_frame["status"].isin(NO_EFFECT), "metric"]),
        pair_p={(r.metric, r.A, r.B): float(r.p_corr) for r in posthoc_frame.itertuples()},
        collided_trials=collided,
        trials=trials,
        equivalence_p=equivalence,
        equivalence_margin=margins,
        power=power,
    )
    n = int(three["participant"].nunique())
    return MeasureJudgement(measures, summary, paper.judge(summary), descriptive_frame, anova_frame, excluded, n,
                            tuple(missing), paper.judge_further(summary))


OTHER_COLUMNS = ["condition", "metric", "versus", "n", "mean_condition", "mean_versus", "difference", "T", "p_unc",
                 "p_holm", "significant"]


def other_conditions(episodes: pd.DataFrame, conditions: Sequence[str], measures: str,
                     alpha: float = paper.ALPHA) -> pd.DataFrame:
    """Every condition of ``conditions`` beyond :data:`PAPER_CONDITIONS` against each of the three,
    on the numeric outcome columns of measure set ``measures``: the paired t-test of
    :func:`analysis.anova.pair_rows` on the participants with both trials, Holm-corrected
    over the three comparisons of one condition and column (fluency columns without the
    excluded participants). Columns :data:`OTHER_COLUMNS`; empty when there is no other condition.
    """
    import pingouin

    measure_set = paper.MEASURE_SETS[measures]
    others = [c for c in conditions if c not in PAPER_CONDITIONS]
    rows: list[dict] = []
    for other in others:
        frame = episodes[episodes["condition"].isin([*PAPER_CONDITIONS, other])]
        excluded = fluency_exclusions(frame, measures)["participant"]
        for metric in dict.fromkeys(o.metric for o in paper.OUTCOMES):
            column = measure_set.column(metric)
            if column not in frame.columns or pd.api.types.is_bool_dtype(frame[column]) or metric == "collided":
                continue
            data = frame[~frame["participant"].isin(excluded)] if measure_set.excludes(metric) else frame
            block = []
            for versus in PAPER_CONDITIONS:
                if not {other, versus} <= set(data["condition"]):
                    continue
                pair = metric_data(data, column, [other, versus])
                if len(pair.wide.columns) < 2 or len(pair.wide) < 2:
                    test = {"T": math.nan, "p_unc": math.nan}
                else:
                    test = pair_rows(pair, alpha)[0]
                block.append({"condition": other, "metric": column, "versus": versus, "n": len(pair.wide),
                              "mean_condition": float(pair.wide[other].mean()) if other in pair.wide else math.nan,
                              "mean_versus": float(pair.wide[versus].mean()) if versus in pair.wide else math.nan,
                              "difference": float((pair.wide[other] - pair.wide[versus]).mean())
                              if len(pair.wide.columns) == 2 else math.nan,
                              "T": float(test["T"]), "p_unc": float(test["p_unc"])})
            p_unc = [r["p_unc"] for r in block]
            finite = [i for i, p in enumerate(p_unc) if not math.isnan(p)]
            corrected = pingouin.multicomp([p_unc[i] for i in finite], method="holm")[1] if finite else []
            for r in block:
                r["p_holm"], r["significant"] = math.nan, False
            for i, p in zip(finite, corrected):
                block[i]["p_holm"], block[i]["significant"] = float(p), bool(p < alpha)
            rows += block
    return pd.DataFrame(rows, columns=OTHER_COLUMNS)
