"""The simulated participant's behaviour, alone and with a scripted robot (50 Hz tick, no physics)."""

from __future__ import annotations

import math
from itertools import groupby

import numpy as np
import pytest

from teaming.human import (
    ACTIVITIES,
    HABITS,
    Participant,
    ParticipantParams,
    ParticipantView,
    Population,
    population_config,
)
from teaming.human.reach import minimum_jerk_peak_speed_mps
from teaming.human.solo import HERB_HOME_TOOLS, parked, piecewise_linear, run_solo

DT_S = 0.02
BOXES = np.array([[0.90, y, 0.815] for y in (-0.45, -0.15, 0.15, 0.45)])  # docs/interfaces.md row
REST = np.array([1.30, 0.20, 0.76])  # a relaxed right hand at the person's table edge
HOME = HERB_HOME_TOOLS[0]
IDLE_SPEED_MPS = 0.03  # MetricsConfig.idle_speed_mps: a slower hand is still
COLLISION_M = 0.08  # the paper's collision threshold
CALM = dict(order_noise_prob=0.0, mind_change_prob=0.0)  # a person with no random detours


def person(seed: int = 0, boxes=BOXES, **params) -> Participant:
    return Participant(ParticipantParams(**params), np.random.default_rng(seed), boxes, REST)


def runs(log):
    """[(activity, goal_box, start index, n ticks)] of the log's contiguous stretches."""
    out, i = [], 0
    for (activity, goal), group in groupby(zip(log.activity, log.goal_box)):
        n = len(list(group))
        out.append((str(activity), int(goal), i, n))
        i += n
    return out


def velocity_jumps(log) -> np.ndarray:
    """|change of hand velocity| from one tick to the next, m/s."""
    velocity = np.diff(log.hand_position, axis=0) / DT_S
    return np.linalg.norm(np.diff(velocity, axis=0), axis=1)


def still_from(speeds: np.ndarray) -> int:
    """Index of the first tick, after the fastest one, on which the hand is still."""
    fastest = int(np.argmax(speeds))
    return fastest + int(np.argmax(speeds[fastest:] < IDLE_SPEED_MPS))


def tool_distance(log) -> np.ndarray:
    return np.linalg.norm(log.hand_position[:-1] - log.tool_positions[:, 0], axis=1)


# --- alone ------------------------------------------------------------------------------------------


@pytest.mark.parametrize("seed", [0, 1])
@pytest.mark.parametrize("habit", HABITS)
def test_alone_a_person_ties_every_box_exactly_once_and_is_done(habit, seed):
    log = run_solo(person(seed, order_habit=habit))
    assert log.tie_count.tolist() == [1, 1, 1, 1]
    assert sorted(log.tied_now[log.tied_now >= 0].tolist()) == [0, 1, 2, 3]
    assert log.activity[-1] == "done" and math.isfinite(log.finish_s)
    assert set(log.activity) <= set(ACTIVITIES)
    assert velocity_jumps(log).max() < 0.25  # no restart from rest anywhere


@pytest.mark.parametrize("habit, order", [("left_to_right", [0, 1, 2, 3]), ("right_to_left", [3, 2, 1, 0]),
                                          ("nearest_first", [2, 1, 0, 3])])
def test_the_order_habit_sets_the_order_of_a_calm_person(habit, order):
    # nearest_first from the rest hand at y = 0.20: box 2 (y = 0.15), then its neighbours
    log = run_solo(person(3, order_habit=habit, **CALM))
    assert log.tied_now[log.tied_now >= 0].tolist() == order


def test_default_population_alone_takes_the_calibrated_time():
    population = Population(population_config("default"))
    finish = []
    for index in range(26):
        participant = Participant(population.sample(1, index), np.random.default_rng([1, index, 7]), BOXES, REST)
        log = run_solo(participant, parked(HERB_HOME_TOOLS))
        assert log.tie_count.tolist() == [1, 1, 1, 1], index
        finish.append(log.finish_s)
    assert 50.0 <= np.mean(finish) <= 65.0  # FACTS.md: about 55-60 s for four boxes
    assert np.std(finish) > 2.0  # people differ


