"""The distance cost's closed forms against brute force: value iteration, finite differences."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.ndimage import map_coordinates
from scipy.special import logsumexp

from teaming.inference.cost import ROTATION_COST, TRANSLATION_COST, DistanceCost, GoalTargets, soft_min


def value_iteration_1d(cost: DistanceCost, grid_step_m: float, length_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Cost-to-go on a 1-D grid [0, length] to a target at 0, moves of at most cost.step_m.

    Every tick costs cost.step_m * slope(d(x')) whatever the move's length,
    the target (grid point 0) is absorbing at value 0. Returns (d, V).
    """
    reach = int(round(cost.step_m / grid_step_m))
    assert reach * grid_step_m == pytest.approx(cost.step_m)
    distances = np.arange(int(round(length_m / grid_step_m)) + 1) * grid_step_m
    n = distances.size
    tick = cost.tick_cost(distances)  # cost of a tick that ends at each grid point
    value = np.full(n, np.inf)
    value[0] = 0.0
    for _ in range(10 * n):
        candidates = [tick + value]  # a still tick costs too
        for shift in range(1, reach + 1):
            # Move toward the target by `shift` cells, or away from it.
            toward = np.full(n, np.inf)
            toward[shift:] = tick[:-shift] + value[:-shift]
            away = np.full(n, np.inf)
            away[:-shift] = tick[shift:] + value[shift:]
            candidates += [toward, away]
        new = np.min(candidates, axis=0)
        new[0] = 0.0
        if np.array_equal(new, value):
            break
        value = new
    else:
        raise AssertionError("1-D value iteration did not converge")
    return distances, value


def value_iteration_2d(
    cost: DistanceCost, targets: np.ndarray, grid_step_m: float, half_width_m: float, n_directions: int = 48
) -> tuple[np.ndarray, np.ndarray]:
    """Semi-Lagrangian value iteration on a square 2-D grid with the given targets (on grid points).

    A tick moves exactly cost.step_m in one of n_directions directions (the
    value there bilinearly interpolated), or onto a target within one step; it
    costs cost.step_m * slope(distance to the nearest target after the move).
    Returns grid points (n, n, 2) and V (n, n).
    """
    axis = np.arange(-half_width_m, half_width_m + grid_step_m / 2, grid_step_m)
    xs, ys = np.meshgrid(axis, axis, indexing="ij")
    points = np.stack((xs, ys), axis=-1)
    angles = np.linspace(0.0, 2.0 * math.pi, n_directions, endpoint=False)
    moves = cost.step_m * np.stack((np.cos(angles), np.sin(angles)), axis=-1)
    destinations = points[None] + moves[:, None, None, :]  # (n_dir, n, n, 2)

    def nearest_distance(p):
        return np.min(np.linalg.norm(p[..., None, :] - targets, axis=-1), axis=-1)

    move_cost = cost.tick_cost(nearest_distance(destinations))
    coords = ((destinations - axis[0]) / grid_step_m).transpose(3, 0, 1, 2).reshape(2, -1)
    to_target = nearest_distance(points)
    finish_cost = np.where(to_target <= cost.step_m, cost.tick_cost(0.0), np.inf)
    is_target = to_target < 1e-12
    value = np.where(is_target, 0.0, nearest_distance(points) * 10.0)  # any finite start
    for _ in range(500):
        interpolated = map_coordinates(value, coords, order=1, mode="nearest").reshape(destinations.shape[:3])
        new = np.minimum(np.min(move_cost + interpolated, axis=0), finish_cost)
        new[is_target] = 0.0
        if np.max(np.abs(new - value)) < 1e-10:
            break
        value = new
    else:
        raise AssertionError("2-D value iteration did not converge")
    return points, value


@pytest.mark.parametrize(
    "cost",
    [
        DistanceCost(step_m=0.002),
        DistanceCost(linear_slope=1.0, delta_m=0.2, constant_slope=0.0, weight=3.0, step_m=0.004),
        DistanceCost(linear_slope=0.0, delta_m=0.05, constant_slope=1.5, step_m=0.002),
    ],
    ids=["authors", "no-constant", "pure-linear"],
)
def test_value_matches_1d_value_iteration(cost):
    distances, oracle = value_iteration_1d(cost, grid_step_m=cost.step_m / 4, length_m=0.6)
    closed = cost.value(distances)
    # Value iteration pays the slope at the end of each step (a Riemann sum of
    # the slope's integral), so it is off V by at most one step's cost.
    tolerance = cost.step_m * cost.far_slope + 1e-9
    assert np.max(np.abs(closed - oracle)) <= tolerance
    # The oracle can tell a wrong quadratic coefficient (L / delta instead of L / (2 delta)).
    if cost.linear_slope > 0:
        near = np.minimum(distances, cost.delta_m)
        wrong = closed + cost.weight * cost.linear_slope / (2 * cost.delta_m) * near**2
        assert np.max(np.abs(wrong - oracle)) > 5 * tolerance


