"""The simulated participant's mind: which box next, how to reach it, tying, and reacting to the robot.

A ``Participant`` reads the true world each 50 Hz control tick (``ParticipantView``)
and returns where its hand goes next and what it is doing (``HumanDecision``). It
stands in for the 26 people of the gift-wrapping study (Javdani et al. 2018,
"Human-Robot Teaming Experiment"): it ties a bow on every box once, in a personal
order, waits for or avoids the robot's hand, and sometimes changes its mind
mid-reach. Pure numpy; the body in PyBullet (``teaming.sim.human_body``) only
follows ``hand_target``. The model and its sources: docs/participant.md.

Activities (``HumanDecision.activity``):

- ``rest``: before the first choice (reaction time after the start);
- ``hesitate``: the short pause, hand settling, between finishing a bow and choosing the next box;
- ``reach``: moving to a box's tying point;
- ``tie``: at the box, tying (small loops); the box's tie progresses on these ticks only;
- ``wait``: hand stopping or still, a tie not progressing: waiting short of a box the
  robot is at or heading into, or a tie paused while a robot tool is at the box;
- ``retreat``: pulling the hand back toward the person from an approaching robot tool;
- ``done``: every box tied; the hand returns to rest (stays ``done`` for ever).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from teaming.population import (
    HABITS,
    POPULATIONS,
    ParticipantParams,
    Population,
    PopulationConfig,
    Spread,
    population_config,
)
from teaming.reach import ReachPath, StillHand, TyingLoops, bump

__all__ = [
    "ACTIVITIES", "HABITS", "POPULATIONS", "HumanDecision", "Participant", "ParticipantParams",
    "ParticipantView", "Population", "PopulationConfig", "Spread", "population_config",
]
"""The participant's interface (docs/interfaces.md); the population names come from teaming.population."""

ACTIVITIES: tuple[str, ...] = ("rest", "hesitate", "reach", "tie", "wait", "retreat", "done")
"""Every value ``HumanDecision.activity`` takes."""

_TOWARD_PERSON = np.array([1.0, 0.0, 0.0])  # the person sits at +x, facing -x (docs/interfaces.md)

# The person judges the gap between their hand and the robot's, not between centres:
# the hand point is the middle of a 0.185 m hand (FACTS.md: wrist to fingertip), the
# robot's hand points are the axes of links about 0.04 m in radius (FACTS.md: the
# finger spheres of HERB's planner). Reach clearances are gaps; the retreat distance
# stays centre to centre (a late flinch when the robot's hand is about to touch).
HAND_HALF_LENGTH_M = 0.0925
ROBOT_HAND_RADIUS_M = 0.04
GAP_OFFSET_M = HAND_HALF_LENGTH_M + ROBOT_HAND_RADIUS_M
# How often a reaching person looks again at the robot's hand to bend the rest of the
# reach around it (online visual guidance of a reach, ~100 ms loops) [prior].
REACH_LOOK_PERIOD_S = 0.1
# Routing around the robot bends a reach by at most this fraction of its length, or
# MAX_BOW_M if that is longer [prior].
MAX_BOW_FRACTION = 0.5
MAX_BOW_M = 0.15
# A reach is bent again only with this much of it left (the last part runs as planned),
# and only for a clearance short by more than the tolerance [prior].
REACH_REPLAN_MIN_S = 0.35
REACH_REPLAN_TOLERANCE_M = 0.01


@dataclass(frozen=True)
class ParticipantView:
    """What the participant perceives on one tick: the true world and the task state.

    ``hand_position`` (3,) m; ``robot_tool_positions`` / ``robot_tool_velocities``
    (n_arms, 3) m and m/s (stamp tip of the right arm, palm of the left);
    ``box_top_centres`` (n_boxes, 3) m; ``tied`` / ``stamped`` (n_boxes,) bool.
    ``robot_hand_points`` (n_arms, k, 3) m: points along each robot hand (for the stamp
    hand: tip, grip, knuckles, tool plate) that the person keeps their hand clear of, as
    one sees the whole hand and not its control point; None stands for the tool
    positions alone. This model reacts to the arms' motion, not to the robot's
    bookkeeping: it reads neither ``stamped`` nor ``robot_done`` (they are there for
    other participant models).
    """

    t_s: float
    dt_s: float
    hand_position: NDArray[np.float64]
    robot_tool_positions: NDArray[np.float64]
    robot_tool_velocities: NDArray[np.float64]
    box_top_centres: NDArray[np.float64]
    tied: NDArray[np.bool_]
    stamped: NDArray[np.bool_]
    robot_done: bool
    robot_hand_points: NDArray[np.float64] | None = None


