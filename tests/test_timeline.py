"""analysis.timeline, .intervals, .steps: interval extraction against brute force, idle shading from the metric's
rule, and the CLI writing a PNG from a tiny results folder (or one error line, status 2)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hypothesis import given
from hypothesis import strategies as st
from PIL import Image

from analysis.intervals import Interval, completion_events, runs, tick_spans, work_intervals
from analysis.steps import control_dt_s, metrics_config
from analysis.timeline import DPI, FIGURE_SIZE_IN, default_output, main, write_timeline
from teaming.metrics import MetricsConfig, idle_flags

REPO = Path(__file__).resolve().parents[1]
DT_S = 0.02

# A scripted trial, phase by phase: (duration_s, activity, person goal box, tying box,
# robot goal box, hand speed m/s, distance m). Box numbers None = none.
SCRIPT = (
    (0.4, "rest", None, None, 2, 0.0, 0.9),
    (1.0, "reach", 0, None, 2, 0.5, 0.6),
    (2.0, "tie", 0, 0, 2, 0.1, 0.4),
    (0.6, "hesitate", None, None, 3, 0.0, 0.3),
    (1.0, "wait", 3, None, 3, 0.0, 0.05),     # waiting, still, the robot over box 3: idle, under 8 cm
    (0.2, "wait", 3, None, None, 0.0, 0.2),   # 0.2 s still: shorter than a bout, not idle
    (0.8, "reach", 3, None, 1, 0.4, 0.5),
    (1.0, "tie", 3, 3, 1, 0.1, 0.5),
)


def scripted_log(n_boxes: int = 4, with_belief: bool = True) -> pd.DataFrame:
    """A per-tick log in the columns of docs/interfaces.md following ``SCRIPT``."""
    rows = []
    t = 0.0
    n_tied = n_stamped = 0
    tick = 0
    for duration_s, activity, goal, tying, robot, speed, distance in SCRIPT:
        n_ticks = int(round(duration_s / DT_S))
        for i in range(n_ticks):
            tick += 1
            t = tick * DT_S
            last = i == n_ticks - 1
            if last and activity == "tie":
                n_tied += 1
            if last and robot is not None and activity in ("tie", "hesitate"):
                n_stamped += 1
            belief = np.full(n_boxes, 1.0 / n_boxes)
            if goal is not None:
                belief = np.full(n_boxes, 0.1 / (n_boxes - 1))
                belief[goal] = 0.9
            row = {"t_s": t, "hand_x": 1.4, "hand_y": 0.0, "hand_z": 0.9, "tracked_x": 1.4,
                   "tracked_y": 0.0, "tracked_z": 0.9, "tracker_state": "tracked", "tool_x": 0.6,
                   "tool_y": 0.0, "tool_z": 1.0, "left_x": 0.5, "left_y": 0.3, "left_z": 0.9,
                   "distance_m": distance, "clearance_m": distance, "hand_speed_mps": speed,
                   "tool_speed_mps": 0.2, "human_activity": activity,
                   "human_goal_box": np.nan if goal is None else float(goal),
                   "human_tying_box": np.nan if tying is None else float(tying),
                   "robot_goal_box": np.nan if robot is None else float(robot)}
            for k in range(n_boxes):
                row[f"belief_{k}"] = belief[k] if with_belief else np.nan
            row.update(n_tied=n_tied, n_stamped=n_stamped, human_done=False, robot_done=False)
            rows.append(row)
    return pd.DataFrame(rows)


def tiny_results(folder: Path, log: pd.DataFrame, key: str = "0-policy", suffix: str = ".csv.gz",
                 metrics: dict | None = None) -> Path:
    """A results folder holding only a manifest and one trial's steps file."""
    (folder / "steps").mkdir(parents=True)
    config = {"metrics": metrics or {"collision_threshold_m": 0.08, "idle_speed_mps": 0.03,
                                     "min_idle_bout_s": 0.3}, "episode": {"control_hz": 50.0}}
    (folder / "manifest.json").write_text(json.dumps({"name": "tiny", "conditions": ["policy"], "config": config}))
    path = folder / "steps" / f"{key}{suffix}"
    if suffix == ".parquet":
        log.to_parquet(path, index=False)
    else:
        log.to_csv(path, index=False, compression="gzip")
    return folder