def test_value_matches_2d_value_iteration():
    cost = DistanceCost(step_m=0.01)
    target = np.array([[0.0, 0.0]])
    points, oracle = value_iteration_2d(cost, target, grid_step_m=0.005, half_width_m=0.25)
    distance = np.linalg.norm(points - target[0], axis=-1)
    inside = distance <= 0.2
    closed = cost.value(distance)
    # One step's cost (Riemann sum) plus a little for 48 directions and bilinear interpolation.
    tolerance = cost.step_m * cost.far_slope + 0.005
    assert np.max(np.abs(closed - oracle)[inside]) <= tolerance
    near = np.minimum(distance, cost.delta_m)
    wrong = closed + cost.linear_slope / (2 * cost.delta_m) * near**2  # L / delta instead of L / (2 delta)
    assert np.max(np.abs(wrong - oracle)[inside]) > 2 * tolerance


@pytest.mark.parametrize("cost", [TRANSLATION_COST, ROTATION_COST, DistanceCost(weight=2.5, delta_m=0.3)], ids=["translation", "rotation", "scaled"])
def test_closed_forms_join_smoothly_at_delta(cost):
    below, above = np.nextafter(cost.delta_m, 0.0), np.nextafter(cost.delta_m, 1.0)
    assert cost.value(below) == pytest.approx(cost.value(above), abs=1e-12)
    assert cost.slope(below) == pytest.approx(cost.slope(above), abs=1e-9)
    assert cost.slope(10.0) == pytest.approx(cost.far_slope)
    assert cost.value(0.0) == 0.0
    # The authors' form: L / (2 delta) d^2 + c d inside, (L + c) d - L delta / 2 outside.
    L, c, w, delta = cost.linear_slope, cost.constant_slope, cost.weight, cost.delta_m
    assert cost.value(delta / 2) == pytest.approx(w * (L / (2 * delta) * (delta / 2) ** 2 + c * delta / 2))
    assert cost.value(3 * delta) == pytest.approx(w * ((L + c) * 3 * delta - L * delta / 2))


def test_authors_constants_are_the_defaults():
    assert (TRANSLATION_COST.linear_slope, TRANSLATION_COST.delta_m, TRANSLATION_COST.constant_slope) == (2.25, 0.07, 0.2)
    assert TRANSLATION_COST.step_m == 0.02
    assert (ROTATION_COST.linear_slope, ROTATION_COST.delta_m, ROTATION_COST.constant_slope) == (0.2, math.pi / 32, 0.01)
    assert ROTATION_COST.weight == 0.07


@given(
    offset=st.lists(st.floats(-2.0, 2.0), min_size=1, max_size=4),
    linear_slope=st.floats(0.0, 5.0),
    delta_m=st.floats(0.01, 0.5),
    constant_slope=st.floats(0.01, 1.0),
)
def test_value_gradient_matches_finite_differences(offset, linear_slope, delta_m, constant_slope):
    cost = DistanceCost(linear_slope=linear_slope, delta_m=delta_m, constant_slope=constant_slope)
    x = np.array(offset)
    if np.linalg.norm(x) < 1e-3:  # V has a kink at the target itself
        x = x + 1e-2
    h = 1e-7  # V is C1 but its curvature jumps by w L / delta at delta: keep h small
    numeric = np.array(
        [(cost.value(np.linalg.norm(x + h * e)) - cost.value(np.linalg.norm(x - h * e))) / (2 * h) for e in np.eye(x.size)]
    )
    np.testing.assert_allclose(cost.value_gradient(x), numeric, rtol=1e-5, atol=1e-5)


def test_value_gradient_is_zero_at_the_target_and_batches():
    cost = TRANSLATION_COST
    assert np.array_equal(cost.value_gradient(np.zeros(3)), np.zeros(3))
    offsets = np.array([[0.0, 0.0], [0.3, 0.4], [0.03, 0.0]])
    value, gradient = cost.value_and_gradient(offsets)
    np.testing.assert_allclose(value, cost.value([0.0, 0.5, 0.03]))
    np.testing.assert_allclose(gradient[1], cost.far_slope * np.array([0.6, 0.8]))
    np.testing.assert_allclose(gradient[2], [cost.slope(0.03), 0.0])


