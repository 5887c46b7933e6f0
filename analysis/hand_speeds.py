"""How fast the simulated hands move: each trial's peak hand speed, read from its per-tick log.

A check of the simulated person against people, scene by scene and scheduler by scheduler, on the
true hand's speed (``hand_speed_mps``, not the tracker's). Two marks: FACTS.md's motion-captured
table-top reaches peak at 0.5-1.3 m/s (``REACH_PEAK_MPS``, the upper end), and ISO 13855:2010's
2.0 m/s for a hand within 0.5 m (``teaming.safety.ssm.ISO13855_REACHING_SPEED_MPS``), the approach
speed the speed and separation monitor's ``iso13855`` rule assumes. A hand faster than the first is
faster than the people reaching was calibrated on; faster than the second, faster than the
standard's protective distances allow for.

Per trial: the peak speed, when it came, what the person was doing and for which box, the exact
distance to the robot then, and the time spent above each mark. Per scheduler (and scene): the
trials, the median, 99th percentile and largest peak, and how many trials went above each mark.

CLI: ``python -m analysis.hand_speeds DIR [--out OUT]``, where DIR is a study folder, a replicates
parent or a safety evaluation (``analysis.study_tree``); writes ``hand_speeds.csv`` (one row per
trial with a per-tick log) and ``hand_speeds.md`` into OUT (default DIR). The summaries that
``python -m teaming.summaries`` keeps have no per-tick logs.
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
from analysis.steps import control_dt_s
from analysis.study_tree import read_trial_logs
from teaming.safety.ssm import ISO13855_REACHING_SPEED_MPS

PROG = "python -m analysis.hand_speeds"

REACH_PEAK_MPS = 1.3
"""FACTS.md: 300 motion-captured table-top reaches (median 0.55 m) peaked at 0.5-1.3 m/s; the upper end."""

MARKS_MPS: dict[str, float] = {"reach_peak": REACH_PEAK_MPS, "iso13855": ISO13855_REACHING_SPEED_MPS}
"""The speeds each trial is compared with, by the name its columns carry."""

PEAK_COLUMNS: tuple[str, ...] = ("t_s", "human_activity", "human_goal_box", "distance_m")
"""The per-tick log columns reported at the tick of the peak."""


def trial_peak(log: pd.DataFrame, dt_s: float) -> dict[str, Any]:
    """The peak hand speed of one per-tick log, the state at its (first) tick, and the seconds above
    each of ``MARKS_MPS`` (``s_over_<mark>``: ticks faster than the mark times ``dt_s``)."""
    speed = pd.to_numeric(log["hand_speed_mps"], errors="coerce").to_numpy(dtype=float)
    if not np.isfinite(speed).any():
        raise ResultsError("hand_speed_mps has no finite value")
    at = int(np.nanargmax(speed))
    row: dict[str, Any] = {"peak_hand_speed_mps": float(speed[at])}
    row.update({name: log[name].iloc[at] for name in PEAK_COLUMNS})
    for mark, mps in MARKS_MPS.items():
        row[f"s_over_{mark}"] = float(np.count_nonzero(speed > mps) * dt_s)
    return row


def _trial_peak(log: pd.DataFrame, manifest: dict[str, Any], trial: Any) -> dict[str, Any]:
    """A trial's row: :func:`trial_peak` of its log at the study's control period."""
    return trial_peak(log, control_dt_s(manifest, log))


def hand_peaks(root: Path, progress: bool = True) -> tuple[pd.DataFrame, int]:
    """One row per trial under ``root`` with a per-tick log (scene and replicate where DIR has them,
    participant, scheduler, then :func:`trial_peak`), and how many trials had none."""
    columns = ["peak_hand_speed_mps", *PEAK_COLUMNS, *(f"s_over_{mark}" for mark in MARKS_MPS)]
    return read_trial_logs(root, _trial_peak, columns, progress=progress, need_a_log=True)


def summary(frame: pd.DataFrame) -> pd.DataFrame:
    """Per scheduler (and scene): trials; the median, 99th percentile and largest peak (m/s); and the
    trials whose peak went above each of ``MARKS_MPS`` (``over_<mark>``)."""
    keys = [k for k in ("scene", "scheduler") if k in frame.columns]
    if frame.empty:
        return pd.DataFrame(columns=[*keys, "trials"])
    peak = pd.to_numeric(frame["peak_hand_speed_mps"])
    marked = frame.assign(**{f"over_{mark}": peak > mps for mark, mps in MARKS_MPS.items()})
    table = (marked.groupby(keys, sort=False)
             .agg(trials=("peak_hand_speed_mps", "size"),
                  median_peak_mps=("peak_hand_speed_mps", "median"),
                  p99_peak_mps=("peak_hand_speed_mps", lambda p: float(np.quantile(p, 0.99))),
                  max_peak_mps=("peak_hand_speed_mps", "max"),
                  **{f"over_{mark}": (f"over_{mark}", "sum") for mark in MARKS_MPS})
             .reset_index())
    return ordered(table)


def write_hand_speeds(root: Path, out: Path, progress: bool = True) -> str:
    """Read ``root``, write ``hand_speeds.csv`` and ``.md`` into ``out``; the line to print."""
    frame, missing = hand_peaks(root, progress)
    table = summary(frame).round({"median_peak_mps": 2, "p99_peak_mps": 2, "max_peak_mps": 2})
    lost = f" {missing} trial(s) without a per-tick log left out." if missing else ""
    write_table_and_summary(
        out, "hand_speeds", frame, "How fast the simulated hands move",
        f"From {root}: each trial's peak true hand speed (hand_speed_mps), from its per-tick log.{lost} "
        f"over_reach_peak: trials whose peak is above {REACH_PEAK_MPS:g} m/s, the upper end of the "
        "peaks of motion-captured table-top reaches (FACTS.md); over_iso13855: above "
        f"{ISO13855_REACHING_SPEED_MPS:g} m/s, ISO 13855's approach speed of a hand within 0.5 m, "
        "which the monitor's iso13855 rule assumes. One row per trial in hand_speeds.csv, with the "
        "tick of the peak and the seconds above each mark.",
        table, "peak hand speed per trial")
    over = int((pd.to_numeric(frame["peak_hand_speed_mps"]) > ISO13855_REACHING_SPEED_MPS).sum()) if len(frame) else 0
    return (f"wrote hand_speeds.csv and hand_speeds.md in {out} ({len(frame)} trial(s), {over} above "
            f"{ISO13855_REACHING_SPEED_MPS:g} m/s" + (f", {missing} without a per-tick log" if missing else "") + ")")


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m analysis.hand_speeds DIR [--out OUT]``; the exit status (2: a mistake)."""
    marks = "; ".join(f"over_{mark}: a peak above {mps:g} m/s" for mark, mps in MARKS_MPS.items())
    return cli.trial_logs_main(PROG, __doc__.split("\n\n")[0],
                               lambda args: write_hand_speeds(args.root, args.out, not args.no_progress), argv,
                               epilog=f"Marks: {marks} (FACTS.md's table-top reaches; ISO 13855 within 0.5 m).")


if __name__ == "__main__":
    sys.exit(main())
