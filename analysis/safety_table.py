"""The safety evaluation's table: ``python -m analysis.safety_table DIR`` (DIR from tools/safety_study.py).

Scheduler x scene -> studies, trials, contact trials, trials under 8 cm (on the paper's
measure, the tracked hand joint on participants not excluded for tracking, and on the
exact one), trials that stalled or ran to the time limit, robot time ratio to ``fixed``,
human idle time, time in protective stop and SSM violations; then, per scene, whether the fast
safe scheduler meets issue 20's goals and by how much it misses those it does not. Writes ``safety_table.csv``,
``safety_goals.csv`` and ``safety_table.md`` into DIR (or ``--out``). Reads the
manifests and ``episodes.csv`` of the complete studies only (docs/safety.md, "The
replicated evaluation").
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from analysis import cli
from analysis.document import Heading, Paragraph, Table, to_markdown
from analysis.load import ResultsError, flags, load_results
from analysis.replication import CONFIDENCE, wilson_interval
from analysis.safety_figure import write_goals_figure
from analysis.safety_folder import evaluation_studies, ordered
from teaming import paper
from teaming.arguments import OneLineParser
from teaming.study.scenes import ARMS, DEFAULT_SCENE, FAST_SAFE

COLUMNS = ("contact", "kinect_min_distance_m", "tracking_excluded", "min_distance_m", "robot_duration_s",
           "idle_s", "protective_stop_s", "ssm_violations", "end_reason")
"""The episodes.csv columns the table reads."""
MAX_ROBOT_TIME_RATIO = 1.05
"""Issue 20: the fast safe scheduler's robot time at most 1.05 x fixed's."""
MAX_IDLE_S = paper.TEAMING_METRICS["idle_s"].mean_sd["policy"][0]
"""Issue 20: idle at most the paper's policy's mean human idle time (0.46 s, Sec. 5.1.6)."""
STUDIES_NEEDED = {DEFAULT_SCENE: 100}
"""Issue 20: at least 100 studies of the default scene ..."""
STUDIES_NEEDED_VARIED = 20
"""... and 20 of each varied one."""
TOLERANCE = 1e-9
"""A mean at a bound to rounding (the mean of twenty 0.46 s is 0.46 + 6e-17) meets it."""


def read_episodes(root: Path) -> tuple[pd.DataFrame, list[str], int]:
    """Every complete study's trials under ``root`` as one frame (scene, replicate, scheduler, participant
    and COLUMNS), the scenes in the index's order, and how many studies were left out as not complete."""
    studies, scenes, left_out = evaluation_studies(root)
    frames = []
    for scene, arm_name, replicate, folder in studies:
        episodes = load_results(folder, min_conditions=1).episodes  # an arm may run one scheduler
        frame = episodes.reindex(columns=["participant", "condition", *COLUMNS])
        frames.append(frame.assign(scene=scene, replicate=replicate, arm=arm_name,
                                   scheduler=frame["condition"] + ARMS[arm_name].suffix).drop(columns="condition"))
    if not frames:
        raise ResultsError(f"{root}: no complete study yet (run tools/safety_study.py --out {root})")
    return pd.concat(frames, ignore_index=True), scenes, left_out


def _sum_if_any(values: pd.Series) -> float:
    """The sum of the values that are there; NaN if none is (the monitor was off: not zero)."""
    return float(pd.to_numeric(values).sum(min_count=1))


