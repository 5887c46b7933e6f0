"""The paper's outcomes over replicated studies: ``python -m analysis.replicate PARENT [--out DIR]``.

PARENT is a folder written by ``python -m teaming.run --replicates K`` (its
``replicates.json`` lists the K studies, each a results folder). Every complete
study is judged on the paper's three conditions and both measure sets
(:mod:`analysis.replication`); studies whose manifest status is not ``complete`` are
left out and counted. Writes ``replication.csv`` (one row per outcome and measure
set), ``replication.md`` (tables, the exclusion count, other conditions) and
``replication.png`` (the share reproduced per outcome with its Wilson interval).
Reads ``episodes.csv`` and the manifests only, never the per-tick logs.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Sequence

import pandas as pd

from analysis import cli, text
from analysis.document import Block, BulletList, Heading, Paragraph, Table, to_markdown
from analysis.load import FINISHED_STATUS, ResultsError
from analysis.protocol import PAPER_CONDITIONS
from analysis.replicates_folder import read_records, study_folders
from analysis.replication import StudyRecord, exclusion_summary, further_table, others_table, replication_table
from teaming import paper
from teaming.arguments import OneLineParser

def _interval(value: float, low: float, high: float) -> str:
    if math.isnan(value):
        return "-"
    return f"{text.number(value)} [{text.number(low)}, {text.number(high)}]"


def probability_frame(table: pd.DataFrame, measures: str) -> pd.DataFrame:
    """The md's table of one measure set: outcome, statement, column, studies, verdict counts, probability [CI]."""
    rows = table[table["measures"] == measures]
    return pd.DataFrame({
        "#": rows["outcome"], "the paper": rows["statement"], "measure": rows["metric"], "studies": rows["studies"],
        "reproduced": rows["reproduced"], "disagreed": rows["disagreed"], "not significant": rows["not_significant"],
        "not testable": rows["not_testable"],
        "median power": [text.number(x) if not math.isnan(x) else "-" for x in rows["median_power"]],
        "probability [95% CI]": [_interval(r.probability, r.ci_low, r.ci_high) for r in rows.itertuples()],
    })  # fmt: skip


def further_frame(further: pd.DataFrame) -> pd.DataFrame:
    """The md's table of the further findings: one row per finding and measure set, or one per finding
    where both measure sets judge it alike (a duration does not depend on how distance is measured)."""
    rows = []
    for _, group in further.groupby("finding", sort=True):
        same = group[["studies", "reproduced", "disagreed", "not_testable"]].nunique().eq(1).all()
        for r in (group.head(1) if same else group).itertuples():
            rows.append({"#": r.finding, "the paper": r.statement, "paper's numbers": r.paper,
                         "measures": "both" if same else r.measures, "studies": r.studies, "reproduced": r.reproduced,
                         "disagreed": r.disagreed, "not testable": r.not_testable,
                         "probability [95% CI]": _interval(r.probability, r.ci_low, r.ci_high)})
    return pd.DataFrame(rows)


def effects_frame(table: pd.DataFrame, measures: str) -> pd.DataFrame:
    """The md's effect table: per outcome and condition the pooled mean [CI] (pooled SD) beside the paper's."""
    out = []
    for r in table[table["measures"] == measures].to_dict("records"):
        row = {"#": r["outcome"], "measure": r["metric"]}
        for c in PAPER_CONDITIONS:
            row[c] = f"{_interval(r[f'mean_{c}'], r[f'mean_{c}_ci_low'], r[f'mean_{c}_ci_high'])} ({text.number(r[f'sd_{c}'])})"
            row[f"paper {c}"] = text.mean_sd(r[f"paper_mean_{c}"], r[f"paper_sd_{c}"]) if not math.isnan(r[f"paper_mean_{c}"]) else "-"
        row.update({"median F": text.number(r["median_F"]), "median p": text.p_cell(r["median_p"]),
                    "share p < alpha": text.number(r["share_p_below_alpha"]), "paper": r["paper_test"] or "-"})
        out.append(row)
    return pd.DataFrame(out)


def _exclusion_line(excluded: dict[str, float], n_studies: int) -> str:
    if not excluded["studies"]:
        return ("Fluency exclusion (paper's measures, outcomes 1 and 6): not applied, the studies have no "
                "tracking_excluded column; the paper left out 5 of 26.")
    return (f"Fluency exclusion (paper's measures, outcomes 1 and 6): {text.number(excluded['mean'])} participants "
            f"per study on average (range {excluded['min']:.0f}-{excluded['max']:.0f}, over {excluded['studies']} of "
            f"{n_studies} studies) left out for a trial with the hand lost or inferred longer than [metrics] "
            "max_untracked_pct; the paper left out 5 of 26.")


