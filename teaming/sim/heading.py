"""The stamp hand's heading task: which horizontal direction velocity control and tool IK
hold the right hand at, and how strongly, as a function of where its control point is."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from teaming.sim.herb_geometry import SHOULDER_POSITIONS_M, Side

HEADING_FREE_X_M = 0.70     # the stamp tip is at x = 0.66 m at home, the boxes start at 0.84 m
HEADING_RAMP_M = 0.12


def hand_heading_rad(tool_rotation: NDArray[np.float64]) -> float:
    """The horizontal direction (rad, world yaw from +x) the hand points in: the control
    point frame's second column (its approach axis), which is horizontal while the tool
    axis points down (the hand's z7 axis leans MARKER_TILT_RAD below it)."""
    return math.atan2(tool_rotation[1, 1], tool_rotation[0, 1])


def wanted_heading_rad(side: Side, tool_position_m: ArrayLike) -> float | None:
    """The hand heading (rad) velocity control holds ``side``'s hand at with its control
    point at ``tool_position_m`` (3,), or None where only the tool axis is held.

    The right hand (the stamp) points away from its shoulder, horizontally: reaching out
    over the row it meets each box from the robot's side of the table, its palm and
    fingers behind the marker rather than over the neighbouring boxes (a heading left
    free settles along the row, the hand 0.19 m over the next box's edge: a near miss
    with a person tying that box). The idle left arm holds only the tool axis."""
    if side != "right":
        return None
    shoulder_x, shoulder_y, _ = SHOULDER_POSITIONS_M["right"]
    return math.atan2(float(tool_position_m[1]) - shoulder_y, float(tool_position_m[0]) - shoulder_x)


def heading_weight(side: Side, tool_position_m: ArrayLike) -> float:
    """How strongly (0..1) velocity control holds ``side``'s hand heading with its control
    point at ``tool_position_m`` (3,): not at all on the left arm, nor on the right near
    home (x up to HEADING_FREE_X_M, where the radial heading would swing fast and the
    wrist is near J6's limit), fully from HEADING_FREE_X_M + HEADING_RAMP_M on (over the
    table, short of the boxes), linearly between."""
    if side != "right":
        return 0.0
    return min(max((float(tool_position_m[0]) - HEADING_FREE_X_M) / HEADING_RAMP_M, 0.0), 1.0)


def heading_error_rad(wanted_rad: float, actual_rad: float) -> float:
    """``wanted - actual`` wrapped to [-pi, pi)."""
    return (wanted_rad - actual_rad + math.pi) % (2.0 * math.pi) - math.pi
