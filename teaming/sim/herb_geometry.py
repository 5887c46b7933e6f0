"""HERB's geometry: the WAM's DH table, joint names and limits, the hand and stamp, home.

The right arm holds the stamp (the marker of the paper's gift-wrapping experiment,
section "Human-Robot Teaming Experiment"); its control point is the stamp tip. The
left arm holds nothing; its control point is its palm centre. The numbers below
(FACTS.md: the WAM's standard DH table, joint limits, masses, HERB's shoulder
positions and velocity limits) are the one source that ``tools/make_urdf.py`` writes
``urdf/herb.urdf`` from; the tests check the URDF against an independent DH model.
``RobotConfig`` holds the limits and gains of the arms' velocity control.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from teaming.schema import Range, check_fields, param

Side = Literal["right", "left"]
SIDES: tuple[Side, Side] = ("right", "left")

# --- names in urdf/herb.urdf (tools/make_urdf.py writes them from here) ------------------------

BASE_LINK = "herb_base"
ARM_LINKS = ("wam_base",) + tuple(f"wam_link{i}" for i in range(1, 8))  # each prefixed "right_"/"left_"
HAND_LINKS = ("hand_palm", "finger_1", "finger_2", "finger_3")
STAMP_LINK = "right_stamp"
TOOL_LINKS = {"right": "right_stamp_tip", "left": "left_palm_centre"}


def arm_joint_names(side: Side) -> tuple[str, ...]:
    """The names of ``side``'s seven arm joints, J1..J7 (e.g. ``"right_j1"``)."""
    return tuple(f"{side}_j{i}" for i in range(1, 8))


# --- geometry (FACTS.md) -----------------------------------------------------------------------

WAM_DH = np.array([  # standard DH per joint: a (m), alpha (rad), d (m); Barrett manual D1001
    [0.0, -np.pi / 2, 0.0],
    [0.0, np.pi / 2, 0.0],
    [0.045, -np.pi / 2, 0.55],
    [-0.045, np.pi / 2, 0.0],
    [0.0, -np.pi / 2, 0.30],
    [0.0, np.pi / 2, 0.0],
    [0.0, 0.0, 0.06],
])
WAM_JOINT_LIMITS_RAD = np.array([
    [-2.6, 2.6], [-2.0, 2.0], [-2.8, 2.8], [-0.9, 3.1], [-4.76, 1.24], [-1.6, 1.6], [-3.0, 3.0],
])
HERB_JOINT_SPEED_LIMITS_RAD_S = (0.75, 0.75, 2.0, 2.0, 2.5, 2.5, 2.5)
WAM_LINK_MASSES_KG = (10.77, 3.87, 1.80, 2.40, 0.124, 0.418, 0.069)
WAM_BASE_MASS_KG = 9.97

# Shoulder = origin of DH frame 0 (J1 and J2 axes cross there), world frame.
SHOULDER_POSITIONS_M = {"right": (0.351, -0.191, 0.913), "left": (0.351, 0.216, 0.913)}
# DH frame 0 in the world: z0 (the J1 axis) forward (+x), x0 down, y0 left. Same for both arms.
ARM_BASE_ROTATION = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])

# The hand, in the tool-plate (DH frame 7) frame: z7 is the approach axis out of the palm.
PALM_LENGTH_M = 0.087          # F/T sensor 0.012 + palm to the finger knuckles 0.075
FINGER_LENGTH_M = 0.123        # knuckle to the marker: proximal 0.07 + part of the distal link
MARKER_RADIUS_M = 0.02
MARKER_LENGTH_M = 0.10
MARKER_GRIP_DISTANCE_M = PALM_LENGTH_M + FINGER_LENGTH_M
# The marker is pinched at the finger tips, MARKER_GRIP_DISTANCE_M out from the tool
# plate (0.087 + 0.123: the short end of FACTS.md's 0.21-0.35 m), its axis in the
# hand's y7-z7 plane, tilted MARKER_TILT_RAD from -y7 toward the approach axis z7.
# With the marker pointing down the hand then points 30 deg below the horizontal: the
# tool plate is 0.185 m over the box tops while stamping, the fingers run down from
# there to the grip, and the arm still reaches the default row and a six-box row 0.25 m
# apart. (A marker along z7, the hand pointing straight down, puts the wrist 0.27 m
# above the tip: then the right arm misses the far box (+y) at any row x from 0.8 m;
# across the hand, along -y7, the level palm hovers 0.075 m over the next box; at 45
# deg the six-box row's end box is out of reach.)
MARKER_TILT_RAD = math.pi / 6
MARKER_CENTRE_DROP_M = 0.025   # grip to marker centre, along the marker (it sticks out below the grip)
TOOL_DOWN_AXIS_IN_FLANGE = np.array([0.0, -math.cos(MARKER_TILT_RAD), math.sin(MARKER_TILT_RAD)])
# The control point's link frame in the tool-plate frame, turned (pi/2 - tilt) about x:
# its z is the tool axis (TOOL_DOWN_AXIS_IN_FLANGE), its x the plate's x.
_TURN_RAD = math.pi / 2 - MARKER_TILT_RAD
TOOL_FRAME_IN_FLANGE = np.array([[1.0, 0.0, 0.0], [0.0, math.cos(_TURN_RAD), -math.sin(_TURN_RAD)],
                                 [0.0, math.sin(_TURN_RAD), math.cos(_TURN_RAD)]])
