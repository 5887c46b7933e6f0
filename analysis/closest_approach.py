"""Where the near misses happen: each trial's closest approach, read from its per-tick log.

For every trial whose exact hand to end-effector distance (``min_distance_m``) came under a
threshold (the paper's 8 cm by default), the state at the tick of its smallest ``distance_m``:
the time, what the person was doing and for which box, the robot's goal box, the boxes tied and
stamped, the hand's and the tool's speeds, and the monitor's state where ``[safety]`` ran. Then,
per scheduler (and scene, for a safety evaluation), how many of those trials had the person
waiting, waiting at the box the robot was working on, and the tool and the hand still.

CLI: ``python -m analysis.closest_approach DIR [--under-m M] [--out OUT]``, where DIR is a study
folder (``python -m teaming.run``), a replicates parent (``--replicates K``) or a safety evaluation
(``tools/safety_study.py --out DIR``); writes ``closest_approach.csv`` (one row per trial) and
``closest_approach.md`` (the summary) into OUT (default DIR). It needs the per-tick logs
(``steps/``): the summaries ``python -m teaming.summaries`` keeps have none.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from analysis import cli
from analysis.document import write_table_and_summary
from analysis.load import ResultsError, read_manifest
from analysis.safety_folder import ordered
from analysis.steps import metrics_config
from analysis.study_tree import StudyEntry, read_trial_logs, studies_under
from teaming import paper
from teaming.arguments import positive_float

PROG = "python -m analysis.closest_approach"

TICK_COLUMNS: tuple[str, ...] = ("t_s", "distance_m", "human_activity", "human_goal_box", "robot_goal_box",
                                 "n_tied", "n_stamped", "hand_speed_mps", "tool_speed_mps", "ssm_state")
"""The per-tick log columns reported at the closest tick (``tool_speed_mps``, ``ssm_state``: where logged)."""

WAITING = "wait"
"""``human_activity`` of a person waiting for a box the robot holds (teaming.human.participant)."""


def closest_tick(log: pd.DataFrame, robot_still_mps: float) -> dict[str, Any]:
    """The state at the first tick of smallest ``distance_m`` of one trial's per-tick ``log``.

    TICK_COLUMNS (NaN where the log has no such column), then ``waiting_at_robot_box`` (the person
    waiting for the box that is the robot's goal) and ``tool_still`` (the tool slower than
    ``robot_still_mps``, the ``[metrics] robot_idle_speed_mps`` of the study)."""
    distance_m = pd.to_numeric(log["distance_m"], errors="coerce")
    if distance_m.isna().all():
        raise ResultsError("the per-tick log has no distance_m value")
    row = log.loc[distance_m.idxmin()]
    state = {name: row[name] if name in log.columns else math.nan for name in TICK_COLUMNS}
    robot_box, human_box = state["robot_goal_box"], state["human_goal_box"]
    state["waiting_at_robot_box"] = bool(state["human_activity"] == WAITING and pd.notna(robot_box)
                                         and pd.notna(human_box) and float(robot_box) == float(human_box))
    state["tool_still"] = bool(pd.notna(state["tool_speed_mps"]) and state["tool_speed_mps"] < robot_still_mps)
    return state


def _near_misses(under_m: float) -> Callable[[pd.DataFrame, Path], pd.DataFrame]:
    """The trials of a study's episodes with ``min_distance_m`` < ``under_m``."""
    def select(episodes: pd.DataFrame, folder: Path) -> pd.DataFrame:
        if "min_distance_m" not in episodes.columns:
            raise ResultsError(f"{folder}: episodes has no min_distance_m column (expected the columns python -m "
                               "teaming.run writes)")
        return episodes[pd.to_numeric(episodes["min_distance_m"], errors="coerce") < under_m]
    return select


def _robot_still_mps(manifest: dict[str, Any]) -> float:
    """The study's ``[metrics] robot_idle_speed_mps``: a tool slower than this is still."""
    return metrics_config(manifest).robot_idle_speed_mps


