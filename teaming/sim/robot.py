"""HERB's two WAM-like 7-DOF arms in PyBullet: kinematics, IK and tool velocity control.

The right arm holds the stamp (the marker of the paper's gift-wrapping experiment,
section "Human-Robot Teaming Experiment"); its control point is the stamp tip. The
left arm holds nothing; its control point is its palm centre. The geometry below
(FACTS.md: the WAM's standard DH table, joint limits, masses, HERB's shoulder
positions and velocity limits) is the one source that ``tools/make_urdf.py`` writes
``urdf/herb.urdf`` from; the tests check the URDF against an independent DH model.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import pybullet
from numpy.typing import ArrayLike, NDArray

from teaming.assets import urdf_path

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
# Shoulder-to-wrist-centre distance over the J4 range (DH frame 0 to frame 5), m:
# no joint positions put the wrist outside [WRIST_MIN_REACH_M, WRIST_MAX_REACH_M].
HEADING_FREE_X_M = 0.70     # the stamp tip is at x = 0.66 m at home, the boxes start at 0.84 m
HEADING_RAMP_M = 0.12
_MAX_HEADING_RATE_RAD_S = 1.0   # the hand turns toward its heading no faster than this
_STUCK_RAD_S = 1e-3             # a joint whose velocity bound is below this is held at its limit
_MAX_HELD_JOINTS = 3            # at most this many joints are taken out of the task at once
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
    ``motor_max_torque_n_m``: the joint motors' force bound (high: they must track).
    """

    joint_speed_limits_rad_s: tuple[float, ...] = HERB_JOINT_SPEED_LIMITS_RAD_S
    joint_acceleration_limit_rad_s2: float = 2.0
    max_tool_speed_mps: float = 0.5
    dls_damping: float = 0.02
    orientation_gain_per_s: float = 5.0
    posture_gain_per_s: float = 0.3
    joint_limit_margin_rad: float = 0.05
    drift_gain_per_s: float = 5.0
    motor_max_torque_n_m: float = 500.0

    def __post_init__(self) -> None:
        name = type(self).__name__
        speeds = tuple(self.joint_speed_limits_rad_s)
        if len(speeds) != 7 or not all(np.isfinite(s) and s > 0 for s in speeds):
            raise ValueError(f"{name}.joint_speed_limits_rad_s = {list(speeds)}: "
                             "expected 7 speeds > 0 rad/s (J1..J7)")
        object.__setattr__(self, "joint_speed_limits_rad_s", tuple(float(s) for s in speeds))
        positive = {
            "joint_acceleration_limit_rad_s2": "an acceleration > 0 rad/s^2",
            "max_tool_speed_mps": "a speed > 0 m/s",
            "orientation_gain_per_s": "a gain > 0 1/s",
            "motor_max_torque_n_m": "a torque > 0 N m",
        }
        for field, expected in positive.items():
            value = getattr(self, field)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{name}.{field} = {value}: expected {expected}")
        if not (np.isfinite(self.dls_damping) and 0 < self.dls_damping < 1):
            raise ValueError(f"{name}.dls_damping = {self.dls_damping}: expected a damping in (0, 1)")
        for field in ("posture_gain_per_s", "drift_gain_per_s"):
            value = getattr(self, field)
            if not (np.isfinite(value) and value >= 0):
                raise ValueError(f"{name}.{field} = {value}: expected a gain >= 0 1/s")
        if not (0 <= self.joint_limit_margin_rad <= 0.3):
            raise ValueError(f"{name}.joint_limit_margin_rad = {self.joint_limit_margin_rad}: "
                             "expected a margin in [0, 0.3] rad")


class UnreachableTargetError(ValueError):
    """An IK target the arm cannot reach with its tool axis down inside its joint limits."""


# --- kinematics in numpy (no PyBullet state) ---------------------------------------------------

_MAX_DRIFT_RAD_S = 0.05   # bound on the drift correction: it only ever undoes the motors' creep
_LIMIT_ZONE_RAD = 0.3     # posture_velocity pushes joints out of this zone inside their limits
_LIMIT_PUSH_PER_S = 4.0   # ... at this rate per rad of intrusion


def arm_base_transform(side: Side) -> NDArray[np.float64]:
    """The world pose of ``side``'s DH frame 0 (the shoulder), a (4, 4) homogeneous matrix."""
    transform = np.eye(4)
    transform[:3, :3] = ARM_BASE_ROTATION
    transform[:3, 3] = SHOULDER_POSITIONS_M[side]
    return transform


