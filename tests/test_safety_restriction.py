"""Restriction by distance and the retreat that replaces a stall: the situations that stalled or collided."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from scheduler_harness import DT, HOME, TIE_OFFSET, TOPS, Hand, KinematicRobot, observation, task_view
from teaming.inference.restriction import distance_restriction
from teaming.schedulers.policy import PolicyConfig, PolicyScheduler

FAR_HAND = np.array([1.35, 0.0, 0.9])
"""A hand at rest on the person's side, away from every box."""


def test_a_hand_at_a_box_forbids_it_and_a_hand_9_cm_from_a_neighbour_forbids_that_too():
    boxes = np.array([[0.9, y, 0.815] for y in (0.0, 0.2)])
    hand = boxes[1] + [0.0, -0.09, 0.0]          # 9 cm from box 1, 11 cm from box 0
    assert distance_restriction(hand, 0.0, boxes, 0.15).tolist() == [True, True]
    assert distance_restriction(boxes[0] + [0.0, -0.3, 0.0], 0.0, boxes, 0.15).tolist() == [False, False]


def test_the_uncertainty_widens_the_clearance():
    boxes = np.array([[0.9, 0.0, 0.815]])
    hand = boxes[0] + [0.0, 0.2, 0.0]
    assert not distance_restriction(hand, 0.0, boxes, 0.15)[0]
    assert distance_restriction(hand, 0.06, boxes, 0.15)[0]


def test_heading_for_a_box_forbids_its_neighbours_within_the_clearance():
    boxes = np.array([[0.9, y, 0.815] for y in (0.0, 0.12, 0.5)])
    far = np.array([1.4, 0.0, 0.9])
    assert distance_restriction(far, 0.0, boxes, 0.15, goal_belief=[0.9, 0.05, 0.05]).tolist() == [True, True, False]


def scheduler(distance: bool) -> PolicyScheduler:
    s = PolicyScheduler(policy=PolicyConfig(distance_restriction=distance))
    s.reset(task_view(), np.random.default_rng(0))
    return s


def run(s: PolicyScheduler, robot: KinematicRobot, hand_at, ticks: int, t0: float = 0.0, tied=None):
    """Run ``ticks`` ticks with the hand given by ``hand_at(t)``; the commands' goal boxes and tool positions."""
    goals, tools = [], []
    for i in range(1, ticks + 1):
        t = t0 + i * DT
        command = s.act(observation(t, robot, hand_at(t), tied))
        robot.apply(command.tool_velocity_mps)
        goals.append(command.goal_box)
        tools.append(robot.tool.copy())
    return goals, np.array(tools)


def test_the_person_waiting_at_the_robots_last_box_makes_it_retreat_then_resume():
    s, robot = scheduler(True), KinematicRobot()
    robot.stamped[:] = [True, True, True, False]
    waiting = Hand(TOPS[3] + TIE_OFFSET)
    goals, tools = run(s, robot, lambda t: waiting, 150)
    assert not robot.stamped[3]
    assert all(g is None for g in goals)
    assert np.min(np.linalg.norm(tools - waiting.position, axis=1)) > 0.3   # it kept away at home
    # the person leaves: the box is allowed again and the robot stamps it (no stall)
    goals, _ = run(s, robot, lambda t: Hand(FAR_HAND), 400, t0=3.0)
    assert robot.stamped[3]


def test_a_hand_9_cm_from_the_robots_box_keeps_the_robot_off_it():
    s, robot = scheduler(True), KinematicRobot()
    robot.stamped[:] = [True, True, False, True]
    near = Hand(TOPS[2] + [0.0, -0.09, 0.03])      # beside box 2, on box 1's side
    goals, tools = run(s, robot, lambda t: near, 200)
    assert not robot.stamped[2]
    assert 2 not in goals
    assert not any(k == 2 for _, k in s.started_stamps)


def test_the_paper_policy_without_the_switch_is_unchanged_by_it():
    on, off = scheduler(False), PolicyScheduler()
    off.reset(task_view(), np.random.default_rng(0))
    r1, r2 = KinematicRobot(), KinematicRobot()
    hand = lambda t: Hand(TOPS[1] + TIE_OFFSET)
    g1, t1 = run(on, r1, hand, 100)
    g2, t2 = run(off, r2, hand, 100)
    assert g1 == g2 and np.array_equal(t1, t2)


def test_a_lost_track_forbids_every_box_until_the_hand_is_seen_again():
    s, robot = scheduler(True), KinematicRobot()
    lost = Hand(TOPS[0] + TIE_OFFSET, state="lost", age_s=1.2, new_sample=False)
    goals, tools = run(s, robot, lambda t: lost, 100)
    assert not robot.stamped.any() and not s.started_stamps
    assert all(g is None for g in goals)
    assert np.linalg.norm(tools[-1] - HOME) < 0.02
    run(s, robot, lambda t: Hand(FAR_HAND), 300, t0=2.0)
    assert robot.stamped.any()


def _edge_hand(t: float) -> Hand:
    """A hand tying box 1 whose sample ages as a 30 Hz, 66 ms tracker's do at 50 Hz control: the
    restriction's radius about it (clearance + uncertainty + 1 m/s x age) crosses box 2, 0.30 m away,
    on some ticks and not on others."""
    age = 0.066 + (t % (1 / 30))
    return Hand(TOPS[1] + [0.0, 0.0, 0.0], age_s=age)


