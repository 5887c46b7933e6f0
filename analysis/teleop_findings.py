"""The paper's teleoperation findings, each with a machine check, judged on one study and over K replicates.

Grasping (Sec. 4.1.5): a two-factor repeated-measures ANOVA, method x object (pingouin
``rm_anova`` with two within factors, on the per-object columns ``<object>_<metric>``),
as the paper ran it; a finding agrees when the method's main effect is significant in
the paper's direction. Feeding (Sec. 4.2.5): a one-way rm-ANOVA over the four methods
(Greenhouse-Geisser where Mauchly rejects, :func:`analysis.anova.anova_table`) with Holm
pairs, on every feeding measure: success, time, input, mode switches, assistance (the
share of time assisted) and the time to the first assistance. A pair the paper lists as
significant agrees when the main effect and the Holm pair are significant and the means
go the paper's way; a pair the paper found no difference in agrees only when it is shown
equivalent (paired TOST at a stated margin, :mod:`analysis.equivalence`), else it is "not
significant". :func:`replicate_teleop` pools the verdicts of K studies into each
finding's reproduction probability with its Wilson interval.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence

import numpy as np
import pandas as pd

from analysis.anova import TESTED, anova_table, metric_data, posthoc_table
from analysis.equivalence import tost_pairs
from analysis.replication import mean_interval, wilson_interval
from teaming.paper.reported import ALPHA
from teaming.paper.teleoperation import TELEOPERATION

SCENARIO_STUDY = {"teleop_grasping": "grasping", "teleop_feeding": "feeding"}
"""The paper's teleop study each teleop scenario replicates."""
GRASP_OBJECTS = ("canteen", "block", "glass")
"""The grasping objects (the per-object columns' prefixes)."""

TIME_MARGIN_S = 2.0
"""[prior] Equivalence margin of a feeding trial's time, s: about one more correction (a 0.4 s
switch press, a reaction of 0.3 s and a re-steer of a second), chosen from the task, not a result."""
SWITCH_MARGIN = 1.0
"""[prior] Equivalence margin of mode switches per trial: one press, the smallest difference a user makes."""


@dataclass(frozen=True)
class TeleopFinding:
    """One of the paper's teleop findings: ``kind`` "lower" (``a`` below ``b`` on ``column``),
    "null" (no difference at ``margin``) or "exceeds" (``a``'s ``column`` above ``b``'s ``versus``)."""

    id: str
    study: str
    column: str
    kind: str
    a: str
    b: str
    sentence: str
    paper: str
    margin: float = math.nan
    versus: str = ""


def _lower(study: str, column: str, a: str, b: str, reported: str, sentence: str, number: int) -> TeleopFinding:
    return TeleopFinding(f"{study[0].upper()}{number}", study, column, "lower", a, b, sentence, reported)


def _findings() -> tuple[TeleopFinding, ...]:
    feeding = TELEOPERATION["feeding"]
    found: list[TeleopFinding] = [
        _lower("grasping", "total_time_s", "policy", "blend", TELEOPERATION["grasping"].anova["execution_time_s"].text(),
               "policy grasps faster than blend (method x object)", 1),
        _lower("grasping", "total_input", "policy", "blend", TELEOPERATION["grasping"].anova["joystick_input"].text(),
               "policy needs less joystick input than blend (method x object)", 2),
    ]
    columns = {"success_rate": "success_rate", "execution_time_s": "total_time_s", "mode_switches": "mode_switches",
               "joystick_input": "total_input"}
    for measure, pairs in feeding.pairs.items():
        for pair in pairs:
            text = f"{feeding.anova[measure].text()}; pair p {'<' if pair.p_is_bound else '='} {pair.p:g}"
            found.append(_lower("feeding", columns[measure], pair.lower, pair.higher, text,
                                f"{pair.lower} below {pair.higher} on {columns[measure]}", len(found) - 1))
    for column, a, b, margin in (("total_time_s", "blend", "direct", TIME_MARGIN_S),
                                 ("mode_switches", "blend", "direct", SWITCH_MARGIN),
                                 ("mode_switches", "policy", "autonomy", SWITCH_MARGIN)):
        found.append(TeleopFinding(f"F{len(found) - 1}", "feeding", column, "null", a, b,
                                   f"{a} and {b} do not differ on {column}", "not among the significant pairs", margin))
    found.append(TeleopFinding(f"F{len(found) - 1}", "feeding", "assisted_pct", "lower", "blend", "policy",
                               "blend assists a smaller share of the time than policy",
                               f"blend assisted {100 * feeding.figures['blend_assist_fraction']:.0f}% of the time"))
    found.append(TeleopFinding(f"F{len(found) - 1}", "feeding", "time_to_first_assist_s", "exceeds", "blend", "policy",
                               "blend first assists later than policy's whole trial takes",
                               f"{feeding.figures['blend_first_confidence_s']} s vs {feeding.figures['policy_mean_trial_s']} s",
                               versus="total_time_s"))
    return tuple(found)


