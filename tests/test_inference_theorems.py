"""The appendix's two multi-target theorems, checked on small deterministic discrete MDPs.

Theorem 1 (assistance): with goal cost C_{k*}, k* = argmin_k V_k(x'), the
goal's value is min_k V_k and its Q is Q_{k*}. Theorem 2 (prediction): the
goal's soft values are soft-mins over targets, so the user's action
probability is exp(softmin_k V~_k - softmin_k Q~_k). Oracles: value iteration
on the goal's own MDP, and enumeration of every trajectory.
"""

import itertools

import numpy as np
import pytest
from scipy.special import logsumexp

from teaming.inference.cost import DistanceCost, GoalTargets, soft_min


def random_mdp(seed: int, n_states: int, n_actions: int):
    """A deterministic MDP: successor[s, a]; action 0 walks a ring so every state reaches every other."""
    rng = np.random.default_rng(seed)
    successor = rng.integers(0, n_states, size=(n_states, n_actions))
    successor[:, 0] = (np.arange(n_states) + 1) % n_states
    return rng, successor


def value_iteration(cost: np.ndarray, successor: np.ndarray, absorbing: np.ndarray) -> np.ndarray:
    """Least cost-to-go V (n_states,) for cost[s, a] >= 0, zero and absorbing at `absorbing` states."""
    value = np.where(absorbing, 0.0, np.inf)
    for _ in range(10 * len(value)):
        new = np.where(absorbing, 0.0, np.min(cost + value[successor], axis=1))
        if np.array_equal(new, value):
            return value
        value = new
    raise AssertionError("value iteration did not converge")


@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4])
def test_assistance_theorem_shared_action_cost(seed):
    # A goal reached at any of its targets; moving costs the same whatever the target.
    n_states, n_actions = 14, 3
    rng, successor = random_mdp(seed, n_states, n_actions)
    action_cost = rng.uniform(0.1, 1.0, size=(n_states, n_actions))
    targets = rng.choice(n_states, size=3, replace=False)
    target_values = np.stack(
        [value_iteration(action_cost, successor, np.arange(n_states) == t) for t in targets]
    )  # (n_targets, n_states)

    # The goal's own MDP: cost of the target with least value after the action.
    best_target = np.argmin(target_values[:, successor], axis=0)  # (n_states, n_actions)
    goal_cost = action_cost  # identical for every target here
    goal_value = value_iteration(goal_cost, successor, np.isin(np.arange(n_states), targets))
    np.testing.assert_allclose(goal_value, target_values.min(axis=0), rtol=1e-12)

    goal_q = goal_cost + goal_value[successor]
    target_q = action_cost[None] + target_values[:, successor]  # (n_targets, n_states, n_actions)
    chosen_q = np.take_along_axis(target_q, best_target[None], axis=0)[0]
    np.testing.assert_allclose(goal_q, chosen_q, rtol=1e-12)


@pytest.mark.parametrize("targets_m", [(0.1, 0.45), (0.0, 0.3, 0.32), (0.05,)], ids=["two", "three", "one"])
def test_assistance_theorem_distance_cost_on_a_line(targets_m):
    # Target-dependent costs: C_k = step * slope(d_k(x')), on a 1-D lattice,
    # moves of -2..2 cells. The goal takes the cost of k* = argmin_k V_k(x').
    cost = DistanceCost(step_m=0.01)
    positions = np.round(np.arange(0.0, 0.6001, 0.005), 6)
    n = positions.size
    moves = np.arange(-2, 3)
    successor = np.clip(np.arange(n)[:, None] + moves[None, :], 0, n - 1)
    target_index = [int(np.argmin(np.abs(positions - t))) for t in targets_m]
    distance_after = np.abs(positions[successor][None] - positions[target_index][:, None, None])
    target_cost = cost.tick_cost(distance_after)  # (n_targets, n_states, n_actions)
    target_values = np.stack(
        [value_iteration(target_cost[k], successor, np.arange(n) == t) for k, t in enumerate(target_index)]
    )
    best_target = np.argmin(target_values[:, successor], axis=0)
    goal_cost = np.take_along_axis(target_cost, best_target[None], axis=0)[0]
    goal_value = value_iteration(goal_cost, successor, np.isin(np.arange(n), target_index))
    np.testing.assert_allclose(goal_value, target_values.min(axis=0), rtol=1e-12)

    # The library's hard min over a goal's targets, with the closed-form V,
    # stays within one step's cost of this value iteration.
    goals = GoalTargets.from_sequence([np.array(targets_m)[:, None]])
    closed = np.array([goals.goal_values([p], cost)[0] for p in positions])
    assert np.max(np.abs(closed - goal_value)) <= cost.step_m * cost.far_slope + 1e-9


def soft_value_iteration(target_cost: np.ndarray, successor: np.ndarray, horizon: int):
    """Finite-horizon soft values: V~[t] (n_states,), Q~[t] (n_states, n_actions), for t = 0..horizon-1."""
    n_states = successor.shape[0]
    soft_v = np.zeros((horizon + 1, n_states))
    soft_q = np.zeros((horizon, *successor.shape))
    for t in range(horizon - 1, -1, -1):
        soft_q[t] = target_cost + soft_v[t + 1][successor]
        soft_v[t] = -logsumexp(-soft_q[t], axis=1)
    return soft_v[:horizon], soft_q


def enumerated_action_probability(target_costs, successor, start, steps):
    """p(first action | start) and -log Z by enumerating every action sequence of `steps` and every target.

    p(trajectory, k) is proportional to exp(-C_k(trajectory)).
    """
    n_targets, _, n_actions = target_costs.shape
    log_weights = np.full((n_actions,), -np.inf)
    for actions in itertools.product(range(n_actions), repeat=steps):
        state = start
        totals = np.zeros(n_targets)
        for action in actions:
            totals += target_costs[:, state, action]
            state = successor[state, action]
        log_weights[actions[0]] = np.logaddexp(log_weights[actions[0]], logsumexp(-totals))
    log_partition = logsumexp(log_weights)
    return np.exp(log_weights - log_partition), -log_partition


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_prediction_theorem_soft_min_over_targets(seed):
    n_states, n_actions, n_targets, horizon = 5, 3, 3, 5
    rng, successor = random_mdp(seed, n_states, n_actions)
    target_costs = rng.uniform(0.0, 2.0, size=(n_targets, n_states, n_actions))  # arbitrary, target-dependent
    soft = [soft_value_iteration(target_costs[k], successor, horizon) for k in range(n_targets)]
    soft_v = np.stack([v for v, _ in soft])  # (n_targets, horizon, n_states)
    soft_q = np.stack([q for _, q in soft])  # (n_targets, horizon, n_states, n_actions)
    hard_errors = []
    for t in (0, 2, horizon - 1):
        for start in range(n_states):
            probability, goal_soft_value = enumerated_action_probability(target_costs, successor, start, horizon - t)
            goal_v = soft_min(soft_v[:, t, start], axis=0)
            goal_q = soft_min(soft_q[:, t, start, :], axis=0)
            assert goal_v == pytest.approx(goal_soft_value, rel=1e-12)
            np.testing.assert_allclose(np.exp(goal_v - goal_q), probability, rtol=1e-10)
            # A hard min over targets is not the same model: the check can tell.
            hard = np.exp(soft_v[:, t, start].min() - soft_q[:, t, start, :].min(axis=0))
            hard_errors.append(np.max(np.abs(hard - probability)))
    assert max(hard_errors) > 1e-3