TOOL_FRAME_RPY_RAD = (_TURN_RAD, 0.0, 0.0)
MARKER_GRIP_IN_FLANGE_M = np.array([0.0, 0.0, MARKER_GRIP_DISTANCE_M])
TOOL_OFFSETS_M = {  # control point in the tool-plate frame
    "right": MARKER_GRIP_IN_FLANGE_M + (MARKER_CENTRE_DROP_M + MARKER_LENGTH_M / 2) * TOOL_DOWN_AXIS_IN_FLANGE,
    "left": np.array([0.0, 0.0, PALM_LENGTH_M]),
}
PALM_CENTRE_IN_FLANGE_M = np.array([0.0, 0.0, PALM_LENGTH_M])

# Home: palms at about (0.585, +-0.44, 1.31) m (FACTS.md), tool axis down, elbows out
# to the sides. Found once by ``solve_tool_ik`` (seeded with the posture below); the
# tests check that they still put the palms there.
HOME_JOINT_POSITIONS_RAD = {
    "right": np.array([-0.166869, -1.723946, -0.831046, 2.197561, 0.016557, 0.122849, 1.55417]),
    "left": np.array([-1.140513, -1.601854, -1.120620, 2.005679, -2.272039, -1.197163, -1.932555]),
}
# What velocity control pulls the redundancy toward. The right arm's is its pose with
# the stamp 0.22 m above the middle of the default row, the hand pointing away from
# the shoulder (``wanted_heading_rad``), chosen among IK solutions because from it (and
# home) velocity control covers the default row and a six-box row 0.22 m apart at
# x = 0.90-0.95 with the stamp vertical and every joint at least 0.23 rad inside its
# limits (at x = 0.85 the wrist folds back onto J4's limit). The hand meets each box
# from the robot's side, its tool plate 0.19 m from the marker back toward the shoulder and
# 0.185 m above the box tops. The left arm, idle, keeps its home.
POSTURE_JOINT_POSITIONS_RAD = {
    "right": np.array([-0.058545, -1.436748, 0.325649, 2.318728, -0.046783, -0.370192, 1.619385]),
    "left": HOME_JOINT_POSITIONS_RAD["left"],
}
# The right arm's home and control posture while its hand heading was left free (before
# commit 2a713b1 made the hand hold its heading; ``RobotConfig.hold_stamp_heading = false``
# restores them): elbow up and out, the hand meeting a box pointing roughly along +y, its
# tool plate 0.19 m to the robot's right of the marker. From them velocity control covers
# rows at x = 0.85-0.95 with the stamp within 0.5 deg of vertical (that commit's notes).
FREE_HEADING_JOINT_POSITIONS_RAD = {
    "home": np.array([1.129041, -1.673199, 0.945419, 1.904552, -3.725507, -1.140884, -1.632561]),
    "posture": np.array([0.961773, -0.851042, 0.808384, 1.868704, -3.965689, -0.731979, -1.799711]),
}
# Shoulder-to-wrist-centre distance over the J4 range (DH frame 0 to frame 5), m:
# no joint positions put the wrist outside [WRIST_MIN_REACH_M, WRIST_MAX_REACH_M].
WRIST_MIN_REACH_M = 0.272
WRIST_MAX_REACH_M = 0.855


