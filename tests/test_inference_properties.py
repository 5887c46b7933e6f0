"""Properties of the goal predictor over generated scenes (hypothesis, derandomized by conftest)."""

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from test_inference_predictor import oracle_belief
from teaming.inference.cost import TRANSLATION_COST, DistanceCost
from teaming.inference.predictor import GoalPredictor

SCALES_M = (0.0, 1e-9, 1e-3, 0.02, 0.3, 1.0, 1e3)


def unit_rows(rng, count, dim):
    """`count` random unit vectors, (count, dim)."""
    directions = rng.normal(size=(count, dim))
    return directions / np.maximum(np.linalg.norm(directions, axis=1, keepdims=True), 1e-12)


def random_offsets(rng, count, dim, scales_m):
    """`count` displacements (count, dim) with lengths drawn from `scales_m` (times 0.5..1)."""
    lengths = rng.choice(scales_m, size=count) * rng.uniform(0.5, 1.0, size=count)
    return unit_rows(rng, count, dim) * lengths[:, None]


@st.composite
def scenes(draw, max_goals=6, max_targets=4, target_scales_m=SCALES_M):
    """(dim, x, goal_targets, inputs): targets and moves at distances from 1e-9 m to 1e3 m.

    Hypothesis draws the structure, x and a seed; the seed's Generator draws
    directions and lengths (fast, and still replayed exactly).
    """
    dim = draw(st.integers(1, 3))
    x = np.array(draw(st.lists(st.floats(-1e3, 1e3), min_size=dim, max_size=dim)))
    n_targets = draw(st.lists(st.integers(1, max_targets), min_size=1, max_size=max_goals))
    n_inputs = draw(st.integers(1, 8))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    goal_targets = [x + random_offsets(rng, n, dim, target_scales_m) for n in n_targets]
    inputs = list(random_offsets(rng, n_inputs, dim, SCALES_M))
    return dim, x, goal_targets, inputs


@given(scene=scenes(), cap=st.sampled_from([None, 0.99, 1.0]), remove_first=st.booleans(), scale=st.sampled_from([0.1, 1.0, 50.0]))
def test_belief_is_a_finite_distribution_for_any_finite_scene(scene, cap, remove_first, scale):
    dim, x, goal_targets, inputs = scene
    if cap is not None and cap <= 1.0 / len(goal_targets):
        cap = None
    predictor = GoalPredictor(goal_targets, cap=cap, prediction_scale=scale)
    if remove_first and len(goal_targets) > 1:
        predictor.remove(0)
    for u in inputs:
        belief = predictor.update(x, u)
        assert np.isfinite(belief).all()
        assert (belief >= 0.0).all() and (belief <= 1.0).all()
        assert abs(belief.sum() - 1.0) < 1e-9
        assert np.all(belief[~predictor.active] == 0.0)
        assert np.all(np.isfinite(predictor.log_belief[predictor.active]))
        if cap is not None and predictor.active.sum() > 1:
            assert belief.max() <= cap + 1e-12
        x = x + u


@given(scene=scenes(max_goals=5, max_targets=3), seed=st.integers(0, 2**32 - 1))
def test_vectorised_belief_matches_the_goal_by_goal_oracle(scene, seed):
    dim, x, goal_targets, inputs = scene
    # Keep the oracle's scipy sums comparable: positions within 10 m of x.
    goal_targets = [x + np.clip(t - x, -10.0, 10.0) for t in goal_targets]
    path = np.cumsum([x] + [np.clip(u, -1.0, 1.0) for u in inputs], axis=0)
    prior = np.random.default_rng(seed).uniform(0.1, 1.0, size=len(goal_targets))
    cost = DistanceCost(step_m=0.03)
    predictor = GoalPredictor(goal_targets, cost=cost, prior=prior)
    belief = predictor.belief
    for a, b in zip(path[:-1], path[1:]):
        belief = predictor.update(a, b - a)
    np.testing.assert_allclose(belief, oracle_belief(goal_targets, path, cost, prior=prior), rtol=1e-8, atol=1e-12)


@st.composite
def straight_toward_a(draw):
    """Single-target goals, x, and goal A with every other goal beyond delta + step of x."""
    dim = draw(st.integers(1, 3))
    x = np.array(draw(st.lists(st.floats(-5.0, 5.0), min_size=dim, max_size=dim)))
    n_goals = draw(st.integers(2, 6))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    step_m = TRANSLATION_COST.step_m
    far = TRANSLATION_COST.delta_m + step_m
    distances = np.concatenate(([draw(st.floats(step_m, 3.0))], rng.uniform(far * 1.001, 3.0, size=n_goals - 1)))
    goals = x + unit_rows(rng, n_goals, dim) * distances[:, None]
    index = draw(st.integers(0, n_goals - 1))
    goals[[0, index]] = goals[[index, 0]]
    prior = rng.uniform(0.05, 1.0, size=n_goals)
    return x, list(goals), index, prior


