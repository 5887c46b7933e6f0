"""What each scheduler does in a given situation: its mechanism, never a study's outcome.

The schedulers are driven with hand-built observations (``scheduler_harness``), with the
predictor replaced by a belief the test sets where the rule under test reads a belief, and
with a few short real trials where the mechanism lives in the whole loop. No test here
says which method collides less or finishes sooner: those are findings of replicated
studies (issue 18). Each test's comment names the bug it catches.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from scheduler_harness import DT, HOME, TIE_OFFSET, TOPS, Hand, KinematicRobot, observation, task_view
from teaming.config import ExperimentConfig
from teaming.episode import build_trial, make_condition_scheduler, run_episode
from teaming.human.reach import minimum_jerk_position
from teaming.schedulers.base import RobotCommand, Scheduler
from teaming.schedulers.plan import PlanConfig
from teaming.schedulers.policy import PolicyConfig, PolicyScheduler
from teaming.schedulers.policy_fast import FastPolicyConfig
from teaming.schedulers.registry import make

FAR_HAND = np.array([1.45, 0.0, 0.95])  # at rest, out of reach of the tool at every box
APPROACH = TOPS + [0, 0, 0.15]  # the harness's approach points (task_view)
POLICIES = ["policy", "policy_fast"]
FEW = settings(max_examples=25)


class SetBelief:
    """Stands in for the predictor: the belief is whatever the test sets (``belief``, (4,))."""

    def __init__(self, belief):
        self.belief = np.asarray(belief, dtype=float)

    def observe(self, obs):
        return self.belief


def with_belief(scheduler, belief):
    """Give ``scheduler`` (reset) a belief the test controls; returns the stand-in."""
    scheduler.prediction = SetBelief(belief)
    return scheduler.prediction


def policy_with_threshold(name: str, abort_belief: float):
    """``policy`` or ``policy_fast`` with its descent threshold at ``abort_belief``, reset."""
    if name == "policy":
        scheduler = make(name, policy=PolicyConfig(abort_belief=abort_belief))
    else:
        scheduler = make(name, policy_fast=FastPolicyConfig(abort_belief=abort_belief))
    scheduler.reset(task_view(), np.random.default_rng(0))
    return scheduler


def belief_on(box: int, probability: float):
    """A belief with ``probability`` on ``box`` and the rest spread evenly over the others."""
    belief = np.full(4, (1.0 - probability) / 3)
    belief[box] = probability
    return belief


# -- policy: the descent guard ----------------------------------------------------------------

# Catches: a descent started whatever the belief (guard missing), a strict ">" where the rule
# is "at or above", or a threshold hard-coded instead of read from the scheduler's config.
@pytest.mark.parametrize("name", POLICIES)
@FEW
@given(box=st.integers(0, 3), threshold=st.floats(0.05, 0.95), probability=st.floats(0.0, 1.0))
@example(box=1, threshold=0.5, probability=0.5)  # exactly at the threshold: no descent
@example(box=2, threshold=0.5, probability=np.nextafter(0.5, 0.0))  # just under it: descent
def test_policy_starts_a_descent_only_on_a_box_believed_below_its_threshold(name, box, threshold,
                                                                            probability):
    scheduler = policy_with_threshold(name, threshold)
    with_belief(scheduler, belief_on(box, probability))
    robot = KinematicRobot()
    robot.tool = APPROACH[box].copy()  # the robot goal of `box` reached
    command = scheduler.act(observation(DT, robot, Hand(FAR_HAND)))
    started = [k for _, k in scheduler.started_stamps]
    if probability < threshold:
        assert started == [box] and command.goal_box == box
    else:
        assert started == []


# Catches: the guard reading anything but the belief the tracked hand produced (a stale or
# uniform belief), or the predictor not concentrating on a hand held at a box. The tool is
# held at the box's approach point for a second, after the hand has tied there for two.
@pytest.mark.parametrize("name", POLICIES)
@pytest.mark.parametrize("box", [0, 1, 2, 3])
def test_policy_never_descends_onto_the_box_the_tracked_hand_is_at(name, box):
    scheduler = make(name)
    scheduler.reset(task_view(), np.random.default_rng(0))
    noise = np.random.default_rng(box)
    robot = KinematicRobot()
    n_settle, n_hold = int(2.0 / DT), int(1.0 / DT)
    for i in range(n_settle + n_hold):
        if i == n_settle:
            robot.tool = APPROACH[box].copy()
        hand = Hand(TOPS[box] + TIE_OFFSET + noise.normal(0.0, 0.005, 3))  # Kinect-like jitter
        scheduler.act(observation((i + 1) * DT, robot, hand))  # the tool is held, not moved
    assert scheduler.prediction.belief[box] >= scheduler.config.abort_belief
    assert box not in [k for _, k in scheduler.started_stamps]


def start_descent(name: str, box: int = 1):
    """A policy at ``box``'s approach point with no belief on it: it starts the stamp."""
    scheduler = make(name)
    scheduler.reset(task_view(), np.random.default_rng(0))
    belief = with_belief(scheduler, belief_on(box, 0.0))
    robot = KinematicRobot()
    robot.tool = APPROACH[box].copy()
    robot.apply(scheduler.act(observation(DT, robot, Hand(FAR_HAND))).tool_velocity_mps)
    assert [k for _, k in scheduler.started_stamps] == [box]
    return scheduler, belief, robot