def _forbidden_box_2(s: PolicyScheduler, robot: KinematicRobot, hand_at, ticks: int, t0: float = 0.0) -> list[bool]:
    out = []
    for i in range(1, ticks + 1):
        t = t0 + i * DT
        robot.apply(s.act(observation(t, robot, hand_at(t))).tool_velocity_mps)
        out.append(bool(s._forbidden_now[2]))
    return out


def test_a_hand_at_the_clearances_edge_forbids_the_box_steadily_not_every_other_tick():
    raw = [distance_restriction(_edge_hand(i * DT).position, 0.075 + _edge_hand(i * DT).age_s, TOPS, 0.15)[2]
           for i in range(1, 101)]
    assert 0 < sum(raw) < len(raw)  # the situation: the bare rule flickers on box 2
    for release_s, steady in ((0.5, True), (0.0, False)):
        s, robot = scheduler(True), KinematicRobot()
        s.config = replace(s.config, restriction_release_s=release_s)
        robot.stamped[:] = [True, False, False, True]
        forbidden = _forbidden_box_2(s, robot, _edge_hand, 100)
        first = forbidden.index(True)
        changes = sum(a != b for a, b in zip(forbidden[first:], forbidden[first + 1:]))
        assert (changes == 0) is steady, (release_s, changes)  # the dwell holds it; without it, it flickers


def test_a_forbidden_box_is_released_once_clear_for_the_dwell():
    s, robot = scheduler(True), KinematicRobot()
    s.config = replace(s.config, restriction_release_s=0.5)
    robot.stamped[:] = [True, True, False, True]
    near = Hand(TOPS[2] + TIE_OFFSET)
    assert all(_forbidden_box_2(s, robot, lambda t: near, 10))
    after = _forbidden_box_2(s, robot, lambda t: Hand(FAR_HAND), 40, t0=10 * DT)
    assert after == [True] * 25 + [False] * 15  # clear from the first far tick; released 0.5 s (25 ticks) on


@pytest.mark.parametrize("field", ["restriction_clearance_m", "hand_uncertainty_m", "restriction_release_s"])
def test_negative_lengths_are_refused(field):
    with pytest.raises(ValueError, match=field):
        replace(PolicyConfig(), **{field: -0.1})


class PinnedRobot(KinematicRobot):
    """A tool that does not move while ``pinned`` (an arm held at a joint limit on its way)."""

    pinned = False

    def apply(self, v):
        if self.pinned:
            self.velocity = np.zeros(3)
            return
        super().apply(v)


def test_a_pinned_arm_is_sent_home_after_the_watchdog_time_and_then_stamps_the_box():
    from teaming.schedulers.policy import STUCK_AFTER_S, STUCK_HOME_DWELL_S

    s, robot = scheduler(True), PinnedRobot()
    robot.stamped[:] = [False, True, True, True]
    run(s, robot, lambda t: Hand(FAR_HAND), 30)          # on its way to box 0
    robot.pinned = True
    ticks = round(STUCK_AFTER_S / DT)
    goals, _ = run(s, robot, lambda t: Hand(FAR_HAND), ticks - 1, t0=30 * DT)
    assert not s.stuck_retreats and all(g == 0 for g in goals)   # still trying, under the watchdog time
    goals, _ = run(s, robot, lambda t: Hand(FAR_HAND), 3, t0=(29 + ticks) * DT)
    assert len(s.stuck_retreats) == 1 and goals[-1] is None        # gave up: home
    robot.pinned = False
    goals, tools = run(s, robot, lambda t: Hand(FAR_HAND), 1000, t0=(32 + ticks) * DT)
    at_home = np.linalg.norm(tools - HOME, axis=1) < 0.02
    arrived = int(np.flatnonzero(at_home)[0])                       # it went home
    left = arrived + int(np.flatnonzero(~at_home[arrived:])[0])
    assert (left - arrived) * DT >= STUCK_HOME_DWELL_S - DT         # waited there the dwell, then left
    assert robot.stamped[0]                                         # and stamped the box


def test_the_paper_policy_has_no_watchdog():
    s, robot = scheduler(False), PinnedRobot()
    robot.stamped[:] = [False, True, True, True]
    robot.pinned = True
    goals, _ = run(s, robot, lambda t: Hand(FAR_HAND), 300)
    assert not s.stuck_retreats and all(g == 0 for g in goals)


def test_once_every_box_is_tied_a_hand_at_rest_within_the_radius_no_longer_holds_the_robot_off():
    """A late tracker's sample age (0.35 s: 0.575 m radius) widens the restriction over the boxes by
    a resting hand; while the person has a box left it keeps the robot off, once all are tied it ends."""
    resting = Hand(TOPS[1] + [0.45, 0.0, 0.0], age_s=0.35)          # 0.45 m from box 1, 0.54 m from box 0
    all_tied, one_left = np.ones(4, dtype=bool), np.array([True, True, True, False])
    s, robot = scheduler(True), KinematicRobot()
    robot.stamped[:] = [False, False, True, True]
    run(s, robot, lambda t: resting, 400, tied=one_left)
    assert not robot.stamped[:2].any() and not s.started_stamps
    s, robot = scheduler(True), KinematicRobot()
    robot.stamped[:] = [False, False, True, True]
    run(s, robot, lambda t: resting, 1500, tied=all_tied)
    assert robot.stamped.all()
