"""Hindsight-optimisation action: gradient of E_b[V_g] by finite differences, speed and direction."""

import math

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from teaming.inference.cost import TRANSLATION_COST, DistanceCost, GoalTargets
from teaming.inference.hindsight import expected_value, expected_value_gradient, goal_values, hindsight_action


@st.composite
def beliefs_and_goals(draw):
    dim = draw(st.integers(1, 3))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    n_targets = draw(st.lists(st.integers(1, 4), min_size=1, max_size=5))
    goals = [rng.uniform(-0.5, 0.5, size=(n, dim)) for n in n_targets]
    belief = rng.dirichlet(np.ones(len(goals)))
    x = rng.uniform(-0.6, 0.6, size=dim)
    return belief, x, goals


@given(case=beliefs_and_goals())
def test_gradient_matches_finite_differences_of_the_expected_value(case):
    belief, x, goals = case
    targets = GoalTargets.from_sequence(goals)
    distances = np.sort(np.where(targets.mask, targets.distances_m(x), np.inf), axis=1)
    distances = np.concatenate((distances, np.full((len(goals), 1), np.inf)), axis=1)
    # Away from targets (kink of V) and from ties between a goal's two nearest targets (kink of the min).
    assume(np.all(distances[:, 0] > 1e-3) and np.all(distances[:, 1] - distances[:, 0] > 1e-4))
    h = 1e-7
    numeric = np.array(
        [(expected_value(belief, x + h * e, goals) - expected_value(belief, x - h * e, goals)) / (2 * h) for e in np.eye(x.size)]
    )
    np.testing.assert_allclose(expected_value_gradient(belief, x, goals), numeric, rtol=1e-5, atol=1e-5)


@given(case=beliefs_and_goals(), speed=st.floats(0.0, 2.0))
def test_action_never_exceeds_the_speed_and_descends_the_expected_value(case, speed):
    belief, x, goals = case
    action = hindsight_action(belief, x, goals, max_speed_mps=speed)
    assert np.linalg.norm(action) <= speed * (1 + 1e-12)
    gradient = expected_value_gradient(belief, x, goals)
    assert action @ gradient <= 1e-15
    np.testing.assert_allclose(action, -speed * gradient / TRANSLATION_COST.far_slope, atol=1e-12)


def test_far_from_one_goal_the_robot_goes_straight_at_full_speed():
    goal = np.array([[1.0, 2.0, 0.5]])
    x = np.array([0.2, 0.1, 0.9])
    action = hindsight_action([1.0], x, [goal], max_speed_mps=0.4)
    np.testing.assert_allclose(action, 0.4 * (goal[0] - x) / np.linalg.norm(goal[0] - x), rtol=1e-12)


def test_within_delta_the_robot_slows_down_toward_the_target():
    cost = TRANSLATION_COST
    speeds = []
    for d in (0.2, 0.07, 0.05, 0.02, 0.005):
        action = hindsight_action([1.0], [d, 0.0], [[0.0, 0.0]], cost, max_speed_mps=0.5)
        assert action[0] < 0.0 and action[1] == 0.0
        speeds.append(np.linalg.norm(action))
        assert speeds[-1] == pytest.approx(0.5 * min(1.0, float(cost.slope(d)) / cost.far_slope))
    assert speeds == sorted(speeds, reverse=True) and speeds[0] == pytest.approx(0.5)


def test_speed_is_clipped_when_the_belief_sums_a_little_over_one():
    # Beliefs within 1e-6 of summing to 1 are accepted; the action still keeps the limit.
    action = hindsight_action([0.5, 0.5000009], [0.0, 0.0], [[1.0, 0.0], [2.0, 0.0]], max_speed_mps=0.3)
    assert np.linalg.norm(action) <= 0.3
    np.testing.assert_allclose(action, [0.3, 0.0])


def test_a_split_belief_moves_toward_several_goals_at_once():
    x = np.zeros(2)
    opposite = hindsight_action([0.5, 0.5], x, [[1.0, 0.0], [-1.0, 0.0]], max_speed_mps=1.0)
    np.testing.assert_allclose(opposite, [0.0, 0.0], atol=1e-15)
    square = hindsight_action([0.5, 0.5], x, [[1.0, 0.0], [0.0, 1.0]], max_speed_mps=1.0)
    np.testing.assert_allclose(square, [0.5, 0.5])  # halfway between, at |a| = 1/sqrt(2)
    leaning = hindsight_action([0.8, 0.2], x, [[1.0, 0.0], [0.0, 1.0]], max_speed_mps=1.0)
    np.testing.assert_allclose(leaning, [0.8, 0.2])


def test_each_goal_pulls_toward_its_nearest_target():
    goals = [np.array([[1.0, 0.0], [-0.2, 0.0]]), np.array([[0.0, 3.0]])]
    action = hindsight_action([1.0, 0.0], np.zeros(2), goals, max_speed_mps=1.0)
    np.testing.assert_allclose(action, [-1.0, 0.0])
    np.testing.assert_allclose(goal_values([0.0, 0.0], goals), TRANSLATION_COST.value([0.2, 3.0]))


def test_the_cost_weight_does_not_change_the_action():
    # Scaling the cost scales the gradient and alpha alike.
    goals = [[0.03, 0.0], [0.0, 0.5]]
    plain = hindsight_action([0.6, 0.4], [0.0, 0.0], goals, TRANSLATION_COST, 0.3)
    heavy = hindsight_action([0.6, 0.4], [0.0, 0.0], goals, DistanceCost(weight=7.0), 0.3)
    np.testing.assert_allclose(plain, heavy)


@pytest.mark.parametrize(
    "belief, x, speed, message",
    [
        ([0.5, 0.6], [0.0, 0.0], 1.0, "sum to 1"),
        ([1.5, -0.5], [0.0, 0.0], 1.0, "probabilities >= 0"),
        ([math.nan, 1.0], [0.0, 0.0], 1.0, "belief"),
        ([1.0], [0.0, 0.0], 1.0, r"belief has shape \(1,\): expected \(2,\)"),
        ([0.5, 0.5], [0.0, math.nan], 1.0, "x = "),
        ([0.5, 0.5], [0.0], 1.0, "x has 1 coordinates: expected 2"),
        ([0.5, 0.5], [0.0, 0.0], -1.0, "max_speed_mps = -1.0"),
        ([0.5, 0.5], [0.0, 0.0], math.inf, "max_speed_mps"),
    ],
)
def test_bad_input_is_a_value_error(belief, x, speed, message):
    with pytest.raises(ValueError, match=message):
        hindsight_action(belief, x, [[1.0, 0.0], [0.0, 1.0]], max_speed_mps=speed)