def run(scheduler, robot, hand, t0_s: float, duration_s: float, tied=None):
    """Drive the kinematic robot with ``scheduler`` for ``duration_s``; the tool heights (m)."""
    heights = []
    for i in range(int(round(duration_s / DT))):
        command = scheduler.act(observation(t0_s + (i + 1) * DT, robot, hand, tied))
        robot.apply(command.tool_velocity_mps)
        heights.append(robot.tool[2])
    return np.array(heights)


# Catches: a descent that goes on down onto a box the person has become likely to be at (no
# abandon, or abandon only strictly above the threshold), and an abandon that still touches.
@pytest.mark.parametrize("name", POLICIES)
def test_a_descent_is_abandoned_once_the_belief_on_its_box_reaches_the_threshold(name):
    scheduler, belief, robot = start_descent(name, box=1)
    run(scheduler, robot, Hand(FAR_HAND), DT, 0.2)  # on the way down, not touched yet
    assert not robot.stamped[1] and robot.tool[2] < APPROACH[1, 2] - 0.01
    belief.belief = belief_on(1, scheduler.config.abort_belief)
    abandon_height = robot.tool[2]
    heights = run(scheduler, robot, Hand(FAR_HAND), 0.22, 0.5)  # back up, before any next box
    assert [k for _, k in scheduler.aborted_stamps] == [1]
    assert not robot.stamped[1]
    assert heights.min() >= abandon_height - 0.01  # it went back up, not on down
    assert heights[-1] == pytest.approx(APPROACH[1, 2], abs=0.01)


# Catches: an abandon after the stamp has touched (the stamp is done; what is left is backing
# up, and "abandoning" it would leave the robot's bookkeeping of its goal wrong).
@pytest.mark.parametrize("name", POLICIES)
def test_a_stamp_that_has_touched_is_not_abandoned(name):
    scheduler, belief, robot = start_descent(name, box=1)
    t = DT
    while not robot.stamped[1]:
        run(scheduler, robot, Hand(FAR_HAND), t, DT)
        t += DT
        assert t < 10.0, "the descent never touched"
    belief.belief = belief_on(1, 1.0)
    run(scheduler, robot, Hand(FAR_HAND), t, 1.0)
    assert scheduler.aborted_stamps == []


# -- plan: commit at the confidence threshold ----------------------------------------------------

