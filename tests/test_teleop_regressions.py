"""Regression tests of two fixes to the feeding study's policy behaviour (docs/teleop.md, "Fixes").

1. The robot's assistance fades out near a goal's target (the paper: "reduces assistance as
   it approaches the final target pose, letting users adjust the final pose"; the fade
   distances of the authors' code), so a user at full deflection can turn the fork a
   little away from the robot's target instead of being held in a stalemate.
2. The simulated user switches modes only toward an error beyond their own acceptance
   tolerance, so a small error the assistance keeps re-creating does not pull them round
   the three modes again and again.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.spatial.transform import Rotation

from teaming.teleop import AssistConfig, make
from teaming.teleop.interface import FEEDING_MODES
from teaming.teleop.methods import MethodObservation, TeleopTask
from teaming.teleop.operator import OperatorParams, OperatorView, SimulatedOperator
from teaming.teleop.pose import PoseTargets
from teaming.teleop.pose_inference import (ASSIST_FADE_ANGLE_RAD, ASSIST_FADE_DISTANCE_M, TargetView,
                                           pose_assistance)

TARGET_M = np.array([0.9, 0.0, 0.8])


def _one_target() -> PoseTargets:
    return PoseTargets.from_goals([[(TARGET_M, np.eye(3))]])


@settings(max_examples=40, deadline=None)
@given(distance_m=st.floats(0.0005, 0.3), angle_rad=st.floats(0.001, 1.0))
def test_assistance_is_the_unfaded_action_times_the_linear_fade(distance_m: float, angle_rad: float) -> None:
    targets = _one_target()
    rotation = Rotation.from_rotvec([angle_rad, 0.0, 0.0]).as_matrix()
    view = TargetView(targets, TARGET_M + np.array([distance_m, 0.0, 0.0]), rotation)
    faded = pose_assistance(np.ones(1), targets, view.offsets_m, view.turns, 0.1, 0.4)
    plain = pose_assistance(np.ones(1), targets, view.offsets_m, view.turns, 0.1, 0.4,
                            fade_distance_m=0.0, fade_angle_rad=0.0)
    np.testing.assert_allclose(faded[:3], plain[:3] * min(1.0, distance_m / ASSIST_FADE_DISTANCE_M), atol=1e-12)
    np.testing.assert_allclose(faded[3:], plain[3:] * min(1.0, angle_rad / ASSIST_FADE_ANGLE_RAD), atol=1e-12)


def test_the_fade_is_per_goal_so_a_far_goal_still_pulls() -> None:
    targets = PoseTargets.from_goals([[(TARGET_M, np.eye(3))], [(TARGET_M + [0.0, 0.2, 0.0], np.eye(3))]])
    view = TargetView(targets, TARGET_M.copy(), np.eye(3))
    twist = pose_assistance(np.array([0.5, 0.5]), targets, view.offsets_m, view.turns, 0.1, 0.4)
    # At goal 0's target its own part is zero; goal 1, 0.2 m away, pulls at half the top speed.
    assert twist[1] == pytest.approx(0.05)
    assert abs(twist[0]) < 1e-12 and abs(twist[2]) < 1e-12


def test_a_user_at_full_deflection_turns_the_fork_away_from_the_policys_target() -> None:
    """0.1 rad from the (only) target, inside the user's perception error: before the fix
    the policy's turn back (0.4 rad/s, the user's full deflection) cancelled the user's."""
    method = make("policy", AssistConfig())
    method.reset(TeleopTask(_one_target(), 0.02), np.random.default_rng(0))
    rotation = Rotation.from_rotvec([0.1, 0.0, 0.0]).as_matrix()
    user = np.array([0.0, 0.0, 0.0, 0.4, 0.0, 0.0])   # full deflection, turning further away
    command = method.act(MethodObservation(TARGET_M.copy(), rotation, user, False))
    assert command.twist[3] > 0.5 * user[3]


def _operator(tolerance_m: float = 0.007, tolerance_rad: float = 0.12) -> SimulatedOperator:
    params = OperatorParams(reaction_time_s=0.02, slowdown_time_s=0.6, input_noise=0.0, reliance=0.6,
                            correction_gain=1.0, switch_ratio=0.4, perception_error_m=0.0,
                            perception_error_rad=0.0, align_tolerance_m=tolerance_m,
                            align_tolerance_rad=tolerance_rad)
    speeds = np.array([0.1] * 3 + [0.4] * 3)
    return SimulatedOperator(params, _one_target(), 0, speeds, FEEDING_MODES, "hold", 0.02,
                             np.random.default_rng(0))


@pytest.mark.parametrize("roll_fraction", [0.6, 0.9])
def test_an_acceptable_error_in_another_mode_does_not_make_the_user_switch(roll_fraction: float) -> None:
    """In mode (x, y) with x 0.8 of the tolerance off, z 0.8 off and the roll a fraction of
    it off: not aligned (the translation's norm is 1.13 tolerances) and the active mode is
    not finished, while every other mode is within what the user accepts. They keep
    steering x; before the fix the larger roll time-to-go made them switch."""
    operator = _operator()
    offset = np.array([0.8 * 0.007, 0.0, 0.8 * 0.007])
    rotation = Rotation.from_rotvec([roll_fraction * 0.12, 0.0, 0.0]).as_matrix()
    view = OperatorView(TARGET_M + offset, rotation, np.zeros(6), 0, False)
    action = operator.decide(view)
    assert not action.switch and not action.hold
    assert action.axes[0] < 0.0   # steering x back toward the target


def test_an_error_beyond_the_tolerance_in_another_mode_still_makes_the_user_switch() -> None:
    operator = _operator()
    rotation = Rotation.from_rotvec([2.0 * 0.12, 0.0, 0.0]).as_matrix()
    view = OperatorView(TARGET_M + np.array([0.001, 0.0, 0.0]), rotation, np.zeros(6), 0, False)
    assert operator.decide(view).switch


def test_fade_constants_are_the_authors() -> None:
    assert ASSIST_FADE_DISTANCE_M == 0.02 and ASSIST_FADE_ANGLE_RAD == pytest.approx(math.pi / 12)
