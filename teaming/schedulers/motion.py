"""The robot's own motion planner: smooth Cartesian stamping actions and a tracker for them.

Stands in for CHOMP on HERB (paper, "Human-Robot Teaming Experiment",
Implementation): a stamping action starts where the tool is, rises to the
transit height, travels above the boxes to the chosen box, descends, touches
the top in a slow guarded move, settles, backs up and returns home. Each
straight segment is timed by the minimum-jerk profile, so speed is zero at
every waypoint and peaks at the segment's speed limit. Planning takes
``planning_time_s`` before the robot moves, as CHOMP took time on HERB; with
``planning_time_sd_s`` > 0 each plan's time is drawn (``PlanningTime``).
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from teaming.schema import Range, check_fields, param
from teaming.seeds import side_stream

MIN_JERK_PEAK = 1.875
"""Peak of the minimum-jerk speed profile, in units of distance / duration."""


MAX_PAUSE_S = 60.0
"""The longest planning time or settling pause (a minute; the defaults: 0.5 s each). Each of the
four stamps waits both, so longer ones are typos that would only run a trial into its time limit."""
_SPEED = Range(0, math.inf, "m/s", "a speed", open_low=True)
_PAUSE = Range(0, MAX_PAUSE_S, "s", "a duration")


@dataclass(frozen=True)
class MotionConfig:
    """Speeds and pauses of the robot's planned motions ([motion] section)."""

    transit_speed_mps: float = param(0.44, _SPEED)
    """Peak tool speed between home and boxes (FACTS.md: 0.2-0.5 m/s in HRI work), calibrated
    so that ``fixed``, which predicts nothing, takes the paper's 46 s (tools/calibrate_transit.py)."""
    approach_speed_mps: float = param(0.04, _SPEED)
    """Peak tool speed of the guarded move down onto the box (FACTS.md: 0.02-0.05 m/s)."""
    planning_time_s: float = param(0.5, _PAUSE)
    """Time the planner takes before each stamping action starts [prior]."""
    planning_time_sd_s: float = param(0.0, _PAUSE)
    """SD across plans of the planning time: each plan's time is a gamma draw of mean ``planning_time_s``
    and this SD [prior]; 0 (the default): every plan takes ``planning_time_s``. The paper reports
    ``fixed``'s robot time with SD 3.5 s across trials; the simulator's constant plans give ~0.05 s."""
    settle_s: float = param(0.5, _PAUSE)
    """Pause with the stamp on the box (FACTS.md: 0.5 s settling pauses)."""
    tracking_gain_per_s: float = param(8.0, Range(0, math.inf, "1/s", "a gain", open_low=True))
    """Feedback gain pulling the tool back onto the planned path (1/s)."""
    arrival_tolerance_m: float = param(0.01, Range(0, math.inf, "m", "a length", open_low=True))
    """How close to a waypoint counts as there (m)."""

    def __post_init__(self) -> None:
        check_fields(self)
        if self.planning_time_sd_s > 0 and self.planning_time_s == 0:
            raise ValueError(f"MotionConfig.planning_time_sd_s = {self.planning_time_sd_s!r}: expected 0 "
                             "while planning_time_s = 0 (a spread needs a mean planning time > 0 s)")


class PlanningTime:
    """How long each plan takes (s): ``planning_time_s``, or with ``planning_time_sd_s`` > 0 a gamma
    draw of that mean and SD (positive, right-skewed, as planner run times are) from a side stream
    of the scheduler's generator (the scheduler's other draws stay as they were), capped at
    ``MAX_PAUSE_S``."""

    def __init__(self, config: MotionConfig, rng: np.random.Generator) -> None:
        self.mean_s, self.sd_s = config.planning_time_s, config.planning_time_sd_s
        self._rng = side_stream(rng, "planning_time") if self.sd_s > 0 else None

    def draw_s(self) -> float:
        """The next plan's planning time (s)."""
        if self._rng is None:
            return self.mean_s
        shape = (self.mean_s / self.sd_s) ** 2
        return min(float(self._rng.gamma(shape, self.sd_s**2 / self.mean_s)), MAX_PAUSE_S)


