"""The statistics of an :class:`analysis.study_analysis.Analysis` as tables, text and files.

What ``python -m analysis.stats`` prints, and stats.csv, posthoc.csv, collisions.csv
and stats.md; the report reuses the same blocks (:func:`stats_blocks`).
"""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd

from analysis import text
from analysis.anova import TESTED
from analysis.document import Block, BulletList, Heading, Paragraph, Table, to_markdown
from analysis.study_analysis import Analysis


def _pairs_text(analysis: Analysis, metric: str) -> str:
    out = []
    for r in analysis.posthoc[(analysis.posthoc["metric"] == metric) & analysis.posthoc["significant"]].itertuples():
        higher = r.B if r.lower == r.A else r.A
        out.append(f"{r.lower} < {higher} ({text.p_value(r.p_corr)})")
    return "; ".join(out)


def _means_by_condition(analysis: Analysis, metric: str) -> dict[str, str]:
    rows = analysis.summary[analysis.summary["metric"] == metric]
    return {r.condition: text.mean_sd(r.mean, r.sd) if r.n else "-" for r in rows.itertuples()}


def main_table(analysis: Analysis) -> pd.DataFrame:
    """One row per metric: the test, mean (SD) per condition, the significant pairs (display strings)."""
    rows = []
    for r in analysis.anova.itertuples():
        means = _means_by_condition(analysis, r.metric)
        rows.append(
            {"metric": r.metric, "n": r.n_participants, "test": r.test, **means, "significant pairs (Holm)": _pairs_text(analysis, r.metric)}
        )
    return pd.DataFrame(rows)


def stats_csv_table(analysis: Analysis) -> pd.DataFrame:
    """The ANOVA table with mean_<condition>, sd_<condition> and the significant pairs (for stats.csv)."""
    table = analysis.anova.copy()
    for condition in analysis.conditions:
        cells = analysis.summary[analysis.summary["condition"] == condition].set_index("metric")
        table[f"mean_{condition}"] = table["metric"].map(cells["mean"])
        table[f"sd_{condition}"] = table["metric"].map(cells["sd"])
    table["significant_pairs"] = [_pairs_text(analysis, m) for m in table["metric"]]
    return table


def describe_sample(analysis: Analysis) -> list[str]:
    """Lines on who was analysed and who was left out."""
    results = analysis.results
    lines = [
        f"{analysis.n_participants} participant(s) with a trial in every condition "
        f"({len(analysis.conditions)}: {', '.join(analysis.conditions)})."
    ]
    if len(analysis.dropped):
        who = ", ".join(f"{r.participant} ({r.reason})" for r in analysis.dropped.itertuples())
        lines.append(f"Dropped {len(analysis.dropped)} participant(s) with a missing or failed trial: {who}.")
    if results.empty_conditions:
        lines.append(f"No successful trial at all in: {', '.join(results.empty_conditions)}.")
    if "completed" in analysis.episodes.columns:
        incomplete = int((~analysis.episodes["completed"].fillna(False).astype(bool)).sum())
        if incomplete:
            lines.append(f"{incomplete} analysed trial(s) did not complete the task (kept, durations are to the time limit).")
    if analysis.n_participants < 3:
        lines.append(
            f"Only {analysis.n_participants} participant(s) to compare: no rm-ANOVA is computed "
            "(it needs at least 3); the descriptive tables are still given."
        )
    return lines


def method_line(alpha: float) -> str:
    """The statistical method in one sentence."""
    return (
        f"Repeated-measures ANOVA over condition with participant as subject, alpha = {alpha:g}; "
        f"Greenhouse-Geisser correction where Mauchly's test rejects sphericity (p < {alpha:g}); "
        "after a significant main effect, paired t-tests with Holm-Bonferroni correction."
    )


def collision_blocks(analysis: Analysis) -> list[Block]:
    """The collision breakdown as document blocks (empty without a ``collided`` column)."""
    c = analysis.collisions
    if c is None:
        return []
    blocks: list[Block] = [
        Heading("Trials with and without a collision", 2),
        Table(c.counts, "Trials per condition by whether the hand came under the collision threshold."),
        Paragraph(c.model_message + "."),
    ]
    if c.model_fitted:
        shown = c.model.assign(**{k: c.model[k].map(text.number) for k in ("odds_ratio", "ci_low", "ci_high")})
        shown["p"] = c.model["p"].map(text.p_cell)
        blocks.append(Table(shown, "Odds ratios with 95% CI."))
    blocks.append(Paragraph(c.cochran_message + "."))
    if len(c.pairs):
        shown = c.pairs.assign(
            p_unc=c.pairs["p_unc"].map(text.p_cell),
            p_corr=c.pairs["p_corr"].map(text.p_cell),
        )
        blocks.append(Table(shown, "Pairs: exact McNemar tests on the discordant trials, Holm-corrected."))
    return blocks