@dataclass(frozen=True)
class RobotConfig:
    """Limits and gains of the arms' tool velocity control.

    ``joint_speed_limits_rad_s``: per joint, J1..J7 (HERB's, FACTS.md);
    ``joint_acceleration_limit_rad_s2``: every joint (HERB's 2 rad/s^2);
    ``max_tool_speed_mps``: commanded tool speeds are clipped to it;
    ``dls_damping``: damped-least-squares damping (m, rad);
    ``orientation_gain_per_s``: how fast a tilted tool axis is turned back down;
    ``posture_gain_per_s``: null-space pull toward the control posture;
    ``joint_limit_margin_rad``: joints stop this far inside their limits;
    ``drift_gain_per_s``: how fast the joints are pulled back onto the integral of the
    commanded velocities (the velocity motors drift under gravity by ~1e-3 rad/s);
    ``motor_max_torque_n_m``: the joint motors' force bound (high: they must track);
    ``hold_stamp_heading``: velocity control holds the stamp hand's heading over the table
    (``teaming.sim.heading``), from the home and posture above; false leaves the heading
    free, from the right arm's ``FREE_HEADING_JOINT_POSITIONS_RAD``, as before commit
    2a713b1 (a change made after seeing a validation: docs/calibration.md). Tool IK (the
    scene check's reach, ``Arm.solve_ik``) still solves at the held heading either way;
    ``heading_null_space``: what the posture may move while the heading row is only partly
    weighted (``teaming.sim.heading.heading_weight`` below 1, the ramp between home and the
    boxes): ``"held"`` (the default, the controller of every result kept before the safety
    evaluation's fourth run) takes the heading out of the null space at any weight above 0,
    so a row of weight 0.01 takes as much of the posture's freedom as a full one;
    ``"free_in_ramp"`` leaves the heading in the null space until the row's weight is 1, so
    the posture may turn the hand there (``joint_velocity_command``; docs/calibration.md: with
    ``"held"`` a wrist wound onto J6 and J7's limits by a far box did not come back near
    home, and the arm pinned by the boxes on its own side).
    """

    joint_speed_limits_rad_s: tuple[float, ...] = param(HERB_JOINT_SPEED_LIMITS_RAD_S, Range(0, math.inf, "rad/s", "a speed", open_low=True))
    joint_acceleration_limit_rad_s2: float = param(2.0, Range(0, math.inf, "rad/s^2", "an acceleration", open_low=True))
    max_tool_speed_mps: float = param(0.5, Range(0, math.inf, "m/s", "a speed", open_low=True))
    dls_damping: float = param(0.02, Range(0, 1, what="a damping", open_low=True, open_high=True))
    orientation_gain_per_s: float = param(5.0, Range(0, math.inf, "1/s", "a gain", open_low=True))
    posture_gain_per_s: float = param(0.3, Range(0, math.inf, "1/s", "a gain"))
    joint_limit_margin_rad: float = param(0.05, Range(0, 0.3, "rad", "a margin"))
    drift_gain_per_s: float = param(5.0, Range(0, math.inf, "1/s", "a gain"))
    motor_max_torque_n_m: float = param(500.0, Range(0, math.inf, "N m", "a torque", open_low=True))
    hold_stamp_heading: bool = True
    heading_null_space: Literal["held", "free_in_ramp"] = "held"

    def __post_init__(self) -> None:
        check_fields(self)
        speeds = tuple(self.joint_speed_limits_rad_s)
        if len(speeds) != 7:
            raise ValueError(f"{type(self).__name__}.joint_speed_limits_rad_s = {list(speeds)}: "
                             "expected 7 speeds > 0 rad/s (J1..J7)")
        object.__setattr__(self, "joint_speed_limits_rad_s", tuple(float(s) for s in speeds))


def home_joint_positions_rad(side: Side, config: RobotConfig) -> NDArray[np.float64]:
    """``side``'s home joint positions (7,) rad under ``config`` (a copy)."""
    if side == "right" and not config.hold_stamp_heading:
        return FREE_HEADING_JOINT_POSITIONS_RAD["home"].copy()
    return HOME_JOINT_POSITIONS_RAD[side].copy()


def posture_joint_positions_rad(side: Side, config: RobotConfig) -> NDArray[np.float64]:
    """``side``'s control posture (7,) rad under ``config``, what velocity control pulls the
    redundancy toward (a copy)."""
    if side == "right" and not config.hold_stamp_heading:
        return FREE_HEADING_JOINT_POSITIONS_RAD["posture"].copy()
    return POSTURE_JOINT_POSITIONS_RAD[side].copy()
