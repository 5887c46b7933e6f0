"""``policy_fast``: the paper's teaming policy made quick, beyond the paper.

The paper's policy never came under 8 cm but was the slowest robot (64.6 s vs
46.4 s for fixed), and the paper names the open problem of a policy as fast
as the others that keeps its zero collisions. This scheduler keeps the
paper's decision rule (hindsight-optimisation teaming over the belief, goal
restriction set, re-planned every tick) and changes how it moves:

- no return home between stamps: after backing up from a box it goes on to
  the next (the goal set is re-evaluated at once), unless
  ``return_home_between_stamps`` (the fast safe scheduler of docs/safety.md);
- a speed profile from the belief: full speed when the belief agrees on where
  the robot should go (the belief mass heading for the chosen robot goal),
  slower when it is split, since a split belief is when the person's next
  move matters most;
- speed and separation monitoring (ISO/TS 15066 style) on the tracked hand:
  the part of the motion that closes in on the hand falls linearly from
  ``slow_within_m`` to zero at ``stop_within_m`` (passing by and moving away
  stay free, so the robot never freezes in the person's way), and a descent is
  abandoned when the hand comes within ``stop_within_m``;
- with ``evade_within_m`` (off by default), a hand that close makes it give up its
  course and leave it, straight away, until the hand is farther by ``EVADE_RELEASE_M``.
Because it departs from the paper's method it has its own name.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from teaming.inference.restriction import TeamingAction
from teaming.schedulers.base import Observation, PredictorConfig
from teaming.schedulers.motion import MotionConfig
from teaming.schedulers.policy import PolicyConfig, PolicyScheduler
from teaming.schedulers.registry import register
from teaming.schema import Range, check_fields, param


_LENGTH = Range(0, math.inf, "m", "a length", open_low=True)
_ZERO_VELOCITY = np.zeros(3)
_LEVEL_HOMEWARD = np.array([-1.0, 0.0, 0.0])
"""Away from the person (who sits at +x), level: an evasion's direction when nothing else gives one."""
EVADE_RELEASE_M = 0.05
"""An evasion ends once the hand is this much farther than ``evade_within_m``, so a hand at the edge
does not switch the robot between leaving and its course every tick [prior]."""


@dataclass(frozen=True)
class FastPolicyConfig:
    """Parameters of ``policy_fast`` ([policy_fast] section)."""

    max_speed_mps: float = param(0.45, Range(0, math.inf, "m/s", "a speed", open_low=True))
    """Tool speed far from targets with a confident belief (FACTS.md: 0.2-0.5 m/s in HRI)."""
    min_speed_fraction: float = param(0.5, Range(0, 1, what="a fraction"))
    """Fraction of ``max_speed_mps`` kept when no belief mass agrees on the robot's goal."""
    slow_within_m: float = param(0.35, _LENGTH)
    """Tracked hand closer than this to the tool slows the robot (m)."""
    stop_within_m: float = param(0.15, _LENGTH)
    """Tracked hand this close stops the robot and abandons a descent (m)."""
    epsilon_m: float = param(0.02, _LENGTH)
    """A robot goal is reached when the tool is this close to it (m)."""
    abort_belief: float = param(0.5, Range(0, 1, what="a probability", open_low=True))
    """No descent onto a box the person is this likely to be working on."""
    distance_restriction: bool = False
    """``[policy] distance_restriction`` for this scheduler: forbid the boxes the tracked hand is at
    or heading for within ``restriction_clearance_m``, retreat home when none is left."""
    restriction_clearance_m: float = param(0.15, Range(0, 10.0, "m", "a length"))
    """``[policy] restriction_clearance_m`` for this scheduler [prior]."""
    hand_uncertainty_m: float = param(0.075, Range(0, 10.0, "m", "a length"))
    """``[policy] hand_uncertainty_m`` for this scheduler [prior]."""
    restriction_release_s: float = param(0.5, Range(0, 60.0, "s", "a duration"))
    """``[policy] restriction_release_s`` for this scheduler [prior]."""
    return_home_between_stamps: bool = False
    """``[policy] return_home_between_stamps`` for this scheduler: go home after every stamp, as the
    paper's policy does (False: straight on to the next box, this scheduler's own motion). Straight on
    across a row at the stamp's height, holding the hand's heading, can wind the wrist onto J6 and
    J7's limits, from where the arm no longer comes down onto the boxes at the row's ends; near
    home the heading is free and the posture comes back (docs/calibration.md)."""

    evade_within_m: float = param(0.0, Range(0, 10.0, "m", "a length"))
    """Leave a tracked hand closer than this to the tool (centre to centre), at ``max_speed_mps``
    straight away from it (never downward; toward home, level, from a hand over the tool), giving up
    the stamp or the move under way; ``0``: never.
    The monitor lets motion straight away from the hand through even in a protective stop, so the
    robot opens the gap a person waiting at, or tying beside, the robot's box closes. It stops once
    the hand is ``EVADE_RELEASE_M`` farther, then goes home as after a stamp if it goes home
    between stamps [prior; the safety evaluation's fast safe scheduler: 0.25 m, about
    ``restriction_clearance_m`` plus ``hand_uncertainty_m``, the radius in which the restriction
    forbids a box; docs/calibration.md]."""

    def __post_init__(self) -> None:
        check_fields(self)
        if self.stop_within_m >= self.slow_within_m:
            raise ValueError(f"FastPolicyConfig.stop_within_m = {self.stop_within_m!r}: "
                             f"expected less than slow_within_m = {self.slow_within_m!r}")