def safety_table(episodes: pd.DataFrame, scenes: Sequence[str] | None = None) -> pd.DataFrame:
    """Scheduler x scene rows from trials (columns scene, replicate, scheduler, participant, COLUMNS).

    A study is one arm of one (scene, replicate); every arm of a replicate shares its seed and
    so its participants. The paper's under-8 cm count leaves out every participant with a trial
    of the study excluded for tracking (``paper_trials`` is what remains; without an ``arm``
    column a replicate counts as one study). Ratios, idle and
    stop times are means over studies of each study's mean; the ratio divides by ``fixed``'s
    mean robot time in the same study, so it averages over the replicates that ran ``fixed``
    (the goal arm has more replicates than the comparisons: its others count in every column
    but the ratio; ``ratio_studies`` says how many studies the ratio rests on).
    """
    frame = episodes.copy()
    threshold = paper.COLLISION_THRESHOLD_M
    # the paper's exclusion is per participant of a study: one arm of a replicate (arms run other
    # replicate counts, so pooling them would let the comparisons' count decide the goal arm's)
    study = [frame["scene"], frame["replicate"], frame["participant"]] + ([frame["arm"]] if "arm" in frame else [])
    excluded = flags(frame["tracking_excluded"]).groupby(study).transform("any")
    frame["paper_kept"] = ~excluded
    frame["under_paper"] = frame["paper_kept"] & (pd.to_numeric(frame["kinect_min_distance_m"]) < threshold)
    frame["under_exact"] = pd.to_numeric(frame["min_distance_m"]) < threshold
    frame["contact"] = flags(frame["contact"])
    # a trial that stalled or ran to the time limit (issue 20: no scheduler stalls); none recorded: not counted
    reason = frame["end_reason"] if "end_reason" in frame else pd.Series(None, index=frame.index, dtype=object)
    frame["not_completed"] = reason.notna() & (reason != "completed")
    frame["ssm_violation_trial"] = pd.to_numeric(frame["ssm_violations"]).gt(0).where(
        frame["ssm_violations"].notna())
    studies = frame.groupby(["scene", "replicate", "scheduler"], sort=False).agg(
        trials=("participant", "size"), contact_trials=("contact", "sum"), under_8cm_paper=("under_paper", "sum"),
        paper_trials=("paper_kept", "sum"), under_8cm_exact=("under_exact", "sum"),
        not_completed_trials=("not_completed", "sum"), robot_duration_s=("robot_duration_s", "mean"),
        idle_s=("idle_s", "mean"),
        protective_stop_s=("protective_stop_s", "mean"), ssm_violations=("ssm_violations", _sum_if_any),
        ssm_violation_trials=("ssm_violation_trial", _sum_if_any)).reset_index()
    fixed = studies[studies["scheduler"] == "fixed"].set_index(["scene", "replicate"])["robot_duration_s"]
    same_study = pd.MultiIndex.from_frame(studies[["scene", "replicate"]])
    studies["robot_time_ratio"] = studies["robot_duration_s"].to_numpy() / fixed.reindex(same_study).to_numpy()
    table = studies.groupby(["scene", "scheduler"], sort=False).agg(
        studies=("replicate", "nunique"), trials=("trials", "sum"), contact_trials=("contact_trials", "sum"),
        under_8cm_paper=("under_8cm_paper", "sum"), paper_trials=("paper_trials", "sum"),
        under_8cm_exact=("under_8cm_exact", "sum"), not_completed_trials=("not_completed_trials", "sum"),
        robot_time_ratio=("robot_time_ratio", "mean"),
        ratio_studies=("robot_time_ratio", "count"),
        idle_s=("idle_s", "mean"), protective_stop_s=("protective_stop_s", "mean"),
        ssm_violations=("ssm_violations", _sum_if_any),
        ssm_violation_trials=("ssm_violation_trials", _sum_if_any)).reset_index()
    return ordered(table, scenes)


def studies_needed(scene: str) -> int:
    """How many studies issue 20 asks of ``scene``: 100 of the default, 20 of a varied one."""
    return STUDIES_NEEDED.get(scene, STUDIES_NEEDED_VARIED)


def goals_table(table: pd.DataFrame, scheduler: str = FAST_SAFE) -> pd.DataFrame:
    """Per scene, ``scheduler``'s standing against issue 20's goals: each measure, whether every goal
    and the study count are met (``met``), and ``shortfall``, the goals missed and by how much. With
    the counts, how far they can be trusted: ``contact_rate_ci_high`` and
    ``under_8cm_paper_rate_ci_high``, the upper end of the Wilson interval (``CONFIDENCE``) of the
    per-trial probability (trials of a study are distinct participants, and studies distinct seeds)."""
    rows = []
    for row in table[table["scheduler"] == scheduler].itertuples(index=False):
        needed = studies_needed(row.scene)
        misses = []
        if row.contact_trials > 0:
            misses.append(f"contact in {int(row.contact_trials)} of {int(row.trials)} trials (goal 0)")
        if row.under_8cm_paper > 0:
            misses.append(f"{int(row.under_8cm_paper)} of {int(row.paper_trials)} trials under "
                          f"{paper.COLLISION_THRESHOLD_CM:g} cm on the paper's measure (goal 0)")
        ratio, idle = float(row.robot_time_ratio), float(row.idle_s)
        if not ratio <= MAX_ROBOT_TIME_RATIO + TOLERANCE:
            misses.append(f"robot time {ratio:.3f} x fixed, {ratio - MAX_ROBOT_TIME_RATIO:.3f} over "
                          f"{MAX_ROBOT_TIME_RATIO:g}" if math.isfinite(ratio) else "no fixed to compare robot time to")
        if not idle <= MAX_IDLE_S + TOLERANCE:
            misses.append(f"idle {idle:.3f} s, {idle - MAX_IDLE_S:.3f} s over {MAX_IDLE_S:g} s")
        not_completed = int(row.not_completed_trials)
        if not_completed > 0:
            misses.append(f"{not_completed} of {int(row.trials)} trials stalled or ran to the time limit (goal 0)")
        goals_met = not misses
        if row.studies < needed:
            misses.append(f"{int(row.studies)} of the {needed} studies needed")
        rows.append({"scene": row.scene, "scheduler": scheduler, "studies": int(row.studies),
                     "studies_needed": needed, "contact_trials": int(row.contact_trials),
                     "contact_rate_ci_high": wilson_interval(int(row.contact_trials), int(row.trials))[1],
                     "under_8cm_paper": int(row.under_8cm_paper),
                     "under_8cm_paper_rate_ci_high": wilson_interval(int(row.under_8cm_paper),
                                                                     int(row.paper_trials))[1],
                     "not_completed_trials": not_completed,
                     "robot_time_ratio": ratio,
                     "ratio_studies": int(getattr(row, "ratio_studies", row.studies)), "idle_s": idle,
                     "goals_met": goals_met, "met": not misses, "shortfall": "; ".join(misses) or "-"})
    return pd.DataFrame(rows, columns=["scene", "scheduler", "studies", "studies_needed", "contact_trials",
                                       "contact_rate_ci_high", "under_8cm_paper", "under_8cm_paper_rate_ci_high",
                                       "not_completed_trials", "robot_time_ratio", "ratio_studies",
                                       "idle_s", "goals_met", "met", "shortfall"])


