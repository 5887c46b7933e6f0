"""HERB's arm velocity control in numpy: joint position, speed and acceleration limits,
damped least squares with a null-space posture, and the row that holds the stamp hand's
heading (``teaming.sim.heading`` says which heading).

The gift-wrap arm (``joint_velocity_command``) and the teleoperation arm
(``twist_joint_velocities``) share the limits, the solver and the acceleration rule;
where their rules differ (a joint at its bound) the functions say so.

Every control period runs this on 5- to 7-element vectors, where a numpy call costs more
than its arithmetic: elementwise steps run on Python floats, in the same IEEE operations
and order as the numpy expressions they replaced (so to the last bit), and the SVD is
LAPACK's through numpy's own gufunc, without ``numpy.linalg.svd``'s wrapper.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from teaming.sim.herb_geometry import (
    FREE_HEADING_JOINT_POSITIONS_RAD,
    POSTURE_JOINT_POSITIONS_RAD,
    WAM_JOINT_LIMITS_RAD,
    RobotConfig,
    Side,
)

_MAX_HEADING_RATE_RAD_S = 1.0   # the hand turns toward its heading no faster than this
_STUCK_RAD_S = 1e-3             # a joint whose velocity bound is below this is held at its limit
_MAX_HELD_JOINTS = 3            # at most this many joints are taken out of the task at once
_MAX_DRIFT_RAD_S = 0.05   # bound on the drift correction: it only ever undoes the motors' creep
_LIMIT_ZONE_RAD = 0.3     # posture_velocity pushes joints out of this zone inside their limits
_LIMIT_PUSH_PER_S = 4.0   # ... at this rate per rad of intrusion

try:  # LAPACK gesdd behind numpy.linalg.svd, called without the wrapper (same numbers)
    from numpy.linalg import _umath_linalg

    _SVD = _umath_linalg.svd_s
except (ImportError, AttributeError):  # pragma: no cover - a numpy without the private gufunc
    _SVD = None

def posture_velocity(side: Side, joint_positions_rad: ArrayLike, config: RobotConfig) -> NDArray[np.float64]:
    """The joint velocity (7,) rad/s the arm's redundancy is spent on: drift toward the
    control posture (the right arm's is the free-heading one unless ``config.hold_stamp_heading``),
    and out of a zone near each joint limit (where the braking bounds
    would otherwise stop the whole arm)."""
    q = np.asarray(joint_positions_rad, dtype=float).tolist()
    lower, upper, _ = _limit_floats(config.joint_limit_margin_rad, config.joint_speed_limits_rad_s)
    gain, zone = config.posture_gain_per_s, _LIMIT_ZONE_RAD
    out = []
    posture = _POSTURE_FLOATS[side]
    if side == "right" and not config.hold_stamp_heading:
        posture = _FREE_HEADING_POSTURE_FLOATS
    for qi, lo, up, target in zip(q, lower, upper, posture):
        push = _max0(zone - (qi - lo)) - _max0(zone - (up - qi))
        out.append(gain * (target - qi) + _LIMIT_PUSH_PER_S * push)
    return np.array(out)


_POSTURE_FLOATS = {side: tuple(q.tolist()) for side, q in POSTURE_JOINT_POSITIONS_RAD.items()}
_FREE_HEADING_POSTURE_FLOATS = tuple(FREE_HEADING_JOINT_POSITIONS_RAD["posture"].tolist())


def _max0(x: float) -> float:
    """``np.maximum(0.0, x)`` of one float."""
    return 0.0 if 0.0 >= x else x


# --- velocity control --------------------------------------------------------------------------


def joint_velocity_bounds(
    q_rad: NDArray[np.float64], lower_rad: NDArray[np.float64], upper_rad: NDArray[np.float64],
    speed_rad_s: NDArray[np.float64], acceleration_rad_s2: float, dt_s: float,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Per-joint ``(low, high)`` velocity bounds (rad/s, each (n,)) for the next period ``dt_s``:
    within the speed limit, and slow enough to brake to a stop (at ``acceleration_rad_s2``,
    one period late) before ``lower_rad``/``upper_rad``. Always ``low <= 0 <= high``.
    """
    low, high = _bounds(_floats(q_rad), _floats(lower_rad), _floats(upper_rad), _floats(speed_rad_s),
                        acceleration_rad_s2, dt_s)
    return np.array(low), np.array(high)


def _bounds(q: Sequence[float], lower: Sequence[float], upper: Sequence[float], speeds: Sequence[float],
            acceleration_rad_s2: float, dt_s: float) -> tuple[list[float], list[float]]:
    """``joint_velocity_bounds`` on floats: ``(low, high)`` lists."""
    step = acceleration_rad_s2 * dt_s
    quarter, half, twice = step * step / 4, step / 2, 2 * acceleration_rad_s2
    low, high = [], []
    for qi, lo, up, speed in zip(q, lower, upper, speeds):
        below, above = qi - lo, up - qi
        below = below if below >= 0.0 else 0.0
        above = above if above >= 0.0 else 0.0
        brake_low = _min(math.sqrt(quarter + twice * below) - half, below / dt_s)
        brake_high = _min(math.sqrt(quarter + twice * above) - half, above / dt_s)
        low.append(-_min(speed, brake_low))
        high.append(_min(speed, brake_high))
    return low, high


def _min(a: float, b: float) -> float:
    """``np.minimum(a, b)`` of two floats."""
    return a if a <= b else b


def _floats(x: ArrayLike) -> list[float]:
    """``x`` (n,) as a list of Python floats (whose arithmetic is faster than numpy scalars')."""
    return x.tolist() if isinstance(x, np.ndarray) else [float(v) for v in x]


def limit_acceleration(
    task_change_rad_s: NDArray[np.float64], null_change_rad_s: NDArray[np.float64], max_change_rad_s: float,
) -> NDArray[np.float64]:
    """The velocity change (n,) to apply this period, no joint's above ``max_change_rad_s``.

    The part that changes the tool's motion, ``task_change_rad_s`` (n,), comes first and
    is scaled down as a whole if it does not fit (the tool's velocity then turns part way
    toward the new command, keeping its path); the posture part, ``null_change_rad_s`` (n,),
    gets what room is left, scaled the same way.
    """
    return np.array(_limit_acceleration(_floats(task_change_rad_s), _floats(null_change_rad_s), max_change_rad_s))


def _limit_acceleration(task: list[float], null: list[float], max_change_rad_s: float) -> list[float]:
    """``limit_acceleration`` on floats."""
    n = len(task)
    fraction = _fraction([0.0] * n, task, [-max_change_rad_s] * n, [max_change_rad_s] * n)
    if fraction < 1.0:
        return [t * fraction for t in task]
    rest = _fraction(task, null, [-max_change_rad_s] * n, [max_change_rad_s] * n)
    return [t + c * rest for t, c in zip(task, null)]


def damped_inverse_and_null_space(
    jacobian: NDArray[np.float64], damping: float,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(damped least-squares inverse (n, m), null-space projector (n, n))`` of ``jacobian``
    (m, n), from one SVD: the inverse J^T (J J^T + damping^2 I)^-1, and the exact projector
    onto the joint motions that leave the task unchanged (so a posture motion never
    moves the tool)."""
    if _SVD is None:  # pragma: no cover
        u, sigma, vt = np.linalg.svd(jacobian, full_matrices=False)
    else:
        u, sigma, vt = _SVD(jacobian, signature="d->ddd")
        if not sigma[0] == sigma[0]:   # NaN: what numpy.linalg.svd raises on
            raise np.linalg.LinAlgError("SVD did not converge")
    inverse = (vt.T * (sigma / (sigma * sigma + damping * damping))) @ u.T
    rows = vt if sigma[-1] > 1e-9 else vt[sigma > 1e-9]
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


@functools.lru_cache(maxsize=8)
def _limit_floats(margin_rad: float, speeds: tuple[float, ...]) -> tuple[tuple[float, ...], ...]:
    """``(lower, upper, speeds)`` of ``margin_limits_rad`` and ``speed_limits_rad_s`` as float tuples."""
    lower, upper = margin_limits_rad(margin_rad)
    return tuple(lower.tolist()), tuple(upper.tolist()), tuple(speed_limits_rad_s(speeds).tolist())


def largest_fraction(base: NDArray[np.float64], step: NDArray[np.float64], low: NDArray[np.float64],
                     high: NDArray[np.float64]) -> float:
    """The largest s in [0, 1] with ``low <= base + s * step <= high`` (``step`` (n,), the others
    (n,) or scalars, ``base`` inside the bounds): how much of ``step`` fits, the same fraction
    for every joint."""
    step = np.asarray(step, dtype=float)
    base, low, high = (np.broadcast_to(np.asarray(x, dtype=float), step.shape).tolist() for x in (base, low, high))
    return _fraction(base, step.tolist(), low, high)


def _fraction(base: Sequence[float], step: Sequence[float], low: Sequence[float], high: Sequence[float]) -> float:
    """``largest_fraction`` on floats, each sequence (n,)."""
    room = 1.0   # what numpy's min over the per-joint room gives once clamped to [0, 1]
    for b, s, lo, hi in zip(base, step, low, high):
        target = b + s
        if target > hi:
            r = (hi - b) / s
        elif target < lo:
            r = (lo - b) / s
        else:
            continue
        if r < room:
            room = r
    return min(max(room, 0.0), 1.0)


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
    (``posture_velocity``) goes into its exact null space (of the five tool rows alone while
    the heading row's weight is below 1, with ``config.heading_null_space = "free_in_ramp"``).
    Where a joint would exceed its speed or its braking bound before a position limit, the whole velocity is scaled down
    (the tool slows on its path); a joint with no room left the way it is asked to go is
    first taken out of the task and the rest solved again (up to ``_MAX_HELD_JOINTS``
    joints, one pass each), keeping the solution that lets the largest fraction through.
    The change from ``previous_rad_s`` (the last ``command``) is then held to the
    acceleration limit, the task's part first (``limit_acceleration``). ``motors`` adds
    the pull back onto ``reference_rad`` (where the commands so far should have taken the
    joints); both keep the braking bounds, which outrank the acceleration limit.
    """
    vx, vy, vz = _floats(tool_velocity_mps)
    speed = math.hypot(vx, vy, vz)
    if speed > config.max_tool_speed_mps:
        scale = config.max_tool_speed_mps / speed
        vx, vy, vz = vx * scale, vy * scale, vz * scale
    # Turn the axis toward -z: angular velocity gain * (axis x (0, 0, -1)), its x and y.
    gain = config.orientation_gain_per_s
    ax, ay = float(tool_axis[0]), float(tool_axis[1])
    rows = [vx, vy, vz, -gain * ay, gain * ax]
    if heading_error is not None and heading_weight > 0.0:
        rows.append(heading_weight * min(max(gain * heading_error, -_MAX_HEADING_RATE_RAD_S), _MAX_HEADING_RATE_RAD_S))
        jacobian = jacobian.copy()
        jacobian[5] *= heading_weight
    task = np.array(rows)
    lower, upper, speeds = _limit_floats(config.joint_limit_margin_rad, config.joint_speed_limits_rad_s)
    q = _floats(q_rad)
    low, high = _bounds(q, lower, upper, speeds, config.joint_acceleration_limit_rad_s2, dt_s)
    task_jacobian = jacobian[:len(rows)]
    # "free_in_ramp": a heading row not fully weighted leaves the heading in the null space
    null_rows = 5 if (len(rows) == 6 and heading_weight < 1.0
                      and config.heading_null_space == "free_in_ramp") else len(rows)
    inverse, null = damped_inverse_and_null_space(task_jacobian, config.dls_damping)
    if null_rows < len(rows):
        null = damped_inverse_and_null_space(task_jacobian[:null_rows], config.dls_damping)[1]
    wanted = inverse @ task + null @ posture_rad_s
    fraction = _fraction([0.0] * len(q), wanted.tolist(), low, high)
    if fraction < 1.0 and _any_stuck(wanted.tolist(), low, high):
        wanted, fraction, null = _without_held_joints(task_jacobian, task, posture_rad_s, wanted, fraction, null,
                                                      np.array(low), np.array(high), config.dls_damping, null_rows)
    command = _bounded(wanted * fraction, null, previous_rad_s, low, high,
                       config.joint_acceleration_limit_rad_s2 * dt_s)
    drift_gain = config.drift_gain_per_s
    motors = [_min(_max(_min(_max(drift_gain * (r - qi), -_MAX_DRIFT_RAD_S), _MAX_DRIFT_RAD_S) + c, lo), hi)
              for r, qi, c, lo, hi in zip(_floats(reference_rad), q, command, low, high)]
    return np.array(command), np.array(motors)


def _max(a: float, b: float) -> float:
    """``np.maximum(a, b)`` of two floats."""
    return a if a >= b else b


def _any_stuck(candidate: Sequence[float], low: Sequence[float], high: Sequence[float]) -> bool:
    """Whether some joint is asked past a bound it has (almost) no room left under."""
    return any((c > hi and hi < _STUCK_RAD_S) or (c < lo and lo > -_STUCK_RAD_S)
               for c, lo, hi in zip(candidate, low, high))


def _without_held_joints(
    task_jacobian: NDArray[np.float64], task: NDArray[np.float64], posture_rad_s: NDArray[np.float64],
    wanted: NDArray[np.float64], fraction: float, null: NDArray[np.float64],
    low: NDArray[np.float64], high: NDArray[np.float64], damping: float, null_rows: int,
) -> tuple[NDArray[np.float64], float, NDArray[np.float64]]:
    """``(wanted, fraction, null)`` after taking held joints out of the task (the gift-wrap rule).

    A joint held at a position limit (no room left the way it is asked to go) would
    scale the whole motion to nothing: take it out of the task and solve again with
    the others (saturation in the null space), joint by joint as more turn out to be
    held, keeping the solution that moves the tool furthest. ``null_rows``: how many of the
    task's rows the null space leaves unchanged, as in ``joint_velocity_command``."""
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
        inverse_r, null_r = damped_inverse_and_null_space(reduced, damping)
        if null_rows < len(reduced):
            null_r = damped_inverse_and_null_space(reduced[:null_rows], damping)[1]
        null_r[held, :] = 0.0     # a held joint is no free motion: it would move the tool
        null_r[:, held] = 0.0
        candidate = inverse_r @ task + null_r @ posture_rad_s
        candidate[held] = 0.0
        fraction_r = largest_fraction(0.0, candidate, low, high)
        if fraction_r > fraction:
            wanted, fraction, null = candidate, fraction_r, null_r
    return wanted, fraction, null


def bounded_command(
    wanted_rad_s: NDArray[np.float64], null: NDArray[np.float64], previous_rad_s: NDArray[np.float64],
    low: NDArray[np.float64], high: NDArray[np.float64], max_change_rad_s: float,
) -> NDArray[np.float64]:
    """The joint velocities (n,) rad/s to command: ``wanted_rad_s`` (n,), already scaled inside
    the bounds, reached from ``previous_rad_s`` (n,) within the acceleration step
    ``max_change_rad_s`` (the task's part of the change first, the part in the null space
    ``null`` (n, n) after, ``limit_acceleration``), then clipped to ``low``/``high`` (n,),
    the braking bounds, which outrank the acceleration limit. Both arms' last step."""
    return np.array(_bounded(wanted_rad_s, null, previous_rad_s, _floats(low), _floats(high), max_change_rad_s))


def _bounded(wanted_rad_s: NDArray[np.float64], null: NDArray[np.float64], previous_rad_s: NDArray[np.float64],
             low: Sequence[float], high: Sequence[float], max_change_rad_s: float) -> list[float]:
    """``bounded_command`` with float bounds, as a list."""
    change = wanted_rad_s - previous_rad_s
    redundant = null @ change
    task = (change - redundant).tolist()
    step = _limit_acceleration(task, redundant.tolist(), max_change_rad_s)
    return [_min(_max(p + c, lo), hi) for p, c, lo, hi in zip(_floats(previous_rad_s), step, low, high)]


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