@dataclass(frozen=True)
class HumanDecision:
    """The participant's choice on one tick.

    ``hand_target`` (3,) m: where the hand is at the next tick (``t_s + dt_s``);
    ``activity``: one of ``ACTIVITIES``; ``goal_box``: the box the person is heading
    for, waiting for or working on (None while choosing, resting or done);
    ``tying_box``: the box whose tie progressed this tick (set iff activity is
    "tie"); ``tied_now``: the box whose tie completed this tick (once per box).
    """

    hand_target: NDArray[np.float64]
    activity: str
    goal_box: int | None
    tying_box: int | None
    tied_now: int | None


def _offsets_and_distances(points: NDArray, others: NDArray) -> tuple[NDArray, NDArray]:
    """``(offsets (n, m, 3), distances (n, m))`` from each of ``others`` (m, 3) to each of ``points`` (n, 3)."""
    offsets = points[:, None, :] - others[None, :, :]
    return offsets, np.sqrt((offsets * offsets).sum(axis=2))


def _lognormal_factor(rng: np.random.Generator, cv: float, size: int | None = None) -> NDArray | float:
    """Multiplicative noise of mean 1 and coefficient of variation ``cv``."""
    if cv == 0.0:
        return np.ones(size) if size is not None else 1.0
    sigma = math.sqrt(math.log1p(cv * cv))
    return rng.lognormal(-0.5 * sigma * sigma, sigma, size)


