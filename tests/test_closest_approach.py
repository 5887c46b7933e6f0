"""analysis.closest_approach: the state at a trial's closest tick (hand-built logs, an oracle), which
trials it reads from a study, a replicates parent and a safety evaluation, and the CLI's exit-2 lines."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from results_folders import evaluation, replicates_parent

from analysis.closest_approach import closest_approaches, closest_tick, main, summary

REPO = Path(__file__).resolve().parents[1]
DT_S = 0.02


def log_of(distances: list[float], *, activity: list[str] | None = None, human_box: list[float] | None = None,
           robot_box: list[float] | None = None, tool_mps: list[float] | None = None,
           hand_mps: list[float] | None = None, ssm: bool = True) -> pd.DataFrame:
    """A per-tick log (the columns analysis.steps reads) with the given columns tick by tick."""
    n = len(distances)
    frame = pd.DataFrame({
        "t_s": DT_S * np.arange(1, n + 1), "distance_m": distances,
        "hand_speed_mps": hand_mps or [0.5] * n, "human_activity": activity or ["reach"] * n,
        "human_goal_box": human_box or [1.0] * n, "human_tying_box": [math.nan] * n,
        "robot_goal_box": robot_box or [2.0] * n, "n_tied": list(range(n)), "n_stamped": [0] * n,
        "human_done": [False] * n, "robot_done": [False] * n, "tool_speed_mps": tool_mps or [0.2] * n})
    if ssm:
        frame["ssm_state"] = ["free"] * (n - 1) + ["stop"]
    return frame


def test_the_closest_tick_is_the_first_smallest_distance_and_says_who_was_where() -> None:
    log = log_of([0.5, 0.05, 0.3, 0.05], activity=["reach", "wait", "reach", "wait"],
                 human_box=[0.0, 2.0, 1.0, 2.0], tool_mps=[0.2, 0.004, 0.2, 0.2], hand_mps=[0.5, 0.01, 0.5, 0.5])
    state = closest_tick(log, robot_still_mps=0.01)
    assert state["t_s"] == pytest.approx(2 * DT_S) and state["distance_m"] == 0.05  # the first of the two
    assert state["human_activity"] == "wait" and state["human_goal_box"] == 2.0 and state["n_tied"] == 1
    assert state["waiting_at_robot_box"] is True and state["tool_still"] is True
    assert state["ssm_state"] == "free"
    # the same tick with the tool at the threshold is moving; waiting for another box is not the robot's
    log.loc[1, ["tool_speed_mps", "human_goal_box"]] = [0.01, 3.0]
    state = closest_tick(log, robot_still_mps=0.01)
    assert state["tool_still"] is False and state["waiting_at_robot_box"] is False


def test_reaching_for_the_robots_box_is_not_waiting_and_an_unlogged_column_is_nan() -> None:
    log = log_of([0.2, 0.04], human_box=[2.0, 2.0], ssm=False).drop(columns="tool_speed_mps")
    state = closest_tick(log, robot_still_mps=0.01)
    assert state["waiting_at_robot_box"] is False  # reaching, not waiting
    assert math.isnan(state["ssm_state"]) and math.isnan(state["tool_speed_mps"]) and state["tool_still"] is False
    log.loc[1, "robot_goal_box"] = math.nan  # the robot with no goal: nobody's box
    log.loc[1, "human_activity"] = "wait"
    assert closest_tick(log, robot_still_mps=0.01)["waiting_at_robot_box"] is False


def _study(folder: Path, trials: dict[str, tuple[float, pd.DataFrame | None]], status: str = "complete") -> Path:
    """A results folder: ``trials`` maps '<participant>-<condition>' to (min_distance_m, its log or None)."""
    folder.mkdir(parents=True)
    if any(log is not None for _, log in trials.values()):
        (folder / "steps").mkdir()
    conditions = sorted({key.split("-", 1)[1] for key in trials})
    (folder / "manifest.json").write_text(json.dumps({
        "status": status, "conditions": conditions,
        "config": {"metrics": {"robot_idle_speed_mps": 0.01, "idle_speed_mps": 0.03}}}))
    rows = []
    for key, (min_m, log) in trials.items():
        participant, condition = key.split("-", 1)
        rows.append({"participant": int(participant), "condition": condition, "min_distance_m": min_m,
                     "contact": min_m < 0.01})
        if log is not None:
            log.to_csv(folder / "steps" / f"{key}.csv.gz", index=False)
    pd.DataFrame(rows).to_csv(folder / "episodes.csv", index=False)
    return folder


def test_a_study_reads_only_its_near_misses_and_counts_those_without_a_log(tmp_path: Path) -> None:
    near = log_of([0.3, 0.05, 0.2], activity=["reach", "wait", "wait"], human_box=[2.0, 2.0, 2.0])
    folder = _study(tmp_path / "study", {
        "0-policy": (0.05, near),
        "1-policy": (0.30, None),   # not a near miss: its log is never asked for
        "0-fixed": (0.005, None),   # a near miss without a log
    })
    frame, missing = closest_approaches(folder, progress=False)
    assert missing == 1
    assert frame[["participant", "scheduler"]].values.tolist() == [[0, "policy"]]
    assert frame.iloc[0]["waiting_at_robot_box"] and frame.iloc[0]["distance_m"] == 0.05
    table = summary(frame, hand_still_mps=0.03)
    assert table.to_dict("records")[0]["trials"] == 1 and table.iloc[0]["waiting_at_robot_box"] == 1
    # a threshold under every trial's distance leaves none
    frame, missing = closest_approaches(folder, under_m=0.004, progress=False)
    assert frame.empty and missing == 0


def test_an_evaluation_names_scene_replicate_and_arm(tmp_path: Path) -> None:
    root = tmp_path / "eval"
    folders = evaluation(root, {"off": 1, "safe": 2})
    for arm, condition, statuses in (("off", "fixed", ["complete"]), ("safe", "policy_fast", ["complete", "running"])):
        for folder, status in zip(folders[arm], statuses):
            _study(folder, {f"0-{condition}": (0.04, log_of([0.2, 0.04]))}, status)
    frame, missing = closest_approaches(root, progress=False)
    assert missing == 0
    assert frame[["scene", "replicate", "scheduler"]].values.tolist() == [["default", 0, "fixed"],
                                                                         ["default", 0, "policy_fast+ssm"]]
    assert summary(frame, 0.03)["scheduler"].tolist() == ["fixed", "policy_fast+ssm"]


def test_a_study_without_near_misses_writes_empty_files(tmp_path: Path, capsys) -> None:
    folder = _study(tmp_path / "study", {"0-policy": (0.30, log_of([0.3, 0.3]))})
    assert main([str(folder), "--no-progress"]) == 0
    assert "0 trial(s) under 0.08 m" in capsys.readouterr().out
    assert pd.read_csv(folder / "closest_approach.csv").empty


def test_the_cli_writes_both_files(tmp_path: Path, capsys) -> None:
    folder = _study(tmp_path / "study", {"0-policy": (0.05, log_of([0.3, 0.05]))})
    assert main([str(folder), "--out", str(tmp_path / "out"), "--no-progress"]) == 0
    assert "1 trial(s) under 0.08 m" in capsys.readouterr().out
    assert len(pd.read_csv(tmp_path / "out" / "closest_approach.csv")) == 1
    assert "waiting_at_robot_box" in (tmp_path / "out" / "closest_approach.md").read_text()


def _run(*args: object) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "analysis.closest_approach", *map(str, args)],
                          capture_output=True, text=True, timeout=300, cwd=REPO)


def _no_distances(p: Path) -> Path:
    return _study(p / "blank", {"0-policy": (0.05, log_of([0.3, 0.05]).assign(distance_m=math.nan))})


def _no_min_distance(p: Path) -> Path:
    folder = _study(p / "old", {"0-policy": (0.05, log_of([0.3, 0.05]))})
    pd.read_csv(folder / "episodes.csv").drop(columns="min_distance_m").to_csv(folder / "episodes.csv", index=False)
    return folder


@pytest.mark.parametrize(("make", "args", "words"), [
    (lambda p: p, [], "not a study folder"),
    (_no_distances, [], "no distance_m value"),
    (_no_min_distance, [], "no min_distance_m column"),
    (lambda p: _study(p / "kept", {"0-policy": (0.05, None)}), [], "no per-tick logs"),
    (lambda p: p, ["--under-m", "-1"], "expected a number > 0"),
])
def test_a_folder_it_cannot_read_or_a_bad_threshold_exits_2_with_one_line(tmp_path: Path, make, args, words) -> None:
    result = _run(make(tmp_path), *args)
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.stderr and words in lines[0], result.stderr


def test_a_replicates_parent_reads_its_complete_studies_by_replicate(tmp_path: Path) -> None:
    parent = tmp_path / "parent"
    for folder, status in zip(replicates_parent(parent, 3), ["complete", "interrupted", "complete"]):
        _study(folder, {"3-plan": (0.06, log_of([0.2, 0.06]))}, status)
    frame, _ = closest_approaches(parent, progress=False)
    assert frame[["replicate", "participant", "scheduler"]].values.tolist() == [[0, 3, "plan"], [2, 3, "plan"]]