def reach_hand(box: int, t_s: float, reach_s: float = 1.0, start=FAR_HAND):
    """A hand that reaches from ``start`` to ``box``'s tying point in ``reach_s`` and stays there."""
    return Hand(np.asarray(minimum_jerk_position(start, TOPS[box] + TIE_OFFSET, reach_s, t_s)))


# Catches: a commitment before the top probability reaches PlanConfig.confidence_threshold
# (e.g. on the argmax alone), a commitment later than the first confident tick, a threshold
# not read from the config, and a committed box the predicted goal restricts.
@FEW
@given(box=st.integers(0, 3), threshold=st.floats(0.3, 0.95))
@example(box=0, threshold=0.5)  # the paper's 50%
def test_plan_commits_at_the_first_tick_its_confidence_reaches_the_threshold(box, threshold):
    scheduler = make("plan", plan=PlanConfig(confidence_threshold=threshold))
    scheduler.reset(task_view(), np.random.default_rng(0))
    robot = KinematicRobot()
    first_confident = None
    for i in range(int(6.0 / DT)):
        t = (i + 1) * DT
        command = scheduler.act(observation(t, robot, reach_hand(box, t)))
        if first_confident is None and command.belief.max() >= threshold:
            first_confident, belief = t, command.belief.copy()
        if scheduler.commitments:
            break
        assert not np.any(command.tool_velocity_mps), "the robot moved before committing"
    if threshold <= 0.9:  # a still hand drives the belief past 0.9 (test_schedulers_unit)
        assert first_confident is not None
    if first_confident is None:
        assert scheduler.commitments == []
        return
    commitment, = scheduler.commitments
    assert commitment["t_s"] == first_confident
    assert commitment["predicted_goal"] == int(np.argmax(belief))
    assert not task_view().restricted[commitment["predicted_goal"], commitment["box"]]


# Catches: plan watching the person once committed (the paper: "no additional human goal
# monitoring once the goal action was selected"): the same action whatever the hand does.
def test_plan_executes_a_committed_action_whatever_the_hand_does_next():
    scheduler = make("plan")
    scheduler.reset(task_view(), np.random.default_rng(0))
    robot = KinematicRobot()
    t = 0.0
    while not scheduler.commitments:
        t += DT
        robot.apply(scheduler.act(observation(t, robot, reach_hand(0, t))).tool_velocity_mps)
    committed = scheduler.commitments[0]["box"]
    at_box_0 = TOPS[0] + TIE_OFFSET
    paths = []
    for hand_box in (0, committed):  # the person stays, or moves onto the committed box
        s, r = copy.deepcopy(scheduler), copy.deepcopy(robot)
        velocities = []
        for i in range(int(30.0 / DT)):
            command = s.act(observation(t + (i + 1) * DT, r, reach_hand(hand_box, i * DT, start=at_box_0)))
            if command.goal_box != committed:
                break  # the committed action is over (the robot is home)
            r.apply(command.tool_velocity_mps)
            velocities.append(command.tool_velocity_mps)
        assert r.stamped[committed]
        paths.append(np.array(velocities))
    assert len(paths[0]) > int(2.0 / DT)
    np.testing.assert_array_equal(paths[0], paths[1])


# -- fixed: its drawn order, blind, in real trials -------------------------------------------

class Recorder(Scheduler):
    """Passes every tick to ``inner`` and keeps what it saw and answered."""

    def __init__(self, inner: Scheduler):
        self.inner, self.observations, self.commands = inner, [], []

    def reset(self, task, rng):
        self.inner.reset(task, rng)

    def act(self, obs) -> RobotCommand:
        command = self.inner.act(obs)
        self.observations.append(obs)
        self.commands.append(command)
        return command


def real_trial(condition: str, participant: int, scheduler_rng=None):
    """One default trial; the recorder, the result and the trial's TaskView."""
    config = ExperimentConfig()
    parts = build_trial(config, participant, condition)
    recorder = Recorder(make_condition_scheduler(config, condition))
    try:
        result = run_episode(parts.trial, recorder, scheduler_rng or parts.scheduler_rng)
    finally:
        parts.world.close()
    return recorder, result, parts.trial.view