FINDINGS: tuple[TeleopFinding, ...] = _findings()
"""Every teleop finding, grasping's then feeding's."""


def _p(p: float) -> str:
    return "p < 0.001" if p < 0.001 else f"p = {p:.3f}"


def method_object_anova(episodes: pd.DataFrame, metric: str, conditions: Sequence[str]) -> dict[str, float]:
    """The method x object rm-ANOVA of ``metric`` (columns ``<object>_<metric>``): F, p and df of the
    method's main effect (``F``, ``p``, ``df1``, ``df2``), NaN where it cannot be computed."""
    import pingouin

    columns = [f"{o}_{metric}" for o in GRASP_OBJECTS]
    nan = {"F": math.nan, "p": math.nan, "df1": math.nan, "df2": math.nan}
    if not set(columns) <= set(episodes.columns):
        return nan
    frame = episodes[episodes["condition"].isin(conditions)]
    long = frame.melt(id_vars=["participant", "condition"], value_vars=columns, var_name="object", value_name="value")
    long = long.dropna(subset=["value"])
    cells = long.groupby("participant").size()
    long = long[long["participant"].isin(cells.index[cells == len(conditions) * len(GRASP_OBJECTS)])]
    if long["participant"].nunique() < 2 or long["value"].std() == 0:
        return nan
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            table = pingouin.rm_anova(data=long, dv="value", within=["condition", "object"], subject="participant")
        except (ZeroDivisionError, ValueError, np.linalg.LinAlgError):
            # too few participants for the two-way test (pingouin's sphericity test divides by zero at 2)
            return nan
    row = table[table["Source"] == "condition"].iloc[0]
    p = row["p_unc"] if "p_unc" in row else row["p-unc"]
    return {"F": float(row["F"]), "p": float(p), "df1": float(row["ddof1"]), "df2": float(row["ddof2"])}


def _judge_lower(finding: TeleopFinding, means: dict[str, float], main_p: float, pair_p: float | None,
                 alpha: float) -> tuple[str, str]:
    a, b = means.get(finding.a, math.nan), means.get(finding.b, math.nan)
    if math.isnan(a) or math.isnan(b):
        return "not testable", f"no {finding.column} for {finding.a} or {finding.b}"
    shown = f"{finding.a} {a:.3g} vs {finding.b} {b:.3g}"
    if math.isnan(main_p):
        return "not testable", f"no rm-ANOVA ({shown})"
    if not a < b:
        return "disagrees", f"direction reversed or equal: {shown}"
    if not main_p < alpha:
        return "disagrees", f"same direction ({shown}), main effect n.s. ({_p(main_p)})"
    if pair_p is not None and not pair_p < alpha:
        return "disagrees", f"same direction ({shown}), main effect {_p(main_p)}, pair n.s. ({_p(pair_p)})"
    return "agrees", f"{shown}; main effect {_p(main_p)}" + (f", pair {_p(pair_p)}" if pair_p is not None else "")


def _holm_pair_p(frame: pd.DataFrame, table: pd.DataFrame, finding: TeleopFinding, alpha: float,
                 conditions: Sequence[str]) -> float:
    """The Holm-corrected p of ``finding``'s pair among the post-hoc pairs (1.0 if it is not among them)."""
    pairs = posthoc_table(frame, table, alpha, conditions)
    return next((float(r.p_corr) for r in pairs.itertuples() if {r.A, r.B} == {finding.a, finding.b}), 1.0)


