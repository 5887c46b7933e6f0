"""The float rewrites of per-tick code give the same numbers, to the bit, as the numpy forms they replace.

Each oracle below is the vectorised numpy expression the hot path used before
(or still uses on its general path); hypothesis (derandomised) draws the inputs.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from teaming.inference.cost import DistanceCost
from teaming.inference.predictor import GoalPredictor
from teaming.schedulers.motion import MotionConfig, TrajectoryFollower, stamping_action
from teaming.task import GiftWrapTask

HYPOTHESIS = settings(max_examples=200, derandomize=True, deadline=None)
TOPS = np.array([[0.9, y, 0.815] for y in (-0.45, -0.15, 0.15, 0.45)])
BOX_SIZE_M = (0.16, 0.12, 0.08)
coordinate = st.floats(-1.5, 1.5, allow_nan=False)
points = st.tuples(coordinate, coordinate, coordinate).map(np.array)


@HYPOTHESIS
@given(seed=st.integers(0, 2**32 - 1), n_goals=st.integers(1, 6), step_m=st.floats(1e-3, 0.05),
       delta_m=st.floats(0.01, 0.2), scale=st.floats(0.5, 10.0), near=st.booleans())
def test_predictor_float_path_equals_the_vectorised_one(seed, n_goals, step_m, delta_m, scale, near):
    rng = np.random.default_rng(seed)
    targets = rng.uniform(-1, 1, (n_goals, 3))
    predictor = GoalPredictor(targets, cost=DistanceCost(step_m=step_m, delta_m=delta_m), prediction_scale=scale)
    x = targets[0] + rng.normal(0, 0.03, 3) if near else rng.uniform(-1, 1, 3)
    u = rng.normal(0, 0.01, 3)
    fast = predictor._single_target_log_likelihoods(x, u)
    single, predictor._single_targets = predictor._single_targets, None  # the general path
    try:
        general = predictor._log_likelihoods(x, u)
    finally:
        predictor._single_targets = single
    np.testing.assert_array_equal(fast, general)


def numpy_box_under_tool(task: GiftWrapTask, tool: np.ndarray) -> int | None:
    offset = tool[:2] - task.box_top_centres[:, :2]
    inside = np.all(np.abs(offset) <= task.half_footprint_xy, axis=1)
    low = tool[2] - task.box_top_centres[:, 2] <= task.config.working_height_m
    hits = np.flatnonzero(inside & low)
    return int(hits[0]) if hits.size else None


@HYPOTHESIS
@given(box=st.integers(0, 3), offset=st.tuples(st.floats(-0.1, 0.1), st.floats(-0.1, 0.1), st.floats(-0.05, 0.2)))
def test_box_under_tool_equals_the_numpy_test(box, offset):
    task = GiftWrapTask(TOPS, BOX_SIZE_M, np.array([0.6, -0.35, 1.1]))
    tool = TOPS[box] + np.array(offset)
    assert task.box_under_tool(tool) == numpy_box_under_tool(task, tool)


def numpy_sample(trajectory, t_s: float) -> tuple[np.ndarray, np.ndarray]:
    if t_s >= trajectory.duration_s:
        return trajectory.waypoints[-1].copy(), np.zeros(3)
    t_s = max(t_s, 0.0)
    i = int(np.searchsorted(trajectory.starts_s, t_s, side="right") - 1)
    p0, p1 = trajectory.waypoints[i], trajectory.waypoints[i + 1]
    T = trajectory.durations_s[i]
    if T <= 0.0:
        return p1.copy(), np.zeros(3)
    tau = (t_s - trajectory.starts_s[i]) / T
    s = tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)
    ds = 30.0 * tau**2 * (1.0 - tau) ** 2 / T
    return p0 + s * (p1 - p0), ds * (p1 - p0)


@HYPOTHESIS
@given(box=st.integers(0, 3), start=points, tool=points, t_s=st.floats(-1.0, 30.0))
def test_path_follower_equals_the_numpy_formulas(box, start, tool, t_s):
    top = TOPS[box]
    trajectory = stamping_action(start, top + [0, 0, 0.15], top + [0, 0, 0.04], top.copy(),
                                 np.array([0.6, -0.35, 1.1]), MotionConfig())
    follower = TrajectoryFollower(trajectory, 0.0, 8.0)
    p_ref, v_ref = numpy_sample(trajectory, t_s)
    position, velocity = trajectory.sample(t_s)
    np.testing.assert_array_equal(position, p_ref)
    np.testing.assert_array_equal(velocity, v_ref)
    np.testing.assert_array_equal(follower.command(t_s, tool), v_ref + 8.0 * (p_ref - tool))