def test_hurried_people_finish_before_default_ones_and_hesitant_ones_after():
    def mean_finish(name):
        population = Population(population_config(name))
        return np.mean([run_solo(Participant(population.sample(2, i), np.random.default_rng(i), BOXES, REST)
                                 ).finish_s for i in range(6)])

    assert mean_finish("hurried") < mean_finish("default") < mean_finish("hesitant")


# --- reaching ---------------------------------------------------------------------------------------

STRAIGHT = dict(reach_duration_cv=0.0, endpoint_noise_m=0.0, path_lift_fraction=0.0,
                path_bow_sd_fraction=0.0, **CALM)


def _first_reach(log):
    activity, goal, start, n = next(r for r in runs(log) if r[0] == "reach")
    return goal, start, n


def test_a_reach_is_minimum_jerk_with_the_personal_duration_and_closed_form_peak_speed():
    participant = person(order_habit="left_to_right", **STRAIGHT)
    log = run_solo(participant, duration_s=3.0)
    goal, start, n = _first_reach(log)
    p = participant.params
    target = participant.tie_points[goal]
    distance = np.linalg.norm(target - REST)
    duration = p.reach_duration_intercept_s + p.reach_duration_slope_s_per_m * distance
    assert n * DT_S == pytest.approx(duration, abs=DT_S)
    speeds = log.hand_speed_mps[start:start + n]
    # sampled speeds average over a tick: the peak is within 0.1 % of 1.875 d / T
    assert speeds.max() == pytest.approx(minimum_jerk_peak_speed_mps(distance, duration), rel=2e-3)
    assert (speeds.argmax() + 0.5) * DT_S == pytest.approx(duration / 2, abs=DT_S)
    # straight: every hand position lies on the segment from rest to the tying point
    path = log.hand_position[start:start + n + 1] - REST
    direction = (target - REST) / distance
    off_line = path - np.outer(path @ direction, direction)
    assert np.abs(off_line).max() < 1e-9
    assert np.allclose(log.hand_position[start + n], target)


def test_the_reach_bows_up_by_the_lift_fraction_at_mid_reach():
    lift = 0.1
    participant = person(**{**STRAIGHT, "path_lift_fraction": lift})
    log = run_solo(participant, duration_s=3.0)
    goal, start, n = _first_reach(log)
    target = participant.tie_points[goal]
    straight = person(**STRAIGHT)  # same person without the bow
    straight_log = run_solo(straight, duration_s=3.0)
    p = participant.params
    duration = p.reach_duration_intercept_s + p.reach_duration_slope_s_per_m * np.linalg.norm(target - REST)
    mid = start + n // 2  # hand_position[i] is the hand at t = i * dt; the reach starts at start * dt
    tau = (mid - start) * DT_S / duration
    offset = log.hand_position[mid] - straight_log.hand_position[mid]
    u = (target - REST) / np.linalg.norm(target - REST)
    up = np.array([0, 0, 1.0]) - u[2] * u
    up /= np.linalg.norm(up)
    bump = 64 * tau**3 * (1 - tau) ** 3
    np.testing.assert_allclose(offset, lift * np.linalg.norm(target - REST) * bump * up, atol=1e-6)


def test_reach_endpoints_scatter_by_the_endpoint_noise():
    noise = 0.006
    errors = []
    for seed in range(60):
        participant = person(seed, **{**STRAIGHT, "endpoint_noise_m": noise})
        log = run_solo(participant, duration_s=2.5)
        goal, start, n = _first_reach(log)
        errors.append(log.hand_position[start + n] - participant.tie_points[goal])
    sd = np.std(errors, axis=0)
    assert np.all((0.6 * noise < sd) & (sd < 1.5 * noise))


def test_default_reaches_have_the_speeds_reported_for_table_top_reaches():
    peaks = []
    for seed in range(5):
        log = run_solo(person(seed, **CALM))
        for activity, goal, start, n in runs(log):
            if activity == "reach":
                peaks.append(log.hand_speed_mps[start:start + n].max())
    assert 0.5 <= min(peaks) and max(peaks) <= 1.3  # FACTS.md: peak speed 0.5-1.3 m/s