@given(case=straight_toward_a())
def test_a_full_step_straight_toward_a_goal_never_lowers_it(case):
    x, goals, index, prior = case
    predictor = GoalPredictor(goals, prior=prior)
    before = predictor.belief[index]
    direction = (goals[index] - x) / np.linalg.norm(goals[index] - x)
    u = TRANSLATION_COST.step_m * direction
    log_likelihood = predictor.log_likelihoods(x, u)
    assert log_likelihood[index] >= -1e-12
    assert log_likelihood[index] >= log_likelihood.max() - 1e-12
    assert predictor.update(x, u)[index] >= before * (1.0 - 1e-12)


@given(scene=scenes(), permutation_seed=st.integers(0, 2**32 - 1), cap=st.sampled_from([None, 0.99]))
def test_relabelling_goals_permutes_the_belief(scene, permutation_seed, cap):
    dim, x, goal_targets, inputs = scene
    n_goals = len(goal_targets)
    if cap is not None and cap <= 1.0 / n_goals:
        cap = None
    rng = np.random.default_rng(permutation_seed)
    order = rng.permutation(n_goals)
    prior = rng.uniform(0.1, 1.0, size=n_goals)
    predictor = GoalPredictor(goal_targets, prior=prior, cap=cap)
    relabelled = GoalPredictor([goal_targets[i] for i in order], prior=prior[order], cap=cap)
    if n_goals > 2:
        predictor.remove(int(order[0]))
        relabelled.remove(0)
    for u in inputs:
        belief = predictor.update(x, u)
        permuted = relabelled.update(x, u)
        x = x + u
    np.testing.assert_allclose(permuted, belief[order], rtol=1e-9, atol=1e-12)


@st.composite
def equidistant_goals(draw):
    """x and goals whose targets sit at the same set of distances from x, in any directions."""
    dim = draw(st.integers(1, 3))
    x = np.array(draw(st.lists(st.floats(-1e3, 1e3), min_size=dim, max_size=dim)))
    radii = np.array(draw(st.lists(st.sampled_from((1e-9, 1e-4, 0.03, 0.07, 0.5, 1e3)), min_size=1, max_size=3)))
    n_goals = draw(st.integers(1, 6))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    goals = [x + unit_rows(rng, radii.size, dim) * radii[:, None] for _ in range(n_goals)]
    prior = rng.uniform(0.05, 1.0, size=n_goals)
    return x, goals, prior


@given(case=equidistant_goals(), ticks=st.integers(1, 20))
def test_a_still_hand_equally_far_from_every_goal_keeps_the_belief(case, ticks):
    x, goals, prior = case
    predictor = GoalPredictor(goals, prior=prior)
    before = predictor.belief
    for _ in range(ticks):
        belief = predictor.update(x, np.zeros_like(x))
    np.testing.assert_allclose(belief, before, rtol=1e-9, atol=1e-15)


@given(scene=scenes(target_scales_m=(0.15, 0.3, 1.0, 1e3)), ticks=st.integers(1, 20))
def test_a_still_hand_beyond_delta_of_every_target_keeps_the_belief(scene, ticks):
    dim, x, goal_targets, _ = scene
    assert min(np.min(np.linalg.norm(t - x, axis=1)) for t in goal_targets) > TRANSLATION_COST.delta_m
    predictor = GoalPredictor(goal_targets, prior=np.linspace(1.0, 2.0, len(goal_targets)))
    before = predictor.belief
    for _ in range(ticks):
        belief = predictor.update(x, np.zeros(dim))
    np.testing.assert_allclose(belief, before, rtol=1e-9, atol=1e-15)


@given(scene=scenes(max_goals=4))
def test_updates_are_deterministic(scene):
    dim, x, goal_targets, inputs = scene
    first, second = GoalPredictor(goal_targets, cap=None), GoalPredictor(goal_targets, cap=None)
    for u in inputs:
        assert np.array_equal(first.update(x, u), second.update(x, u))
    second.reset()
    assert np.array_equal(second.belief, GoalPredictor(goal_targets).belief)
    assert math.isclose(second.belief.sum(), 1.0)
