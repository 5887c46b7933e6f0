"""HERB's arm velocity control in numpy: joint position, speed and acceleration limits,
damped least squares with a null-space posture, the stamp hand's heading task.

The gift-wrap arm (``joint_velocity_command``) and the teleoperation arm
(``twist_joint_velocities``) share the limits, the solver and the acceleration rule;
where their rules differ (a joint at its bound) the functions say so.
"""

from __future__ import annotations

import functools
import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from teaming.sim.herb_geometry import (
    POSTURE_JOINT_POSITIONS_RAD,
    SHOULDER_POSITIONS_M,
    WAM_JOINT_LIMITS_RAD,
    RobotConfig,
    Side,
)

HEADING_FREE_X_M = 0.70     # the stamp tip is at x = 0.66 m at home, the boxes start at 0.84 m
HEADING_RAMP_M = 0.12
_MAX_HEADING_RATE_RAD_S = 1.0   # the hand turns toward its heading no faster than this
_STUCK_RAD_S = 1e-3             # a joint whose velocity bound is below this is held at its limit
_MAX_HELD_JOINTS = 3            # at most this many joints are taken out of the task at once
_MAX_DRIFT_RAD_S = 0.05   # bound on the drift correction: it only ever undoes the motors' creep
_LIMIT_ZONE_RAD = 0.3     # posture_velocity pushes joints out of this zone inside their limits
_LIMIT_PUSH_PER_S = 4.0   # ... at this rate per rad of intrusion

def posture_velocity(side: Side, joint_positions_rad: ArrayLike, config: RobotConfig) -> NDArray[np.float64]:
    """The joint velocity (7,) rad/s the arm's redundancy is spent on: drift toward the
    control posture, and out of a zone near each joint limit (where the braking bounds
    would otherwise stop the whole arm)."""
    q = np.asarray(joint_positions_rad, dtype=float)
    lower, upper = margin_limits_rad(config.joint_limit_margin_rad)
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
def margin_limits_rad(margin_rad: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(lower, upper)`` joint limits (7,) rad ``margin_rad`` inside the WAM's, read-only, made once."""
    lower = WAM_JOINT_LIMITS_RAD[:, 0] + margin_rad
    upper = WAM_JOINT_LIMITS_RAD[:, 1] - margin_rad
    lower.setflags(write=False)
    upper.setflags(write=False)
    return lower, upper


@functools.lru_cache(maxsize=8)
def speed_limits_rad_s(speeds: tuple[float, ...]) -> NDArray[np.float64]:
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
    lower, upper = margin_limits_rad(config.joint_limit_margin_rad)
    low, high = joint_velocity_bounds(q_rad, lower, upper, speed_limits_rad_s(config.joint_speed_limits_rad_s),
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
    command = bounded_command(wanted * fraction, null, previous_rad_s, low, high,
                              config.joint_acceleration_limit_rad_s2 * dt_s)
    drift = _clip(config.drift_gain_per_s * (reference_rad - q_rad), -_MAX_DRIFT_RAD_S, _MAX_DRIFT_RAD_S)
    return command, _clip(command + drift, low, high)




def bounded_command(
    wanted_rad_s: NDArray[np.float64], null: NDArray[np.float64], previous_rad_s: NDArray[np.float64],
    low: NDArray[np.float64], high: NDArray[np.float64], max_change_rad_s: float,
) -> NDArray[np.float64]:
    """The joint velocities (n,) rad/s to command: ``wanted_rad_s`` (n,), already scaled inside
    the bounds, reached from ``previous_rad_s`` (n,) within the acceleration step
    ``max_change_rad_s`` (the task's part of the change first, the part in the null space
    ``null`` (n, n) after, ``limit_acceleration``), then clipped to ``low``/``high`` (n,),
    the braking bounds, which outrank the acceleration limit. Both arms' last step."""
    change = wanted_rad_s - previous_rad_s
    redundant_change = null @ change
    change = limit_acceleration(change - redundant_change, redundant_change, max_change_rad_s)
    return _clip(previous_rad_s + change, low, high)


def twist_joint_velocities(
    jacobian: NDArray[np.float64], twist: NDArray[np.float64], posture_rad_s: NDArray[np.float64],
    previous_rad_s: NDArray[np.float64], low: NDArray[np.float64], high: NDArray[np.float64],
    damping: float, max_change_rad_s: float, max_passes: int = 3,
) -> NDArray[np.float64]:
    """The joint velocities (7,) rad/s that follow ``twist`` (6,) (linear m/s, angular rad/s,
    world frame, already clipped) for one period: damped least squares on the full 6-row
    ``jacobian`` (6, 7), ``posture_rad_s`` (7,) in the null space, inside the velocity
    bounds ``low``/``high`` (7,) (``joint_velocity_bounds``), the change from
    ``previous_rad_s`` (7,) held to ``max_change_rad_s`` (``bounded_command``).

    The teleoperation arm's rule for a joint at its bound differs from the gift-wrap
    arm's (``joint_velocity_command``), because here all six twist rows are the user's:
    a joint whose solution leaves its bounds is held *at that bound* (not at rest), its
    motion subtracted from the twist, and the rest solved again by the other joints
    (their posture pull restricted to them), up to ``max_passes`` passes; whatever still
    does not fit scales the whole velocity. The acceleration step splits the change with
    the full Jacobian's null space.
    """
    free = np.ones(7, dtype=bool)
    wanted = np.zeros(7)
    for _ in range(max_passes):
        held = np.where(free, 0.0, wanted)
        inverse, null_free = damped_inverse_and_null_space(jacobian[:, free], damping)
        wanted = held.copy()
        wanted[free] = inverse @ (twist - jacobian @ held) + null_free @ posture_rad_s[free]
        outside = free & ((wanted < low) | (wanted > high))
        if not outside.any():
            break
        wanted[outside] = np.minimum(np.maximum(wanted[outside], low[outside]), high[outside])
        free &= ~outside
        if not free.any():
            break
    _, null = damped_inverse_and_null_space(jacobian, damping)
    wanted = wanted * largest_fraction(np.zeros(7), wanted, low, high)
    return bounded_command(wanted, null, previous_rad_s, low, high, max_change_rad_s)