# --- tying ------------------------------------------------------------------------------------------


def test_a_tie_progresses_only_on_tie_ticks_for_its_drawn_duration():
    participant = person(4)
    log = run_solo(participant)
    for box in range(4):
        ticks = int(np.sum(log.tying_box == box))
        assert ticks == math.ceil(participant.tie_durations_s[box] / DT_S - 1e-9)
        assert np.all(log.activity[log.tying_box == box] == "tie")
    assert np.all((log.activity == "tie") == (log.tying_box >= 0))


def test_tying_keeps_the_hand_moving_in_small_loops_at_the_box():
    participant = person(5, **CALM)
    log = run_solo(participant)
    p = participant.params
    ramp = int(p.tie_motion_ramp_s / DT_S) + 1
    for activity, goal, start, n in runs(log):
        if activity != "tie":
            continue
        speeds = log.hand_speed_mps[start + ramp:start + n]
        assert speeds.min() > IDLE_SPEED_MPS  # not idle while tying
        spread = log.hand_position[start:start + n] - log.hand_position[start]
        assert np.abs(spread).max() <= 2 * p.tie_motion_amplitude_m + 1e-9
        assert np.linalg.norm(log.hand_position[start] - participant.tie_points[goal]) < 0.03


def test_tie_durations_vary_from_box_to_box_around_the_personal_mean():
    durations = np.concatenate([person(seed).tie_durations_s for seed in range(200)])
    assert durations.mean() == pytest.approx(ParticipantParams().tie_duration_s, rel=0.02)
    assert durations.std() / durations.mean() == pytest.approx(ParticipantParams().tie_duration_cv, rel=0.15)


# --- the robot takes the person's box -----------------------------------------------------------------

TOP0 = BOXES[0]
ROBOT_TO_BOX0 = piecewise_linear([0.3, 0.9, 1.2, 8.0, 8.3, 9.0],
                                 [HOME, TOP0 + [0, 0, 0.15], TOP0, TOP0, TOP0 + [0, 0, 0.15], HOME])
"""Leaves home as the person starts reaching for box 0, stamps it, stays until 8 s, goes home."""


def _robot_at_box(log, box: int = 0) -> np.ndarray:
    """Per tick: the scripted tool is in the box's near zone (the default thresholds)."""
    tool, top = log.tool_positions[:, 0], BOXES[box]
    return (np.hypot(*(tool[:, :2] - top[:2]).T) < 0.15) & (tool[:, 2] - top[2] < 0.25)


def test_a_waiting_person_holds_the_hand_still_until_the_robot_leaves():
    log = run_solo(person(0, order_habit="left_to_right", switch_prob=0.0, wait_patience_s=30.0, **CALM),
                   ROBOT_TO_BOX0)
    stretches = runs(log)
    assert stretches[1][:2] == ("reach", 0)
    wait = next(r for r in stretches if r[0] == "wait")
    assert wait[1] == 0
    activity, goal, start, n = wait
    speeds = log.hand_speed_mps[start:start + n]
    still = still_from(speeds)
    assert still * DT_S < 1.5  # the hand comes to a stop short of the box ...
    assert np.all(speeds[still:] < IDLE_SPEED_MPS)  # ... and stays still
    assert n * DT_S > 5.0  # waits through the stamping
    assert (start + n) * DT_S >= 8.0  # ... until the robot has left the box
    assert not np.any((log.tying_box == 0) & _robot_at_box(log))
    assert tool_distance(log).min() > 0.10
    assert log.tie_count.tolist() == [1, 1, 1, 1]
    assert velocity_jumps(log).max() < 0.25


def test_a_waiting_person_gives_up_after_their_patience_if_another_box_is_free():
    patience_s = 2.0
    log = run_solo(person(0, order_habit="left_to_right", switch_prob=0.0, wait_patience_s=patience_s, **CALM),
                   ROBOT_TO_BOX0)
    stretches = runs(log)
    wait = next(r for r in stretches if r[0] == "wait")
    after = stretches[stretches.index(wait) + 1]
    assert wait[1] == 0 and wait[3] * DT_S == pytest.approx(patience_s, abs=DT_S)
    assert after[:2] == ("reach", 1)