def _shown(frame: pd.DataFrame) -> pd.DataFrame:
    """Numbers as the Markdown shows them: counts whole, ratios 3 digits, seconds 2 decimals."""
    out = frame.copy().astype(object)
    for column in frame.columns:
        values = frame[column]
        if column.endswith("_ci_high"):
            out[column] = [f"{100 * v:.2f} %" if pd.notna(v) else None for v in values]
        elif column in ("robot_time_ratio",):
            out[column] = [f"{v:.3f}" if pd.notna(v) else None for v in values]
        elif column.endswith("_s"):
            out[column] = [f"{v:.2f}" if pd.notna(v) else None for v in values]
        elif pd.api.types.is_float_dtype(values):
            out[column] = [f"{v:.0f}" if pd.notna(v) else None for v in values]
    return out


def write_tables(root: Path, out: Path) -> str:
    """Read ``root``, write the CSVs and the Markdown into ``out``; the line to print."""
    episodes, scenes, left_out = read_episodes(root)
    table = safety_table(episodes, scenes)
    goals = goals_table(table)
    out.mkdir(parents=True, exist_ok=True)
    table.to_csv(out / "safety_table.csv", index=False)
    goals.to_csv(out / "safety_goals.csv", index=False)
    note = (f"{left_out} {'study' if left_out == 1 else 'studies'} not complete left out. " if left_out else "")
    blocks = [
        Heading("Safety over replicated studies", 1),
        Paragraph(f"From {root}. {note}Counts are trials summed over studies; robot_time_ratio, idle_s and "
                  "protective_stop_s are means over studies of each study's mean (the ratio to fixed's mean in "
                  f"the same study). under_8cm_paper: kinect_min_distance_m < {paper.COLLISION_THRESHOLD_M:g} m "
                  "on participants with no trial of the study excluded for tracking (paper_trials remain); "
                  f"under_8cm_exact: min_distance_m < {paper.COLLISION_THRESHOLD_M:g} m on every trial. "
                  "not_completed_trials: trials that stalled or ran to the time limit. "
                  "'-': not monitored ([safety] mode = \"off\")."),
        Table(_shown(table), "scheduler x scene"),
        Heading(f"Issue 20's goals for {FAST_SAFE}", 2),
        Paragraph(f"0 contact and 0 trials under {paper.COLLISION_THRESHOLD_CM:g} cm on the paper's measure, robot "
                  f"time <= {MAX_ROBOT_TIME_RATIO:g} x fixed, idle <= {MAX_IDLE_S:g} s, in at least "
                  f"{STUDIES_NEEDED[DEFAULT_SCENE]} studies of the default scene and {STUDIES_NEEDED_VARIED} of "
                  "each varied one, and no trial stalled or ran to the time limit (issue 20: no scheduler "
                  "stalls). goals_met: those goals; met: and enough studies. contact_rate_ci_high, "
                  "under_8cm_paper_rate_ci_high: the upper end of the "
                  f"{100 * CONFIDENCE:g} % Wilson interval of the per-trial probability: a higher rate would "
                  "rarely give counts this low."),
        Table(_shown(goals), f"{FAST_SAFE} against the goals, per scene"),
    ]
    (out / "safety_table.md").write_text(to_markdown(blocks))
    write_goals_figure(table, out, MAX_ROBOT_TIME_RATIO, MAX_IDLE_S)
    studies = int(episodes.groupby(["scene", "arm", "replicate"]).ngroups)  # a study: one arm of one replicate
    return (f"wrote safety_table.csv, safety_goals.csv, safety_table.md and safety_goals.png in {out} ({studies} studies"
            + (f", {left_out} not complete left out" if left_out else "") + ")")


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m analysis.safety_table DIR [--out OUT]``; the exit status (2: a folder it cannot read)."""
    parser = OneLineParser(prog="python -m analysis.safety_table", description=__doc__.split("\n\n")[0])
    parser.add_argument("root", metavar="DIR", type=Path, help="a folder written by tools/safety_study.py --out DIR")
    parser.add_argument("--out", type=Path, default=None, help="where to write the tables (default: DIR)")
    args = parser.parse_args(argv)
    lines: list[Any] = []
    status = cli.run(parser.prog, lambda: lines.append(write_tables(args.root, args.out or args.root)))
    if lines:
        print(lines[0])
    return status


if __name__ == "__main__":
    sys.exit(main())
