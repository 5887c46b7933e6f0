"""HERB's arm kinematics in numpy (no PyBullet state): DH forward kinematics, the tool
point's Jacobian, the stamp hand's points and reach, and tool IK with the stamp down."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from teaming.sim.herb_geometry import (
    ARM_BASE_ROTATION,
    FINGER_LENGTH_M,
    MARKER_CENTRE_DROP_M,
    MARKER_GRIP_DISTANCE_M,
    MARKER_LENGTH_M,
    MARKER_TILT_RAD,
    SHOULDER_POSITIONS_M,
    TOOL_FRAME_IN_FLANGE,
    TOOL_OFFSETS_M,
    WAM_DH,
    WAM_JOINT_LIMITS_RAD,
    WRIST_MAX_REACH_M,
    WRIST_MIN_REACH_M,
    Side,
)
from teaming.sim.heading import hand_heading_rad, heading_error_rad, heading_weight, wanted_heading_rad


class UnreachableTargetError(ValueError):
    """An IK target the arm cannot reach with its tool axis down inside its joint limits."""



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
    return frame_from_frames(side, wam_frames(side, joint_positions_rad), point_in_plate_m)


def frame_from_frames(side: Side, frames: NDArray[np.float64], point_in_plate_m: ArrayLike | None = None,
                      ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """:func:`tool_frame` from ``side``'s DH frames (8, 4, 4) (``wam_frames``), computed once for
    both the pose and the Jacobian (:func:`jacobian_from_frames`)."""
    plate = frames[7]
    point = TOOL_OFFSETS_M[side] if point_in_plate_m is None else np.asarray(point_in_plate_m, dtype=float)
    return plate[:3, 3] + plate[:3, :3] @ point, plate[:3, :3] @ TOOL_FRAME_IN_FLANGE


def tool_jacobian(side: Side, joint_positions_rad: ArrayLike, point_in_plate_m: ArrayLike | None = None,
                  ) -> NDArray[np.float64]:
    """Geometric Jacobian of ``side``'s control point (or ``point_in_plate_m``), shape (6, 7):
    linear rows (m/rad), then angular rows, world frame."""
    return jacobian_from_frames(side, wam_frames(side, joint_positions_rad), point_in_plate_m)


def jacobian_from_frames(side: Side, frames: NDArray[np.float64], point_in_plate_m: ArrayLike | None = None,
                         ) -> NDArray[np.float64]:
    """:func:`tool_jacobian` from ``side``'s DH frames (8, 4, 4) (``wam_frames``)."""
    local = TOOL_OFFSETS_M[side] if point_in_plate_m is None else np.asarray(point_in_plate_m, dtype=float)
    point = frames[7, :3, 3] + frames[7, :3, :3] @ local
    axes, origins = frames[:7, :3, 2], frames[:7, :3, 3]
    return np.vstack([np.cross(axes, point - origins).T, axes.T])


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



def quaternion_z_axis(quaternion_xyzw: tuple[float, float, float, float]) -> NDArray[np.float64]:
    """The third column (3,) of the rotation matrix of ``quaternion_xyzw`` (x, y, z, w): where
    the frame's z axis points. The same arithmetic as ``pybullet.getMatrixFromQuaternion``
    (Bullet's btMatrix3x3::setRotation, which scales by 2 / |q|^2), so the same numbers to
    the last bit, without the call and the (3, 3) matrix."""
    x, y, z, w = quaternion_xyzw
    s = 2.0 / (x * x + y * y + z * z + w * w)
    xs, ys, zs = x * s, y * s, z * s
    return np.array([x * zs + w * ys, y * zs - w * xs, 1.0 - (x * xs + y * ys)])