@register("policy_fast")
class FastPolicyScheduler(PolicyScheduler):
    """The teaming policy with continuous motion, a belief speed profile and separation monitoring."""

    config_section = "policy_fast"
    config_class = FastPolicyConfig

    def __init__(self, motion: MotionConfig | None = None, predictor: PredictorConfig | None = None,
                 policy_fast: FastPolicyConfig | None = None, **_: object):
        self.fast = policy_fast or FastPolicyConfig()
        motion = motion or MotionConfig()
        super().__init__(
            motion=replace(motion, transit_speed_mps=max(motion.transit_speed_mps, self.fast.max_speed_mps)),
            predictor=predictor,
            policy=PolicyConfig(max_speed_mps=self.fast.max_speed_mps, epsilon_m=self.fast.epsilon_m,
                                abort_belief=self.fast.abort_belief,
                                return_home_between_stamps=self.fast.return_home_between_stamps,
                                distance_restriction=self.fast.distance_restriction,
                                restriction_clearance_m=self.fast.restriction_clearance_m,
                                hand_uncertainty_m=self.fast.hand_uncertainty_m,
                                restriction_release_s=self.fast.restriction_release_s))

    def _hand_distance(self, obs: Observation) -> float:
        hand = obs.tracked_hand
        if hand.state == "lost":
            return 0.0  # a lost hand could be anywhere: be as careful as if it were close
        return float(np.linalg.norm(np.asarray(hand.position) - obs.robot.tool_position))

    def _evasion(self, obs: Observation) -> NDArray[np.float64] | None:
        """Straight away from a tracked hand within ``evade_within_m`` at ``max_speed_mps``, until it
        is ``EVADE_RELEASE_M`` farther; None otherwise. Where away points down (into the boxes and the
        table) only its horizontal part, and where the hand is over the tool within its uncertainty
        (``hand_uncertainty_m``: that part is then the tracker's noise) toward home, level. A hand
        lost during an evasion gives no direction: the robot holds still, still evading, until it
        is seen again (the monitor stops it too)."""
        f = self.fast
        hand = obs.tracked_hand
        if f.evade_within_m <= 0.0:
            return None
        if hand.state == "lost":
            return _ZERO_VELOCITY.copy() if self._evading else None
        tool = obs.robot.tool_position
        away = tool - np.asarray(hand.position, dtype=float)
        distance = math.sqrt(away.dot(away))
        if distance >= f.evade_within_m + (EVADE_RELEASE_M if self._evading else 0.0):
            return None
        if away[2] < 0.0 or distance == 0.0:  # level, never down
            away = np.array([away[0], away[1], 0.0])
            if math.sqrt(away.dot(away)) < f.hand_uncertainty_m:
                home = self.task.home_tool_position
                away = np.array([home[0] - tool[0], home[1] - tool[1], 0.0])
        norm = math.sqrt(away.dot(away))
        away = away / norm if norm > 0.0 else _LEVEL_HOMEWARD
        return f.max_speed_mps * away

    def should_abort(self, obs: Observation, box: int) -> bool:
        """Abandon the descent if the person is likely on the box or their hand is close."""
        return super().should_abort(obs, box) or self._hand_distance(obs) <= self.fast.stop_within_m

    def shape_velocity(self, obs: Observation, result: TeamingAction,
                       velocity: NDArray[np.float64]) -> NDArray[np.float64]:
        """Scale by belief agreement; near the hand, remove the part of the motion toward it.

        Motion along or away from the hand is kept, so the robot can always pass
        by or leave; only closing in is slowed, to zero at ``stop_within_m``.
        """
        f = self.fast
        agreement = float(result.robot_goal_belief.max(initial=0.0))
        velocity = velocity * (f.min_speed_fraction + (1.0 - f.min_speed_fraction) * agreement)
        distance = self._hand_distance(obs)
        if distance >= f.slow_within_m:
            return velocity
        allowed = np.clip((distance - f.stop_within_m) / (f.slow_within_m - f.stop_within_m), 0.0, 1.0)
        hand = np.asarray(obs.tracked_hand.position, dtype=float)
        toward = hand - obs.robot.tool_position
        norm = np.linalg.norm(toward)
        if norm == 0.0 or obs.tracked_hand.state == "lost":
            return velocity * allowed
        toward /= norm
        closing = max(0.0, float(velocity @ toward))
        return velocity - (1.0 - allowed) * closing * toward