def test_with_no_other_box_free_the_person_waits_for_the_robot_to_leave():
    one_box = BOXES[1:2]
    top = one_box[0]
    robot = piecewise_linear([0.0, 10.0, 10.5], [top, top, HOME])
    log = run_solo(person(0, boxes=one_box, **CALM), robot)
    stretches = runs(log)
    assert stretches[1][:2] == ("wait", 0)  # heads for the box, to wait short of it
    activity, goal, start, n = stretches[1]
    assert (start + n) * DT_S > 10.0
    speeds = log.hand_speed_mps[start:start + n]
    still = still_from(speeds)
    assert np.all(speeds[still:] < IDLE_SPEED_MPS) and (n - still) * DT_S > 7.0
    assert not np.any((log.tying_box == 0) & (log.t_s < 10.0))
    assert log.tie_count.tolist() == [1]
    assert tool_distance(log).min() > COLLISION_M


def test_a_switching_person_goes_to_another_box_at_once():
    log = run_solo(person(0, order_habit="left_to_right", switch_prob=1.0, **CALM), ROBOT_TO_BOX0)
    stretches = runs(log)
    assert stretches[1][:2] == ("reach", 0)
    assert stretches[2][:2] == ("reach", 1)  # switched mid-reach, no wait
    assert stretches[2][2] * DT_S < 0.9  # while the robot is still on its way
    assert "wait" not in log.activity[: int(9.0 / DT_S)]
    assert log.tie_count.tolist() == [1, 1, 1, 1]
    assert velocity_jumps(log).max() < 0.25


@pytest.mark.parametrize("seed", [0, 1])
@pytest.mark.parametrize("box", [0, 2, 3])
@pytest.mark.parametrize("habit", HABITS)
def test_a_robot_parked_on_a_box_is_never_tied_through(habit, box, seed):
    top = BOXES[box]
    leave_s = 40.0
    robot = piecewise_linear([0.0, leave_s, leave_s + 0.5], [top, top, HOME])
    log = run_solo(person(seed, order_habit=habit), robot, duration_s=120.0)
    parked_ticks = log.t_s < leave_s
    assert not np.any((log.tying_box == box) & parked_ticks)
    assert _first_reach(log)[0] != box  # never chosen while the robot is on it
    assert log.tie_count.tolist() == [1, 1, 1, 1]  # ... and tied once it has left
    assert tool_distance(log).min() > COLLISION_M


@pytest.mark.parametrize("clearance_m", [0.12, 0.16])
def test_a_reach_past_a_parked_tool_bends_around_it(clearance_m):
    top = BOXES[2]  # the robot stamps box 2 while the person goes from box 1 to box 3
    robot = piecewise_linear([0.0, 80.0, 80.5], [top, top, HOME])
    calm = dict(order_habit="left_to_right", **CALM)
    routed = run_solo(person(0, reach_clearance_m=clearance_m, **calm), robot, duration_s=120.0)
    straight = run_solo(person(0, reach_clearance_m=0.0, **calm), robot, duration_s=120.0)
    assert [g for a, g, _, _ in runs(routed) if a == "reach"][:3] == [0, 1, 3]
    crossing = (routed.activity == "reach") & (routed.goal_box != 2)
    assert tool_distance(routed)[crossing].min() > clearance_m - 0.005
    # without routing the hand would pass right over the tool
    assert tool_distance(straight)[(straight.activity == "reach") & (straight.goal_box != 2)].min() < COLLISION_M
    assert velocity_jumps(routed).max() < 0.25


