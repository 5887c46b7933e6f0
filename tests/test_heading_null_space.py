"""``[robot] heading_null_space``: between home and the boxes the heading row is partly weighted.
``"held"`` takes the hand's heading out of the posture's null space at any weight above 0;
``"free_in_ramp"`` leaves it there until the weight is 1, so a wrist wound onto J6 and J7's
limits by a far box comes back near home instead of pinning the arm by the next box."""

from __future__ import annotations

import numpy as np
import pytest

from teaming.sim.heading import heading_weight
from teaming.sim.herb_geometry import POSTURE_JOINT_POSITIONS_RAD, WAM_JOINT_LIMITS_RAD, RobotConfig
from teaming.sim.world import SceneConfig, World

WOUND_RAD = np.array([0.95, -1.75, 0.79, 2.17, -1.54, 1.46, 2.82])
"""The right arm's joints near home after the far box of a 2-box row 1.26 m wide (a safety-evaluation
trial): J6 and J7 within 0.14 and 0.18 rad of their upper limits, the tool at x = 0.702 m."""


def _held_still(mode: str, start_rad: np.ndarray, seconds: float,
                velocity_mps=(0.0, 0.0, 0.0)) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(joints, tool, tool at the start) after commanding ``velocity_mps`` for ``seconds``."""
    with World(SceneConfig(), RobotConfig(heading_null_space=mode), control_hz=50.0) as lab:
        arm = lab.robot.right
        arm.reset_joints(start_rad)
        start = arm.tool_position()
        for _ in range(int(round(seconds * 50))):
            arm.command_tool_velocity(np.asarray(velocity_mps))
            lab.step_control_period()
        return arm.joint_positions(), arm.tool_position(), start


def test_the_wound_wrist_is_in_the_ramp():
    with World(SceneConfig(), RobotConfig(), control_hz=50.0) as lab:
        lab.robot.right.reset_joints(WOUND_RAD)
        assert 0.0 < heading_weight("right", lab.robot.right.tool_position()) < 0.1


def test_held_leaves_the_wound_wrist_at_its_limit():
    q, _, _ = _held_still("held", WOUND_RAD, 3.0)
    assert q[6] > WAM_JOINT_LIMITS_RAD[6, 1] - 0.1


def test_free_in_ramp_unwinds_the_wrist_and_keeps_the_tool_still():
    q, tool, start = _held_still("free_in_ramp", WOUND_RAD, 3.0)
    assert q[6] < WAM_JOINT_LIMITS_RAD[6, 1] - 0.3
    assert np.linalg.norm(tool - start) < 0.01


@pytest.mark.parametrize("velocity_mps", [(0.0, 0.0, 0.0), (0.0, 0.1, -0.05)])
def test_over_the_boxes_where_the_heading_is_fully_held_both_modes_command_the_same(velocity_mps):
    """At weight 1 (the control posture, the stamp over the middle of the row) nothing differs, to the bit."""
    held = _held_still("held", POSTURE_JOINT_POSITIONS_RAD["right"], 1.0, velocity_mps)
    free = _held_still("free_in_ramp", POSTURE_JOINT_POSITIONS_RAD["right"], 1.0, velocity_mps)
    assert heading_weight("right", held[2]) == 1.0 and heading_weight("right", held[1]) == 1.0
    assert np.array_equal(held[0], free[0])