# --- runs and spans ----------------------------------------------------------------------------


def brute_force_runs(values: list) -> list[tuple]:
    out = []
    i = 0
    while i < len(values):
        j = i
        while j + 1 < len(values) and (values[j + 1] == values[i] or (values[i] != values[i] and values[j + 1] != values[j + 1])):
            j += 1
        if values[i] == values[i]:  # not NaN
            out.append((values[i], i, j + 1))
        i = j + 1
    return out


@given(st.lists(st.sampled_from([0.0, 1.0, 2.0, float("nan")]), max_size=40))
def test_runs_match_brute_force(values: list) -> None:
    got = [(float(v), s, e) for v, s, e in runs(np.array(values, dtype=float))]
    assert got == brute_force_runs(values)


@given(st.lists(st.booleans(), min_size=1, max_size=60))
def test_tick_spans_cover_exactly_the_flagged_ticks(flags: list) -> None:
    t_s = DT_S * np.arange(1, len(flags) + 1)
    spans = tick_spans(np.array(flags), t_s, DT_S)
    covered = [any(start - 1e-9 <= t - DT_S / 2 <= end + 1e-9 for start, end in spans) for t in t_s]
    assert covered == flags
    assert all(later[0] > earlier[1] for earlier, later in zip(spans, spans[1:]))  # separate spans


def test_work_intervals_follow_the_script() -> None:
    log = scripted_log()
    got = work_intervals(log, DT_S)
    robot = [(i.box, round(i.start_s, 6), round(i.end_s, 6)) for i in got if i.kind == "robot"]
    assert robot == [(2, 0.0, 3.4), (3, 3.4, 5.0), (1, 5.2, 7.0)]
    person = [(i.box, i.kind, round(i.start_s, 6), round(i.end_s, 6)) for i in got if i.kind != "robot"]
    assert person == [(0, "heading", 0.4, 1.4), (0, "tying", 1.4, 3.4), (3, "waiting", 4.0, 5.2),
                      (3, "heading", 5.2, 6.0), (3, "tying", 6.0, 7.0)]
    assert all(isinstance(i, Interval) for i in got)


def test_completion_events_name_the_box() -> None:
    log = scripted_log()
    assert completion_events(log, "n_tied", "human_tying_box") == [(pytest.approx(3.4), 0), (pytest.approx(7.0), 3)]
    stamps = completion_events(log, "n_stamped", "robot_goal_box")
    assert [box for _, box in stamps] == [2, 3, 1]


def test_idle_shading_is_the_metrics_rule() -> None:
    log = scripted_log()
    config = MetricsConfig()
    spans = tick_spans(idle_flags(log, config, DT_S), log["t_s"].to_numpy(), DT_S)
    # rest 0.4 s and hesitate+wait 1.6 s are still bouts; the 0.2 s wait joins the bout before it.
    assert [(round(a, 6), round(b, 6)) for a, b in spans] == [(0.0, 0.4), (3.4, 5.2)]


def test_thresholds_come_from_the_manifest() -> None:
    manifest = {"config": {"metrics": {"collision_threshold_m": 0.1, "min_idle_bout_s": 1.0, "unknown": 3},
                           "episode": {"control_hz": 25.0}}}
    config = metrics_config(manifest)
    assert config.collision_threshold_m == 0.1 and config.min_idle_bout_s == 1.0
    assert control_dt_s(manifest, scripted_log()) == pytest.approx(0.04)
    assert control_dt_s({}, scripted_log()) == pytest.approx(DT_S)  # no manifest: the log's spacing