def wam_frames(side: Side, joint_positions_rad: ArrayLike) -> NDArray[np.float64]:
    """DH frames 0..7 of ``side``'s arm in the world, shape (8, 4, 4); frame 7 is the tool plate."""
    q = np.asarray(joint_positions_rad, dtype=float)
    frames = np.empty((8, 4, 4))
    frames[0] = arm_base_transform(side)
    for i, (a, alpha, d) in enumerate(WAM_DH):
        ct, st, ca, sa = np.cos(q[i]), np.sin(q[i]), np.cos(alpha), np.sin(alpha)
        link = np.array([[ct, -st * ca, st * sa, a * ct],
                         [st, ct * ca, -ct * sa, a * st],
                         [0.0, sa, ca, d],
                         [0.0, 0.0, 0.0, 1.0]])
        frames[i + 1] = frames[i] @ link
    return frames


def tool_pose(side: Side, joint_positions_rad: ArrayLike, point_in_plate_m: ArrayLike | None = None,
              ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(position (3,) m, tool axis (3,) unit)`` of ``side``'s control point, world frame.

    The tool axis is the one velocity control keeps pointing down: the marker's
    direction from grip to tip on the right arm, the same hand axis on the left.
    ``point_in_plate_m`` (3,) replaces the control point (tool-plate frame), e.g. the palm centre.
    """
    position, rotation = tool_frame(side, joint_positions_rad, point_in_plate_m)
    return position, rotation[:, 2]


def tool_frame(side: Side, joint_positions_rad: ArrayLike, point_in_plate_m: ArrayLike | None = None,
               ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(position (3,) m, rotation (3, 3))`` of ``side``'s control point's link frame in the
    world: columns are the plate's x, the approach axis and the tool axis."""
    plate = wam_frames(side, joint_positions_rad)[7]
    point = TOOL_OFFSETS_M[side] if point_in_plate_m is None else np.asarray(point_in_plate_m, dtype=float)
    return plate[:3, 3] + plate[:3, :3] @ point, plate[:3, :3] @ TOOL_FRAME_IN_FLANGE


def tool_jacobian(side: Side, joint_positions_rad: ArrayLike, point_in_plate_m: ArrayLike | None = None,
                  ) -> NDArray[np.float64]:
    """Geometric Jacobian of ``side``'s control point (or ``point_in_plate_m``), shape (6, 7):
    linear rows (m/rad), then angular rows, world frame."""
    frames = wam_frames(side, joint_positions_rad)
    local = TOOL_OFFSETS_M[side] if point_in_plate_m is None else np.asarray(point_in_plate_m, dtype=float)
    point = frames[7, :3, 3] + frames[7, :3, :3] @ local
    axes, origins = frames[:7, :3, 2], frames[:7, :3, 3]
    return np.vstack([np.cross(axes, point - origins).T, axes.T])


def posture_velocity(side: Side, joint_positions_rad: ArrayLike, config: RobotConfig) -> NDArray[np.float64]:
    """The joint velocity (7,) rad/s the arm's redundancy is spent on: drift toward the
    control posture, and out of a zone near each joint limit (where the braking bounds
    would otherwise stop the whole arm)."""
    q = np.asarray(joint_positions_rad, dtype=float)
    lower, upper = _margin_limits_rad(config.joint_limit_margin_rad)
    push = np.maximum(0.0, _LIMIT_ZONE_RAD - (q - lower)) - np.maximum(0.0, _LIMIT_ZONE_RAD - (upper - q))
    return config.posture_gain_per_s * (POSTURE_JOINT_POSITIONS_RAD[side] - q) + _LIMIT_PUSH_PER_S * push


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
    offset = np.asarray(tool_position_m, dtype=float) - np.asarray(SHOULDER_POSITIONS_M["right"])
    return math.atan2(offset[1], offset[0])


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


def stamp_hand_points(tool_position_m: ArrayLike, tool_rotation: NDArray[np.float64]) -> NDArray[np.float64]:
    """Points (4, 3) m along the right hand from the stamp tip (``tool_position_m``, frame
    ``tool_rotation`` (3, 3) as ``Arm.tool_rotation``): the tip, the marker grip, the finger
    knuckles and the tool plate; what a person keeps clear of."""
    tip = np.asarray(tool_position_m, dtype=float)
    grip = tip - (MARKER_CENTRE_DROP_M + MARKER_LENGTH_M / 2) * tool_rotation[:, 2]
    # The hand's approach axis z7, in the control point's frame: (0, cos(tilt), sin(tilt)).
    approach = math.cos(MARKER_TILT_RAD) * tool_rotation[:, 1] + math.sin(MARKER_TILT_RAD) * tool_rotation[:, 2]
    return np.array([tip, grip, grip - FINGER_LENGTH_M * approach, grip - MARKER_GRIP_DISTANCE_M * approach])


def stamp_reach_shortfall_m(tool_target: ArrayLike) -> float:
    """How far (m) a down-pointing stamp tip at ``tool_target`` (3,) lies outside any pose
    of the right arm; > 0 means no joint positions can reach it (a necessary condition:
    joint limits can still forbid a target with a shortfall <= 0).

    With the marker down the hand points MARKER_TILT_RAD below the horizontal, so the
    wrist centre lies ``MARKER_GRIP_DISTANCE_M + d7`` back up the hand from the grip: on a
    horizontal circle around the grip (the hand may point any way), that much times
    sin(tilt) above it; some point of the circle must lie between ``WRIST_MIN_REACH_M``
    and ``WRIST_MAX_REACH_M`` from the shoulder.
    """
    target = np.asarray(tool_target, dtype=float)
    grip = target + np.array([0.0, 0.0, MARKER_CENTRE_DROP_M + MARKER_LENGTH_M / 2])
    back_m = MARKER_GRIP_DISTANCE_M + WAM_DH[6, 2]
    offset = grip - np.asarray(SHOULDER_POSITIONS_M["right"])
    circle_m = back_m * math.cos(MARKER_TILT_RAD)
    rise_m = offset[2] + back_m * math.sin(MARKER_TILT_RAD)
    horizontal = math.hypot(offset[0], offset[1])
    nearest = math.hypot(abs(horizontal - circle_m), rise_m)
    farthest = math.hypot(horizontal + circle_m, rise_m)
    return max(nearest - WRIST_MAX_REACH_M, WRIST_MIN_REACH_M - farthest)


def solve_tool_ik(
    side: Side, target_m: ArrayLike, seed_rad: ArrayLike, *, point_in_plate_m: ArrayLike | None = None,
    margin_rad: float = 0.05, tolerance_m: float = 1e-4, tolerance_rad: float = 1e-3,
    max_iterations: int = 300, damping: float = 0.02,
) -> NDArray[np.float64]:
    """Joint positions (7,) rad putting ``side``'s control point at ``target_m`` (3,) with the
    tool axis down (and the hand at ``wanted_heading_rad``, where the side holds one),
    ``margin_rad`` inside the joint limits, the redundancy kept near ``seed_rad``.

    Damped Newton steps on the task of ``joint_velocity_command`` (position, the tool
    axis's tilt, the hand's heading), joints clipped to their limits after each step.
    Raises UnreachableTargetError if the residual stays above the tolerances.
    """
    target = np.asarray(target_m, dtype=float)
    low, high = WAM_JOINT_LIMITS_RAD[:, 0] + margin_rad, WAM_JOINT_LIMITS_RAD[:, 1] - margin_rad
    seed = np.clip(np.asarray(seed_rad, dtype=float), low, high)
    q = seed.copy()
    heading = wanted_heading_rad(side, target)
    weight = heading_weight(side, target)
    if weight == 0.0:
        heading = None
    rows = 5 if heading is None else 6
    damping_sq = damping * damping * np.eye(rows)
    for _ in range(max_iterations):
        position, rotation = tool_frame(side, q, point_in_plate_m)
        axis = rotation[:, 2]
        error = np.concatenate([target - position, (-axis[1], axis[0])])   # axis x (0, 0, -1), x and y
        if heading is not None:
            error = np.append(error, weight * heading_error_rad(heading, hand_heading_rad(rotation)))
        if np.linalg.norm(error[:3]) < tolerance_m and np.linalg.norm(error[3:]) < tolerance_rad:
            return q
        jacobian = tool_jacobian(side, q, point_in_plate_m)[:rows]
        if heading is not None:
            jacobian[5] *= weight
        pinv = jacobian.T @ np.linalg.solve(jacobian @ jacobian.T + damping_sq, np.eye(rows))
        null = np.eye(7) - np.linalg.pinv(jacobian) @ jacobian  # exact: leaves the task alone
        step = pinv @ error + 0.1 * null @ (seed - q)
        largest = np.max(np.abs(step))
        q = np.clip(q + step * min(1.0, 0.3 / largest) if largest > 0 else q, low, high)
    position, axis = tool_pose(side, q, point_in_plate_m)
    turned = "" if heading is None else f" heading {math.degrees(heading):.1f} deg,"
    raise UnreachableTargetError(
        f"{side} arm: no joint positions put the tool at {np.round(target, 4).tolist()} pointing down,{turned} "
        f"(best: {1000 * np.linalg.norm(target - position):.1f} mm off, "
        f"{np.degrees(np.arccos(np.clip(-axis[2], -1, 1))):.1f} deg tilted)")


# --- velocity control, pure numpy --------------------------------------------------------------


def joint_velocity_bounds(
    q_rad: NDArray[np.float64], lower_rad: NDArray[np.float64], upper_rad: NDArray[np.float64],
    speed_rad_s: NDArray[np.float64], acceleration_rad_s2: float, dt_s: float,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Per-joint ``(low, high)`` velocity bounds (rad/s, each (n,)) for the next period ``dt_s``:
    within the speed limit, and slow enough to brake to a stop (at ``acceleration_rad_s2``,
    one period late) before ``lower_rad``/``upper_rad``. Always ``low <= 0 <= high``.
    """
    step = acceleration_rad_s2 * dt_s
    # Both sides at once, row 0 toward the lower limits, row 1 the upper (one ufunc per step).
    distance = np.maximum(np.stack((q_rad - lower_rad, upper_rad - q_rad)), 0.0)
    brake = np.minimum(np.sqrt(step * step / 4 + 2 * acceleration_rad_s2 * distance) - step / 2,
                       distance / dt_s)
    bounds = np.minimum(speed_rad_s, brake)
    return -bounds[0], bounds[1]


def limit_acceleration(
    task_change_rad_s: NDArray[np.float64], null_change_rad_s: NDArray[np.float64], max_change_rad_s: float,
) -> NDArray[np.float64]:
    """The velocity change (n,) to apply this period, no joint's above ``max_change_rad_s``.

    The part that changes the tool's motion, ``task_change_rad_s`` (n,), comes first and
    is scaled down as a whole if it does not fit (the tool's velocity then turns part way
    toward the new command, keeping its path); the posture part, ``null_change_rad_s`` (n,),
    gets what room is left, scaled the same way.
    """
    # Bounds as scalars (they broadcast): every joint has the same one.
    task = largest_fraction(0.0, task_change_rad_s, -max_change_rad_s, max_change_rad_s)
    if task < 1.0:
        return task_change_rad_s * task
    return task_change_rad_s + null_change_rad_s * largest_fraction(
        task_change_rad_s, null_change_rad_s, -max_change_rad_s, max_change_rad_s)


def damped_inverse_and_null_space(
    jacobian: NDArray[np.float64], damping: float,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(damped least-squares inverse (n, m), null-space projector (n, n))`` of ``jacobian``
    (m, n), from one SVD: the inverse J^T (J J^T + damping^2 I)^-1, and the exact projector
    onto the joint motions that leave the task unchanged (so a posture motion never
    moves the tool)."""
    u, sigma, vt = np.linalg.svd(jacobian, full_matrices=False)
    inverse = (vt.T * (sigma / (sigma * sigma + damping * damping))) @ u.T
    rows = vt[sigma > 1e-9]
    return inverse, _identity(jacobian.shape[1]) - rows.T @ rows


@functools.lru_cache(maxsize=8)
def _identity(n: int) -> NDArray[np.float64]:
    """The (n, n) identity, read-only, made once per size (this runs every control period)."""
    identity = np.eye(n)
    identity.setflags(write=False)
    return identity


@functools.lru_cache(maxsize=8)
def _margin_limits_rad(margin_rad: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(lower, upper)`` joint limits (7,) rad ``margin_rad`` inside the WAM's, read-only, made once."""
    lower = WAM_JOINT_LIMITS_RAD[:, 0] + margin_rad
    upper = WAM_JOINT_LIMITS_RAD[:, 1] - margin_rad
    lower.setflags(write=False)
    upper.setflags(write=False)
    return lower, upper


@functools.lru_cache(maxsize=8)
def _speed_limits_rad_s(speeds: tuple[float, ...]) -> NDArray[np.float64]:
    """``speeds`` as a read-only array, made once per tuple."""
    array = np.asarray(speeds, dtype=float)
    array.setflags(write=False)
    return array


def _clip(x: NDArray[np.float64], low: Any, high: Any) -> NDArray[np.float64]:
    """``np.clip(x, low, high)`` for bounds with ``low <= high`` (two ufuncs: np.clip's wrapper
    costs more than the clipping of seven numbers)."""
    return np.minimum(np.maximum(x, low), high)


def largest_fraction(base: NDArray[np.float64], step: NDArray[np.float64], low: NDArray[np.float64],
                     high: NDArray[np.float64]) -> float:
    """The largest s in [0, 1] with ``low <= base + s * step <= high`` (``step`` (n,), the others
    (n,) or scalars, ``base`` inside the bounds): how much of ``step`` fits, the same fraction
    for every joint."""
    target = base + step
    over, under = target > high, target < low
    if not (over.any() or under.any()):
        return 1.0
    room = np.ones_like(step)
    np.divide(high - base, step, out=room, where=over)
    np.divide(low - base, step, out=room, where=under)
    return min(max(float(room.min()), 0.0), 1.0)


def joint_velocity_command(
    jacobian: NDArray[np.float64], tool_axis: NDArray[np.float64], tool_velocity_mps: NDArray[np.float64],
    q_rad: NDArray[np.float64], previous_rad_s: NDArray[np.float64], reference_rad: NDArray[np.float64],
    posture_rad_s: NDArray[np.float64], config: RobotConfig, dt_s: float,
    heading_error: float | None = None, heading_weight: float = 1.0,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(command, motors)``, joint velocities (7,) rad/s each, for one control period
    ``dt_s`` that move the tool at ``tool_velocity_mps`` (3,) (clipped to
    ``config.max_tool_speed_mps``) while turning ``tool_axis`` (3,) back toward world -z.

    ``jacobian`` (6, 7) is the tool point's (linear rows, then angular, world frame). The
    task has 5 rows, the tool's velocity and the tilt of its axis (rotation about the
    vertical does not tilt it), and a sixth where ``heading_error`` (rad, wanted minus
    actual hand heading) is given: the hand turns about the vertical at the orientation
    gain times it, the row weighted by ``heading_weight`` (0 leaves the heading free, as
    without the row). It is solved by damped least squares; ``posture_rad_s``
    (``posture_velocity``) goes into its exact null space. Where a joint would exceed its
    speed or its braking bound before a position limit, the whole velocity is scaled down
    (the tool slows on its path); a joint with no room left the way it is asked to go is
    first taken out of the task and the rest solved again (up to ``_MAX_HELD_JOINTS``
    joints, one pass each), keeping the solution that lets the largest fraction through.
    The change from ``previous_rad_s`` (the last
    ``command``) is then held to the acceleration limit, the task's part first
    (``limit_acceleration``). ``motors`` adds the pull back onto ``reference_rad`` (where
    the commands so far should have taken the joints); both keep the braking bounds,
    which outrank the acceleration limit.
    """
    velocity = np.asarray(tool_velocity_mps, dtype=float)
    speed = math.hypot(*velocity)
    if speed > config.max_tool_speed_mps:
        velocity = velocity * (config.max_tool_speed_mps / speed)
    # Turn the axis toward -z: angular velocity gain * (axis x (0, 0, -1)), its x and y.
    gain = config.orientation_gain_per_s
    rows = [velocity[0], velocity[1], velocity[2], -gain * tool_axis[1], gain * tool_axis[0]]
    if heading_error is not None and heading_weight > 0.0:
        rows.append(heading_weight * min(max(gain * heading_error, -_MAX_HEADING_RATE_RAD_S), _MAX_HEADING_RATE_RAD_S))
        jacobian = jacobian.copy()
        jacobian[5] *= heading_weight
    task = np.array(rows)
    lower, upper = _margin_limits_rad(config.joint_limit_margin_rad)
    low, high = joint_velocity_bounds(q_rad, lower, upper, _speed_limits_rad_s(config.joint_speed_limits_rad_s),
                                      config.joint_acceleration_limit_rad_s2, dt_s)
    task_jacobian = jacobian[:len(rows)]
    inverse, null = damped_inverse_and_null_space(task_jacobian, config.dls_damping)
    wanted = inverse @ task + null @ posture_rad_s
    fraction = largest_fraction(0.0, wanted, low, high)
    # A joint held at a position limit (no room left the way it is asked to go) would
    # scale the whole motion to nothing: take it out of the task and solve again with
    # the others (saturation in the null space), joint by joint as more turn out to be
    # held, keeping the solution that moves the tool furthest.
    held = np.zeros(len(wanted), dtype=bool)
    candidate = wanted
    for _ in range(_MAX_HELD_JOINTS):
        stuck = ((candidate > high) & (high < _STUCK_RAD_S)) | ((candidate < low) & (low > -_STUCK_RAD_S))
        stuck &= ~held
        if fraction >= 1.0 or not stuck.any():
            break
        held |= stuck
        if held.all():
            break
        reduced = task_jacobian.copy()
        reduced[:, held] = 0.0
        inverse_r, null_r = damped_inverse_and_null_space(reduced, config.dls_damping)
        null_r[held, :] = 0.0     # a held joint is no free motion: it would move the tool
        null_r[:, held] = 0.0
        candidate = inverse_r @ task + null_r @ posture_rad_s
        candidate[held] = 0.0
        fraction_r = largest_fraction(0.0, candidate, low, high)
        if fraction_r > fraction:
            wanted, fraction, null = candidate, fraction_r, null_r
    wanted = wanted * fraction
    change = wanted - previous_rad_s
    redundant_change = null @ change
    change = limit_acceleration(change - redundant_change, redundant_change,
                                config.joint_acceleration_limit_rad_s2 * dt_s)
    command = _clip(previous_rad_s + change, low, high)
    drift = _clip(config.drift_gain_per_s * (reference_rad - q_rad), -_MAX_DRIFT_RAD_S, _MAX_DRIFT_RAD_S)
    return command, _clip(command + drift, low, high)


def quaternion_z_axis(quaternion_xyzw: tuple[float, float, float, float]) -> NDArray[np.float64]:
    """The third column (3,) of the rotation matrix of ``quaternion_xyzw`` (x, y, z, w): where
    the frame's z axis points. The same arithmetic as ``pybullet.getMatrixFromQuaternion``
    (Bullet's btMatrix3x3::setRotation, which scales by 2 / |q|^2), so the same numbers to
    the last bit, without the call and the (3, 3) matrix."""
    x, y, z, w = quaternion_xyzw
    s = 2.0 / (x * x + y * y + z * z + w * w)
    xs, ys, zs = x * s, y * s, z * s
    return np.array([x * zs + w * ys, y * zs - w * xs, 1.0 - (x * xs + y * ys)])


# --- the arms in PyBullet ------------------------------------------------------------------------


class Arm:
    """One of HERB's arms in a loaded ``herb.urdf``: state, IK and tool velocity control.

    Made by ``Herb``; ``body_id`` is HERB's multibody, ``tool_link_index`` the link whose
    frame is the control point (stamp tip / palm centre) with its z axis the tool axis.
    """

    def __init__(self, client: int, body_id: int, side: Side, joint_indices: list[int],
                 tool_link_index: int, movable_joint_indices: list[int], config: RobotConfig,
                 control_dt_s: float) -> None:
        self.client, self.body_id, self.side, self.config = client, body_id, side, config
        self.joint_indices = list(joint_indices)
        self.tool_link_index = tool_link_index
        self.control_dt_s = control_dt_s
        self.lower_limits_rad = WAM_JOINT_LIMITS_RAD[:, 0].copy()
        self.upper_limits_rad = WAM_JOINT_LIMITS_RAD[:, 1].copy()
        self.speed_limits_rad_s = np.asarray(config.joint_speed_limits_rad_s, dtype=float)
        self.home_joint_positions = HOME_JOINT_POSITIONS_RAD[side].copy()
        self.posture_joint_positions = POSTURE_JOINT_POSITIONS_RAD[side].copy()
        self.home_tool_position = tool_pose(side, self.home_joint_positions)[0]
        self._movable = list(movable_joint_indices)
        self._columns = [self._movable.index(j) for j in self.joint_indices]
        self._zeros = [0.0] * len(self._movable)
        self._forces = [config.motor_max_torque_n_m] * 7
        self._command = np.zeros(7)          # the last commanded joint velocities, rad/s
        self._reference = self.home_joint_positions.copy()   # where they have taken the joints

    def joint_positions(self) -> NDArray[np.float64]:
        """Joint positions J1..J7, rad, shape (7,)."""
        states = pybullet.getJointStates(self.body_id, self.joint_indices, physicsClientId=self.client)
        return np.array([state[0] for state in states])

    def joint_velocities(self) -> NDArray[np.float64]:
        """Joint velocities J1..J7, rad/s, shape (7,)."""
        states = pybullet.getJointStates(self.body_id, self.joint_indices, physicsClientId=self.client)
        return np.array([state[1] for state in states])

    def tool_position(self) -> NDArray[np.float64]:
        """The control point (stamp tip / palm centre) in the world, m, shape (3,)."""
        state = pybullet.getLinkState(self.body_id, self.tool_link_index, computeForwardKinematics=1,
                                      physicsClientId=self.client)
        return np.array(state[4])

    def tool_velocity(self) -> NDArray[np.float64]:
        """The control point's velocity in the world, m/s, shape (3,)."""
        state = pybullet.getLinkState(self.body_id, self.tool_link_index, computeLinkVelocity=1,
                                      computeForwardKinematics=1, physicsClientId=self.client)
        return np.array(state[6])

    def tool_axis(self) -> NDArray[np.float64]:
        """The tool axis (unit, (3,)) in the world; velocity control keeps it pointing down."""
        state = pybullet.getLinkState(self.body_id, self.tool_link_index, computeForwardKinematics=1,
                                      physicsClientId=self.client)
        return quaternion_z_axis(state[5])

    def tool_rotation(self) -> NDArray[np.float64]:
        """The control point's frame in the world, (3, 3): columns plate x, approach axis, tool axis."""
        state = pybullet.getLinkState(self.body_id, self.tool_link_index, computeForwardKinematics=1,
                                      physicsClientId=self.client)
        return np.array(pybullet.getMatrixFromQuaternion(state[5], physicsClientId=self.client)).reshape(3, 3)

    def forward_kinematics(self, joint_positions_rad: ArrayLike) -> NDArray[np.float64]:
        """Where the control point would be (m, (3,)) at ``joint_positions_rad`` (7,); no state change."""
        return tool_pose(self.side, joint_positions_rad)[0]

    def solve_ik(self, position: ArrayLike, seed_rad: ArrayLike | None = None, *,
                 tolerance_m: float = 1e-4) -> NDArray[np.float64]:
        """Joint positions (7,) rad that put the control point at ``position`` (3,) m with the
        tool axis down, ``config.joint_limit_margin_rad`` inside the limits; the redundancy
        stays near ``seed_rad`` (default: the control posture). No state change. Raises
        UnreachableTargetError if there are none from that seed."""
        seed = self.posture_joint_positions if seed_rad is None else seed_rad
        return solve_tool_ik(self.side, position, seed, margin_rad=self.config.joint_limit_margin_rad,
                             tolerance_m=tolerance_m)

    def command_tool_velocity(self, v_mps: ArrayLike) -> None:
        """Set the joint motors so the control point moves at ``v_mps`` (3,) m/s, clipped to
        ``config.max_tool_speed_mps``, tool axis held down, joint position, velocity and
        acceleration limits respected (``joint_velocity_command`` on PyBullet's Jacobian of
        the control point). Meant to be called every control period; a command holds
        until the next one (or ``hold``)."""
        states = pybullet.getJointStates(self.body_id, self._movable, physicsClientId=self.client)
        q_all = [state[0] for state in states]
        q = np.array([q_all[c] for c in self._columns])
        linear, angular = pybullet.calculateJacobian(self.body_id, self.tool_link_index, [0.0, 0.0, 0.0],
                                                     q_all, self._zeros, self._zeros,
                                                     physicsClientId=self.client)
        jacobian = np.array((*linear, *angular))[:, self._columns]
        state = pybullet.getLinkState(self.body_id, self.tool_link_index, computeForwardKinematics=1,
                                      physicsClientId=self.client)
        heading = wanted_heading_rad(self.side, state[4])
        weight = heading_weight(self.side, state[4])
        heading_error = None
        if heading is not None and weight > 0.0:
            rotation = np.array(pybullet.getMatrixFromQuaternion(state[5], physicsClientId=self.client)).reshape(3, 3)
            heading_error = heading_error_rad(heading, hand_heading_rad(rotation))
        command, motors = joint_velocity_command(
            jacobian, quaternion_z_axis(state[5]), np.asarray(v_mps, dtype=float), q, self._command,
            self._reference, posture_velocity(self.side, q, self.config), self.config, self.control_dt_s,
            heading_error, weight)
        self._command = command
        self._reference = self._reference + command * self.control_dt_s
        pybullet.setJointMotorControlArray(self.body_id, self.joint_indices, pybullet.VELOCITY_CONTROL,
                                           targetVelocities=motors.tolist(), forces=self._forces,
                                           physicsClientId=self.client)

    def hold(self) -> None:
        """Hold the joints where they are now (position motors), whatever the last command was;
        the next ``command_tool_velocity`` starts from rest."""
        q = self.joint_positions()
        self._command = np.zeros(7)
        self._reference = q
        pybullet.setJointMotorControlArray(self.body_id, self.joint_indices, pybullet.POSITION_CONTROL,
                                           targetPositions=q.tolist(), targetVelocities=[0.0] * 7,
                                           forces=self._forces, physicsClientId=self.client)

    def reset_joints(self, joint_positions_rad: ArrayLike) -> None:
        """Put the joints at ``joint_positions_rad`` (7,) at rest, at once (no physics), and hold."""
        for index, value in zip(self.joint_indices, np.asarray(joint_positions_rad, dtype=float)):
            pybullet.resetJointState(self.body_id, index, float(value), 0.0, physicsClientId=self.client)
        self.hold()

    def reset_to_home(self) -> None:
        """Put the arm at its home joint positions, at rest."""
        self.reset_joints(self.home_joint_positions)


class Herb:
    """HERB (``urdf/herb.urdf``: torso, two arms, hands, the stamp in the right hand), loaded
    into the PyBullet client ``client`` with a fixed base at the world origin.

    ``link_indices`` maps every link name to its index (the base ``herb_base`` is -1);
    ``end_effector_link_indices`` lists both hands' palm and fingers and the stamp. HERB
    collides with nothing in PyBullet (the task detects a stamp touch geometrically and
    proximity measures distances with FCL), so arms never push or get pushed.
    """

    def __init__(self, client: int, config: RobotConfig = RobotConfig(), control_dt_s: float = 0.02) -> None:
        self.client, self.config = client, config
        self.body_id = pybullet.loadURDF(str(urdf_path("herb.urdf")), [0.0, 0.0, 0.0], useFixedBase=True,
                                         flags=pybullet.URDF_USE_INERTIA_FROM_FILE | pybullet.URDF_USE_IMPLICIT_CYLINDER,
                                         physicsClientId=client)
        self.link_indices: dict[str, int] = {BASE_LINK: -1}
        self.joint_indices: dict[str, int] = {}
        movable = []
        for index in range(pybullet.getNumJoints(self.body_id, physicsClientId=client)):
            info = pybullet.getJointInfo(self.body_id, index, physicsClientId=client)
            self.joint_indices[info[1].decode()] = index
            self.link_indices[info[12].decode()] = index
            if info[2] != pybullet.JOINT_FIXED:
                movable.append(index)
        for link in self.link_indices.values():
            pybullet.setCollisionFilterGroupMask(self.body_id, link, 0, 0, physicsClientId=client)
        self.end_effector_link_indices = [
            self.link_indices[f"{side}_{name}"] for side in SIDES for name in HAND_LINKS
        ] + [self.link_indices[STAMP_LINK]]
        arms = {
            side: Arm(client, self.body_id, side, [self.joint_indices[n] for n in arm_joint_names(side)],
                      self.link_indices[TOOL_LINKS[side]], movable, config, control_dt_s)
            for side in SIDES
        }
        self.right, self.left = arms["right"], arms["left"]
        self.reset_to_home()

    def hand_states(self) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """``(positions, velocities, hand points)`` of both hands from one PyBullet query (one
        forward-kinematics pass), rows right then left: the control points (2, 3) m and their
        velocities (2, 3) m/s, world frame, and the points along each hand (2, 4, 3) m: the
        stamp hand's ``stamp_hand_points``, the idle left hand's palm centre four times."""
        right, left = pybullet.getLinkStates(
            self.body_id, [self.right.tool_link_index, self.left.tool_link_index], computeLinkVelocity=1,
            computeForwardKinematics=1, physicsClientId=self.client)
        rotation = np.array(pybullet.getMatrixFromQuaternion(right[5], physicsClientId=self.client)).reshape(3, 3)
        points = np.stack((stamp_hand_points(right[4], rotation), np.repeat([left[4]], 4, axis=0)))
        return np.array((right[4], left[4])), np.array((right[6], left[6])), points

    def hand_points(self) -> NDArray[np.float64]:
        """Points (2, 4, 3) m along both hands (``hand_states``' third part)."""
        return self.hand_states()[2]

    def reset_to_home(self) -> None:
        """Both arms at home, at rest."""
        self.right.reset_to_home()
        self.left.reset_to_home()
