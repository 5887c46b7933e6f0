"""The goal predictor: the per-tick cost's consequences, a loop-by-loop oracle, cap, removal, errors."""

import math

import numpy as np
import pytest
from scipy.special import logsumexp

from teaming.inference.cost import TRANSLATION_COST, DistanceCost
from teaming.inference.predictor import GoalPredictor

BOXES = np.array([[1.0, y, 0.815] for y in (-0.45, -0.15, 0.15, 0.45)])


def oracle_belief(goal_targets, path, cost, scale=1.0, prior=None):
    """Belief after a path of positions, goal by goal and target by target (no vectorisation)."""
    log_belief = np.log(np.full(len(goal_targets), 1.0 / len(goal_targets)) if prior is None else np.asarray(prior) / np.sum(prior))
    for x, x_next in zip(path[:-1], path[1:]):
        for g, targets in enumerate(goal_targets):
            values = [float(cost.value(np.linalg.norm(x - t))) for t in targets]
            q_values = [float(cost.tick_cost(np.linalg.norm(x_next - t)) + cost.value(np.linalg.norm(x_next - t))) for t in targets]
            log_belief[g] += scale * (-logsumexp(-np.array(values)) + logsumexp(-np.array(q_values)))
        log_belief -= logsumexp(log_belief)
    return np.exp(log_belief)


def run(predictor, path):
    belief = predictor.belief
    for x, x_next in zip(path[:-1], path[1:]):
        belief = predictor.update(x, x_next - x)
    return belief


def straight_path(start, goal, step_m, n_ticks):
    direction = (goal - start) / np.linalg.norm(goal - start)
    return np.array([start + i * step_m * direction for i in range(n_ticks + 1)])


def test_full_step_toward_a_far_goal_keeps_its_likelihood_and_others_lose():
    predictor = GoalPredictor(BOXES)
    x = np.array([0.6, 0.0, 1.2])
    direction = (BOXES[2] - x) / np.linalg.norm(BOXES[2] - x)
    log_likelihood = predictor.log_likelihoods(x, TRANSLATION_COST.step_m * direction)
    assert log_likelihood[2] == pytest.approx(0.0, abs=1e-12)
    assert np.all(np.delete(log_likelihood, 2) < -1e-3)


def test_full_step_toward_a_near_goal_gains_a_little():
    # Inside delta the slope at the end of the step is below its average over the step.
    predictor = GoalPredictor(BOXES)
    x = BOXES[1] + np.array([0.0, 0.0, 0.05])
    log_likelihood = predictor.log_likelihoods(x, [0.0, 0.0, -0.02])
    assert 0.0 < log_likelihood[1] < 0.02 * TRANSLATION_COST.far_slope
    assert np.all(np.delete(log_likelihood, 1) < 0.0)


def test_still_hand_far_from_every_goal_leaves_the_belief_unchanged():
    predictor = GoalPredictor(BOXES, prior=[0.1, 0.2, 0.3, 0.4])
    before = predictor.belief
    x = np.array([0.5, 0.3, 1.3])  # far (> delta) from every box, at different distances
    for _ in range(200):
        predictor.update(x, np.zeros(3))
    np.testing.assert_allclose(predictor.belief, before, rtol=1e-12)


def test_still_hand_within_delta_of_a_goal_pulls_the_belief_to_it():
    predictor = GoalPredictor(BOXES)
    x = BOXES[0] + np.array([0.0, 0.0, 0.03])
    previous = predictor.belief[0]
    for _ in range(100):
        belief = predictor.update(x, np.zeros(3))
        assert belief[0] > previous
        previous = belief[0]
    # Each still tick costs step * slope(0.03 m) for box 0 and step * (L + c) for the others.
    cost = TRANSLATION_COST
    log_odds = 100 * cost.step_m * (cost.far_slope - float(cost.slope(0.03)))
    assert previous == pytest.approx(math.exp(log_odds) / (math.exp(log_odds) + 3), rel=1e-9)


