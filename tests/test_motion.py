"""The robot's motion planner: minimum-jerk segments, stamping actions, path following."""

from __future__ import annotations

import numpy as np
import pytest

from teaming.schedulers.motion import (
    MotionConfig,
    Trajectory,
    TrajectoryFollower,
    min_jerk_duration_s,
    move_to,
    plan_path,
    stamping_action,
)


def test_min_jerk_segment_peaks_at_its_speed_limit_halfway():
    traj = plan_path(np.array([[0, 0, 1.0], [0.6, 0, 1.0]]), np.array([0.3]))
    T = traj.duration_s
    assert T == pytest.approx(1.875 * 0.6 / 0.3)
    times = np.linspace(0, T, 2001)
    speeds = np.array([np.linalg.norm(traj.sample(t)[1]) for t in times])
    assert speeds.max() == pytest.approx(0.3, rel=1e-4)
    assert times[np.argmax(speeds)] == pytest.approx(T / 2, abs=T / 1000)
    assert speeds[0] == pytest.approx(0.0) and speeds[-1] == pytest.approx(0.0, abs=1e-9)


def test_sampled_velocity_is_the_derivative_of_sampled_position():
    traj = plan_path(np.array([[0, 0, 1.0], [0.3, 0.2, 1.0], [0.3, 0.2, 0.8]]), np.array([0.3, 0.05]))
    for t in np.linspace(0.01, traj.duration_s - 0.01, 37):
        h = 1e-6
        numeric = (traj.sample(t + h)[0] - traj.sample(t - h)[0]) / (2 * h)
        np.testing.assert_allclose(traj.sample(t)[1], numeric, atol=1e-5)


def test_pauses_hold_position():
    traj = plan_path(np.array([[0, 0, 1.0], [0.1, 0, 1.0], [0.2, 0, 1.0]]), np.array([0.1, 0.1]),
                     pauses_s=np.array([0.5, 0.0]))
    first = min_jerk_duration_s(0.1, 0.1)
    p, v = traj.sample(first + 0.25)
    np.testing.assert_allclose(p, [0.1, 0, 1.0])
    np.testing.assert_allclose(v, 0.0)
    assert traj.duration_s == pytest.approx(2 * first + 0.5)


def test_stamping_action_rises_before_travelling_and_touches_the_top():
    config = MotionConfig()
    start = np.array([0.585, -0.44, 1.31])
    approach = np.array([0.9, 0.15, 0.965])
    above = np.array([0.9, 0.15, 0.855])
    touch = np.array([0.9, 0.15, 0.815])
    traj = stamping_action(start, approach, above, touch, start, config)
    ts = np.linspace(0, traj.duration_s, 4000)
    points = np.array([traj.sample(t)[0] for t in ts])
    assert points[:, 2].min() == pytest.approx(0.815)
    # Wherever the tool is below the transit height it is over the target box.
    low = points[:, 2] < approach[2] - 1e-6
    np.testing.assert_allclose(points[low, :2], np.broadcast_to(touch[:2], (low.sum(), 2)), atol=1e-9)
    np.testing.assert_allclose(points[-1], start)


def test_move_to_same_point_is_empty():
    traj = move_to(np.zeros(3), np.zeros(3), MotionConfig())
    assert traj.duration_s == 0.0


def test_follower_corrects_toward_the_path():
    traj = Trajectory(np.array([[0, 0, 1.0], [0, 0, 1.0]]), np.array([1.0]))
    follower = TrajectoryFollower(traj, t0_s=0.0, gain_per_s=5.0)
    v = follower.command(0.5, np.array([0.1, 0, 1.0]))
    np.testing.assert_allclose(v, [-0.5, 0, 0])
    assert not follower.finished(0.5, np.array([0, 0, 1.0]), 0.01)
    assert follower.finished(1.0, np.array([0, 0, 1.005]), 0.01)


@pytest.mark.parametrize("field", ["transit_speed_mps", "approach_speed_mps", "planning_time_s"])
def test_bad_motion_config_names_the_field(field):
    with pytest.raises(ValueError, match=f"MotionConfig.{field}"):
        MotionConfig(**{field: -1.0})