def visit_order(commands) -> list[int]:
    """The boxes the robot headed for, in order, each run of ticks counted once."""
    goals = [c.goal_box for c in commands if c.goal_box is not None]
    return [g for i, g in enumerate(goals) if i == 0 or goals[i - 1] != g]


# Catches: fixed reading the person (tracker or task timing) to choose or time its boxes.
# Two participants, so two different hand trajectories; one scheduler seed for both.
@pytest.mark.slow
def test_fixed_visits_its_drawn_order_on_the_same_path_whatever_the_hand_does():
    runs = [real_trial("fixed", p, np.random.default_rng(7)) for p in (0, 1)]
    hands = [np.array([o.tracked_hand.position for o in r.observations]) for r, _, _ in runs]
    n = min(len(h) for h in hands)
    assert np.abs(hands[0][:n] - hands[1][:n]).max() > 0.1, "the two hands did not differ"
    orders = [r.inner.order for r, _, _ in runs]
    assert orders[0] == orders[1] == visit_order(runs[0][0].commands) == visit_order(runs[1][0].commands)
    assert runs[0][1].info["stamp_times_s"] == runs[1][1].info["stamp_times_s"]
    tools = [np.array([o.robot.tool_position for o in r.observations[:n]]) for r, _, _ in runs]
    np.testing.assert_array_equal(tools[0], tools[1])


# Catches, in the whole loop (real tracker, participant, task): a descent started on a box
# the belief the policy logged that tick puts at or above its threshold.
@pytest.mark.slow
@pytest.mark.parametrize("name", POLICIES)
def test_in_a_real_trial_every_descent_starts_below_the_threshold(name):
    recorder, result, _ = real_trial(name, 0)
    policy = recorder.inner
    by_time = {round(o.t_s, 9): (o, c) for o, c in zip(recorder.observations, recorder.commands)}
    assert len(policy.started_stamps) >= 4
    for t_s, box in policy.started_stamps:
        obs, command = by_time[round(t_s, 9)]
        assert obs.task.tied.all() or command.belief[box] < policy.config.abort_belief, (t_s, box)


# Catches, in the whole loop: plan choosing a box on an idle tick whose belief is not yet
# confident, or sitting idle on a tick where it was confident and had a box it could take.
@pytest.mark.slow
def test_in_a_real_trial_plan_waits_exactly_while_it_is_not_confident():
    recorder, _, view = real_trial("plan", 1)
    plan = recorder.inner
    threshold = plan.config.confidence_threshold
    starts = {round(c["t_s"], 9) for c in plan.commitments}
    idle = 0
    for obs, command, previous in zip(recorder.observations[1:], recorder.commands[1:], recorder.commands):
        unstamped = ~obs.task.stamped
        if previous.goal_box is not None or not unstamped.any() or obs.task.tied.all():
            continue  # executing or planning an action, going home at the end, or unconstrained
        goal = int(np.argmax(command.belief))
        could = command.belief[goal] >= threshold and (unstamped & ~view.restricted[goal]).any()
        assert (round(obs.t_s, 9) in starts) == could, obs.t_s
        idle += 1
    assert idle > 0 and len(plan.commitments) == 4


# -- policy_fast: what it adds to the paper's policy -------------------------------------------

def fast_and_reference(belief):
    """``policy_fast`` and the paper's policy with the same motion, goals and speed, both reset."""
    fast = make("policy_fast")
    reference = PolicyScheduler(motion=fast.motion, policy=fast.config)
    for scheduler in (fast, reference):
        scheduler.reset(task_view(), np.random.default_rng(0))
        with_belief(scheduler, belief)
    return fast, reference