def test_belief_matches_a_goal_by_goal_oracle_with_multiple_targets():
    rng = np.random.default_rng(7)
    goal_targets = [rng.uniform(-0.5, 0.5, size=(n, 3)) for n in (1, 4, 2, 3)]
    path = np.cumsum(rng.normal(0.0, 0.012, size=(60, 3)), axis=0)
    cost = DistanceCost(weight=1.3, step_m=0.015)
    predictor = GoalPredictor(goal_targets, cost=cost, prior=[1.0, 2.0, 3.0, 4.0], prediction_scale=0.7)
    np.testing.assert_allclose(run(predictor, path), oracle_belief(goal_targets, path, cost, 0.7, [1, 2, 3, 4]), rtol=1e-9, atol=1e-15)


def test_walking_to_a_goal_makes_it_the_most_likely():
    predictor = GoalPredictor(BOXES)
    path = straight_path(np.array([0.4, 0.0, 1.2]), BOXES[3], 0.02, 30)
    previous = predictor.belief[3]
    for x, x_next in zip(path[:-1], path[1:]):
        belief = predictor.update(x, x_next - x)
        assert belief[3] > previous
        previous = belief[3]
    assert np.argmax(belief) == 3


def test_multi_target_goal_rises_toward_either_target():
    # Goal 0 has targets on both sides; goal 1 has one target straight ahead.
    goal_targets = [np.array([[-0.5, 0.0], [0.5, 0.0]]), np.array([[0.0, 0.5]])]
    for side in (-1.0, 1.0):
        predictor = GoalPredictor(goal_targets)
        path = straight_path(np.zeros(2), np.array([0.5 * side, 0.0]), 0.02, 10)
        previous = 0.5
        for x, x_next in zip(path[:-1], path[1:]):
            belief = predictor.update(x, x_next - x)
            assert belief[0] > previous
            previous = belief[0]


def test_prediction_scale_multiplies_the_log_likelihoods():
    x, u = np.array([0.6, 0.1, 1.1]), np.array([0.01, -0.012, 0.0])
    base = GoalPredictor(BOXES).log_likelihoods(x, u)
    np.testing.assert_allclose(GoalPredictor(BOXES, prediction_scale=3.0).log_likelihoods(x, u), 3.0 * base)


def test_cap_holds_the_top_probability_and_lets_the_belief_recover():
    # Wait 6 s near goal A, then walk at full speed to goal B: with the cap the
    # belief turns to B sooner, because A never got out of reach.
    goals = np.array([[0.0, 0.0], [3.0, 0.0], [0.0, 3.0]])

    def ticks_to_switch(cap):
        predictor = GoalPredictor(goals, cap=cap)
        waiting = np.array([0.0, -0.02])
        for _ in range(300):
            belief = predictor.update(waiting, np.zeros(2))
            if cap is not None:
                assert belief.max() <= cap + 1e-12
        path = straight_path(waiting, goals[1], 0.02, 140)
        for tick, (x, x_next) in enumerate(zip(path[:-1], path[1:])):
            if np.argmax(predictor.update(x, x_next - x)) == 1:
                return tick
        return math.inf

    capped, uncapped = ticks_to_switch(0.99), ticks_to_switch(None)
    assert capped < 0.7 * uncapped < math.inf


@pytest.mark.parametrize("cap", [0.3, 0.45, 0.6])
def test_low_cap_clips_several_goals_and_keeps_the_rest_in_proportion(cap):
    predictor = GoalPredictor([[0.0], [1.0], [2.0], [3.0]], prior=[0.5, 0.4, 0.08, 0.02], cap=cap)
    belief = predictor.belief
    assert belief.sum() == pytest.approx(1.0)
    assert belief.max() <= cap + 1e-12
    free = belief < cap - 1e-12
    np.testing.assert_allclose(belief[free] / belief[free].sum(), np.array([0.5, 0.4, 0.08, 0.02])[free] / np.array([0.5, 0.4, 0.08, 0.02])[free].sum())


