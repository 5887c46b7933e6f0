"""teaming.view and its helpers: frames, videos read back, the overlay, pacing, and the CLI's
one-line errors. The GUI itself is checked by hand under Xvfb (docs/seeing.md); these tests
need no display and use one PyBullet DIRECT client each."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import imageio.v3 as iio
import numpy as np
import pybullet
import pytest
from hypothesis import given
from hypothesis import strategies as st

from teaming.viewing.overlay import (
    COLLISION_COLOUR,
    SAFE_COLOUR,
    OverlayState,
    annotate_frame,
    caption,
    rgb255,
    sphere_wireframe,
)
from teaming.sim.render import CAMERA_PRESETS, Camera, CameraPreset
from teaming.viewing.gui import Pacer, display_problem
from teaming.viewing.recorder import Recorder, StopTrial
from teaming.viewing.video import VideoWriter, frames_due

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture
def client():
    """A PyBullet DIRECT client with a red sphere (r 5 cm) at (0.9, 0.1, 0.9)."""
    cid = pybullet.connect(pybullet.DIRECT)
    shape = pybullet.createVisualShape(pybullet.GEOM_SPHERE, radius=0.05, rgbaColor=[1, 0, 0, 1], physicsClientId=cid)
    body = pybullet.createMultiBody(0, -1, shape, [0.9, 0.1, 0.9], physicsClientId=cid)
    yield SimpleNamespace(id=cid, body=body, centre=np.array([0.9, 0.1, 0.9]))
    pybullet.disconnect(cid)


def red_mask(frame: np.ndarray) -> np.ndarray:
    return (frame[:, :, 0] > 150) & (frame[:, :, 1] < 90) & (frame[:, :, 2] < 90)


# --- camera ------------------------------------------------------------------------------------


@pytest.mark.parametrize("preset", sorted(CAMERA_PRESETS))
def test_projection_lands_on_the_rendered_sphere(client, preset: str) -> None:
    camera = Camera(CAMERA_PRESETS[preset], 160, 120)
    frame = camera.render(client.id)
    assert frame.shape == (120, 160, 3) and frame.dtype == np.uint8
    ys, xs = np.nonzero(red_mask(frame))
    assert len(xs) > 3, "the sphere should be in view of every preset"
    (pixel,), in_front = camera.project(client.centre)
    assert in_front[0]
    assert abs(xs.mean() + 0.5 - pixel[0]) < 1.5 and abs(ys.mean() + 0.5 - pixel[1]) < 1.5
    # the sphere's on-screen radius: its disc's area
    assert camera.pixel_radius(client.centre, 0.05) == pytest.approx(math.sqrt(len(xs) / math.pi), rel=0.3)


def test_points_behind_the_camera_are_flagged(client) -> None:
    camera = Camera(CAMERA_PRESETS["side"], 64, 48)
    eye = camera.position_m
    behind = eye + (eye - np.array(CAMERA_PRESETS["side"].target_m))
    _, in_front = camera.project(np.stack([behind, np.array(CAMERA_PRESETS["side"].target_m)]))
    assert in_front.tolist() == [False, True]
    # the target is the image centre
    (centre,), _ = camera.project(np.array(CAMERA_PRESETS["side"].target_m))
    assert centre == pytest.approx([32, 24], abs=1e-4)  # float32 matrices


def test_preset_rejects_bad_values() -> None:
    with pytest.raises(ValueError, match=r"CameraPreset.pitch_deg = 95"):
        CameraPreset(target_m=(0, 0, 0), distance_m=1.0, yaw_deg=0.0, pitch_deg=95.0)
    with pytest.raises(ValueError, match=r"CameraPreset.distance_m = -1"):
        CameraPreset(target_m=(0, 0, 0), distance_m=-1.0, yaw_deg=0.0, pitch_deg=-30.0)


# --- frame schedule ----------------------------------------------------------------------------


@given(st.integers(1, 50), st.integers(1, 400))
def test_one_frame_at_most_per_tick_and_ceil_duration_fps_in_all(fps: int, n_ticks: int) -> None:
    dt = 1.0 / 50.0
    counts = [frames_due((i + 1) * dt, fps) for i in range(n_ticks)]
    steps = np.diff([0, *counts])
    assert set(steps.tolist()) <= {0, 1}
    assert counts[-1] == math.ceil(round(n_ticks * dt * fps, 9))
    # frame j is rendered at the tick during which instant j / fps falls
    for j in range(counts[-1]):
        tick = counts.index(j + 1)
        assert tick * dt - 1e-9 <= j / fps < (tick + 1) * dt + 1e-9


def test_pacer_sleeps_to_the_simulated_time() -> None:
    now = [100.0]
    slept = []

    def sleep(s: float) -> None:
        slept.append(s)
        now[0] += s

    pacer = Pacer(speed=2.0, clock=lambda: now[0], sleep=sleep)
    assert pacer.wait(0.02) == 0.0  # the first tick starts the clock
    now[0] += 0.001  # the tick took 1 ms of work
    assert pacer.wait(0.04) == pytest.approx(0.01 - 0.001)
    now[0] += 0.5  # a slow tick: no sleep, and no catching up afterwards either
    assert pacer.wait(0.06) == 0.0
    assert now[0] == pytest.approx(100.0 + 0.01 + 0.5)


# --- video files -------------------------------------------------------------------------------


def moving_frames(client, camera: Camera, n: int) -> list[np.ndarray]:
    frames = []
    for i in range(n):
        pybullet.resetBasePositionAndOrientation(client.body, [0.9, 0.05 + 0.01 * i, 0.9], [0, 0, 0, 1],
                                                 physicsClientId=client.id)
        frames.append(camera.render(client.id))
    return frames


def count_frames(path: Path) -> tuple[int, tuple[int, int]]:
    """Frames and (height, width) of a video file, read back from the file itself."""
    frames = list(iio.imiter(path))
    return len(frames), frames[0].shape[:2]


@pytest.mark.parametrize("suffix", [".mp4", ".gif"])
def test_video_writer_file_holds_the_frames_written(client, tmp_path: Path, suffix: str) -> None:
    camera = Camera(CAMERA_PRESETS["side"], 160, 120)
    path = tmp_path / f"clip{suffix}"
    writer = VideoWriter(path, 10.0, 160, 120)
    for frame in moving_frames(client, camera, 7):
        writer.append(frame)
    assert writer.close() == path
    assert count_frames(path) == (7, (120, 160))
    assert [p.name for p in tmp_path.iterdir()] == [path.name]  # no temporary file left
    if suffix == ".gif":
        assert iio.immeta(path, index=0)["duration"] == 100  # ms per frame at 10 fps


def test_png_keeps_the_last_frame(client, tmp_path: Path) -> None:
    camera = Camera(CAMERA_PRESETS["side"], 160, 120)
    frames = moving_frames(client, camera, 3)
    writer = VideoWriter(tmp_path / "still.png", 25.0, 160, 120)
    for frame in frames:
        writer.append(frame)
    writer.close()
    assert np.array_equal(iio.imread(tmp_path / "still.png"), frames[-1])


def test_a_failed_recording_leaves_no_file(client, tmp_path: Path) -> None:
    path = tmp_path / "clip.mp4"
    with pytest.raises(RuntimeError):
        with VideoWriter(path, 25.0, 160, 120) as writer:
            writer.append(np.zeros((120, 160, 3), np.uint8))
            raise RuntimeError("trial failed")
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(ValueError, match="expected \\(120, 160, 3\\) uint8"):
        VideoWriter(tmp_path / "x.gif", 25.0, 160, 120).append(np.zeros((10, 10, 3), np.uint8))
    with pytest.raises(ValueError, match="even width and height"):
        VideoWriter(tmp_path / "odd.mp4", 25.0, 161, 120)


# --- the overlay -------------------------------------------------------------------------------


def state(**changes) -> OverlayState:
    base = dict(t_s=1.0, box_top_centres=np.array([[1.0, y, 0.815] for y in (-0.45, -0.15, 0.15, 0.45)]),
                half_footprint_xy_m=np.array([0.06, 0.08]), belief=np.array([0.1, 0.6, 0.2, 0.1]), goal_box=2,
                tied=np.zeros(4, bool), stamped=np.zeros(4, bool), hand_position=np.array([1.3, 0.0, 0.9]),
                distance_m=0.3, threshold_m=0.08)
    base.update(changes)
    return OverlayState(**base)


def ring_colour_counts(frame: np.ndarray, camera: Camera, s: OverlayState) -> tuple[int, int]:
    (centre,), _ = camera.project(s.hand_position)
    r = camera.pixel_radius(s.hand_position, s.threshold_m)
    yy, xx = np.mgrid[: frame.shape[0], : frame.shape[1]]
    near_ring = np.abs(np.hypot(xx + 0.5 - centre[0], yy + 0.5 - centre[1]) - r) < 1.5
    def close_to(colour: str) -> np.ndarray:
        return np.all(np.abs(frame.astype(int) - rgb255(colour)) < 40, axis=2) & near_ring
    return int(close_to(SAFE_COLOUR).sum()), int(close_to(COLLISION_COLOUR).sum())


def test_collision_sphere_turns_red_when_crossed() -> None:
    camera = Camera(CAMERA_PRESETS["side"], 320, 240)
    blank = np.full((240, 320, 3), 255, np.uint8)
    safe = state(distance_m=0.081)
    crossed = state(distance_m=0.079)
    assert not safe.in_collision and crossed.in_collision
    green, red = ring_colour_counts(annotate_frame(blank, safe, camera), camera, safe)
    assert green > 20 and red == 0
    green, red = ring_colour_counts(annotate_frame(blank, crossed, camera), camera, crossed)
    assert red > 20 and green == 0
    assert "COLLISION" in caption(crossed) and "COLLISION" not in caption(safe)


def test_belief_bars_are_as_tall_as_the_belief() -> None:
    s = state()
    for k, value in enumerate(s.belief):
        foot, head = s.bar(k)
        assert head - foot == pytest.approx([0, 0, 0.25 * value])
    assert np.all(np.ptp(np.stack(state(belief=None).bar(1)), axis=0) == 0)  # no belief, no bar
    outline = s.goal_outline()
    assert outline[:, :2].mean(axis=0) == pytest.approx(s.box_top_centres[2, :2])
    assert np.ptp(outline[:, 0]) == pytest.approx(0.12) and np.ptp(outline[:, 1]) == pytest.approx(0.16)
    assert state(goal_box=None).goal_outline() is None


def test_sphere_wireframe_lies_on_the_sphere() -> None:
    centre = np.array([1.0, 2.0, 3.0])
    segments = sphere_wireframe(centre, 0.08, segments=16)
    assert segments.shape == (48, 2, 3)
    assert np.linalg.norm(segments - centre, axis=2) == pytest.approx(np.full((48, 2), 0.08))


# --- the recorder on a scripted tick stream (no trial needed) ------------------------------------


def scripted_ticks(client, n_ticks: int, done_at: int | None = None):
    world = SimpleNamespace(client=client.id, box_top_centres=state().box_top_centres)
    for i in range(n_ticks):
        done = done_at is not None and i >= done_at
        task = SimpleNamespace(done=done, tied=np.zeros(4, bool), stamped=np.zeros(4, bool),
                               half_footprint_xy=np.array([0.06, 0.08]))
        command = SimpleNamespace(belief=np.full(4, 0.25), goal_box=1)
        yield SimpleNamespace(index=i, t_s=(i + 1) * 0.02, world=world, hand_position=np.array([1.3, 0.0, 0.9]),
                              decision=SimpleNamespace(activity="reach"), command=command,
                              distance_m=0.5, task=task)
        if done:
            return


@pytest.mark.parametrize(("fps", "end_s", "expected"), [(25.0, 1.0, 25), (10.0, 0.5, 5), (30.0, 0.7, 21)])
def test_recorder_stops_at_the_end_with_ceil_frames(client, tmp_path: Path, fps: float, end_s: float,
                                                    expected: int) -> None:
    writer = VideoWriter(tmp_path / "r.gif", fps, 64, 48)
    recorder = Recorder(writer, Camera(CAMERA_PRESETS["side"], 64, 48), fps, end_s, 0.02, 0.08)
    seen = 0
    with pytest.raises(StopTrial):
        for tick in scripted_ticks(client, 1000):
            seen += 1
            recorder(tick)
    assert seen == round(end_s / 0.02)
    writer.close()
    assert writer.n_frames == expected == math.ceil(end_s * fps - 1e-9)
    assert count_frames(tmp_path / "r.gif") == (expected, (48, 64))


def test_recorder_ends_with_the_trial(client, tmp_path: Path) -> None:
    writer = VideoWriter(tmp_path / "r.gif", 25.0, 64, 48)
    recorder = Recorder(writer, Camera(CAMERA_PRESETS["side"], 64, 48), 25.0, 10.0, 0.02, 0.08)
    for tick in scripted_ticks(client, 1000, done_at=29):  # the trial ends at 0.6 s
        recorder(tick)
    writer.close()
    assert writer.n_frames == 15
    with pytest.raises(ValueError, match="at most the control rate 50 Hz"):
        Recorder(writer, Camera(CAMERA_PRESETS["side"], 64, 48), 60.0, 1.0, 0.02, 0.08)


# --- no display ----------------------------------------------------------------------------------


def run_view(*args: str, env: dict | None = None) -> subprocess.CompletedProcess:
    base = {"PATH": "/usr/bin:/bin", "PYTHONPATH": str(REPO), "HOME": os.environ.get("HOME", "/tmp")}
    return subprocess.run([sys.executable, "-m", "teaming.view", *args], cwd=REPO, capture_output=True, text=True,
                          timeout=300, env={**base, **(env or {})})


def assert_one_line_error(result: subprocess.CompletedProcess, *words: str) -> None:
    assert result.returncode == 2, (result.stdout, result.stderr)
    assert "Traceback" not in result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    for word in words:
        assert word in lines[0], lines[0]


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the display check is X11's")
def test_gui_without_a_display_exits_2_in_one_line() -> None:
    result = run_view("--participant", "0", "--condition", "policy")  # no DISPLAY in the environment
    assert_one_line_error(result, "no display", "DISPLAY is not set", "xvfb-run")


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the display check is X11's")
def test_display_problem_detects_a_display_nobody_serves() -> None:
    assert "DISPLAY is not set" in display_problem({})
    problem = display_problem({"DISPLAY": ":987"})
    assert problem is not None and ("cannot open the X display" in problem or "libX11" in problem)


# --- the GUI overlay's bookkeeping, against a recording stand-in for pybullet's debug calls ------


class DebugCalls:
    """Records addUserDebugLine / addUserDebugText calls and hands out item ids like the GUI."""

    def __init__(self):
        self.next_id = 0
        self.lines: dict[int, tuple] = {}
        self.texts: dict[int, str] = {}
        self.created = 0
        self.text_calls = 0
        self.line_calls = 0

    def _id(self, replace: int) -> int:
        if replace >= 0:
            return replace
        self.created += 1
        self.next_id += 1
        return self.next_id

    def addUserDebugLine(self, start, end, colour, lineWidth, replaceItemUniqueId, physicsClientId, **parent):
        self.line_calls += 1
        item = self._id(replaceItemUniqueId)
        self.lines[item] = (tuple(start), tuple(end), tuple(colour))
        return item

    def addUserDebugText(self, text, position, colour, textSize, replaceItemUniqueId, physicsClientId):
        self.text_calls += 1
        item = self._id(replaceItemUniqueId)
        self.texts[item] = text
        return item


def test_gui_overlay_reuses_its_items_and_rations_text_updates(monkeypatch) -> None:
    import teaming.viewing.overlay as overlay

    calls = DebugCalls()
    monkeypatch.setattr(overlay, "pybullet", calls)
    gui = overlay.GuiOverlay(client=0, title="participant 0, policy", text_every=2)
    gui.update(state(t_s=0.02))
    n_lines = len(calls.lines)
    assert n_lines == 4 * 2 + 4 + 3 * overlay.GuiOverlay.SPHERE_SEGMENTS  # tracks, bars, goal, sphere
    assert calls.text_calls == 1  # one text, the others wait
    per_update, line_calls = [], []
    for i in range(40):
        before, lines_before = calls.text_calls, calls.line_calls
        gui.update(state(t_s=0.02 * (i + 2), distance_m=0.05, hand_position=np.array([1.3, 0.001 * i, 0.9])))
        per_update.append(calls.text_calls - before)
        line_calls.append(calls.line_calls - lines_before)
    assert len(calls.lines) == n_lines and calls.created == gui.n_items  # replaced in place, none leaked
    assert per_update[:18] == [0, 1] * 9 and max(per_update) == 1  # one text every second update
    # 10 texts (4 beliefs, 4 box labels, title, caption) once, then the caption when t passes 0.5 s
    assert calls.text_calls == 11
    # only the sphere moves (1 mm a tick): it alone is redrawn, its colour changed on the first
    assert set(line_calls) == {3 * overlay.GuiOverlay.SPHERE_SEGMENTS}
    gui.flush_all()
    texts = set(calls.texts.values())
    assert {"10%", "60%", "20%", "participant 0, policy"} <= texts and "box 0" in texts
    sphere = [line for key, item in gui._lines.items() if key[0] == "sphere" for line in [calls.lines[item]]]
    assert all(colour == overlay.rgb(COLLISION_COLOUR) for _, _, colour in sphere)
    gui.update(state(distance_m=0.2, goal_box=None))
    sphere = [calls.lines[item] for key, item in gui._lines.items() if key[0] == "sphere"]
    assert all(colour == overlay.rgb(SAFE_COLOUR) for _, _, colour in sphere)
    goal = [calls.lines[item] for key, item in gui._lines.items() if key[0] == "goal"]
    assert all(start == end for start, end, _ in goal)  # no goal: the outline collapses


# --- the command line on the real trial ----------------------------------------------------------


def record_args(path: Path, *extra: str) -> list[str]:
    return ["--participant", "0", "--condition", "policy", "--record", str(path), "--width", "160",
            "--height", "120", *extra]


@pytest.mark.parametrize(("suffix", "fps", "seconds", "expected"), [(".mp4", "10", "1.0", 10), (".gif", "25", "0.6", 15)])
def test_a_short_recording_has_the_frames_and_size_asked_for(tmp_path: Path, capsys, suffix: str, fps: str,
                                                            seconds: str, expected: int) -> None:
    from teaming.view import main

    path = tmp_path / f"trial{suffix}"
    assert main(record_args(path, "--fps", fps, "--max-seconds", seconds)) == 0
    assert count_frames(path) == (expected, (120, 160))
    assert expected == math.ceil(float(seconds) * float(fps))
    out = capsys.readouterr().out
    assert f"{expected} frames of 160 x 120" in out


def test_a_still_is_one_frame_of_the_scene(tmp_path: Path) -> None:
    from teaming.view import main

    path = tmp_path / "scene.png"
    assert main(record_args(path, "--max-seconds", "0.2", "--camera", "top")) == 0
    frame = iio.imread(path)
    assert frame.shape == (120, 160, 3)
    assert len({tuple(p) for p in frame.reshape(-1, 3)[::5]}) > 10  # a scene, not a blank frame


BAD_TOML = "[scene]\nbox_spacing_m = -0.3\n"


@pytest.mark.parametrize(("case", "expected"), [
    ("participant", "expected an index from 0 to 25"),
    ("condition", "did you mean 'policy'"),
    ("config", "box_spacing_m"),
    ("missing_config", "no such experiment file"),
    ("no_folder", "no folder"),
    ("suffix", "unknown video suffix '.avi'"),
    ("odd_size", "even width and height"),
    ("fps", "at most the control rate 50 Hz"),
])
def test_a_users_mistake_exits_2_with_one_line(tmp_path: Path, case: str, expected: str) -> None:
    out = tmp_path / "t.mp4"
    args = record_args(out)
    if case == "participant":
        args[1] = "99"
    elif case == "condition":
        args[3] = "polcy"
    elif case == "config":
        (tmp_path / "bad.toml").write_text(BAD_TOML)
        args = [str(tmp_path / "bad.toml"), *args]
    elif case == "missing_config":
        args = [str(tmp_path / "absent.toml"), *args]
    elif case == "no_folder":
        args[5] = str(tmp_path / "nowhere" / "t.mp4")
    elif case == "suffix":
        args[5] = str(tmp_path / "t.avi")
    elif case == "odd_size":
        args[7] = "161"
    else:
        args += ["--fps", "60"]
    assert_one_line_error(run_view(*args), expected)
    assert not out.exists()


def test_a_missing_video_extra_names_the_install(tmp_path: Path, monkeypatch, capsys) -> None:
    import importlib.util

    import teaming.viewing.video as video
    from teaming.view import main

    real = importlib.util.find_spec
    monkeypatch.setattr(video.importlib.util, "find_spec",
                        lambda name, *a: None if name == "imageio_ffmpeg" else real(name, *a))
    assert main(record_args(tmp_path / "t.mp4")) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and 'pip install ".[video]"' in err[0] and "imageio-ffmpeg" in err[0]


def test_a_sphere_on_the_hand_link_needs_no_redraw_until_its_colour_changes(monkeypatch) -> None:
    import teaming.viewing.overlay as overlay

    calls = DebugCalls()
    monkeypatch.setattr(overlay, "pybullet", calls)
    gui = overlay.GuiOverlay(client=0)
    gui.hand_anchor = (7, 3, np.zeros(3))
    gui.update(state(distance_m=0.3))
    counts = []
    for i, distance in enumerate((0.3, 0.2, 0.05, 0.05, 0.3)):
        before = calls.line_calls
        gui.update(state(distance_m=distance, hand_position=np.array([1.3, 0.01 * i, 0.9])))
        counts.append(calls.line_calls - before)
    n = 3 * overlay.GuiOverlay.SPHERE_SEGMENTS
    assert counts == [0, 0, n, 0, n]  # redrawn when it turns red and when it turns green again


def test_the_sphere_anchor_is_the_hand_point_in_the_links_inertial_frame() -> None:
    from teaming.viewing.overlay import GuiOverlay

    cid = pybullet.connect(pybullet.DIRECT)
    try:
        shape = pybullet.createCollisionShape(pybullet.GEOM_SPHERE, radius=0.02, physicsClientId=cid)
        body = pybullet.createMultiBody(
            1.0, shape, -1, [0.3, 0.2, 1.0], linkMasses=[0.5], linkCollisionShapeIndices=[shape],
            linkVisualShapeIndices=[-1], linkPositions=[[0.2, 0, 0]], linkOrientations=[[0, 0, 0, 1]],
            linkInertialFramePositions=[[0.05, 0.02, -0.01]],
            linkInertialFrameOrientations=[pybullet.getQuaternionFromEuler([0.3, 0.1, 0.5])],
            linkParentIndices=[0], linkJointTypes=[pybullet.JOINT_REVOLUTE], linkJointAxis=[[0, 0, 1]],
            physicsClientId=cid)
        pybullet.resetJointState(body, 0, 0.7, physicsClientId=cid)
        state_ = pybullet.getLinkState(body, 0, computeForwardKinematics=1, physicsClientId=cid)
        hand = np.array(state_[4])  # the hand point: the link frame's origin
        gui = GuiOverlay(client=cid)
        gui.attach_sphere(body, 0, hand)
        _, _, local = gui.hand_anchor
        back, _ = pybullet.multiplyTransforms(state_[0], state_[1], local.tolist(), [0, 0, 0, 1], physicsClientId=cid)
        assert np.allclose(back, hand, atol=1e-9)
        assert np.linalg.norm(local) > 0.01  # the inertial frame really is offset
    finally:
        pybullet.disconnect(cid)


def test_recording_does_not_change_the_trial(tmp_path: Path) -> None:
    from teaming.config import load_experiment
    from teaming.episode import run_trial

    config = load_experiment(None, {"episode": {"time_limit_s": 0.6}})
    plain = run_trial(config, 1, "policy")
    writer = VideoWriter(tmp_path / "r.gif", 25.0, 64, 48)
    recorder = Recorder(writer, Camera(CAMERA_PRESETS["side"], 64, 48), 25.0, 10.0, 0.02, 0.08)
    recorded = run_trial(config, 1, "policy", on_tick=recorder)
    assert writer.n_frames == 15
    assert recorded.log.equals(plain.log)


def test_a_results_folder_gives_the_config(tmp_path: Path) -> None:
    import json

    from teaming.config import experiment_to_dict, load_experiment
    from teaming.view import load_config

    config = load_experiment(None, {"study": {"participants": 2, "seed": 7}})
    (tmp_path / "manifest.json").write_text(json.dumps({"config": experiment_to_dict(config)}))
    assert load_config(tmp_path, None) == config
    assert load_config(tmp_path, 9).study.seed == 9
    result = run_view(str(tmp_path), "-p", "5", "-c", "policy", "--record", str(tmp_path / "t.png"))
    assert_one_line_error(result, "expected an index from 0 to 1")  # the folder's 2 participants


def test_gui_viewer_paces_holds_and_stops(client, monkeypatch) -> None:
    from teaming.viewing.gui import GuiViewer

    calls = DebugCalls()
    for name in ("addUserDebugLine", "addUserDebugText"):
        monkeypatch.setattr(pybullet, name, getattr(calls, name))
    for name in ("configureDebugVisualizer", "resetDebugVisualizerCamera"):
        monkeypatch.setattr(pybullet, name, lambda *a, **k: None)
    now = [0.0]
    slept = []

    def sleep(s: float) -> None:
        slept.append(s)
        now[0] += s

    viewer = GuiViewer(CAMERA_PRESETS["side"], 2.0, end_s=0.5, control_dt_s=0.02, threshold_m=0.08, hold_s=3.0,
                       pacer=Pacer(2.0, clock=lambda: now[0], sleep=sleep))
    ticks = 0
    with pytest.raises(StopTrial):
        for tick in scripted_ticks(client, 1000):
            ticks += 1
            viewer(tick)
    assert ticks == 25
    assert slept[-1] == 3.0 and sum(slept[:-1]) == pytest.approx(24 * 0.01)  # 2x real time, then the hold
    assert viewer.achieved_speed() == pytest.approx(2.0)
    assert calls.created == viewer.overlay.n_items > 0