def _judge_null(finding: TeleopFinding, frame: pd.DataFrame, means: dict[str, float], pair_p: float | None,
                alpha: float, conditions: Sequence[str]) -> tuple[str, str]:
    """A null: "agrees" when paired TOST shows the two equivalent within the margin, "disagrees" when
    they differ (the main effect and the Holm pair significant), else "not significant" (neither shown)."""
    wide = metric_data(frame, finding.column, conditions).wide[[finding.a, finding.b]].dropna()
    tost = tost_pairs(wide, finding.margin).get((finding.a, finding.b), math.nan)
    if tost < alpha:
        return "agrees", f"equivalent at +/-{finding.margin:g} (TOST {_p(tost)})"
    shown = f"{finding.a} {means.get(finding.a, math.nan):.3g} vs {finding.b} {means.get(finding.b, math.nan):.3g}"
    if pair_p is not None and pair_p < alpha:
        return "disagrees", f"the two differ ({shown}, pair {_p(pair_p)}); not equivalent (TOST {_p(tost)})"
    return "not significant", f"neither different nor shown equivalent ({shown}, TOST {_p(tost)})"


def judge_study(episodes: pd.DataFrame, study: str, alpha: float = ALPHA) -> list[dict[str, object]]:
    """Every finding of ``study`` ("grasping" or "feeding") on one study's ``episodes``: one dict per
    finding with id, verdict, reason, the means of its two conditions, F and p."""
    conditions = TELEOPERATION[study].conditions
    frame = episodes[episodes["condition"].isin(conditions)]
    counts = frame.groupby("participant")["condition"].nunique()
    frame = frame[frame["participant"].isin(counts.index[counts == len(conditions)])]
    out = []
    for finding in (f for f in FINDINGS if f.study == study):
        means = {c: float(v) for c, v in frame.groupby("condition")[finding.column].mean().items()} \
            if finding.column in frame else {}
        if not finding.versus:
            mean_b = means.get(finding.b, math.nan)
        else:  # "exceeds" compares a's column with b's versus
            mean_b = float(frame.loc[frame["condition"] == finding.b, finding.versus].mean()) \
                if finding.versus in frame else math.nan
        row: dict[str, object] = {"finding": finding.id, "mean_a": means.get(finding.a, math.nan),
                                  "mean_b": mean_b, "F": math.nan, "p": math.nan}
        if finding.column not in frame or frame["participant"].nunique() < 2:
            verdict, reason = "not testable", f"no {finding.column} or under 2 participants"
        elif study == "grasping":
            test = method_object_anova(frame, finding.column, conditions)
            row.update(F=test["F"], p=test["p"])
            verdict, reason = _judge_lower(finding, means, test["p"], None, alpha)
        elif finding.kind == "exceeds":
            verdict, reason = _judge_exceeds(finding, frame, alpha)
        else:
            table = anova_table(frame, [finding.column], alpha, conditions)
            status, main_p = table["status"].iloc[0], float(table["p"].iloc[0])
            row.update(F=float(table["F"].iloc[0]), p=main_p)
            main_p = main_p if status in TESTED else math.nan
            pair_p = _holm_pair_p(frame, table, finding, alpha, conditions) if main_p < alpha else None
            if finding.kind == "null":
                verdict, reason = _judge_null(finding, frame, means, pair_p, alpha, conditions)
            else:
                verdict, reason = _judge_lower(finding, means, main_p, pair_p, alpha)
        row.update(verdict=verdict, reason=reason)
        out.append(row)
    return out


def _judge_exceeds(finding: TeleopFinding, frame: pd.DataFrame, alpha: float) -> tuple[str, str]:
    """``a``'s ``column`` against ``b``'s ``versus`` per participant: a paired t-test (scipy), a greater mean."""
    from scipy import stats

    a = frame[frame["condition"] == finding.a].set_index("participant")[finding.column]
    b = frame[frame["condition"] == finding.b].set_index("participant")[finding.versus]
    pair = pd.concat([a, b], axis=1, keys=["a", "b"]).dropna()
    if len(pair) < 2:
        return "not testable", f"under 2 participants with {finding.a} {finding.column} (blend never assisted?)"
    shown = f"{finding.a} {finding.column} {pair['a'].mean():.3g} vs {finding.b} {finding.versus} {pair['b'].mean():.3g}"
    if not pair["a"].mean() > pair["b"].mean():
        return "disagrees", f"not later: {shown}"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        p = float(stats.ttest_rel(pair["a"], pair["b"]).pvalue)
    return ("agrees", f"{shown}; paired {_p(p)}") if p < alpha else ("disagrees", f"{shown}; paired n.s. ({_p(p)})")


