"""Minimum-jerk and quintic path math (teaming/human/reach.py) against closed forms and a linear-solve oracle."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from teaming.human.reach import (
    ReachPath,
    StillHand,
    TyingLoops,
    bump,
    minimum_jerk_peak_speed_mps,
    minimum_jerk_position,
    quintic_coefficients,
    quintic_position,
    quintic_state,
)

finite = st.floats(-2.0, 2.0, allow_nan=False, allow_infinity=False)
vector = st.tuples(finite, finite, finite).map(np.array)
durations = st.floats(0.1, 3.0)


def _oracle_coefficients(p0, v0, a0, p1, v1, a1, T):
    """Solve the 6x6 boundary-condition system directly, one axis at a time."""
    rows = []
    for t in (0.0, T):
        rows.append([t**i for i in range(6)])
        rows.append([i * t ** (i - 1) if i >= 1 else 0.0 for i in range(6)])
        rows.append([i * (i - 1) * t ** (i - 2) if i >= 2 else 0.0 for i in range(6)])
    M = np.array(rows)
    rhs = np.stack([p0, v0, a0, p1, v1, a1])
    return np.linalg.solve(M, rhs)


@settings(derandomize=True, max_examples=60, deadline=None)
@given(vector, vector, vector, vector, vector, vector, durations)
def test_quintic_coefficients_match_a_direct_solve(p0, v0, a0, p1, v1, a1, T):
    ours = quintic_coefficients(p0, v0, a0, p1, v1, a1, T)
    np.testing.assert_allclose(ours, _oracle_coefficients(p0, v0, a0, p1, v1, a1, T), rtol=1e-7, atol=1e-7)


@settings(derandomize=True, max_examples=60, deadline=None)
@given(vector, vector, vector, vector, vector, vector, durations)
def test_quintic_meets_its_boundary_conditions(p0, v0, a0, p1, v1, a1, T):
    c = quintic_coefficients(p0, v0, a0, p1, v1, a1, T)
    for t, (p, v, a) in ((0.0, (p0, v0, a0)), (T, (p1, v1, a1))):
        got = quintic_state(c, t)
        for want, have in zip((p, v, a), got):
            np.testing.assert_allclose(have, want, atol=1e-8 * (1 + 1 / T**2))
        np.testing.assert_allclose(quintic_position(c, t), got[0], atol=1e-12)


@settings(derandomize=True, max_examples=40, deadline=None)
@given(vector, vector, durations)
def test_rest_to_rest_quintic_is_the_minimum_jerk_closed_form(start, end, T):
    zero = np.zeros(3)
    c = quintic_coefficients(start, zero, zero, end, zero, zero, T)
    times = np.linspace(0.0, T, 23)
    closed = minimum_jerk_position(start, end, T, times)
    ours = np.array([quintic_position(c, t) for t in times])
    np.testing.assert_allclose(ours, closed, atol=1e-9)


@pytest.mark.parametrize("distance_m, duration_s", [(0.3, 0.9), (0.45, 1.1), (0.6, 1.3), (1.0, 0.5)])
def test_minimum_jerk_peak_speed_is_1_875_d_over_T_at_half_time(distance_m, duration_s):
    zero = np.zeros(3)
    end = np.array([distance_m, 0.0, 0.0])
    c = quintic_coefficients(zero, zero, zero, end, zero, zero, duration_s)
    times = np.linspace(0.0, duration_s, 2001)
    speeds = np.array([np.linalg.norm(quintic_state(c, t)[1]) for t in times])
    assert speeds.max() == pytest.approx(minimum_jerk_peak_speed_mps(distance_m, duration_s), rel=1e-6)
    assert minimum_jerk_peak_speed_mps(distance_m, duration_s) == pytest.approx(1.875 * distance_m / duration_s)
    assert times[speeds.argmax()] == pytest.approx(duration_s / 2, abs=duration_s / 2000)
    # the move takes exactly T: it is still at the target from T on, and not before
    assert quintic_position(c, duration_s) == pytest.approx(end)
    assert np.linalg.norm(quintic_position(c, 0.99 * duration_s) - end) > 0


def test_minimum_jerk_position_clamps_outside_the_move():
    start, end = np.zeros(2), np.array([1.0, 2.0])
    np.testing.assert_allclose(minimum_jerk_position(start, end, 1.0, [-1.0, 0.0, 0.5, 1.0, 3.0]),
                               [start, start, (start + end) / 2, end, end])


@settings(derandomize=True, max_examples=50, deadline=None)
@given(st.floats(0.0, 1.0))
def test_bump_derivatives_match_finite_differences(tau):
    h = 1e-6
    value, slope, curvature = bump(tau)
    if 2 * h < tau < 1 - 2 * h:
        assert slope == pytest.approx((bump(tau + h)[0] - bump(tau - h)[0]) / (2 * h), abs=1e-5)
        assert curvature == pytest.approx((bump(tau + h)[1] - bump(tau - h)[1]) / (2 * h), abs=1e-4)
    assert 0.0 <= value <= 1.0


def test_bump_peaks_at_half_and_vanishes_smoothly_at_both_ends():
    assert bump(0.5)[0] == pytest.approx(1.0)
    for edge in (0.0, 1.0):
        assert bump(edge) == (0.0, 0.0, 0.0)
    for near in (1e-4, 1 - 1e-4):
        value, slope, curvature = bump(near)
        assert abs(value) < 1e-9 and abs(slope) < 1e-5 and abs(curvature) < 0.05


@pytest.mark.parametrize("bad", [0.0, -1.0])
def test_non_positive_durations_are_refused(bad):
    zero = np.zeros(3)
    with pytest.raises(ValueError, match="duration_s"):
        quintic_coefficients(zero, zero, zero, zero, zero, zero, bad)
    with pytest.raises(ValueError, match="duration_s"):
        minimum_jerk_peak_speed_mps(0.3, bad)
    with pytest.raises(ValueError, match="duration_s"):
        minimum_jerk_position(zero, zero, bad, 0.0)


# --- the hand motions built on them ---------------------------------------------------------------


def _finite_difference_check(motion, times):
    h = 1e-5
    for t in times:
        p, v, a = motion.state(t)
        np.testing.assert_allclose(p, motion.position(t), atol=1e-12)
        np.testing.assert_allclose(v, (motion.position(t + h) - motion.position(t - h)) / (2 * h), atol=1e-5)
        np.testing.assert_allclose(a, (motion.state(t + h)[1] - motion.state(t - h)[1]) / (2 * h), atol=1e-4)


def test_reach_path_starts_from_the_given_state_and_comes_to_rest_at_its_end():
    start, velocity, acceleration = np.array([1.3, 0.2, 0.76]), np.array([-0.5, 0.3, 0.1]), np.array([1, -2, 0.5])
    end = np.array([0.94, -0.15, 0.845])
    bow = np.array([0.0, 0.01, 0.03])
    path = ReachPath(2.0, start, velocity, acceleration, end, 1.1, bow)
    for got, want in zip(path.state(2.0), (start, velocity, acceleration)):
        np.testing.assert_allclose(got, want, atol=1e-12)
    for t in (3.1, 3.1 - 1e-9, 5.0):
        p, v, a = path.state(t)
        np.testing.assert_allclose(p, end, atol=1e-7)
        np.testing.assert_allclose(v, 0, atol=1e-6)
    _finite_difference_check(path, np.linspace(2.05, 3.05, 9))
    # the bow adds exactly bump(tau) * bow to the quintic
    plain = ReachPath(2.0, start, velocity, acceleration, end, 1.1)
    np.testing.assert_allclose(path.position(2.55) - plain.position(2.55), bump(0.5)[0] * bow, atol=1e-12)


def test_tying_loops_start_still_and_circle_at_their_radius():
    centre, amplitude, frequency, ramp = np.array([0.94, 0.15, 0.845]), 0.015, 1.5, 0.3
    loops = TyingLoops(1.0, centre, amplitude, frequency, ramp)
    p, v, a = loops.state(1.0)
    np.testing.assert_allclose(p, centre)
    np.testing.assert_allclose(v, 0, atol=1e-12)
    np.testing.assert_allclose(a, 0, atol=1e-12)
    times = np.linspace(1.0 + ramp, 4.0, 200)
    speeds = [np.linalg.norm(loops.state(t)[1]) for t in times]
    np.testing.assert_allclose(speeds, 2 * np.pi * frequency * amplitude, rtol=1e-9)
    radii = [np.linalg.norm(loops.position(t) - (centre + [0, 0, amplitude])) for t in times]
    np.testing.assert_allclose(radii, amplitude, rtol=1e-9)
    _finite_difference_check(loops, np.linspace(1.01, 2.0, 11))


def test_a_still_hand_does_not_move():
    point = np.array([1.0, 2.0, 3.0])
    hand = StillHand(point)
    p, v, a = hand.state(7.0)
    np.testing.assert_array_equal(p, point)
    assert not v.any() and not a.any()
