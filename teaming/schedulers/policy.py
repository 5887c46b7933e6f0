"""The paper's ``policy`` method: hindsight-optimisation teaming, re-planned every tick.

Paper, section "Human-Robot Teaming": every control tick the robot follows the
belief-weighted gradient of its value, where under each user goal the value is
the min over the robot goals that goal does not restrict (and that are not yet
done). A robot goal is achieved when the tool comes within ``epsilon`` of it:
here the robot goals are the points at transit height over each box, and
achieving one starts the stamping primitive (down, touch, settle, up). A change
of the person's mind changes the belief and so the robot's course at once.

Two guards keep the primitive consistent with the policy's own belief: a
descent is not started, and a started one is abandoned (back up), while the
person's probability of working on that box is at or above
``abort_belief``. A user goal that leaves the robot no allowed box (the last
box is the person's) pulls the robot toward a stand-off (home) instead.

Beyond the paper, ``distance_restriction = true`` (off for the paper's policy)
also forbids every box the tracked hand is at or heading for within
``restriction_clearance_m`` (``teaming.inference.restriction.distance_restriction``),
with the hand's uncertainty; a lost hand forbids every box. A forbidden box is
released only once it has been clear for ``restriction_release_s``; once the person
has tied every box the restriction ends, as the paper's does. With no allowed
box left, every user goal's term heads for the stand-off: the robot retreats home and
resumes when a box is allowed again, instead of stalling over a box.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from teaming.inference.cost import GoalTargets
from teaming.inference.restriction import TeamingAction, distance_restriction, teaming_action
from teaming.schedulers.base import (
    Observation,
    PredictorConfig,
    RobotCommand,
    Scheduler,
    TaskView,
)
from teaming.schedulers.motion import (
    MotionConfig,
    TrajectoryFollower,
    move_to,
    stamp_primitive,
)
from teaming.schedulers.prediction import HandGoalPredictor
from teaming.schedulers.registry import register
from teaming.schema import Range, check_fields, param

_ZERO = np.zeros(3)
STUCK_AFTER_S = 2.0
"""With the distance restriction on, a tool commanded to move that has not moved for this long is
pinned (an arm at a joint limit on its way to a box, as the safety evaluation's first runs found),
so the robot gives up its course and goes home, from where every box is reachable [prior]."""
STUCK_COMMAND_MPS = 0.05
"""A command at least this fast (m/s) is a command to move, for ``STUCK_AFTER_S``."""
STUCK_SPEED_MPS = 0.005
"""A tool slower than this (m/s) has not moved, for ``STUCK_AFTER_S``."""
STUCK_HOME_DWELL_S = 8.0
"""How long an arm the watchdog sent home waits there before it starts again: at home the hand's
heading is free and the posture unwinds a wrist wound onto J6 and J7's limits, at ``[robot]
posture_gain_per_s`` (0.3/s: after 8 s, 9 % of the wind is left) [prior; docs/calibration.md:
with ``[robot] heading_null_space = "free_in_ramp"`` it ended 2 of the 3 time-outs left]."""


@dataclass(frozen=True)
class PolicyConfig:
    """Parameters of the teaming policy ([policy] section)."""

    max_speed_mps: float = param(0.44, Range(0, math.inf, "m/s", "a speed", open_low=True))
    """Tool speed far from every target: the robot's calibrated transit speed, as for the planner."""
    epsilon_m: float = param(0.02, Range(0, math.inf, "m", "a length", open_low=True))
    """A robot goal is reached when the tool is this close to it (m)."""
    abort_belief: float = param(0.5, Range(0, 1, what="a probability", open_low=True))
    """No descent onto a box the person is this likely to be working on; abandon one under way."""
    return_home_between_stamps: bool = True
    """Go home after every stamp, as every stamping action of the paper ended (False: go on)."""
    distance_restriction: bool = False
    """Also forbid the boxes the tracked hand is at or heading for within ``restriction_clearance_m``
    (beyond the paper; off: the paper's restriction set, the same box only)."""
    restriction_clearance_m: float = param(0.15, Range(0, 10.0, "m", "a length"))
    """Hand (or its goal box) to a box's top centre under which that box is forbidden [prior: the
    8 cm collision threshold plus the robot hand's 4 cm link radius and 3 cm; under the 0.30 m
    spacing of the paper's boxes less the default uncertainty. With the sample's age added (the
    default tracker's 66-100 ms at 1 m/s) the radius is 0.29-0.32 m, so a hand tying a box of the
    paper's row forbids its neighbours on most ticks: docs/safety.md]."""
    hand_uncertainty_m: float = param(0.075, Range(0, 10.0, "m", "a length"))
    """How far the tracked hand may be from the true one, added to the clearance, plus the predictor's
    nominal hand speed times the sample's age [prior: 3 SDs of the default tracker's 2.5 cm error]."""
    restriction_release_s: float = param(0.5, Range(0, 60.0, "s", "a duration"))
    """A box the distance restriction forbids stays forbidden until it has been clear this long, so a
    hand at the clearance's edge (the sample's age, noise, a tying motion) does not switch the robot
    between the box and its retreat every tick [prior: 15 samples of the default 30 Hz tracker]."""

    def __post_init__(self) -> None:
        check_fields(self)


@register("policy")
class PolicyScheduler(Scheduler):
    """Hindsight-optimisation teaming over the belief; stamps on arrival."""

    config_section = "policy"
    config_class = PolicyConfig

    def __init__(self, motion: MotionConfig | None = None, predictor: PredictorConfig | None = None,
                 policy: PolicyConfig | None = None, **_: object):
        self.motion = motion or MotionConfig()
        self.predictor_config = predictor or PredictorConfig()
        self.config = policy or PolicyConfig()

    def reset(self, task: TaskView, rng: np.random.Generator) -> None:
        """Fresh belief; the robot seeks its first box."""
        self.task = task
        self.rng = rng
        self.prediction = HandGoalPredictor(self.predictor_config, task.box_top_centres, task.control_dt_s,
                                            rng=rng)
        self._follower: TrajectoryFollower | None = None
        self._stamp_box: int | None = None
        self._descending = False
        self._going_home = False
        self._aborting = False
        self._forbidden_now: NDArray[np.bool_] | None = None
        self._clear_since_s = np.full(task.n_boxes, -math.inf)  # since when each box has been clear
        self._last_velocity_mps = _ZERO  # the last command's tool velocity (read by the watchdog)
        self._unmoved_since_s: float | None = None
        self._evading = False
        self.evasions: list[float] = []  # when the robot began to leave a close hand (policy_fast's evade_within_m)
        self.stuck_retreats: list[float] = []  # when the watchdog sent a pinned arm home
        self.started_stamps: list[tuple[float, int]] = []
        self.aborted_stamps: list[tuple[float, int]] = []
        n = task.n_boxes
        # (n robot goals, 1 target, 3), checked and padded once, not every tick
        self._targets = GoalTargets.from_sequence(task.approach[:, None, :])
        self._no_restriction = np.zeros((1, n), dtype=bool)

    # -- the primitive -----------------------------------------------------------------
    def _start_stamp(self, t: float, tool: NDArray[np.float64], k: int) -> None:
        task, m = self.task, self.motion
        trajectory = stamp_primitive(tool, task.approach[k], task.above_box[k], task.stamp_down[k], m)
        self._follower = TrajectoryFollower(trajectory, t, m.tracking_gain_per_s)
        self._stamp_box, self._descending = k, True
        self.started_stamps.append((t, k))

    def _abort_stamp(self, t: float, tool: NDArray[np.float64]) -> None:
        k = self._stamp_box
        self.aborted_stamps.append((t, k))
        self._follower = TrajectoryFollower(move_to(tool, self.task.approach[k], self.motion), t,
                                            self.motion.tracking_gain_per_s)
        self._descending = False
        self._aborting = True

    def _forbidden(self, obs: Observation) -> NDArray[np.bool_] | None:
        """The distance restriction's forbidden boxes this tick (None when the switch is off): those it
        forbids now and those it forbade within the last ``restriction_release_s``; none once the
        person has tied every box (as the paper's restriction set, which ends then too: else a hand
        at rest within the radius, which a late tracker's sample age widens, would hold the robot
        off its last boxes for good)."""
        c = self.config
        if not c.distance_restriction:
            return None
        if obs.task.tied.all():  # the person has no box left: like the paper's set, the restriction ends
            return np.zeros(self.task.n_boxes, dtype=bool)
        hand = obs.tracked_hand
        if hand.state == "lost":
            now = np.ones(self.task.n_boxes, dtype=bool)  # the hand could be anywhere
        else:
            uncertainty = c.hand_uncertainty_m + self.predictor_config.nominal_hand_speed_mps * float(hand.age_s)
            now = distance_restriction(hand.position, uncertainty, self.task.box_top_centres,
                                       c.restriction_clearance_m, self.prediction.belief, c.abort_belief)
        self._clear_since_s[now] = math.inf  # forbidden: clear from no time yet
        newly_clear = ~now & (self._clear_since_s == math.inf)
        self._clear_since_s[newly_clear] = obs.t_s
        # a box is released once clear for the dwell (to rounding of the tick times)
        return obs.t_s - self._clear_since_s < c.restriction_release_s - 1e-9

    def _belief_on(self, k: int, obs: Observation) -> float:
        belief = self.prediction.belief
        return 0.0 if obs.task.tied.all() else float(belief[k])

    # -- one tick ----------------------------------------------------------------------
    def act(self, obs: Observation) -> RobotCommand:
        """Follow the primitive if one is under way, else the teaming gradient (with the distance
        restriction on, first the watchdog: a pinned arm goes home)."""
        command = self._decide(obs)
        self._last_velocity_mps = command.tool_velocity_mps
        return command

    def _pinned(self, obs: Observation) -> bool:
        """Whether the tool, commanded to move, has stood still for ``STUCK_AFTER_S`` (distance
        restriction on only: the paper's policy is as the paper's)."""
        if not self.config.distance_restriction:
            return False
        moving, commanded = obs.robot.tool_velocity, self._last_velocity_mps  # sqrt(v.v): norm without its overhead
        still = math.sqrt(moving.dot(moving)) < STUCK_SPEED_MPS
        if not (still and math.sqrt(commanded.dot(commanded)) >= STUCK_COMMAND_MPS):
            self._unmoved_since_s = None
            return False
        if self._unmoved_since_s is None:
            self._unmoved_since_s = obs.t_s
        return obs.t_s - self._unmoved_since_s >= STUCK_AFTER_S - 1e-9

    def _decide(self, obs: Observation) -> RobotCommand:
        self.prediction.observe(obs)
        belief = self.prediction.belief
        self._forbidden_now = self._forbidden(obs)
        t, tool = obs.t_s, obs.robot.tool_position
        stamped = obs.task.stamped
        tol = self.motion.arrival_tolerance_m
        evasion = self._evasion(obs)
        if evasion is not None:  # give up the course and leave the hand (policy_fast's evade_within_m)
            if not self._evading:
                self.evasions.append(t)
                if self._descending and not stamped[self._stamp_box]:
                    self.aborted_stamps.append((t, self._stamp_box))
            self._follower, self._stamp_box, self._descending = None, None, False
            self._going_home = self._aborting = False
            self._evading, self._unmoved_since_s = True, None
            return RobotCommand(evasion, None, belief)
        if self._evading:  # the hand is far enough: home, as after a stamp, or on with the teaming action
            self._evading = False
            if self.config.return_home_between_stamps:
                self._go_home(t, tool)
                return RobotCommand(self._follower.command(t, tool), None, belief)
        if self._pinned(obs):  # give up the course (a primitive or the teaming action) and go home
            self.stuck_retreats.append(t)
            self._stamp_box, self._descending, self._aborting, self._unmoved_since_s = None, False, False, None
            self._go_home(t, tool, dwell_s=STUCK_HOME_DWELL_S)
            return RobotCommand(self._follower.command(t, tool), None, belief)
        if self._follower is not None:
            if self._descending and stamped[self._stamp_box]:
                self._descending = False  # touched: the rest is backing up
            if self._descending and self.should_abort(obs, self._stamp_box):
                self._abort_stamp(t, tool)
            if not self._follower.finished(t, tool, tol):
                return RobotCommand(self._follower.command(t, tool), self._stamp_box, belief)
            # a primitive that ends without its touch registering (a stamp the monitor held back) is no
            # longer descending: the next follower (home, retreat) has no stamp box to watch
            self._follower, self._stamp_box, self._descending = None, None, False
            if self._going_home or self._aborting:
                self._going_home = self._aborting = False
            elif self.config.return_home_between_stamps:
                self._go_home(t, tool)
                return RobotCommand(self._follower.command(t, tool), None, belief)
        unstamped = ~stamped
        home = self.task.home_tool_position
        if not unstamped.any():
            if np.linalg.norm(tool - home) > tol:
                self._go_home(t, tool)
                return RobotCommand(self._follower.command(t, tool), None, belief)
            return RobotCommand(_ZERO, None, belief)
        # Robot goals reached: within epsilon of an unstamped box's approach point.
        distance = np.linalg.norm(self.task.approach - tool, axis=1)
        for k in np.flatnonzero(unstamped & (distance <= self.config.epsilon_m)):
            # the same rule that abandons a descent decides whether one starts: a scheduler
            # that would abandon it on the next tick (policy_fast, the hand close) does not begin it
            if not self.should_abort(obs, int(k)):
                self._start_stamp(t, tool, int(k))
                return RobotCommand(self._follower.command(t, tool), int(k), belief)
        if obs.task.tied.all():
            user_belief, restricted = np.ones(1), self._no_restriction
        else:
            user_belief, restricted = belief, self.task.restricted
        done = stamped if self._forbidden_now is None else stamped | self._forbidden_now
        result = teaming_action(user_belief, tool, self._targets, restricted,
                                robot_goal_done=done, standoff_target=home,
                                max_speed_mps=self.config.max_speed_mps)
        velocity, goal = _action_and_goal(result)
        return RobotCommand(self.shape_velocity(obs, result, velocity), goal, belief)

    def _evasion(self, obs: Observation) -> NDArray[np.float64] | None:
        """The tool velocity that leaves a hand too close, or None to go on (the paper's policy never
        evades: None)."""
        return None

    def should_abort(self, obs: Observation, box: int) -> bool:
        """Abandon the descent onto ``box``: the person is likely working on it (or, with the
        distance restriction, the box is forbidden by where the hand is)."""
        forbidden = self._forbidden_now
        if forbidden is not None and forbidden[box]:
            return True
        return self._belief_on(box, obs) >= self.config.abort_belief

    def shape_velocity(self, obs: Observation, result: TeamingAction,
                       velocity: NDArray[np.float64]) -> NDArray[np.float64]:
        """The teaming action's velocity as commanded (the paper's policy: unchanged)."""
        return velocity

    def _go_home(self, t: float, tool: NDArray[np.float64], dwell_s: float = 0.0) -> None:
        self._follower = TrajectoryFollower(
            move_to(tool, self.task.home_tool_position, self.motion,
                    via_height_m=float(self.task.approach[0, 2]), pause_at_end_s=dwell_s),
            t, self.motion.tracking_gain_per_s)
        self._going_home = True


def _action_and_goal(result: TeamingAction) -> tuple[NDArray[np.float64], int | None]:
    """The velocity of a teaming decision and the robot goal most of the belief heads for."""
    if result.standoff_belief >= result.robot_goal_belief.max(initial=0.0):
        return result.action_mps, None
    return result.action_mps, int(np.argmax(result.robot_goal_belief))