@given(
    d=st.floats(0.0, 3.0),
    angle=st.floats(0.0, 2 * math.pi),
    fraction=st.floats(0.0, 1.0),
    step_m=st.floats(0.001, 0.05),
)
def test_closed_form_value_is_a_bellman_fixed_point(d, angle, fraction, step_m):
    # For every move u with |u| <= step: Q(x, u) >= V(x) - step^2 * w L / delta,
    # and a full step straight at the target reaches that bound from above.
    cost = DistanceCost(step_m=step_m)
    x = np.array([d, 0.0])
    u = fraction * step_m * np.array([math.cos(angle), math.sin(angle)])
    slack = step_m**2 * cost.weight * cost.linear_slope / cost.delta_m + 1e-12
    assert cost.q_value(np.linalg.norm(x + u)) >= cost.value(d) - slack
    straight = cost.q_value(max(d - step_m, 0.0))
    if d >= step_m:
        assert cost.value(d) - slack <= straight <= cost.value(d) + 1e-12


def test_tick_values_agree_with_value_and_q_value():
    cost = DistanceCost(weight=1.7)
    distances = np.random.default_rng(3).uniform(0.0, 0.3, size=(2, 5, 4))
    both = cost.tick_values(distances.copy())
    np.testing.assert_allclose(both[0], cost.value(distances[0]), atol=1e-14)
    np.testing.assert_allclose(both[1], cost.q_value(distances[1]), atol=1e-14)
    np.testing.assert_allclose(cost.q_value(distances[1]), cost.step_m * cost.slope(distances[1]) + cost.value(distances[1]))


@given(st.lists(st.one_of(st.floats(-1e3, 1e3), st.just(math.inf)), min_size=1, max_size=8))
def test_soft_min_matches_scipy_logsumexp(values):
    values = np.array(values)
    if np.isinf(values).all():
        values[0] = 0.0
    assert soft_min(values) == pytest.approx(-logsumexp(-values), rel=1e-12, abs=1e-12)
    assert soft_min(values) <= values.min() + 1e-12


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"delta_m": -0.07}, "DistanceCost.delta_m = -0.07"),
        ({"delta_m": 0.0}, "DistanceCost.delta_m"),
        ({"step_m": math.nan}, "DistanceCost.step_m"),
        ({"linear_slope": -1.0}, "DistanceCost.linear_slope"),
        ({"constant_slope": -0.2}, "DistanceCost.constant_slope"),
        ({"weight": 0.0}, "DistanceCost.weight"),
        ({"linear_slope": 0.0, "constant_slope": 0.0}, "linear_slope + constant_slope"),
        ({"delta_m": "0.07"}, "DistanceCost.delta_m"),
    ],
)
def test_bad_cost_fields_are_named(kwargs, message):
    with pytest.raises(ValueError, match=message.replace("+", r"\+")):
        DistanceCost(**kwargs)


def test_goal_targets_pad_ragged_goals():
    goals = GoalTargets.from_sequence([[[0.0, 0.0], [1.0, 0.0]], [2.0, 2.0], np.zeros((3, 2))])
    assert goals.targets_m.shape == (3, 3, 2)
    assert goals.n_targets.tolist() == [2, 1, 3]
    assert goals.mask.tolist() == [[True, True, False], [True, False, False], [True, True, True]]
    np.testing.assert_array_equal(goals.targets_m[1], [[2.0, 2.0]] * 3)  # padding copies the first target
    assert np.isinf(goals.pad_penalty[0, 2]) and goals.pad_penalty[0, 1] == 0.0
    np.testing.assert_allclose(goals.goal_values([1.0, 0.0], TRANSLATION_COST), TRANSLATION_COST.value([0.0, math.sqrt(5), 1.0]))
    with pytest.raises(ValueError):
        goals.targets_m[0, 0, 0] = 5.0  # read-only


@pytest.mark.parametrize(
    "goal_targets, message",
    [
        ([], "empty"),
        ([[0.0, 0.0], [[1.0, 0.0, 0.0]]], "mix dimensions"),
        ([np.zeros((0, 2))], r"goal_targets\[0\] has shape"),
        ([[0.0, math.nan]], r"goal_targets\[0\] holds NaN"),
        ([[[[0.0]]]], r"expected \(n_targets >= 1, dim >= 1\)"),
    ],
    ids=["empty", "mixed-dims", "no-targets", "nan", "too-deep"],
)
def test_bad_goal_targets_are_refused(goal_targets, message):
    with pytest.raises(ValueError, match=message):
        GoalTargets.from_sequence(goal_targets)