def _closest_state(log: pd.DataFrame, robot_still_mps: float, trial: Any) -> dict[str, Any]:
    """A near-miss trial's row: its min_distance_m and contact, then :func:`closest_tick` of its log."""
    return {"min_distance_m": float(trial.min_distance_m), "contact": bool(getattr(trial, "contact", False)),
            **closest_tick(log, robot_still_mps)}


def closest_approaches(root: Path, under_m: float = paper.COLLISION_THRESHOLD_M, progress: bool = True,
                       studies: list[StudyEntry] | None = None) -> tuple[pd.DataFrame, int]:
    """One row per trial under ``root`` whose ``min_distance_m`` is under ``under_m`` (scene and replicate
    where DIR has them, participant, scheduler, min_distance_m, contact, then :func:`closest_tick`), and
    how many such trials had no per-tick log."""
    columns = ["min_distance_m", "contact", *TICK_COLUMNS, "waiting_at_robot_box", "tool_still"]
    return read_trial_logs(root, _closest_state, columns, _near_misses(under_m), _robot_still_mps, progress, studies)


def summary(frame: pd.DataFrame, hand_still_mps: float) -> pd.DataFrame:
    """Per scheduler (and scene): near-miss trials, contacts, the person waiting, waiting at the robot's
    box, the tool still, the hand still (slower than ``hand_still_mps``), and the median time of the tick."""
    keys = [k for k in ("scene", "scheduler") if k in frame.columns]
    if frame.empty:
        return pd.DataFrame(columns=[*keys, "trials"])
    table = (frame.assign(waiting=frame["human_activity"] == WAITING,
                          hand_still=pd.to_numeric(frame["hand_speed_mps"]) < hand_still_mps)
             .groupby(keys, sort=False)
             .agg(trials=("min_distance_m", "size"), contact=("contact", "sum"), waiting=("waiting", "sum"),
                  waiting_at_robot_box=("waiting_at_robot_box", "sum"), tool_still=("tool_still", "sum"),
                  hand_still=("hand_still", "sum"), median_t_s=("t_s", "median"),
                  median_distance_cm=("distance_m", lambda d: 100 * d.median()))
             .reset_index())
    return ordered(table)


def write_closest_approaches(root: Path, out: Path, under_m: float, progress: bool = True) -> str:
    """Read ``root``, write ``closest_approach.csv`` and ``.md`` into ``out``; the line to print."""
    studies = studies_under(root)
    frame, missing = closest_approaches(root, under_m, progress, studies)
    hand_still_mps = metrics_config(read_manifest(studies[0][1])).idle_speed_mps
    table = summary(frame, hand_still_mps).round({"median_t_s": 1, "median_distance_cm": 1})
    lost = f" {missing} near-miss trial(s) without a per-tick log left out." if missing else ""
    write_table_and_summary(
        out, "closest_approach", frame, "Where the near misses happen",
        f"From {root}: every trial whose exact distance (min_distance_m) came under {under_m:g} m, read "
        f"at the tick of its closest approach.{lost} waiting: the person waiting for a box; "
        "waiting_at_robot_box: for the robot's goal box; tool_still: the tool slower than "
        "[metrics] robot_idle_speed_mps; hand_still: the hand slower than [metrics] idle_speed_mps "
        f"({hand_still_mps:g} m/s). One row per trial in closest_approach.csv.",
        table, "near-miss trials at their closest tick")
    return (f"wrote closest_approach.csv and closest_approach.md in {out} ({len(frame)} trial(s) under "
            f"{under_m:g} m" + (f", {missing} without a per-tick log" if missing else "") + ")")


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m analysis.closest_approach DIR [--under-m M] [--out OUT]``; the exit status (2: a mistake)."""
    def add_threshold(parser: argparse.ArgumentParser) -> None:
        parser.add_argument("--under-m", type=positive_float, default=paper.COLLISION_THRESHOLD_M, metavar="M",
                            help="the near-miss threshold on the exact distance, m (default %(default)s, the paper's)")

    return cli.trial_logs_main(PROG, __doc__.split("\n\n")[0], lambda args: write_closest_approaches(
        args.root, args.out, args.under_m, not args.no_progress), argv, add_threshold)


if __name__ == "__main__":
    sys.exit(main())