def stats_blocks(analysis: Analysis) -> list[Block]:
    """The statistics as document blocks (the body of stats.md and of the report's tables)."""
    posthoc = analysis.posthoc.copy()
    for column in ("mean_A", "mean_B", "T", "hedges"):
        posthoc[column] = posthoc[column].map(text.number)
    for column in ("p_unc", "p_corr"):
        posthoc[column] = posthoc[column].map(text.p_cell)
    summary = analysis.summary.copy()
    for column in ("mean", "sd", "median", "min", "max"):
        summary[column] = summary[column].map(text.number)
    anova = analysis.anova[["metric", "status", "n_participants", "df1", "df2", "F", "p_unc", "eps", "p_spher", "gg_corrected", "p"]].copy()
    for column in ("df1", "df2"):
        anova[column] = anova[column].map(lambda x: "-" if math.isnan(x) else text.dof(x))
    for column in ("F", "eps"):
        anova[column] = anova[column].map(text.number)
    for column in ("p_unc", "p_spher", "p"):
        anova[column] = anova[column].map(text.p_cell)
    blocks: list[Block] = [
        Paragraph(method_line(analysis.alpha)),
        BulletList(tuple(describe_sample(analysis))),
        Table(main_table(analysis), "Each metric: the test as the paper reports it, mean (SD) per condition, significant pairs."),
        Heading("ANOVA details", 3),
        Table(anova, "p_unc: uncorrected; eps: Greenhouse-Geisser epsilon; p_spher: Mauchly's test; p: the p that decides."),
    ]
    if len(posthoc):
        blocks += [Heading("Post-hoc pairs", 3), Table(posthoc, "Paired t-tests, Holm-corrected within each metric.")]
    blocks += [Heading("Descriptive statistics", 3), Table(summary, "Per metric and condition, over the analysed participants.")]
    return blocks + collision_blocks(analysis)


def console_text(analysis: Analysis) -> str:
    """The statistics as the CLI prints them: one paragraph per metric, in the paper's wording."""
    results = analysis.results
    version = results.manifest.get("version", "?")
    seed = results.manifest.get("seed", "?")
    note = results.unfinished_note()
    lines = [f"{results.path}: {results.name} (teaming {version}, seed {seed})", *([f"Warning: {note}."] if note else []),
             *describe_sample(analysis), method_line(analysis.alpha), ""]
    for r in analysis.anova.itertuples():
        lines.append(f"{r.metric}: {r.test}")
        means = _means_by_condition(analysis, r.metric)
        lines.append("    " + "   ".join(f"{c} {v}" for c, v in means.items()))
        pairs = _pairs_text(analysis, r.metric)
        if r.status in TESTED and r.significant:
            lines.append(f"    post-hoc (Holm): {pairs or 'no pair significant'}")
    c = analysis.collisions
    if c is not None:
        lines += ["", "collisions: " + ", ".join(f"{r.condition} {r.collision}/{r.trials}" for r in c.counts.itertuples())]
        lines += [f"    {c.model_message}", f"    {c.cochran_message}"]
        for r in c.pairs[c.pairs["significant"]].itertuples() if len(c.pairs) else []:
            lines.append(f"    {r.A} vs {r.B}: exact McNemar, Holm {text.p_value(r.p_corr)}")
    return "\n".join(lines)


def write_stats(analysis: Analysis) -> list[Path]:
    """Writes stats.csv (one row per metric), posthoc.csv, collisions.csv and stats.md into the results folder; returns their paths."""
    folder = analysis.results.path
    paths = [folder / "stats.csv", folder / "posthoc.csv"]
    stats_csv_table(analysis).to_csv(paths[0], index=False)
    analysis.posthoc.to_csv(paths[1], index=False)
    if analysis.collisions is not None:
        paths.append(folder / "collisions.csv")
        analysis.collisions.counts.to_csv(paths[-1], index=False)
    paths.append(folder / "stats.md")
    note = analysis.results.unfinished_note()
    blocks = [Heading(f"Statistics: {analysis.results.name}", 1), *([Paragraph(f"Warning: {note}.")] if note else []),
              *stats_blocks(analysis)]
    paths[-1].write_text(to_markdown(blocks))
    return paths