def test_a_tie_pauses_while_the_robot_is_over_the_box_and_resumes_after():
    hover = TOP0 + [0, 0, 0.2]  # in the box's near zone, out of the hand's reach
    robot = piecewise_linear([4.0, 5.0, 9.0, 10.0], [HOME, hover, hover, HOME])
    calm = dict(order_habit="left_to_right", **CALM)
    alone = run_solo(person(1, **calm))
    disturbed = run_solo(person(1, **calm), robot)
    at_box = _robot_at_box(disturbed)
    assert not np.any((disturbed.tying_box == 0) & at_box)
    paused = [r for r in runs(disturbed) if r[0] == "wait" and r[1] == 0]
    assert len(paused) == 1
    activity, goal, start, n = paused[0]
    settle = int(ParticipantParams().settle_duration_s / DT_S) + 1
    assert np.all(disturbed.hand_speed_mps[start + settle:start + n] < IDLE_SPEED_MPS)
    # the pause draws nothing at random: the rest of the trial is the same, shifted by the pause
    assert disturbed.finish_s - alone.finish_s == pytest.approx(n * DT_S, abs=1.5 * DT_S)
    assert disturbed.tie_count.tolist() == [1, 1, 1, 1]


def test_a_tool_closing_in_on_the_hand_makes_it_pull_back():
    boxes = BOXES[:2]
    tie_point = boxes[1] + ParticipantParams().tie_offset_m
    robot = piecewise_linear([4.0, 6.0, 9.0, 10.0], [tie_point - [0.4, 0, 0], tie_point, tie_point, HOME])
    log = run_solo(person(1, boxes=boxes, order_habit="right_to_left", **CALM), robot)
    retreats = [r for r in runs(log) if r[0] == "retreat"]
    assert retreats
    activity, goal, start, n = retreats[0]
    assert log.hand_position[start + n, 0] - log.hand_position[start, 0] > 0.05  # toward the person
    assert tool_distance(log).min() > COLLISION_M
    assert np.any(_robot_at_box(log, 1))
    assert not np.any((log.tying_box == 1) & _robot_at_box(log, 1))
    assert log.tie_count.tolist() == [1, 1]
    assert velocity_jumps(log).max() < 0.25


def test_the_person_senses_a_robot_at_or_heading_into_a_box():
    participant = person()
    above_box2 = BOXES[2] + [0, 0, 0.4]
    assert participant.perception.robot_at_boxes(np.array([BOXES[1], HOME])) == (False, True, False, False)
    assert not any(participant.perception.robot_at_boxes(np.array([BOXES[1] + [0, 0, 0.3]])))
    assert not any(participant.perception.robot_at_boxes(np.array([BOXES[1] + [-0.2, 0.0, 0.0]])))
    down = np.array([[0, 0, -0.3]])
    assert participant.perception.robot_heading_into_boxes(above_box2[None], down) == (False, False, True, False)
    assert not any(participant.perception.robot_heading_into_boxes(above_box2[None], -down))  # leaving
    assert not any(participant.perception.robot_heading_into_boxes(above_box2[None], 0.1 * down))  # too slow
    far = BOXES[2] + [0, 0, 0.6]
    assert not any(participant.perception.robot_heading_into_boxes(far[None], down))  # too far


# --- changing one's mind ----------------------------------------------------------------------------


def test_a_change_of_mind_mid_reach_keeps_the_hand_velocity_continuous():
    participant = person(2, mind_change_prob=1.0, mind_change_window_fraction=(0.5, 0.5), order_noise_prob=0.0,
                         reach_duration_cv=0.0)
    log = run_solo(participant)
    stretches = runs(log)
    (a1, g1, s1, n1), (a2, g2, s2, n2) = stretches[1], stretches[2]
    assert (a1, a2) == ("reach", "reach") and g1 != g2
    p = participant.params
    planned = p.reach_duration_intercept_s + p.reach_duration_slope_s_per_m * np.linalg.norm(
        participant.tie_points[g1] - REST)
    assert n1 * DT_S == pytest.approx(0.5 * planned, abs=DT_S)
    speed_before, speed_after = log.hand_speed_mps[s2 - 1], log.hand_speed_mps[s2]
    assert speed_before > 0.5  # switched at full speed ...
    assert abs(speed_after - speed_before) < 0.1  # ... without stopping
    assert velocity_jumps(log).max() < 0.25
    assert log.tie_count.tolist() == [1, 1, 1, 1]