def test_remove_zeroes_a_goal_and_renormalises_the_rest():
    predictor = GoalPredictor(BOXES, prior=[0.1, 0.2, 0.3, 0.4])
    belief = predictor.remove(3)
    np.testing.assert_allclose(belief, [1 / 6, 2 / 6, 3 / 6, 0.0])
    assert predictor.active.tolist() == [True, True, True, False]
    assert predictor.log_belief[3] == -math.inf
    # The removed goal stays at zero even when the hand waits on it.
    for _ in range(50):
        belief = predictor.update(BOXES[3], np.zeros(3))
    assert belief[3] == 0.0 and belief.sum() == pytest.approx(1.0)
    with pytest.raises(ValueError, match="already removed"):
        predictor.remove(3)
    predictor.remove(0)
    predictor.remove(1)
    with pytest.raises(ValueError, match="last active goal"):
        predictor.remove(2)
    with pytest.raises(ValueError, match="expected a goal index"):
        predictor.remove(4)
    predictor.reset()
    np.testing.assert_allclose(predictor.belief, [0.1, 0.2, 0.3, 0.4])
    assert predictor.active.all()


def test_remove_with_cap_rescales_under_the_cap():
    predictor = GoalPredictor(BOXES, prior=[0.97, 0.01, 0.01, 0.01], cap=0.9)
    assert predictor.belief[0] == pytest.approx(0.9)
    belief = predictor.remove(1)
    assert belief[0] == pytest.approx(0.9) and belief[1] == 0.0
    np.testing.assert_allclose(belief[2:], [0.05, 0.05])


def test_state_is_not_aliased():
    predictor = GoalPredictor(BOXES)
    predictor.belief[0] = 5.0
    predictor.log_belief[0] = 5.0
    predictor.active[0] = False
    np.testing.assert_allclose(predictor.belief, 0.25)
    assert predictor.active.all()
    assert predictor.n_goals == 4


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"goal_targets": []}, "empty"),
        ({"goal_targets": [[0.0, 0.0], [0.0, 0.0, 0.0]]}, "mix dimensions"),
        ({"goal_targets": [[0.0, math.nan]]}, "NaN"),
        ({"prior": [1.0, 1.0]}, r"GoalPredictor.prior has shape \(2,\)"),
        ({"prior": [1.0, 0.0, 1.0, 1.0]}, "GoalPredictor.prior"),
        ({"prior": [1.0, math.nan, 1.0, 1.0]}, "GoalPredictor.prior"),
        ({"cap": 0.25}, r"GoalPredictor.cap = 0.25: expected None or a probability in \(1/4, 1\]"),
        ({"cap": 1.5}, "GoalPredictor.cap"),
        ({"prediction_scale": 0.0}, "GoalPredictor.prediction_scale"),
        ({"prediction_scale": math.inf}, "GoalPredictor.prediction_scale"),
        ({"cost": "huber"}, "GoalPredictor.cost"),
    ],
)
def test_bad_construction_is_a_value_error(kwargs, message):
    kwargs = {"goal_targets": BOXES, **kwargs}
    with pytest.raises(ValueError, match=message):
        GoalPredictor(**kwargs)


@pytest.mark.parametrize(
    "x, u, message",
    [
        ([0.5, 0.0, math.nan], [0.0, 0.0, 0.0], r"x = \[0.5, 0.0, nan\]: expected finite"),
        ([0.5, 0.0, 1.0], [0.0, math.inf, 0.0], "u = .*expected finite"),
        ([0.5, 0.0], [0.0, 0.0], "x has 2 coordinates: expected 3"),
        ([0.5, 0.0, 1.0], [0.0, 0.0], "u has 2 coordinates: expected 3"),
        ([[0.5, 0.0, 1.0]], [0.0, 0.0, 0.0], r"x has shape \(1, 3\)"),
        ([1e200, 0.0, 0.0], [1e200, 0.0, 0.0], "not finite"),
    ],
    ids=["nan-x", "inf-u", "short-x", "short-u", "matrix-x", "overflow"],
)
@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # inf - inf on the way to the error
def test_bad_update_is_a_value_error_and_leaves_the_belief(x, u, message):
    predictor = GoalPredictor(BOXES, prior=[0.1, 0.2, 0.3, 0.4])
    with pytest.raises(ValueError, match=message):
        predictor.update(x, u)
    np.testing.assert_allclose(predictor.belief, [0.1, 0.2, 0.3, 0.4])
    assert np.isfinite(predictor.log_belief).all()


def test_delta_below_zero_is_refused_before_any_belief():
    with pytest.raises(ValueError, match=r"DistanceCost.delta_m = -0.1: expected a distance > 0 m"):
        GoalPredictor(BOXES, cost=DistanceCost(delta_m=-0.1))
