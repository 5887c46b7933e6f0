"""analysis.robot_time: a trial's working time split four ways (hand-built logs, an oracle and a
property), the protective stop where the monitor ran, and the CLI's files and exit-2 lines."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from results_folders import study

from analysis.load import ResultsError
from analysis.robot_time import PARTS, main, robot_times, summary, time_parts

REPO = Path(__file__).resolve().parents[1]
DT_S = 0.02
STILL_MPS = 0.01


def log_of(goal: list[float], tool_mps: list[float], done: list[bool], ssm: list[str] | None = None) -> pd.DataFrame:
    """A per-tick log (the columns analysis.steps reads) with the robot's goal box, tool speed and done flag."""
    n = len(goal)
    frame = pd.DataFrame({
        "t_s": DT_S * np.arange(1, n + 1), "distance_m": [0.5] * n, "hand_speed_mps": [0.3] * n,
        "human_activity": ["reach"] * n, "human_goal_box": [1.0] * n, "human_tying_box": [math.nan] * n,
        "robot_goal_box": goal, "n_tied": [0] * n, "n_stamped": [0] * n, "human_done": [False] * n,
        "robot_done": done, "tool_speed_mps": tool_mps})
    if ssm is not None:
        frame["ssm_state"] = ssm
    return frame


def test_each_working_tick_counts_once_by_goal_and_motion_and_done_ticks_not_at_all() -> None:
    nan = math.nan
    log = log_of(goal=[0.0, 0.0, nan, nan, 2.0, nan], tool_mps=[0.2, 0.005, 0.3, 0.0, STILL_MPS, 0.4],
                 done=[False] * 5 + [True], ssm=["free", "stop", "stop", "free", "slowed", "stop"])
    row = time_parts(log, DT_S, STILL_MPS)
    assert row["s_to_box_moving"] == pytest.approx(2 * DT_S)  # 0.2 m/s, and exactly the threshold: moving
    assert row["s_to_box_still"] == pytest.approx(DT_S)
    assert row["s_no_box_moving"] == pytest.approx(DT_S) and row["s_no_box_still"] == pytest.approx(DT_S)
    assert row["s_working"] == pytest.approx(5 * DT_S)  # the done tick is in none of them
    assert row["s_protective_stop"] == pytest.approx(2 * DT_S)  # the stop after done is not counted


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.sampled_from([math.nan, 0.0, 3.0]), st.floats(0.0, 0.5), st.booleans()),
                min_size=1, max_size=50))
def test_the_parts_add_up_to_the_working_time(ticks: list[tuple[float, float, bool]]) -> None:
    goal, speed, done = (list(column) for column in zip(*ticks))
    row = time_parts(log_of(goal, speed, done), DT_S, STILL_MPS)
    assert sum(row[p] for p in PARTS) == pytest.approx(row["s_working"])
    assert row["s_working"] == pytest.approx(DT_S * done.count(False))
    assert math.isnan(row["s_protective_stop"])  # no monitor in the log


def test_a_working_tick_without_a_tool_speed_is_an_error_naming_the_column() -> None:
    with pytest.raises(ResultsError, match="tool_speed_mps"):
        time_parts(log_of([0.0, 0.0], [0.1, math.nan], [False, False]), DT_S, STILL_MPS)


def _study(folder: Path, trials: dict[str, pd.DataFrame | None]) -> Path:
    """A results folder: ``trials`` maps '<participant>-<condition>' to its per-tick log (None: not kept)."""
    return study(folder, trials, {"episode": {"control_hz": 1 / DT_S}, "metrics": {"robot_idle_speed_mps": STILL_MPS}},
                 episode={"robot_duration_s": 1.0})


def test_a_study_reads_its_logged_trials_and_the_summary_averages_them(tmp_path: Path) -> None:
    folder = _study(tmp_path / "study", {"0-policy": log_of([0.0, 0.0], [0.2, 0.2], [False, False]),
                                         "1-policy": log_of([math.nan, 0.0], [0.2, 0.2], [False, False]),
                                         "0-fixed": None})
    frame, missing = robot_times(folder, progress=False)
    assert missing == 1 and frame["robot_duration_s"].tolist() == [1.0, 1.0]
    row = summary(frame).to_dict("records")[0]
    assert row["trials"] == 2 and row["s_to_box_moving"] == pytest.approx(1.5 * DT_S)
    assert row["s_no_box_moving"] == pytest.approx(0.5 * DT_S)


def test_the_cli_writes_both_files_and_refuses_a_folder_without_logs(tmp_path: Path, capsys) -> None:
    folder = _study(tmp_path / "study", {"0-policy": log_of([0.0], [0.2], [False])})
    assert main([str(folder), "--out", str(tmp_path / "out"), "--no-progress"]) == 0
    assert "1 trial(s)" in capsys.readouterr().out
    assert "s_no_box_still" in (tmp_path / "out" / "robot_time.md").read_text()
    (folder / "steps" / "0-policy.csv.gz").unlink()
    result = subprocess.run([sys.executable, "-m", "analysis.robot_time", str(folder)],
                            capture_output=True, text=True, timeout=300, cwd=REPO)
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 2 and len(lines) == 1 and "per-tick log" in lines[0], result.stderr