def test_without_mind_changes_a_reach_keeps_its_goal():
    log = run_solo(person(2, mind_change_prob=0.0))
    reaches = [r for r in runs(log) if r[0] == "reach"]
    assert len(reaches) == 4
    assert all(g >= 0 for _, g, _, _ in reaches)


# --- bookkeeping --------------------------------------------------------------------------------------


def test_done_stays_done_and_the_hand_returns_to_rest():
    participant = person(6)
    log = run_solo(participant)
    t, hand = log.t_s[-1] + DT_S, log.hand_position[-1]
    for _ in range(150):
        view = ParticipantView(t, DT_S, hand, HERB_HOME_TOOLS, np.zeros((2, 3)), BOXES,
                               np.ones(4, bool), np.zeros(4, bool), False)
        decision = participant.decide(view)
        assert (decision.activity, decision.goal_box, decision.tying_box, decision.tied_now) == \
            ("done", None, None, None)
        hand, t = decision.hand_target, t + DT_S
    np.testing.assert_allclose(hand, REST, atol=1e-9)


def test_the_same_seed_gives_the_same_trial_and_different_seeds_differ():
    params = Population(population_config("default")).sample(1, 7)
    a = run_solo(Participant(params, np.random.default_rng(11), BOXES, REST), ROBOT_TO_BOX0)
    b = run_solo(Participant(params, np.random.default_rng(11), BOXES, REST), ROBOT_TO_BOX0)
    c = run_solo(Participant(params, np.random.default_rng(12), BOXES, REST), ROBOT_TO_BOX0)
    np.testing.assert_array_equal(a.hand_position, b.hand_position)
    np.testing.assert_array_equal(a.activity, b.activity)
    assert a.hand_position.shape != c.hand_position.shape or not np.array_equal(a.hand_position, c.hand_position)


def test_a_box_the_task_reports_tied_is_never_reached_for():
    participant = person(0, order_habit="left_to_right", **CALM)
    tied = np.array([True, False, False, False])
    hand = REST
    goals = set()
    for i in range(300):
        view = ParticipantView(i * DT_S, DT_S, hand, HERB_HOME_TOOLS, np.zeros((2, 3)), BOXES, tied,
                               np.zeros(4, bool), False)
        decision = participant.decide(view)
        goals.add(decision.goal_box)
        hand = decision.hand_target
    assert 0 not in goals and 1 in goals


def test_boxes_of_the_wrong_shape_are_refused():
    with pytest.raises(ValueError, match="box_top_centres"):
        Participant(ParticipantParams(), np.random.default_rng(0), BOXES[:, :2], REST)
    participant = person()
    view = ParticipantView(0.0, DT_S, REST, HERB_HOME_TOOLS, np.zeros((2, 3)), BOXES[:3], np.zeros(3, bool),
                           np.zeros(3, bool), False)
    with pytest.raises(ValueError, match="box_top_centres"):
        participant.decide(view)


# --- the robot's whole hand, and a hand that moves into a reach --------------------------------------


def _reach_start_s(log, box: int) -> float:
    start = next(i for a, g, i, _ in runs(log) if a == "reach" and g == box)
    return float(log.t_s[start])