def transit_command(scheduler, tool, hand) -> np.ndarray:
    """The teaming velocity at ``tool`` (transit, no primitive) with the tracked ``hand``."""
    robot = KinematicRobot()
    robot.tool = np.asarray(tool, dtype=float)
    return scheduler.act(observation(DT, robot, hand)).tool_velocity_mps


beliefs = st.lists(st.floats(0.0, 1.0), min_size=4, max_size=4).filter(lambda b: sum(b) > 1e-3).map(
    lambda b: np.asarray(b) / sum(b))
tools = st.tuples(st.floats(0.7, 1.0), st.floats(-0.6, 0.6), st.floats(0.98, 1.1)).map(np.array).filter(
    lambda x: np.linalg.norm(APPROACH - x, axis=1).min() > 0.03)  # no robot goal reached


# Catches: a speed profile that speeds the robot past the paper's policy, slows it below
# min_speed_fraction, or turns it (it scales the teaming action, never redirects it).
@FEW
@given(belief=beliefs, tool=tools)
@example(belief=np.array([1.0, 0.0, 0.0, 0.0]), tool=np.array([0.7, 0.0, 1.0]))
def test_policy_fast_far_from_the_hand_scales_the_policy_by_belief_agreement(belief, tool):
    fast, reference = fast_and_reference(belief)
    hand = Hand(FAR_HAND + [1.0, 0.0, 0.0])  # beyond slow_within_m of any tool position drawn
    u, v = transit_command(fast, tool, hand), transit_command(reference, tool, hand)
    speed = np.linalg.norm(v)
    if speed < 1e-9:
        np.testing.assert_allclose(u, 0.0, atol=1e-12)
        return
    scale = float(u @ v) / speed**2
    np.testing.assert_allclose(u, scale * v, atol=1e-12)
    assert fast.fast.min_speed_fraction - 1e-12 <= scale <= 1.0 + 1e-12
    if belief.max() == 1.0:  # one user goal, one best robot goal: full agreement, full speed
        assert scale == pytest.approx(1.0)


# Catches: separation monitoring that lets the robot close in on a hand within stop_within_m,
# slows it by more than the closing part, or freezes it when it is passing by or moving away.
@FEW
@given(belief=beliefs, tool=tools, direction=st.tuples(*[st.floats(-1, 1)] * 3), distance_m=st.floats(0.01, 0.5))
def test_policy_fast_near_the_hand_removes_only_the_motion_toward_it(belief, tool, direction, distance_m):
    toward = np.asarray(direction)
    if np.linalg.norm(toward) < 0.1:
        toward = np.array([1.0, 0.0, 0.0])
    toward = toward / np.linalg.norm(toward)
    fast, _ = fast_and_reference(belief)
    far = transit_command(copy.deepcopy(fast), tool, Hand(FAR_HAND + [1.0, 0.0, 0.0]))
    near = transit_command(fast, tool, Hand(tool + distance_m * toward))
    closing_far, closing_near = float(far @ toward), float(near @ toward)
    np.testing.assert_allclose(near - closing_near * toward, far - closing_far * toward, atol=1e-12)
    if closing_far <= 0.0 or distance_m >= fast.fast.slow_within_m:
        assert closing_near == pytest.approx(closing_far, abs=1e-12)
    else:
        assert -1e-12 <= closing_near <= closing_far + 1e-12
    if distance_m <= fast.fast.stop_within_m:
        assert closing_near <= 1e-12


# Catches: policy_fast moving on while the tracker has lost the hand (it could be anywhere).
def test_policy_fast_stops_in_transit_while_the_hand_is_lost():
    belief = belief_on(0, 0.7)
    fast, reference = fast_and_reference(belief)
    lost = Hand(FAR_HAND, state="lost")
    tool = np.array([0.8, 0.0, 1.0])
    assert np.linalg.norm(transit_command(reference, tool, lost)) > 0.01  # there is a motion to stop
    np.testing.assert_array_equal(transit_command(fast, tool, lost), 0.0)


