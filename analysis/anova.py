"""The paper's tests of one metric over condition: rm-ANOVA, Greenhouse-Geisser, Holm post-hoc.

Paper Sec. 5.1.6: a repeated-measures ANOVA of each metric over the method
(participant as subject), alpha = 0.05, Greenhouse-Geisser correction where
sphericity is violated (Mauchly's test), and, after a significant main effect,
paired post-hoc tests with Holm-Bonferroni correction (pingouin ``rm_anova`` and
``pairwise_tests``). Listwise deletion: a participant without a value in every
condition is left out of that metric's test.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Sequence

import numpy as np
import pandas as pd

from analysis import text
from teaming import paper

TESTED = ("ok", "no residual variance")
"""ANOVA statuses that carry a p-value."""
NO_EFFECT = ("constant", "constant within participants")
"""ANOVA statuses that mean the condition changes nothing (no F exists)."""


@dataclass(frozen=True)
class MetricData:
    """One metric ready for the rm-ANOVA.

    ``wide``: (n_participants, n_conditions) values, rows = participants with a
    value in every usable condition, columns = usable conditions in order;
    ``empty_conditions``: conditions with no value at all (e.g. a method that
    predicts nothing has no ``prediction_accuracy``), left out of the test;
    ``n_dropped``: participants left out for a missing value.
    """

    metric: str
    wide: pd.DataFrame
    empty_conditions: tuple[str, ...]
    n_dropped: int


def metric_data(episodes: pd.DataFrame, metric: str, conditions: Sequence[str]) -> MetricData:
    """``metric`` of ``episodes`` as a :class:`MetricData` over ``conditions`` (listwise deletion)."""
    column = episodes[metric]
    if pd.api.types.is_bool_dtype(column):
        values = column.astype("Float64").astype(float)
    else:
        values = pd.to_numeric(column, errors="coerce").astype(float)
    wide = (
        episodes.assign(_value=values)
        .pivot(index="participant", columns="condition", values="_value")
        .reindex(columns=list(conditions))
    )
    empty = tuple(c for c in conditions if wide[c].isna().all())
    wide = wide.drop(columns=list(empty))
    complete = wide.dropna()
    return MetricData(metric, complete.astype(float), empty, int(len(wide) - len(complete)))


def _pingouin():
    """pingouin, imported on first use (it takes seconds; the CLIs' error paths should not wait)."""
    import pingouin

    return pingouin


def _long(wide: pd.DataFrame) -> pd.DataFrame:
    """Long format for pingouin; condition is categorical so pairs keep the study's order."""
    long = wide.rename_axis(index="participant", columns="condition").stack().rename("value").reset_index()
    long["condition"] = pd.Categorical(long["condition"].astype(str), categories=[str(c) for c in wide.columns])
    return long


def summary_table(episodes: pd.DataFrame, metrics: Sequence[str], conditions: Sequence[str]) -> pd.DataFrame:
    """Descriptive statistics of the analysed participants (same rows as the ANOVA).

    Columns: metric, condition, n, mean, sd (ddof 1), median, min, max; one row
    per metric and condition (n = 0 and NaN for a condition without values).
    """
    rows = []
    for metric in metrics:
        data = metric_data(episodes, metric, conditions)
        for condition in conditions:
            column = data.wide[condition] if condition in data.wide else pd.Series(dtype=float)
            n = int(column.size)
            rows.append(
                {
                    "metric": metric,
                    "condition": condition,
                    "n": n,
                    "mean": float(column.mean()) if n else math.nan,
                    "sd": float(column.std(ddof=1)) if n > 1 else math.nan,
                    "median": float(column.median()) if n else math.nan,
                    "min": float(column.min()) if n else math.nan,
                    "max": float(column.max()) if n else math.nan,
                }
            )
    return pd.DataFrame(rows, columns=["metric", "condition", "n", "mean", "sd", "median", "min", "max"])


ANOVA_COLUMNS = [
    "metric", "status", "test", "n_participants", "n_dropped", "conditions", "k",
    "df1", "df2", "F", "p_unc", "eps", "W_spher", "p_spher", "sphericity_violated",
    "gg_corrected", "df1_used", "df2_used", "p", "significant", "ng2",
]  # fmt: skip


def _anova_row(data: MetricData, alpha: float) -> dict:
    wide = data.wide
    n, k = wide.shape
    row = dict.fromkeys(ANOVA_COLUMNS, math.nan)
    row.update(
        metric=data.metric, n_participants=n, n_dropped=data.n_dropped, conditions=";".join(map(str, wide.columns)),
        k=k, sphericity_violated=False, gg_corrected=False, significant=False,
    )  # fmt: skip
    empty = f"; no values for {', '.join(data.empty_conditions)}" if data.empty_conditions else ""
    if n < 3:
        return {
            **row,
            "status": "too few participants",
            "test": f"not computed: {n} participant(s) with every condition; a repeated-measures ANOVA needs at least 3",
        }
    if k < 2:
        return {**row, "status": "too few conditions", "test": f"not computed: values in {k} condition(s) only, needs 2{empty}"}
    values = wide.to_numpy(float)
    if np.ptp(values) == 0:
        return {**row, "status": "constant", "test": f"constant across conditions ({text.number(values[0, 0])} in every trial){empty}"}
    ss_total = float(np.sum((values - values.mean()) ** 2))
    ss_within = float(np.sum((values - values.mean(axis=1, keepdims=True)) ** 2))
    if ss_within <= 1e-12 * ss_total:
        return {
            **row,
            "status": "constant within participants",
            "test": f"each participant had the same value in every condition: no effect of condition{empty}",
        }
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            aov = _pingouin().rm_anova(
                data=_long(wide), dv="value", within="condition", subject="participant", correction=True, detailed=True
            )
    except (ValueError, ZeroDivisionError, np.linalg.LinAlgError) as error:
        return {**row, "status": "failed", "test": f"rm-ANOVA failed: {type(error).__name__}: {error}".splitlines()[0]}
    effect, residual = aov.iloc[0], aov.iloc[1]
    df1, df2 = float(effect["DF"]), float(residual["DF"])
    row.update(df1=df1, df2=df2, ng2=float(effect.get("ng2", math.nan)))
    if float(residual["SS"]) <= 1e-12 * ss_total:
        # Every participant shows the same differences: F is infinite, p is 0 in the limit.
        return {
            **row, "status": "no residual variance", "F": math.inf, "p_unc": 0.0, "p": 0.0,
            "df1_used": df1, "df2_used": df2, "significant": True,
            "test": f"F({text.dof(df1)}, {text.dof(df2)}) = inf, p < 0.001 (no residual variance: every participant differs by the same amounts){empty}",
        }  # fmt: skip
    f, p_unc = float(effect["F"]), float(effect["p_unc"])
    row.update(F=f, p_unc=p_unc, eps=float(effect.get("eps", 1.0)))
    if k > 2:
        w, p_spher = float(effect.get("W_spher", math.nan)), float(effect.get("p_spher", math.nan))
        violated = not (p_spher >= alpha)  # an untestable sphericity (NaN) is treated as violated
        row.update(W_spher=w, p_spher=p_spher, sphericity_violated=violated)
    if row["sphericity_violated"]:
        eps = row["eps"]
        p = float(effect.get("p_GG_corr", math.nan))
        row.update(gg_corrected=True, df1_used=eps * df1, df2_used=eps * df2, p=p)
    else:
        p = p_unc
        row.update(df1_used=df1, df2_used=df2, p=p)
    significant = p < alpha
    test = text.f_test(row["df1_used"], row["df2_used"], f, p) + ("" if significant else ", n.s.")
    if row["gg_corrected"]:
        test += f" (Greenhouse-Geisser, eps = {row['eps']:.3f})"
    return {**row, "status": "ok", "significant": significant, "test": test + empty}


def anova_table(
    episodes: pd.DataFrame, metrics: Sequence[str], alpha: float = paper.ALPHA, conditions: Sequence[str] | None = None
) -> pd.DataFrame:
    """One rm-ANOVA per metric over condition, participant as subject (pingouin ``rm_anova``).

    Columns (see ``ANOVA_COLUMNS``): status ("ok", "constant", "constant within
    participants", "no residual variance", "too few participants", "too few
    conditions", "failed"); test (the line the paper would print); df1, df2, F,
    p_unc (uncorrected); eps, W_spher, p_spher (Mauchly); gg_corrected (when
    Mauchly's p < ``alpha``); df1_used, df2_used, p (the p that decides);
    significant (p < ``alpha``); ng2 (generalised eta squared).
    """
    conditions = tuple(conditions) if conditions is not None else tuple(dict.fromkeys(episodes["condition"]))
    rows = [_anova_row(metric_data(episodes, m, conditions), alpha) for m in metrics]
    return pd.DataFrame(rows, columns=ANOVA_COLUMNS)


POSTHOC_COLUMNS = ["metric", "A", "B", "mean_A", "mean_B", "lower", "T", "dof", "p_unc", "p_corr", "significant", "hedges"]


def pair_rows(data: MetricData, alpha: float) -> list[dict]:
    """Paired t-tests (pingouin ``pairwise_tests``, Holm over the pairs) between the columns of ``data``.

    One row per pair (keys :data:`POSTHOC_COLUMNS`); two identical columns get p = 1,
    one pair is left uncorrected.
    """
    wide = data.wide
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        pairs = _pingouin().pairwise_tests(
            data=_long(wide), dv="value", within="condition", subject="participant", padjust="holm"
        )
    for column in ("T", "p_unc", "hedges"):
        if column not in pairs:  # pingouin leaves them out when the only pair is two identical columns
            pairs[column] = math.nan
    p_unc = pairs["p_unc"].to_numpy(float).copy()
    identical = np.array([bool(np.all(wide[a] == wide[b])) for a, b in zip(pairs["A"], pairs["B"])])
    t_stat = np.where(identical, 0.0, pairs["T"].to_numpy(float))
    # One pair (two conditions) needs no correction, and pingouin then gives no p_corr.
    p_corr = pairs["p_corr"].to_numpy(float) if "p_corr" in pairs else p_unc.copy()
    if identical.any() and len(p_unc) > 1:
        # pingouin leaves p NaN for two identical columns; they do not differ at all.
        p_unc[identical] = 1.0
        p_corr = _pingouin().multicomp(p_unc, method="holm")[1]
    elif identical.any():
        p_unc[identical] = p_corr[identical] = 1.0
    rows = []
    for i, (a, b) in enumerate(zip(pairs["A"], pairs["B"])):
        mean_a, mean_b = float(wide[a].mean()), float(wide[b].mean())
        lower = str(a) if mean_a < mean_b else str(b) if mean_b < mean_a else ""
        rows.append(
            {
                "metric": data.metric, "A": str(a), "B": str(b), "mean_A": mean_a, "mean_B": mean_b, "lower": lower,
                "T": float(t_stat[i]), "dof": float(pairs["dof"].iloc[i]), "p_unc": float(p_unc[i]),
                "p_corr": float(p_corr[i]), "significant": bool(p_corr[i] < alpha),
                "hedges": float(pairs["hedges"].iloc[i]),
            }
        )  # fmt: skip
    return rows


def posthoc_table(
    episodes: pd.DataFrame, anova: pd.DataFrame, alpha: float = paper.ALPHA, conditions: Sequence[str] | None = None
) -> pd.DataFrame:
    """Paired post-hoc t-tests with Holm correction within each metric whose main effect is significant.

    pingouin ``pairwise_tests(within="condition", subject="participant",
    padjust="holm")`` on the ANOVA's own participants. Columns: metric, A, B,
    mean_A, mean_B, lower (the condition with the smaller mean, "" if equal), T,
    dof, p_unc, p_corr (Holm), significant (p_corr < ``alpha``), hedges.
    """
    conditions = tuple(conditions) if conditions is not None else tuple(dict.fromkeys(episodes["condition"]))
    rows: list[dict] = []
    for _, row in anova.iterrows():
        if row["status"] in TESTED and row["significant"]:
            rows += pair_rows(metric_data(episodes, row["metric"], conditions), alpha)
    return pd.DataFrame(rows, columns=POSTHOC_COLUMNS)