def test_a_robot_hand_moving_up_to_a_reach_is_passed_wider_by_a_person_who_looks(monkeypatch):
    # The robot stays home until the person sets off from box 2 for box 3, then stops just
    # beside the middle of that reach (on the robot's side of it). Planned at the start, the
    # reach passes where the hand was not yet; a person looking again every 0.1 s bends the
    # rest of the reach away from it.
    import teaming.human.routing as routing

    # No pulling back, and a hand off the boxes leaves them free: only the routing acts.
    calm = dict(order_habit="left_to_right", retreat_distance_m=0.0, robot_near_box_m=0.05,
                robot_heading_radius_m=0.0, **CALM)
    alone = run_solo(person(0, **calm), parked(HOME), duration_s=80.0)
    leave_s = _reach_start_s(alone, 3) + 0.05
    path = alone.hand_position[:-1][(alone.activity == "reach") & (alone.goal_box == 3)]
    beside = path[len(path) // 2] + (-0.2, 0.0, 0.0)
    robot = piecewise_linear([0.0, leave_s, leave_s + 0.3, 200.0], [HOME, HOME, beside, beside])

    def closest_gap_m() -> float:
        log = run_solo(person(0, **calm), robot, duration_s=80.0)
        assert _reach_start_s(log, 3) == pytest.approx(leave_s - 0.05)
        assert velocity_jumps(log).max() < 0.25
        crossing = (log.activity == "reach") & (log.goal_box == 3)
        return float(tool_distance(log)[crossing].min()) - routing.GAP_OFFSET_M

    looking = closest_gap_m()
    monkeypatch.setattr(routing, "REACH_LOOK_PERIOD_S", math.inf)
    blind = closest_gap_m()
    assert blind < 0.08 and looking > blind + 0.01   # seed 0: 0.068 m blind, 0.082 m looking


def test_the_person_keeps_clear_of_every_point_of_the_robot_hand_not_just_its_tip():
    # The hand points stand over box 2 (tip on the box, the rest above and behind it): a
    # person who sees only the tip passes closer to the palm than one who sees the hand.
    tip = BOXES[2]
    hand = np.array([tip, tip + (0, 0, 0.075), tip + (-0.1, 0, 0.15), tip + (-0.18, 0, 0.19)])
    far = np.repeat(HERB_HOME_TOOLS[1][None, :], 4, axis=0)

    def run(with_points: bool):
        p = person(0, order_habit="left_to_right", **CALM)
        hand_log, t = [], 0.0
        position = REST.copy()
        tied = np.zeros(4, bool)
        tools = np.stack([tip, HERB_HOME_TOOLS[1]])
        for i in range(int(40.0 / DT_S)):
            view = ParticipantView(i * DT_S, DT_S, position, tools, np.zeros((2, 3)), BOXES, tied.copy(),
                                   np.zeros(4, bool), False,
                                   np.stack([hand, far]) if with_points else None)
            decision = p.decide(view)
            if decision.tied_now is not None:
                tied[decision.tied_now] = True
            position = decision.hand_target
            hand_log.append((position, decision.activity, decision.goal_box))
        points = np.array([h[0] for h in hand_log])
        crossing = np.array([a == "reach" and g == 3 for _, a, g in hand_log])
        return np.linalg.norm(points[crossing][:, None, :] - hand[None], axis=2).min()

    assert run(True) > run(False) + 0.01


@pytest.mark.parametrize("clearance_m", [0.12, 0.22])
@pytest.mark.parametrize("box", [0, 3])
def test_reaches_to_boxes_beside_a_parked_tool_keep_a_human_speed(clearance_m, box):
    """Eight boxes touching (0.16 m apart): a box beside the robot's is nearer its hand than the
    clearance, which no bend of a reach ending there can give. Asking for it anyway bent every look's
    re-plan by the most it may, the hand's speed carried into the next, until the hand flew out past
    the person and back at up to 20 m/s. Bent only as far as the ends allow, reaches keep the speeds
    of table-top reaches and stay over the table."""
    row = np.array([[0.90, -0.56 + 0.16 * k, 0.815] for k in range(8)])
    top = row[box]
    robot = piecewise_linear([0.0, 120.0, 120.5], [top, top, HOME])
    log = run_solo(person(0, boxes=row, reach_clearance_m=clearance_m, **CALM), robot, duration_s=120.0)
    speeds = np.linalg.norm(np.diff(log.hand_position, axis=0), axis=1) / DT_S
    assert log.tie_count.tolist() == [int(k != box) for k in range(8)]  # each box but the robot's, once
    assert speeds.max() < 2.0  # FACTS.md: peak speeds of table-top reaches 0.5-1.3 m/s
    assert log.hand_position[:, 0].max() < REST[0] + 0.1 and np.abs(log.hand_position[:, 1]).max() < 0.8