class Participant:
    """One simulated participant in one trial.

    ``params`` are the person's traits; ``rng`` is this trial's own stream (reach
    noise, tie times, choices); ``box_top_centres`` (n_boxes, 3) m;
    ``rest_hand_position`` (3,) m, where the hand starts and returns to.
    """

    def __init__(self, params: ParticipantParams, rng: np.random.Generator,
                 box_top_centres: ArrayLike, rest_hand_position: ArrayLike) -> None:
        self.params = params
        self.rng = rng
        self.box_top_centres = np.array(box_top_centres, dtype=float)
        if self.box_top_centres.ndim != 2 or self.box_top_centres.shape[1] != 3:
            raise ValueError(f"box_top_centres has shape {self.box_top_centres.shape}: expected (n_boxes, 3)")
        self.rest_hand_position = np.array(rest_hand_position, dtype=float).reshape(3)
        self.n_boxes = len(self.box_top_centres)
        self.tie_points = self.box_top_centres + np.asarray(params.tie_offset_m)
        self.tie_durations_s = params.tie_duration_s * np.asarray(
            _lognormal_factor(rng, params.tie_duration_cv, self.n_boxes), dtype=float)
        """(n_boxes,) s: how long each box's bow takes this person in this trial."""
        self.tie_durations_s.setflags(write=False)
        self.tie_remaining_s = self.tie_durations_s.copy()
        """(n_boxes,) s: tying time still needed per box."""
        self.tied = np.zeros(self.n_boxes, dtype=bool)
        """Boxes whose tie this participant completed."""
        self.mode = "rest"
        self.goal: int | None = None
        self._motion: ReachPath | TyingLoops | StillHand = StillHand(self.rest_hand_position)
        self._started = False
        self._until_s = 0.0  # end of the start delay or of a decision pause
        self._mind_change_s: float | None = None
        self._wait_kind = ""  # "robot" (chose to wait), "forced" (no free box), "paused" (tie paused)
        self._wait_since_s = 0.0
        self._free_since_s: float | None = None
        self._alternatives_drawn = False
        self._cos_heading = math.cos(math.radians(params.robot_heading_angle_deg))
        self._tools = np.empty((0, 3))  # robot hand points seen this tick, for routing reaches around them
        self._next_look_s = 0.0         # when a reach next checks its remaining path against the robot

    # --- perception ---------------------------------------------------------------------------------

    def robot_at_boxes(self, tools: NDArray) -> NDArray[np.bool_]:
        """(n_boxes,) bool: some robot tool (rows of ``tools``, (n_arms, 3) m) is at the box:
        within ``robot_near_box_m`` horizontally and below ``robot_over_box_height_m`` above its top."""
        rel = tools[:, None, :] - self.box_top_centres[None, :, :]
        horizontal = np.hypot(rel[..., 0], rel[..., 1])
        near = (horizontal < self.params.robot_near_box_m) & (rel[..., 2] < self.params.robot_over_box_height_m)
        return near.any(axis=0)

    def robot_heading_into_boxes(self, tools: NDArray, velocities: NDArray) -> NDArray[np.bool_]:
        """(n_boxes,) bool: some robot tool within ``robot_heading_radius_m`` of the box's top centre
        moves toward it (faster than ``robot_heading_speed_mps``, within ``robot_heading_angle_deg``)."""
        p = self.params
        speed = np.sqrt((velocities * velocities).sum(axis=1))[:, None]  # (n_arms, 1)
        if not (speed > p.robot_heading_speed_mps).any():
            return np.zeros(self.n_boxes, dtype=bool)
        to_box = self.box_top_centres[None, :, :] - tools[:, None, :]
        distance = np.sqrt((to_box * to_box).sum(axis=2))
        along = (to_box * velocities[:, None, :]).sum(axis=2)
        heading = (distance < p.robot_heading_radius_m) & (speed > p.robot_heading_speed_mps) \
            & (along > self._cos_heading * speed * distance)
        return heading.any(axis=0)

    # --- the tick -----------------------------------------------------------------------------------

    def decide(self, view: ParticipantView) -> HumanDecision:
        """What the participant does this tick (see the module docstring for the activities)."""
        t = view.t_s
        if not self._started:
            self._start(view)
        tools = np.asarray(view.robot_tool_positions, dtype=float).reshape(-1, 3)
        velocities = np.asarray(view.robot_tool_velocities, dtype=float).reshape(-1, 3)
        if view.robot_hand_points is None:
            hand_points, point_velocities = tools, velocities
        else:
            points = np.asarray(view.robot_hand_points, dtype=float)
            hand_points = points.reshape(-1, 3)
            point_velocities = np.repeat(velocities, points.shape[1], axis=0)
        self._tools = hand_points
        at_box = self.robot_at_boxes(tools)
        taken = at_box | self.robot_heading_into_boxes(tools, velocities)
        untied = ~(self.tied | np.asarray(view.tied, dtype=bool))
        free = untied & ~taken
        tied_now: int | None = None
        tying: int | None = None

        if self.mode != "done":
            threatened, clear = self._threat(np.asarray(view.hand_position, dtype=float), hand_points,
                                             point_velocities)
            if threatened:
                if self.mode != "retreat" or t >= self._motion.end_s:
                    self._start_retreat(t)
            elif self.mode == "retreat" and clear:
                self._resume(t, taken, untied, free)

        if self.mode in ("rest", "hesitate"):
            if t >= self._until_s:
                self._choose_next(t, untied, free)
        elif self.mode == "reach":
            g = self.goal
            if taken[g]:
                self._react_to_taken_box(t, g, free)
            elif self._mind_change_s is not None and t >= self._mind_change_s:
                self._mind_change_s = None
                others = np.flatnonzero(free & (np.arange(self.n_boxes) != g))
                if len(others):
                    # a changed mind is not changed again during the same reach
                    self._start_reach(t, int(self.rng.choice(others)), new_goal=False)
            elif t >= self._motion.end_s:
                self._start_tie(t)
            elif t >= self._next_look_s:
                self._reroute_if_blocked(t)
        elif self.mode == "wait":
            self._keep_waiting(t, taken, free)

        if self.mode == "tie":
            g = self.goal
            if at_box[g]:
                self._start_wait(t, g, "paused")
            else:
                tying = g
                self.tie_remaining_s[g] -= view.dt_s
                if self.tie_remaining_s[g] <= 1e-9:
                    tied_now = g
                    self.tied[g] = True
                    self._after_tie(t)

        activity = "tie" if tying is not None else self.mode
        goal = self.goal if activity in ("reach", "tie", "wait", "retreat") else None
        if tying is not None:
            goal = tying
        target = self._motion.position(t + view.dt_s)
        return HumanDecision(hand_target=np.array(target), activity=activity, goal_box=goal,
                             tying_box=tying, tied_now=tied_now)

    # --- transitions --------------------------------------------------------------------------------

    def _start(self, view: ParticipantView) -> None:
        if np.asarray(view.box_top_centres).shape != self.box_top_centres.shape:
            raise ValueError(f"ParticipantView.box_top_centres has shape {np.shape(view.box_top_centres)}: "
                             f"expected {self.box_top_centres.shape}, the boxes this participant was given")
        self._started = True
        self._motion = StillHand(np.array(view.hand_position, dtype=float))
        self._until_s = view.t_s + self.params.start_delay_s

    def _choose_next(self, t: float, untied: NDArray, free: NDArray) -> None:
        if not untied.any():
            self.mode, self.goal = "done", None
            self._move_to(t, self.rest_hand_position)
            return
        if free.any():
            self._start_reach(t, self._pick(t, free), new_goal=True)
        else:
            self._start_wait(t, self._pick(t, untied), "forced")

    def _pick(self, t: float, candidates: NDArray) -> int:
        """A box from ``candidates`` ((n_boxes,) bool, not empty): the habitual one, or with
        ``order_noise_prob`` a random other one."""
        p = self.params
        idx = np.flatnonzero(candidates)
        if p.order_habit == "random":
            return int(self.rng.choice(idx))
        if p.order_habit == "nearest_first":
            hand = self._motion.position(t)
            key = np.linalg.norm(self.tie_points[idx] - hand, axis=1)
        else:
            # the person faces -x, so their left is -y: left to right is increasing y
            key = self.box_top_centres[idx, 1] * (1.0 if p.order_habit == "left_to_right" else -1.0)
        habitual = int(idx[np.argmin(key)])
        if len(idx) > 1 and self.rng.random() < p.order_noise_prob:
            return int(self.rng.choice(idx[idx != habitual]))
        return habitual

    def _reach_duration_s(self, distance_m: float) -> float:
        p = self.params
        law_s = p.reach_duration_intercept_s + p.reach_duration_slope_s_per_m * distance_m
        return law_s * float(_lognormal_factor(self.rng, p.reach_duration_cv))

    def _move_to(self, t: float, end: NDArray, duration_s: float | None = None, bow: bool = False) -> float:
        """Plan a minimum-jerk move from the hand's current state to ``end``; return its duration.

        Without ``duration_s`` the move is a reach: timed by the personal law and routed
        around robot tools; ``bow`` adds the personal random bow.
        """
        start, velocity, acceleration = self._motion.state(t)
        distance = float(np.linalg.norm(end - start))
        timed_by_law = duration_s is None
        if timed_by_law:
            duration_s = self._reach_duration_s(distance)
        bow_vector = self._bow(end - start, distance) if bow else None
        self._motion = ReachPath(t, start, velocity, acceleration, end, duration_s, bow_vector)
        if timed_by_law and len(self._tools) and self.params.reach_clearance_m > 0:
            self._route_around_tools(t)
        return duration_s

    def _route_around_tools(self, t: float) -> None:
        """Bend the planned reach (by enlarging its bow) to pass ``reach_clearance_m`` from every
        robot hand point seen now; the end points stay, so a hand at the target is not avoided here."""
        path = self._motion
        clearance = self.params.reach_clearance_m
        taus = np.linspace(0.05, 0.95, 19)
        for _ in range(4):
            points = np.array([path.position(t + tau * path.duration_s) for tau in taus])
            offsets, distances = _offsets_and_distances(points, self._tools)
            i, j = np.unravel_index(np.argmin(distances), distances.shape)
            shortfall = clearance + GAP_OFFSET_M - distances[i, j]
            if shortfall <= 1e-4:
                return
            away = offsets[i, j] / distances[i, j] if distances[i, j] > 1e-6 else _TOWARD_PERSON
            extra = away * (shortfall / max(bump(float(taus[i]))[0], 0.25))
            bow = extra if path.bow is None else path.bow + extra
            start, velocity, acceleration = path.state(t)
            # A person bends a reach, not loops it: the bow stays within half the reach (or
            # MAX_BOW_M, whichever is longer: a short move still clears a hand beside it).
            limit = max(MAX_BOW_FRACTION * float(np.linalg.norm(path.end - start)), MAX_BOW_M)
            size = float(np.linalg.norm(bow))
            if size > limit:
                bow = bow * (limit / size)
            path = ReachPath(t, start, velocity, acceleration, path.end, path.duration_s, bow)
            self._motion = path

    def _reroute_if_blocked(self, t: float) -> None:
        """During a reach, every ``REACH_LOOK_PERIOD_S`` while at least ``REACH_REPLAN_MIN_S`` of
        it is left: if the robot's hand has come within ``reach_clearance_m`` of the rest of
        the path, re-plan that rest (same end, same arrival time) from the hand's current
        state and route it around the hand."""
        self._next_look_s = t + REACH_LOOK_PERIOD_S
        path = self._motion
        remaining_s = path.end_s - t
        if remaining_s < REACH_REPLAN_MIN_S or not len(self._tools) or self.params.reach_clearance_m <= 0:
            return
        ahead = np.array([path.position(t + tau * remaining_s) for tau in np.linspace(0.1, 1.0, 10)])
        needed_m = self.params.reach_clearance_m + GAP_OFFSET_M - REACH_REPLAN_TOLERANCE_M
        if _offsets_and_distances(ahead, self._tools)[1].min() >= needed_m:
            return
        start, velocity, acceleration = path.state(t)
        self._motion = ReachPath(t, start, velocity, acceleration, path.end, remaining_s)
        self._route_around_tools(t)

    def _bow(self, delta: NDArray, distance: float) -> NDArray | None:
        """A sideways-and-up offset of the mid-path (m), scaled with the reach distance."""
        if distance < 1e-6:
            return None
        p = self.params
        u = delta / distance
        up = np.array([0.0, 0.0, 1.0]) - u[2] * u
        if np.linalg.norm(up) < 1e-6:
            return None
        up /= np.linalg.norm(up)
        side = np.cross(u, up)
        lift, sideways = self.rng.normal([p.path_lift_fraction, 0.0], p.path_bow_sd_fraction)
        return distance * (lift * up + sideways * side)

    def _noisy(self, point: NDArray) -> NDArray:
        return point + self.rng.normal(0.0, self.params.endpoint_noise_m, 3)

    def _start_reach(self, t: float, box: int, new_goal: bool) -> None:
        """Reach for ``box``; a ``new_goal`` (a fresh choice) may bring a change of mind on the way."""
        p = self.params
        self.mode, self.goal = "reach", box
        duration_s = self._move_to(t, self._noisy(self.tie_points[box]), bow=True)
        self._mind_change_s = None
        if new_goal and self.rng.random() < p.mind_change_prob:
            first, last = p.mind_change_window_fraction
            self._mind_change_s = t + duration_s * self.rng.uniform(first, last)

    def _start_tie(self, t: float) -> None:
        p = self.params
        self.mode = "tie"
        self._motion = TyingLoops(t, self._motion.position(t), p.tie_motion_amplitude_m,
                                  p.tie_motion_frequency_hz, p.tie_motion_ramp_s)

    def _start_wait(self, t: float, box: int, kind: str, alternatives_drawn: bool = False,
                    in_place: bool = False) -> None:
        """Wait for ``box``: stop short of it ("robot", "forced"), or hold at the tie centre ("paused").

        ``alternatives_drawn``: the person has already had their chance to switch to a free box;
        ``in_place``: stop where the hand is (after pulling back, the person does not come closer).
        """
        p = self.params
        self.mode, self.goal, self._wait_kind = "wait", box, kind
        self._alternatives_drawn = alternatives_drawn
        self._wait_since_s, self._free_since_s = t, None
        self._mind_change_s = None
        if kind == "paused":
            centre = self._motion.centre if isinstance(self._motion, TyingLoops) else self._motion.position(t)
            self._move_to(t, centre, duration_s=p.settle_duration_s)
        elif in_place:
            start, velocity, _ = self._motion.state(t)
            self._move_to(t, start + 0.5 * p.settle_duration_s * velocity, duration_s=p.settle_duration_s)
        else:
            standoff = self._noisy(self.tie_points[box] + p.wait_standoff_m * _TOWARD_PERSON)
            here, velocity, _ = self._motion.state(t)
            if np.linalg.norm(standoff - here) > 0.02 or np.linalg.norm(velocity) > 1e-6:
                self._move_to(t, standoff)

    def _react_to_taken_box(self, t: float, box: int, free: NDArray, in_place: bool = False) -> None:
        """The robot is at or heading into ``box``, the person's goal: switch (switch_prob) or wait."""
        others = free & (np.arange(self.n_boxes) != box)
        if others.any() and self.rng.random() < self.params.switch_prob:
            self._start_reach(t, self._pick(t, others), new_goal=True)
            return
        self._start_wait(t, box, "robot", alternatives_drawn=bool(others.any()), in_place=in_place)

    def _keep_waiting(self, t: float, taken: NDArray, free: NDArray) -> None:
        p, g = self.params, self.goal
        if taken[g]:
            self._free_since_s = None
        elif self._free_since_s is None:
            self._free_since_s = t
        if self._free_since_s is not None and t - self._free_since_s >= p.resume_reaction_s - 1e-9:
            if self._wait_kind == "paused" and t >= self._motion.end_s:
                self._start_tie(t)
            elif self._wait_kind != "paused":
                self._start_reach(t, g, new_goal=False)
            return
        others = free & (np.arange(self.n_boxes) != g)
        if not others.any():
            return
        if not self._alternatives_drawn and self._wait_kind != "paused":
            # another box has just come free while waiting: one chance to switch now
            self._alternatives_drawn = True
            if self.rng.random() < p.switch_prob:
                self._start_reach(t, self._pick(t, others), new_goal=True)
                return
        if t - self._wait_since_s >= p.wait_patience_s:
            self._start_reach(t, self._pick(t, others), new_goal=True)

    def _after_tie(self, t: float) -> None:
        p = self.params
        if self.tied.all():
            self.mode, self.goal = "done", None
            self._move_to(t, self.rest_hand_position)
            return
        self.mode, self.goal = "hesitate", None
        centre = self._motion.centre if isinstance(self._motion, TyingLoops) else self._motion.position(t)
        self._move_to(t, centre, duration_s=p.settle_duration_s)
        self._until_s = t + p.decision_pause_s * float(_lognormal_factor(self.rng, p.decision_pause_cv))

    # --- pulling back from the robot ----------------------------------------------------------------

    def _threat(self, hand: NDArray, tools: NDArray, velocities: NDArray) -> tuple[bool, bool]:
        """(threatened, clear): a robot hand point (rows of ``tools``, moving at ``velocities``)
        within ``retreat_distance_m`` closes in on the hand; every point is past the clear
        distance or no longer closing in beyond ``retreat_distance_m``."""
        p = self.params
        offset = hand - tools
        distance = np.sqrt((offset * offset).sum(axis=1))
        if distance.min() >= p.retreat_distance_m + p.retreat_clear_margin_m:
            return False, True
        closing = (velocities * offset).sum(axis=1) / np.maximum(distance, 1e-9)
        approaching = closing > p.retreat_closing_speed_mps
        threatened = bool(((distance < p.retreat_distance_m) & approaching).any())
        clear = bool(((distance >= p.retreat_distance_m + p.retreat_clear_margin_m)
                      | ((distance >= p.retreat_distance_m) & ~approaching)).all())
        return threatened, clear

    def _start_retreat(self, t: float) -> None:
        p = self.params
        if self.mode in ("rest", "hesitate"):
            self.goal = None
        self.mode = "retreat"
        self._mind_change_s = None
        here = self._motion.position(t)
        end = here + p.retreat_step_m * _TOWARD_PERSON
        end[0] = min(end[0], max(here[0], self.rest_hand_position[0] + 0.05))
        end[2] = max(end[2], self.rest_hand_position[2])
        self._move_to(t, end, duration_s=p.retreat_duration_s)

    def _resume(self, t: float, taken: NDArray, untied: NDArray, free: NDArray) -> None:
        """After a retreat: go back to the goal box (or choose one, if there was none)."""
        g = self.goal
        if g is None or not untied[g]:
            self._choose_next(t, untied, free)
        elif taken[g]:
            self._react_to_taken_box(t, g, free, in_place=True)
        else:
            self._start_reach(t, g, new_goal=False)
