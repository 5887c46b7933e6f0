"""policy_fast's evasion (``[policy_fast] evade_within_m``): a tracked hand too close to the tool makes the
robot give up its course and leave it, straight away and never downward, until the hand is farther by the
release margin; then it goes home as after a stamp. Off (0) by default, when nothing changes."""

from __future__ import annotations

import numpy as np
import pytest

from scheduler_harness import DT, HOME, TOPS, Hand, KinematicRobot, observation, task_view
from teaming.schedulers.policy_fast import EVADE_RELEASE_M, FastPolicyConfig, FastPolicyScheduler

RADIUS_M = 0.25
FAR_HAND = np.array([1.35, 0.0, 0.9])


def scheduler(radius_m: float = RADIUS_M, home_between: bool = True) -> FastPolicyScheduler:
    s = FastPolicyScheduler(policy_fast=FastPolicyConfig(
        distance_restriction=True, return_home_between_stamps=home_between, evade_within_m=radius_m))
    s.reset(task_view(), np.random.default_rng(0))
    return s


def at(robot: KinematicRobot, position) -> KinematicRobot:
    robot.tool = np.array(position, dtype=float)
    return robot


def test_a_hand_within_the_radius_sends_the_tool_straight_away_at_full_speed() -> None:
    s, robot = scheduler(), at(KinematicRobot(), TOPS[1] + [0, 0, 0.15])
    hand = robot.tool + [0.12, 0.16, 0.0]  # 0.2 m off, level with the tool
    v = s.act(observation(0.02, robot, Hand(hand))).tool_velocity_mps
    away = (robot.tool - hand) / np.linalg.norm(robot.tool - hand)
    assert v == pytest.approx(s.fast.max_speed_mps * away)
    assert s.evasions == [pytest.approx(0.02)]


def test_a_hand_above_the_tool_sends_it_sideways_not_down() -> None:
    s, robot = scheduler(), at(KinematicRobot(), TOPS[2] + [0, 0, 0.02])
    hand = robot.tool + [0.1, 0.0, 0.1]  # above and on the person's side: away points down
    v = s.act(observation(0.02, robot, Hand(hand))).tool_velocity_mps
    assert v[2] == 0.0 and v[0] < 0.0 and np.linalg.norm(v) == pytest.approx(s.fast.max_speed_mps)


@pytest.mark.parametrize("over", [[0.0, 0.0, 0.1], [0.03, -0.02, 0.12], [0.0, 0.0, 0.0]])
def test_a_hand_right_over_the_tool_sends_it_home_level_never_up_into_it(over) -> None:
    """Within the hand's uncertainty of straight over the tool the horizontal part of "away" is the
    tracker's noise: the tool goes toward home, level, not up into the hand (which would close on it
    at nearly full speed), at most a few mm/s toward it where the hand is off the vertical."""
    s, robot = scheduler(), at(KinematicRobot(), TOPS[2] + [0, 0, 0.02])
    hand = robot.tool + over
    v = s.act(observation(0.02, robot, Hand(hand))).tool_velocity_mps
    assert v[2] == 0.0 and np.linalg.norm(v) == pytest.approx(s.fast.max_speed_mps)
    toward = hand - robot.tool
    if np.linalg.norm(toward) > 0:
        assert v @ toward / np.linalg.norm(toward) < 0.02 * s.fast.max_speed_mps
    homeward = (HOME - robot.tool)[:2]
    assert v[:2] == pytest.approx(s.fast.max_speed_mps * homeward / np.linalg.norm(homeward))


def test_a_hand_lost_while_evading_holds_the_robot_still_until_it_is_seen_again() -> None:
    s, robot = scheduler(), at(KinematicRobot(), TOPS[1] + [0, 0, 0.15])
    near = robot.tool + [0.2, 0.0, 0.0]
    s.act(observation(0.02, robot, Hand(near)))
    lost = s.act(observation(0.04, robot, Hand(near, state="lost"))).tool_velocity_mps
    assert np.all(lost == 0.0) and s._evading and len(s.evasions) == 1
    again = s.act(observation(0.06, robot, Hand(near))).tool_velocity_mps
    assert again[0] < 0 and len(s.evasions) == 1  # the same evasion goes on


@pytest.mark.parametrize("hand", [Hand(TOPS[1] + [0, 0, 0.25], state="lost"), Hand(FAR_HAND)])
def test_a_lost_or_a_far_hand_is_not_evaded(hand: Hand) -> None:
    s, robot = scheduler(), at(KinematicRobot(), TOPS[1] + [0, 0, 0.15])
    s.act(observation(0.02, robot, hand))
    assert s.evasions == []


def test_off_by_default_nothing_evades() -> None:
    s, robot = scheduler(radius_m=0.0), at(KinematicRobot(), TOPS[1] + [0, 0, 0.15])
    s.act(observation(0.02, robot, Hand(robot.tool + [0.05, 0.0, 0.0])))
    assert s.evasions == [] and FastPolicyConfig().evade_within_m == 0.0


def test_a_descent_under_way_is_given_up_and_counted_as_aborted() -> None:
    s, robot = scheduler(), at(KinematicRobot(), TOPS[0] + [0, 0, 0.15])
    robot.stamped[:] = [False, True, True, True]
    far = Hand(FAR_HAND)
    for i in range(1, 6):  # at box 0's approach point with the hand far: the descent starts
        robot.apply(s.act(observation(i * DT, robot, far)).tool_velocity_mps)
    assert s.started_stamps and s.started_stamps[0][1] == 0
    close = Hand(robot.tool + [0.15, 0.1, 0.0])
    command = s.act(observation(6 * DT, robot, close))
    assert command.goal_box is None and s.aborted_stamps[-1][1] == 0
    assert command.tool_velocity_mps[2] >= 0.0


def test_it_leaves_until_the_release_margin_then_goes_home() -> None:
    s, robot = scheduler(), at(KinematicRobot(), TOPS[1] + [0, 0, 0.15])
    hand = Hand(robot.tool + [0.2, 0.0, 0.0])  # a still hand 0.2 m away on the person's side
    seen = []  # (distance at the tick, evading after it)
    for i in range(1, 60):
        distance = np.linalg.norm(robot.tool - hand.position)
        robot.apply(s.act(observation(i * DT, robot, hand)).tool_velocity_mps)
        seen.append((distance, s._evading))
    evading = [d for d, e in seen if e]
    after = [d for d, e in seen if not e]
    # it left while the hand was within the radius plus the release margin, and stopped at the margin
    assert max(evading) < RADIUS_M + EVADE_RELEASE_M <= min(after)
    assert len(s.evasions) == 1
    assert np.diff(evading) == pytest.approx(s.fast.max_speed_mps * DT)  # at full speed, straight away
    # then home, as after a stamp
    assert s._going_home
    assert np.linalg.norm(robot.tool - HOME) < np.linalg.norm(TOPS[1] + [0, 0, 0.15] - HOME)


def test_without_going_home_between_stamps_it_takes_up_the_teaming_action() -> None:
    s, robot = scheduler(home_between=False), at(KinematicRobot(), TOPS[1] + [0, 0, 0.15])
    hand = Hand(robot.tool + [0.2, 0.0, 0.0])
    evading_ticks = 0
    for i in range(1, 60):
        robot.apply(s.act(observation(i * DT, robot, hand)).tool_velocity_mps)
        if not s._evading:
            break
        evading_ticks += 1
    assert s.evasions == [pytest.approx(DT)] and evading_ticks > 1  # it did evade, for a while
    s.act(observation(61 * DT, robot, hand))
    assert not s._going_home and not s._evading