def min_jerk_duration_s(distance_m: float, peak_speed_mps: float) -> float:
    """Duration (s) of a minimum-jerk move of ``distance_m`` whose peak speed is ``peak_speed_mps``."""
    return MIN_JERK_PEAK * distance_m / peak_speed_mps


class Trajectory:
    """A piecewise path through waypoints, each segment minimum-jerk timed; pauses allowed.

    ``waypoints`` is ``(n + 1, 3)``, ``durations_s`` is ``(n,)``; a segment whose
    two waypoints coincide is a pause of its duration.
    """

    def __init__(self, waypoints: NDArray[np.float64], durations_s: NDArray[np.float64]):
        self.waypoints = np.asarray(waypoints, dtype=float)
        self.durations_s = np.asarray(durations_s, dtype=float)
        if self.waypoints.ndim != 2 or self.waypoints.shape[1] != 3:
            raise ValueError(f"waypoints must be (n, 3), got {self.waypoints.shape}")
        if self.durations_s.shape != (self.waypoints.shape[0] - 1,):
            raise ValueError("durations_s must have one entry per segment")
        self.starts_s = np.concatenate([[0.0], np.cumsum(self.durations_s)])
        self.duration_s = float(self.starts_s[-1])
        # the per-tick sampling in plain floats (3-vectors cost more in numpy calls than in maths)
        self._points = [tuple(p) for p in self.waypoints.tolist()]
        self._starts = self.starts_s.tolist()
        self._durations = self.durations_s.tolist()

    def sample_floats(self, t_s: float) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """``sample`` as (x, y, z) tuples of floats."""
        if t_s >= self.duration_s:
            return self._points[-1], (0.0, 0.0, 0.0)
        t_s = max(t_s, 0.0)
        i = bisect.bisect_right(self._starts, t_s) - 1
        p0, p1 = self._points[i], self._points[i + 1]
        T = self._durations[i]
        if T <= 0.0:
            return p1, (0.0, 0.0, 0.0)
        tau = (t_s - self._starts[i]) / T
        s = tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)
        ds = 30.0 * tau**2 * (1.0 - tau) ** 2 / T
        return (tuple(a + s * (b - a) for a, b in zip(p0, p1)), tuple(ds * (b - a) for a, b in zip(p0, p1)))

    def sample(self, t_s: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Reference position (m) and velocity (m/s) at ``t_s`` after the start."""
        position, velocity = self.sample_floats(t_s)
        return np.array(position), np.array(velocity)


def plan_path(points: NDArray[np.float64], speeds_mps: NDArray[np.float64],
              pauses_s: NDArray[np.float64] | None = None) -> Trajectory:
    """A trajectory through ``points`` (n, 3); segment i runs at peak ``speeds_mps[i]``.

    ``pauses_s[i]`` (optional) is a stop at point i + 1 after segment i arrives.
    """
    points = np.asarray(points, dtype=float)
    waypoints = [points[0]]
    durations = []
    for i in range(len(points) - 1):
        length = float(np.linalg.norm(points[i + 1] - points[i]))
        waypoints.append(points[i + 1])
        durations.append(min_jerk_duration_s(length, float(speeds_mps[i])))
        if pauses_s is not None and pauses_s[i] > 0:
            waypoints.append(points[i + 1])
            durations.append(float(pauses_s[i]))
    return Trajectory(np.array(waypoints), np.array(durations))


def stamping_action(start: NDArray[np.float64], approach: NDArray[np.float64],
                    above: NDArray[np.float64], touch: NDArray[np.float64],
                    end: NDArray[np.float64], config: MotionConfig) -> Trajectory:
    """One stamping action: start -> over the box -> above -> touch, settle -> above -> over -> end.

    ``start`` first rises to the transit height of ``approach`` before moving
    sideways, so the tool never crosses the row at box height.
    """
    rise = np.array([start[0], start[1], max(start[2], approach[2])])
    back = np.array([end[0], end[1], max(end[2], approach[2])])
    points = np.array([start, rise, approach, above, touch, above, approach, back, end])
    v, a = config.transit_speed_mps, config.approach_speed_mps
    speeds = np.array([v, v, v, a, a, v, v, v])
    pauses = np.zeros(len(speeds))
    pauses[3] = config.settle_s  # on the box top
    keep = np.r_[True, np.linalg.norm(np.diff(points, axis=0), axis=1) > 1e-9]
    # Drop zero-length segments (e.g. start already at transit height), keeping pauses aligned.
    idx = np.flatnonzero(keep)
    seg_keep = keep[1:]
    return plan_path(points[idx], speeds[seg_keep], pauses[seg_keep])


def stamp_primitive(tool: NDArray[np.float64], approach: NDArray[np.float64],
                    above: NDArray[np.float64], touch: NDArray[np.float64],
                    config: MotionConfig) -> Trajectory:
    """The stamp on arrival at a box (the policy's robot goal reached): from ``tool`` down
    to ``above``, a guarded move to ``touch``, settle, back up to ``above``, then ``approach``."""
    points = np.array([tool, above, touch, above, approach])
    speeds = np.array([config.transit_speed_mps, config.approach_speed_mps,
                       config.approach_speed_mps, config.transit_speed_mps])
    pauses = np.array([0.0, config.settle_s, 0.0, 0.0])
    return plan_path(points, speeds, pauses)


def move_to(start: NDArray[np.float64], end: NDArray[np.float64], config: MotionConfig,
            via_height_m: float | None = None, pause_at_end_s: float = 0.0) -> Trajectory:
    """A transit move from ``start`` to ``end``, over ``via_height_m`` if given, then a hold
    of ``pause_at_end_s`` there."""
    points = [np.asarray(start, float)]
    if via_height_m is not None:
        points.append(np.array([start[0], start[1], max(start[2], via_height_m)]))
        points.append(np.array([end[0], end[1], max(end[2], via_height_m)]))
    points.append(np.asarray(end, float))
    pts = np.array(points)
    keep = np.r_[True, np.linalg.norm(np.diff(pts, axis=0), axis=1) > 1e-9]
    pts = pts[keep]
    if len(pts) == 1:
        pts = np.array([pts[0], pts[0]])  # already there: a move of no length
    pauses = np.zeros(len(pts) - 1)
    pauses[-1] = pause_at_end_s
    return plan_path(pts, np.full(len(pts) - 1, config.transit_speed_mps), pauses)


class TrajectoryFollower:
    """Turns a planned trajectory into tool velocity commands with feedback onto the path."""

    def __init__(self, trajectory: Trajectory, t0_s: float, gain_per_s: float):
        self.trajectory = trajectory
        self.t0_s = t0_s
        self.gain_per_s = gain_per_s

    def command(self, t_s: float, tool_position: NDArray[np.float64]) -> NDArray[np.float64]:
        """Tool velocity (m/s) for time ``t_s`` given where the tool is."""
        p_ref, v_ref = self.trajectory.sample_floats(t_s - self.t0_s)
        gain = self.gain_per_s
        return np.array([v + gain * (p - x) for v, p, x in zip(v_ref, p_ref, np.asarray(tool_position, dtype=float).tolist())])

    def finished(self, t_s: float, tool_position: NDArray[np.float64], tolerance_m: float) -> bool:
        """True once the trajectory's time is up and the tool is at its end."""
        return (t_s - self.t0_s >= self.trajectory.duration_s
                and math.dist(tool_position, self.trajectory.waypoints[-1]) <= tolerance_m)
