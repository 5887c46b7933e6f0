"""Goal restriction sets and the teaming action, against a loop-by-loop oracle."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from teaming.inference.cost import TRANSLATION_COST, DistanceCost
from teaming.inference.restriction import (
    STANDOFF,
    RestrictionSet,
    gift_wrap_restriction,
    robot_values,
    teaming_action,
)

BOXES = np.array([[1.0, y, 0.815] for y in (-0.45, -0.15, 0.15, 0.45)])
HOME = np.array([0.6, -0.44, 1.31])
STANDOFF_POINT = np.array([0.5, -0.6, 1.3])


def oracle_robot_values(x, robot_goals, restricted, done, standoff, cost):
    """Per user goal: (value, chosen robot goal, gradient), by plain loops; ties to the lowest index."""
    results = []
    for user_goal in range(restricted.shape[0]):
        best_value, best_goal, best_target = math.inf, STANDOFF, None
        for robot_goal, targets in enumerate(robot_goals):
            if restricted[user_goal, robot_goal] or done[robot_goal]:
                continue
            for target in targets:
                value = float(cost.value(np.linalg.norm(x - target)))
                if value < best_value:
                    best_value, best_goal, best_target = value, robot_goal, target
        if best_goal == STANDOFF and standoff is not None:
            best_value, best_target = float(cost.value(np.linalg.norm(x - standoff))), standoff
        gradient = np.zeros_like(x) if best_target is None else cost.value_gradient(x - best_target)
        results.append((best_value, best_goal, gradient))
    return results


@st.composite
def teaming_cases(draw):
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    dim = draw(st.integers(1, 3))
    n_user = draw(st.integers(1, 8))
    robot_targets = draw(st.lists(st.integers(1, 3), min_size=1, max_size=9))
    robot_goals = [rng.uniform(-1.0, 1.0, size=(n, dim)) for n in robot_targets]
    density = draw(st.sampled_from([0.0, 0.2, 0.6, 0.9, 1.0]))
    restricted = rng.random((n_user, len(robot_goals))) < density
    done = rng.random(len(robot_goals)) < draw(st.sampled_from([0.0, 0.3, 1.0]))
    standoff = rng.uniform(-1.0, 1.0, size=dim) if draw(st.booleans()) else None
    x = rng.uniform(-1.2, 1.2, size=dim)
    return x, robot_goals, restricted, done, standoff


@given(case=teaming_cases())
def test_robot_values_match_the_loop_oracle(case):
    x, robot_goals, restricted, done, standoff = case
    cost = DistanceCost(weight=1.4)
    value, choice, gradient = robot_values(x, robot_goals, restricted, done, standoff, cost)
    expected = oracle_robot_values(x, robot_goals, restricted, done, standoff, cost)
    np.testing.assert_allclose(value, [e[0] for e in expected], rtol=1e-12)
    assert choice.tolist() == [e[1] for e in expected]
    np.testing.assert_allclose(gradient, np.array([e[2] for e in expected]).reshape(gradient.shape), rtol=1e-12, atol=1e-15)


@given(case=teaming_cases(), speed=st.floats(0.0, 1.0))
def test_teaming_action_is_the_belief_weighted_descent(case, speed):
    x, robot_goals, restricted, done, standoff = case
    rng = np.random.default_rng(len(robot_goals))
    belief = rng.dirichlet(np.ones(restricted.shape[0]))
    if standoff is None:
        _, choice, _ = robot_values(x, robot_goals, restricted, done)
        belief[choice == STANDOFF] = 0.0  # else a ValueError is the right answer
        if belief.sum() == 0.0:
            return
        belief /= belief.sum()
    decision = teaming_action(belief, x, robot_goals, restricted, done, standoff, max_speed_mps=speed)
    expected = oracle_robot_values(x, robot_goals, restricted, done, standoff, TRANSLATION_COST)
    gradient = belief @ np.array([e[2] for e in expected])
    np.testing.assert_allclose(decision.action_mps, -speed * gradient / TRANSLATION_COST.far_slope, atol=1e-12)
    assert np.linalg.norm(decision.action_mps) <= speed * (1 + 1e-12)
    assert decision.robot_goal_belief.sum() + decision.standoff_belief == pytest.approx(1.0)
    for robot_goal in range(len(robot_goals)):
        assert decision.robot_goal_belief[robot_goal] == pytest.approx(belief[decision.robot_goal == robot_goal].sum())


def test_robot_avoids_the_box_the_person_is_heading_for():
    # The robot at home is nearest box 0; the person is heading for box 0.
    belief = np.array([0.97, 0.01, 0.01, 0.01])
    decision = teaming_action(belief, HOME, BOXES, gift_wrap_restriction(4), standoff_target=STANDOFF_POINT, max_speed_mps=0.3)
    assert decision.robot_goal.tolist() == [1, 0, 0, 0]
    assert decision.robot_goal_belief[1] == pytest.approx(0.97)
    toward_box_1 = (BOXES[1] - HOME) / np.linalg.norm(BOXES[1] - HOME)
    assert decision.action_mps @ toward_box_1 > 0.9 * 0.3
    # Box 0 stamped: every user goal now sends the robot to box 1, except box 1's own.
    decision = teaming_action(belief, HOME, BOXES, gift_wrap_restriction(4), np.array([True, False, False, False]), STANDOFF_POINT)
    assert decision.robot_goal.tolist() == [1, 2, 1, 1]


def test_a_goal_that_leaves_nothing_allowed_goes_to_the_standoff():
    done = np.array([True, True, True, False])
    belief = np.array([0.0, 0.1, 0.1, 0.8])  # the person is on box 3, the only one left to stamp
    decision = teaming_action(belief, BOXES[3] + [0.0, 0.0, 0.3], BOXES, gift_wrap_restriction(4), done, STANDOFF_POINT, max_speed_mps=0.3)
    assert decision.robot_goal.tolist() == [3, 3, 3, STANDOFF]
    assert decision.standoff_belief == pytest.approx(0.8)
    assert decision.value[3] == pytest.approx(float(TRANSLATION_COST.value(np.linalg.norm(BOXES[3] + [0, 0, 0.3] - STANDOFF_POINT))))
    with pytest.raises(ValueError, match=r"user goals \[3\] \(belief > 0\) leave the robot no allowed"):
        teaming_action(belief, HOME, BOXES, gift_wrap_restriction(4), done)
    # A stranded user goal with no belief needs no stand-off.
    decision = teaming_action([0.5, 0.5, 0.0, 0.0], HOME, BOXES, gift_wrap_restriction(4), done)
    assert decision.robot_goal[3] == STANDOFF and decision.value[3] == math.inf
    assert np.isfinite(decision.action_mps).all()


def test_all_robot_goals_done_sends_every_term_to_the_standoff():
    done = np.ones(4, dtype=bool)
    decision = teaming_action(np.full(4, 0.25), HOME, BOXES, gift_wrap_restriction(4), done, STANDOFF_POINT, max_speed_mps=0.2)
    assert (decision.robot_goal == STANDOFF).all()
    np.testing.assert_allclose(decision.action_mps, 0.2 * (STANDOFF_POINT - HOME) / np.linalg.norm(STANDOFF_POINT - HOME))


def test_ties_go_to_the_lowest_robot_goal_on_both_paths():
    # 30 robot goals exactly 3 m away (integer coordinates: no rounding), more
    # than the candidates ranked first, interleaved with goals farther away.
    shell = np.array([p for p in np.ndindex(7, 7, 7) if sum((c - 3) ** 2 for c in p) == 9], dtype=float) - 3.0
    assert len(shell) == 30
    farther = np.random.default_rng(5).uniform(3.5, 5.0, size=30)[:, None] * shell[::-1] / 3.0
    goals = np.empty((60, 3))
    goals[1::2], goals[0::2] = shell, farther  # ties at the odd indices
    restricted = np.zeros((5, 60), dtype=bool)
    restricted[1, [1, 3]] = True  # the two lowest ties
    restricted[2, 1:11:2] = True  # the five lowest ties (more than the candidates)
    restricted[3, 1::2] = True  # every tie
    restricted[4, :] = True
    _, choice, _ = robot_values(np.zeros(3), goals, restricted, standoff_target=[0.0, -3.0, 0.0])
    nearest_farther = 2 * int(np.argmin(np.linalg.norm(farther, axis=1)))
    assert choice.tolist() == [1, 5, 11, nearest_farther, STANDOFF]


def test_gift_wrap_restriction_is_the_same_box():
    assert np.array_equal(gift_wrap_restriction(4), np.eye(4, dtype=bool))
    assert np.array_equal(RestrictionSet.gift_wrap(4).matrix, gift_wrap_restriction(4))
    with pytest.raises(ValueError, match="n_boxes=0"):
        gift_wrap_restriction(0)


def test_restriction_set_from_pairs():
    restriction = RestrictionSet.from_pairs([(0, 1), (2, 0), (0, 1)], n_user_goals=3, n_robot_goals=2)
    assert restriction.pairs == frozenset({(0, 1), (2, 0)})
    assert restriction.matrix.tolist() == [[False, True], [False, False], [True, False]]
    assert restriction.allowed_robot_goals(0) == [0]
    assert restriction.allowed_robot_goals(1) == [0, 1]
    value_from_set = robot_values(HOME[:2], BOXES[:2, :2], restriction)
    value_from_matrix = robot_values(HOME[:2], BOXES[:2, :2], restriction.matrix)
    np.testing.assert_array_equal(value_from_set[1], value_from_matrix[1])
    assert RestrictionSet.from_pairs([], 2, 2).matrix.sum() == 0


@pytest.mark.parametrize(
    "pairs, message",
    [
        ([(0, 5)], r"RestrictionSet.pairs holds \(0, 5\)"),
        ([(-1, 0)], r"RestrictionSet.pairs holds \(-1, 0\)"),
        ([(0,)], "expected \\(user_goal, robot_goal\\)"),
        ([(0.5, 1)], "whole-number"),
    ],
)
def test_bad_pairs_are_refused(pairs, message):
    with pytest.raises(ValueError, match=message):
        RestrictionSet.from_pairs(pairs, 2, 2)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"restricted": np.eye(3, dtype=bool)}, r"restricted has shape \(3, 3\): expected \(n_user_goals >= 1, 4\)"),
        ({"restricted": np.full((4, 4), 2)}, "other than 0/1"),
        ({"robot_goal_done": [True, False]}, "robot_goal_done"),
        ({"robot_goal_done": np.zeros(4)}, "robot_goal_done .* dtype float64"),
        ({"standoff_target": [0.0, math.nan, 1.0]}, "standoff_target = "),
        ({"x": [0.0, 1.0]}, "x has 2 coordinates: expected 3"),
        ({"belief": [0.5, 0.5]}, r"belief has shape \(2,\)"),
        ({"max_speed_mps": -0.1}, "max_speed_mps"),
    ],
)
def test_bad_teaming_input_is_a_value_error(kwargs, message):
    arguments = {
        "belief": np.full(4, 0.25),
        "x": HOME,
        "robot_goal_targets": BOXES,
        "restricted": gift_wrap_restriction(4),
        "standoff_target": STANDOFF_POINT,
        **kwargs,
    }
    with pytest.raises(ValueError, match=message):
        teaming_action(**arguments)
