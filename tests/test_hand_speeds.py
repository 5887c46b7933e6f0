"""analysis.hand_speeds: a trial's peak hand speed and its time over each mark (hand-built logs, an oracle
and a property), which trials it reads from a study and a safety evaluation, and the CLI's files and
exit-2 lines."""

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

from results_folders import evaluation, study

from analysis.hand_speeds import MARKS_MPS, REACH_PEAK_MPS, hand_peaks, main, summary, trial_peak
from teaming.safety.ssm import ISO13855_REACHING_SPEED_MPS

REPO = Path(__file__).resolve().parents[1]
DT_S = 0.02


def log_of(speeds: list[float], activity: list[str] | None = None) -> pd.DataFrame:
    """A per-tick log (the columns analysis.steps reads) whose hand moves at ``speeds``, tick by tick."""
    n = len(speeds)
    return pd.DataFrame({
        "t_s": DT_S * np.arange(1, n + 1), "distance_m": np.linspace(0.5, 0.2, n), "hand_speed_mps": speeds,
        "human_activity": activity or ["reach"] * n, "human_goal_box": [1.0] * n, "human_tying_box": [math.nan] * n,
        "robot_goal_box": [2.0] * n, "n_tied": [0] * n, "n_stamped": [0] * n, "human_done": [False] * n,
        "robot_done": [False] * n})


def test_the_peak_is_the_first_fastest_tick_and_the_time_over_each_mark_counts_its_ticks() -> None:
    assert REACH_PEAK_MPS < ISO13855_REACHING_SPEED_MPS == 2.0
    log = log_of([0.5, 2.5, 1.5, 2.5, 1.3], activity=["tie", "reach", "reach", "wait", "reach"])
    peak = trial_peak(log, DT_S)
    assert peak["peak_hand_speed_mps"] == 2.5 and peak["human_activity"] == "reach"  # the first of the two
    assert peak["t_s"] == pytest.approx(2 * DT_S) and peak["distance_m"] == pytest.approx(0.425)
    assert peak["s_over_reach_peak"] == pytest.approx(3 * DT_S)  # 2.5, 1.5, 2.5; 1.3 is not over
    assert peak["s_over_iso13855"] == pytest.approx(2 * DT_S)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(0.0, 5.0), min_size=1, max_size=60))
def test_the_peak_is_the_largest_tick_and_each_mark_counts_the_ticks_above_it(speeds: list[float]) -> None:
    peak = trial_peak(log_of(speeds), DT_S)
    assert peak["peak_hand_speed_mps"] == max(speeds)
    assert peak["t_s"] == pytest.approx(DT_S * (1 + speeds.index(max(speeds))))
    for mark, mps in MARKS_MPS.items():  # the oracle: a plain count of the ticks above the mark
        assert peak[f"s_over_{mark}"] == pytest.approx(DT_S * sum(1 for v in speeds if v > mps))


def test_a_log_without_a_speed_is_an_error_naming_the_column() -> None:
    from analysis.load import ResultsError

    with pytest.raises(ResultsError, match="hand_speed_mps"):
        trial_peak(log_of([math.nan, math.nan]), DT_S)


def _study(folder: Path, trials: dict[str, pd.DataFrame | None], status: str = "complete") -> Path:
    """A results folder: ``trials`` maps '<participant>-<condition>' to its per-tick log (None: not kept)."""
    return study(folder, trials, {"episode": {"control_hz": 1 / DT_S}}, status=status,
                 episode={"min_distance_m": 0.3})


def test_a_study_reads_every_logged_trial_and_the_summary_counts_the_marks(tmp_path: Path) -> None:
    folder = _study(tmp_path / "study", {"0-policy": log_of([0.4, 1.0]), "1-policy": log_of([0.4, 2.4]),
                                         "2-policy": log_of([1.5, 0.4]), "0-fixed": None})
    frame, missing = hand_peaks(folder, progress=False)
    assert missing == 1
    assert sorted(frame["participant"]) == [0, 1, 2] and set(frame["scheduler"]) == {"policy"}
    row = summary(frame).to_dict("records")[0]
    assert row["trials"] == 3 and row["median_peak_mps"] == 1.5 and row["max_peak_mps"] == 2.4
    assert row["over_reach_peak"] == 2 and row["over_iso13855"] == 1