def replication_blocks(parent: Path, table: pd.DataFrame, records: Sequence[StudyRecord], left_out: dict[str, int],
                       others: pd.DataFrame, alpha: float, further: pd.DataFrame | None = None) -> list[Block]:
    """The replication page as document blocks."""
    excluded = exclusion_summary(records)
    left = ", ".join(f"{n} with status {s!r}" for s, n in left_out.items())
    blocks: list[Block] = [
        Heading("The paper's outcomes over replicated studies", 1),
        BulletList((
            f"Parent folder: {parent}; {len(records)} complete studies judged"
            + (f"; left out (not complete): {sum(left_out.values())} ({left})" if left_out else "; none left out") + ".",
            f"Each study: the paper's three conditions ({', '.join(PAPER_CONDITIONS)}), about "
            f"{text.number(excluded['participants'])} participants; rm-ANOVA, Holm pairs, alpha = {alpha:g}; "
            "a null (outcomes 5, 6) is reproduced only when every pair is equivalent (paired TOST).",
            _exclusion_line(excluded, len(records)),
            "probability: the share of studies (where the outcome was testable) that reproduce it, with its Wilson 95% "
            "interval; 'not significant' counts nulls neither significant nor shown equivalent; median power: a null's "
            "power to find a difference the size of its equivalence margin (paired t, the worst pair), median over studies.",
        )),
    ]
    for name in paper.MEASURE_SETS:
        label = "the paper's measures" if name == "paper" else "the exact measures"
        blocks += [
            Heading(f"On {label}", 2),
            Paragraph(f"Measures: {paper.MEASURE_SETS[name].description}."),
            Table(probability_frame(table, name), "How often each of the paper's outcomes is reproduced."),
            Table(effects_frame(table, name), "Pooled effect: per condition the mean over studies of the study means "
                  "[95% t interval] (pooled SD), beside the paper's mean (SD); outcome 2 counts trials with a collision "
                  "per study; median rm-ANOVA F and p over studies, and the share of studies with p < alpha."),
        ]
    if further is not None and len(further):
        blocks += [
            Heading("Two further findings of the paper", 2),
            Paragraph("Significant results of the paper's teaming study that its seven outcomes leave out, judged "
                      "the same way (main effect and every named Holm pair significant, in the paper's direction)."),
            Table(further_frame(further), "How often each further finding is reproduced."),
        ]
    blocks.append(Heading("Other conditions against the paper's three", 2))
    if len(others):
        shown = others.assign(**{c: others[c].map(text.number) for c in ("difference", "ci_low", "ci_high", "share_significant")})
        blocks.append(Table(shown, "Mean over studies of the paired difference (condition - versus) [95% t interval], "
                            "and the share of studies where it was significant (paired t, Holm over the three)."))
    else:
        blocks.append(Paragraph("The studies hold no condition beyond the paper's three."))
    return blocks


def write_figure(table: pd.DataFrame, path: Path) -> Path:
    """``replication.png``: one row per outcome, the share reproduced with its Wilson interval, both measure sets."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    figure = Figure(figsize=(7.5, 4.5), dpi=100, layout="constrained")
    ax = figure.subplots()
    for offset, (name, color) in zip((-0.15, 0.15), zip(paper.MEASURE_SETS, ("#1f77b4", "#ff7f0e"))):
        rows = table[table["measures"] == name]
        y = rows["outcome"].to_numpy(float) + offset
        x = rows["probability"].to_numpy(float)
        error = [x - rows["ci_low"].to_numpy(float), rows["ci_high"].to_numpy(float) - x]
        ax.errorbar(x, y, xerr=error, fmt="o", color=color, capsize=3, label=f"{name} measures")
    labels = [f"{o.id}. {o.sentence[:48]}{'...' if len(o.sentence) > 48 else ''}" for o in paper.OUTCOMES]
    ax.set_yticks(range(1, len(labels) + 1), labels, fontsize=7)
    ax.invert_yaxis()
    ax.set_xlim(-0.02, 1.02)
    ax.set_xlabel("share of studies that reproduce the outcome (Wilson 95% interval)")
    ax.legend(fontsize=8, loc="lower right")
    figure.savefig(path)
    return path


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m analysis.replicate``: judge every complete study of a replicates parent and pool them."""
    parser = OneLineParser(prog="python -m analysis.replicate",
                           description="How often the paper's seven outcomes are reproduced over replicated studies.")
    parser.add_argument("parent", metavar="PARENT", type=Path,
                        help="a folder written by python -m teaming.run --replicates K")
    parser.add_argument("--out", type=Path, default=None, help="where to write replication.* (default: PARENT)")
    parser.add_argument("--alpha", type=cli.alpha_level, default=paper.ALPHA,
                        help=f"significance level (default {paper.ALPHA}, the paper's)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)

    def run() -> None:
        # --- registration: a teleop parent is judged on the paper's teleop findings (analysis.teleop_findings);
        # the teaming path below is unchanged.
        from analysis.teleop_findings import replicate_teleop, teleop_studies

        teleop = teleop_studies(study_folders(args.parent))
        if teleop is not None:
            if not teleop:
                raise ResultsError(f"{args.parent}: no complete teleop study; expected at least one whose manifest "
                                   f"status is {FINISHED_STATUS!r}")
            print(replicate_teleop(teleop, args.out if args.out is not None else args.parent, args.alpha))
            return
        # --- end of the teleop registration
        records, left_out = read_records(args.parent, args.alpha, progress=not args.quiet)
        out = args.out if args.out is not None else args.parent
        out.mkdir(parents=True, exist_ok=True)
        table = replication_table(records, args.alpha)
        table.to_csv(out / "replication.csv", index=False)
        others = others_table(records)
        if len(others):
            others.to_csv(out / "replication_others.csv", index=False)
        further = further_table(records)
        further.to_csv(out / "replication_further.csv", index=False)
        blocks = replication_blocks(args.parent, table, records, left_out, others, args.alpha, further)
        (out / "replication.md").write_text(to_markdown(blocks))
        write_figure(table, out / "replication.png")
        print(f"wrote replication.csv, replication_further.csv, replication.md and replication.png in {out} "
              f"({len(records)} studies"
              + (f", {sum(left_out.values())} not complete left out" if left_out else "") + ")")

    return cli.run(parser.prog, run)


if __name__ == "__main__":
    sys.exit(main())