VERDICTS = ("agrees", "disagrees", "not significant", "not testable")


def replication_table(studies: Sequence[list[dict[str, object]]], study: str) -> pd.DataFrame:
    """One row per finding of ``study``: the verdict counts over the studies, the reproduction
    probability (share "agrees" of the testable) with its Wilson 95% interval, the pooled means."""
    rows = []
    for finding in (f for f in FINDINGS if f.study == study):
        records = [r for s in studies for r in s if r["finding"] == finding.id]
        kinds = [str(r["verdict"]) for r in records]
        counts = {k: kinds.count(k) for k in VERDICTS}
        tested = len(kinds) - counts["not testable"]
        low, high = wilson_interval(counts["agrees"], tested)
        mean_a = mean_interval([float(r["mean_a"]) for r in records])
        mean_b = mean_interval([float(r["mean_b"]) for r in records])
        p_values = [float(r["p"]) for r in records if not math.isnan(float(r["p"]))]
        rows.append({"finding": finding.id, "statement": finding.sentence, "paper": finding.paper,
                     "measure": finding.column, "studies": tested, "reproduced": counts["agrees"],
                     "disagreed": counts["disagrees"], "not_significant": counts["not significant"],
                     "not_testable": counts["not testable"],
                     "probability": counts["agrees"] / tested if tested else math.nan, "ci_low": low, "ci_high": high,
                     "mean_a": mean_a[0], "mean_b": mean_b[0],
                     "median_p": float(np.median(p_values)) if p_values else math.nan})
    return pd.DataFrame(rows)


def replicate_teleop(folders: Sequence[Path], out: Path, alpha: float = ALPHA,
                     load: Callable[[Path], object] | None = None) -> str:
    """Judge every teleop study of ``folders`` (one scenario) and write ``replication.csv`` and
    ``replication.md`` in ``out``; the line to print."""
    from analysis import text
    from analysis.document import Heading, Paragraph, Table, to_markdown
    from analysis.load import ResultsError, load_results
    from analysis.study_analysis import complete_participants

    load = load or load_results
    studies, scenario = [], None
    for folder in folders:
        results = load(folder)
        if scenario not in (None, results.scenario):
            raise ResultsError(f"{folder}: scenario {results.scenario!r}: expected {scenario!r} like the others")
        scenario = results.scenario
        kept, _ = complete_participants(results.episodes, results.conditions, results.failed_trials)
        studies.append(judge_study(kept, SCENARIO_STUDY[scenario], alpha))
    study = SCENARIO_STUDY[str(scenario)]
    table = replication_table(studies, study)
    out.mkdir(parents=True, exist_ok=True)
    table.to_csv(out / "replication.csv", index=False)
    shown = pd.DataFrame({
        "finding": table["finding"], "the paper": table["statement"], "paper": table["paper"],
        "studies": table["studies"], "reproduced": table["reproduced"], "not significant": table["not_significant"],
        "probability [95% CI]": [f"{text.number(r.probability)} [{text.number(r.ci_low)}, {text.number(r.ci_high)}]"
                                 if not math.isnan(r.probability) else "-" for r in table.itertuples()],
    })  # fmt: skip
    blocks = [Heading(f"The paper's {study} findings over replicated studies", 1),
              Paragraph(f"{len(studies)} studies, alpha = {alpha:g}; "
                        + ("method x object rm-ANOVA (pingouin), the method's main effect." if study == "grasping"
                           else "rm-ANOVA over the four methods, Holm pairs; nulls by paired TOST.")),
              Table(shown, "How often each finding is reproduced (Wilson 95% interval).")]
    (out / "replication.md").write_text(to_markdown(blocks))
    return f"wrote replication.csv and replication.md in {out} ({len(studies)} {study} studies)"


def teleop_studies(folders: Sequence[Path]) -> list[Path] | None:
    """The complete studies among a replicates parent's ``folders`` whose scenario is a teleop one, or
    None when the first readable one is not a teleop study (the teaming path then judges the parent)."""
    from analysis.load import FINISHED_STATUS, ResultsError, read_manifest, scenario_of

    manifests = []
    for folder in folders:
        try:
            manifests.append((folder, read_manifest(folder)))
        except ResultsError:
            continue
    if not manifests or scenario_of(manifests[0][1]) not in SCENARIO_STUDY:
        return None
    return [folder for folder, manifest in manifests if manifest.get("status") == FINISHED_STATUS]