# --- the PNG -----------------------------------------------------------------------------------


@pytest.mark.parametrize("suffix", [".csv.gz", ".parquet"])
def test_writes_a_png_from_a_tiny_results_folder(tmp_path: Path, suffix: str) -> None:
    folder = tiny_results(tmp_path / "results", scripted_log(), suffix=suffix)
    assert main([str(folder), "--participant", "0", "--condition", "policy"]) == 0
    path = default_output(folder, 0, "policy")
    assert path == folder / "figures" / "timeline-0-policy.png"
    with Image.open(path) as image:
        assert image.format == "PNG"
        assert image.size == (int(FIGURE_SIZE_IN[0] * DPI), int(FIGURE_SIZE_IN[1] * DPI))
        pixels = np.asarray(image.convert("RGB")).reshape(-1, 3)
    colours = {tuple(p) for p in pixels[:: 7]}
    assert len(colours) > 20  # something was drawn, not a blank page


def test_fixed_without_belief_and_output_option(tmp_path: Path) -> None:
    folder = tiny_results(tmp_path / "results", scripted_log(with_belief=False), key="3-fixed")
    out = tmp_path / "elsewhere" / "t.png"
    assert write_timeline(folder, 3, "fixed", out) == out
    assert out.is_file() and not (folder / "figures").exists()


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "analysis.timeline", *args], cwd=REPO, capture_output=True,
                          text=True, timeout=120, env={"PATH": "/usr/bin:/bin", "MPLBACKEND": "Agg",
                                                       "PYTHONPATH": str(REPO)})


def test_cli_writes_the_png_and_prints_its_path(tmp_path: Path) -> None:
    folder = tiny_results(tmp_path / "results", scripted_log(), key="1-plan")
    result = run_cli(str(folder), "-p", "1", "-c", "plan")
    assert result.returncode == 0, result.stderr
    assert result.stderr == ""  # nothing, not even the pybullet banner
    assert Path(result.stdout.strip()).resolve() == default_output(folder, 1, "plan").resolve()


@pytest.mark.parametrize("case", ["unknown_trial", "no_folder", "bad_suffix", "missing_column", "bad_participant"])
def test_mistakes_are_one_line_and_status_2(tmp_path: Path, case: str) -> None:
    folder = tiny_results(tmp_path / "results", scripted_log(), key="0-policy")
    args = [str(folder), "-p", "0", "-c", "policy"]
    expect = ""
    if case == "unknown_trial":
        args = [str(folder), "-p", "5", "-c", "policy"]
        expect = "0-policy"  # names the trials that are there
    elif case == "no_folder":
        args[0] = str(tmp_path / "nowhere")
        expect = "no such results folder"
    elif case == "bad_suffix":
        args += ["-o", str(tmp_path / "t.jpg")]
        expect = ".png"
    elif case == "missing_column":
        scripted_log().drop(columns="distance_m").to_csv(folder / "steps" / "0-policy.csv.gz", index=False)
        expect = "distance_m"
    else:
        args = [str(folder), "-p", "-1", "-c", "policy"]
        expect = "participant"
    result = run_cli(*args)
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.stderr, result.stderr
    assert expect in lines[0]


def test_belief_lines_have_the_colours_of_the_boxes_in_the_world() -> None:
    from matplotlib.colors import to_hex
    from matplotlib.figure import Figure

    from analysis.timeline import draw_belief
    from teaming.sim import colours, world

    assert world.BOX_COLOURS is colours.BOX_COLOURS  # the world paints what the one owner says
    log = scripted_log(n_boxes=4)
    ax = Figure().subplots()
    draw_belief(ax, log, 4)
    painted = [colours.hex_colour(world.BOX_COLOURS[k]) for k in range(4)]
    assert [to_hex(line.get_color()) for line in ax.get_lines()] == painted
