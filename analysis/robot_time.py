"""Where the robot's time goes: each trial's working time split by what the robot was doing.

From the per-tick log, every tick the robot was still working (``robot_done`` false) counts once
in one of four parts, by whether the scheduler had a box it was heading for or stamping
(``robot_goal_box``; none: going home, retreating from a forbidden row, leaving a hand, waiting)
and whether the tool moved (``tool_speed_mps`` at least the study's ``[metrics]
robot_idle_speed_mps``, the threshold of ``robot_idle_s``). The four add up to the robot's
working time. Where ``[safety]`` ran, the time in a protective stop is given too (it overlaps the
four). So a robot time ratio to ``fixed`` can be read as where the extra seconds went: trips
without a box (home between stamps, evasions, retreats), or standing still.

CLI: ``python -m analysis.robot_time DIR [--out OUT]``, where DIR is a study folder, a replicates
parent or a safety evaluation (``analysis.study_tree``); writes ``robot_time.csv`` (one row per
trial with a per-tick log) and ``robot_time.md`` (means per scheduler, and scene) into OUT
(default DIR). The summaries ``python -m teaming.summaries`` keeps have no per-tick logs.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from analysis import cli
from analysis.document import write_table_and_summary
from analysis.load import ResultsError
from analysis.safety_folder import ordered
from analysis.steps import control_dt_s, metrics_config
from analysis.study_tree import read_trial_logs

PROG = "python -m analysis.robot_time"

PARTS: tuple[str, ...] = ("s_to_box_moving", "s_to_box_still", "s_no_box_moving", "s_no_box_still")
"""The four parts of the robot's working time, s: with or without a goal box, the tool moving or still."""

STOP = "stop"
"""``ssm_state`` of a protective stop (teaming.safety.layer)."""


def time_parts(log: pd.DataFrame, dt_s: float, robot_still_mps: float) -> dict[str, float]:
    """The robot's working time of one per-tick log in :data:`PARTS` (s, ticks times ``dt_s``), their
    sum ``s_working``, and ``s_protective_stop`` (NaN where the log has no ``ssm_state``)."""
    working = ~log["robot_done"].to_numpy(dtype=bool)
    with_box = pd.to_numeric(log["robot_goal_box"], errors="coerce").notna().to_numpy()
    speed = pd.to_numeric(log["tool_speed_mps"], errors="coerce").to_numpy(dtype=float)
    if np.isnan(speed[working]).any():
        raise ResultsError("tool_speed_mps has no value at some tick the robot was working")
    moving = speed >= robot_still_mps
    parts = {
        "s_to_box_moving": working & with_box & moving, "s_to_box_still": working & with_box & ~moving,
        "s_no_box_moving": working & ~with_box & moving, "s_no_box_still": working & ~with_box & ~moving,
    }
    row = {name: float(np.count_nonzero(ticks) * dt_s) for name, ticks in parts.items()}
    row["s_working"] = float(np.count_nonzero(working) * dt_s)
    stop = (log["ssm_state"].to_numpy() == STOP) & working if "ssm_state" in log.columns else None
    row["s_protective_stop"] = float(np.count_nonzero(stop) * dt_s) if stop is not None else float("nan")
    return row


def _study_thresholds(manifest: dict[str, Any]) -> tuple[dict[str, Any], float]:
    return manifest, metrics_config(manifest).robot_idle_speed_mps


def _trial_parts(log: pd.DataFrame, study: tuple[dict[str, Any], float], trial: Any) -> dict[str, Any]:
    manifest, robot_still_mps = study
    return {"robot_duration_s": float(getattr(trial, "robot_duration_s", float("nan"))),
            **time_parts(log, control_dt_s(manifest, log), robot_still_mps)}


def robot_times(root: Path, progress: bool = True) -> tuple[pd.DataFrame, int]:
    """One row per trial under ``root`` with a per-tick log (scene and replicate where DIR has them,
    participant, scheduler, robot_duration_s, then :func:`time_parts`), and how many had none."""
    columns = ["robot_duration_s", *PARTS, "s_working", "s_protective_stop"]
    return read_trial_logs(root, _trial_parts, columns, prepare=_study_thresholds, progress=progress,
                           need_a_log=True)


def summary(frame: pd.DataFrame) -> pd.DataFrame:
    """Per scheduler (and scene): trials and the mean of robot_duration_s, each part, s_working and
    s_protective_stop over the trials (NaN stops, an unmonitored scheduler, stay NaN)."""
    keys = [k for k in ("scene", "scheduler") if k in frame.columns]
    values = ["robot_duration_s", *PARTS, "s_working", "s_protective_stop"]
    table = (frame.groupby(keys, sort=False)
             .agg(trials=("s_working", "size"), **{name: (name, "mean") for name in values})
             .reset_index())
    return ordered(table)


def write_robot_times(root: Path, out: Path, progress: bool = True) -> str:
    """Read ``root``, write ``robot_time.csv`` and ``.md`` into ``out``; the line to print."""
    frame, missing = robot_times(root, progress)
    lost = f" {missing} trial(s) without a per-tick log left out." if missing else ""
    write_table_and_summary(
        out, "robot_time", frame, "Where the robot's time goes",
        f"From {root}: the robot's working time per trial (ticks before robot_done), split by "
        "whether it had a goal box (to_box: heading for or stamping one; no_box: going home, "
        "retreating, leaving a hand, waiting) and whether the tool moved (at least [metrics] "
        f"robot_idle_speed_mps); means over trials, in s.{lost} s_protective_stop overlaps the "
        "four parts ('-': not monitored). One row per trial in robot_time.csv.",
        summary(frame).round(2), "robot working time by part, mean s per trial")
    return f"wrote robot_time.csv and robot_time.md in {out} ({len(frame)} trial(s)" + (
        f", {missing} without a per-tick log" if missing else "") + ")"


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m analysis.robot_time DIR [--out OUT]``; the exit status (2: a mistake)."""
    return cli.trial_logs_main(PROG, __doc__.split("\n\n")[0],
                               lambda args: write_robot_times(args.root, args.out, not args.no_progress), argv,
                               epilog="Parts: " + ", ".join(PARTS) + " (they add up to s_working).")


if __name__ == "__main__":
    sys.exit(main())