def test_the_time_over_a_mark_is_in_control_periods_not_in_the_logs_tick_spacing(tmp_path: Path) -> None:
    log = log_of([0.4, 2.5, 2.5, 0.4]).assign(t_s=lambda f: 2 * f["t_s"])  # ticks 2 control periods apart
    frame, _ = hand_peaks(_study(tmp_path / "study", {"0-policy": log}), progress=False)
    assert frame.iloc[0]["s_over_iso13855"] == pytest.approx(2 * DT_S)  # 2 ticks of 1 / control_hz
    assert frame.iloc[0]["t_s"] == pytest.approx(4 * DT_S)


def test_the_99th_percentile_interpolates_the_trials_peaks_and_scenes_keep_their_order(tmp_path: Path) -> None:
    frame = pd.DataFrame({"scene": ["b"] * 101 + ["a"], "scheduler": ["policy"] * 102,
                          "peak_hand_speed_mps": [*np.linspace(0.0, 1.0, 101), 3.0]})
    table = summary(frame)
    assert table["scene"].tolist() == ["b", "a"]  # as they first appear
    assert table.iloc[0]["p99_peak_mps"] == pytest.approx(0.99) and table.iloc[0]["max_peak_mps"] == 1.0
    assert table.iloc[1][["trials", "over_reach_peak", "over_iso13855"]].tolist() == [1, 1, 1]


def test_an_evaluation_names_scene_replicate_and_the_monitored_arm(tmp_path: Path) -> None:
    root = tmp_path / "eval"
    folders = evaluation(root, {"off": 1, "safe": 2})
    for arm, condition, statuses in (("off", "fixed", ["complete"]), ("safe", "policy_fast", ["complete", "running"])):
        for folder, status in zip(folders[arm], statuses):
            _study(folder, {f"0-{condition}": log_of([0.3, 0.9])}, status)
    frame, _ = hand_peaks(root, progress=False)
    assert frame[["scene", "replicate", "scheduler"]].values.tolist() == [["default", 0, "fixed"],
                                                                         ["default", 0, "policy_fast+ssm"]]


def test_the_cli_writes_both_files(tmp_path: Path, capsys) -> None:
    folder = _study(tmp_path / "study", {"0-policy": log_of([0.3, 2.2])})
    assert main([str(folder), "--out", str(tmp_path / "out"), "--no-progress"]) == 0
    assert "1 trial(s), 1 above 2 m/s" in capsys.readouterr().out
    assert pd.read_csv(tmp_path / "out" / "hand_speeds.csv")["peak_hand_speed_mps"].tolist() == [2.2]
    assert "over_iso13855" in (tmp_path / "out" / "hand_speeds.md").read_text()


@pytest.mark.parametrize(("make", "words"), [
    (lambda p: p, "not a study folder"),
    (lambda p: _study(p / "kept", {"0-policy": None}), "no per-tick logs"),
    (lambda p: _study(p / "lost", {"0-policy": log_of([0.2]), "1-policy": None}).joinpath("steps", "0-policy.csv.gz")
     .unlink() or p / "lost", "none of its 2 trials has a per-tick log"),
])
def test_a_folder_it_cannot_read_exits_2_with_one_line(tmp_path: Path, make, words) -> None:
    result = subprocess.run([sys.executable, "-m", "analysis.hand_speeds", str(make(tmp_path))],
                            capture_output=True, text=True, timeout=300, cwd=REPO)
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.stderr and words in lines[0], result.stderr


def test_help_names_the_folder_and_the_marks() -> None:
    result = subprocess.run([sys.executable, "-m", "analysis.hand_speeds", "--help"],
                            capture_output=True, text=True, timeout=300, cwd=REPO)
    assert result.returncode == 0 and "DIR" in result.stdout and "--no-progress" in result.stdout
    assert "over_reach_peak" in result.stdout and "over_iso13855" in result.stdout