# Catches: policy_fast not abandoning a descent when the hand comes within stop_within_m of the
# tool, and the paper's policy abandoning one for the hand alone (its rule is the belief only).
@pytest.mark.parametrize("name", POLICIES)
def test_only_policy_fast_abandons_a_descent_for_a_hand_close_to_the_tool(name):
    scheduler, _, robot = start_descent(name, box=1)
    run(scheduler, robot, Hand(FAR_HAND), DT, 0.2)
    close = Hand(robot.tool + [0.10, 0.0, 0.0])  # within stop_within_m (0.15 m), belief still 0
    run(scheduler, robot, close, 0.22, 3.0)
    aborted = {k for _, k in scheduler.aborted_stamps}
    assert aborted == ({1} if name == "policy_fast" else set())
    assert robot.stamped[1] == (name == "policy")


# A bug this file found (now fixed: the start guard is the abandon rule): policy_fast's start
# guard read the belief only while its abandon guard also reads the hand, so with the hand
# within stop_within_m of the tool at a box the belief is not on, it started a descent,
# abandoned it the next tick, and started again: 70 start/abandon cycles in 3 s.
# Catches: a descent begun next to the hand.
def test_policy_fast_never_starts_a_descent_with_the_hand_within_its_stop_distance():
    scheduler = make("policy_fast")
    scheduler.reset(task_view(), np.random.default_rng(0))
    with_belief(scheduler, belief_on(1, 0.0))
    robot = KinematicRobot()
    robot.tool = APPROACH[1].copy()
    close = Hand(APPROACH[1] + [0.10, 0.0, 0.0])  # within stop_within_m (0.15 m)
    run(scheduler, robot, close, 0.0, 1.0)
    assert scheduler.started_stamps == []


# Catches: policy_fast going home between stamps (it goes on), or the paper's policy not going
# home after each stamp as every stamping action of the paper ended.
@pytest.mark.parametrize("name", POLICIES)
def test_only_the_papers_policy_returns_home_between_stamps(name):
    scheduler, belief, robot = start_descent(name, box=1)
    # The person at box 3 from now on. (A belief split 2:1 between boxes that pull the tool
    # opposite ways parks the hindsight policy short of epsilon: a static belief is not a trial.)
    belief.belief = belief_on(3, 1.0)
    t, nearest_home = DT, np.inf
    while robot.stamped.sum() < 2:
        t += DT
        robot.apply(scheduler.act(observation(t, robot, Hand(FAR_HAND))).tool_velocity_mps)
        if robot.stamped[1]:
            nearest_home = min(nearest_home, np.linalg.norm(robot.tool - HOME))
        assert t < 60.0, "the second stamp never came"
    if name == "policy":
        assert nearest_home < 0.02
    else:
        assert nearest_home > 0.2


class NeverStamps(KinematicRobot):
    """A tool whose touches never register (a stamp the safety monitor held off the box)."""

    def apply(self, v):
        super().apply(v)
        self.stamped[:] = False


# Catches: a primitive that ends without its touch registering leaving the policy "descending"
# onto no box, so the next follower (home) indexed the stamped flags with None and crashed
# (found on eight tight boxes under [safety] mode = "ssm").
@pytest.mark.parametrize("name", POLICIES)
def test_a_stamp_that_never_registers_ends_and_the_policy_goes_on(name):
    scheduler, belief, robot = start_descent(name, box=1)
    stuck = NeverStamps()
    stuck.tool, stuck.velocity = robot.tool.copy(), robot.velocity.copy()
    belief.belief = belief_on(3, 1.0)
    t = DT
    for _ in range(int(round(15.0 / DT))):
        command = scheduler.act(observation(t, stuck, Hand(FAR_HAND)))
        assert np.isfinite(command.tool_velocity_mps).all()
        stuck.apply(command.tool_velocity_mps)
        t += DT
    assert len(scheduler.started_stamps) >= 2, "the policy never went on after the unregistered stamp"
