"""Hindsight optimisation (QMDP): the robot action that descends E_b[V_g].

Paper sections "Hindsight Optimization" (``Q_HS(b, u, a) = E_{g~b}[Q_g(x, u,
a)]`` followed along its gradient, a first-order approximation of the argmin),
its "robot takes over" approximation (``Q_g`` as if the robot finished goal
``g`` alone, so the closed-form ``V`` of the cost applies) and "Multi-Target
Assistance" (a goal's value is the hard min over its targets; ``k*`` is the
target of least value).

The action, for the assistance case where the robot helps reach the user's
own goal: ``a(x) = -max_speed_mps * grad_x E_b[V_g(x)] / alpha`` with ``alpha =
weight * (L + c)`` the cost's largest slope, clipped to ``|a| <= max_speed_mps``.
Far from a single goal that is full speed toward it; within ``delta`` it slows
down; for a belief split between goals in different directions the terms
partly cancel and the robot moves toward several goals at once.
"""

from __future__ import annotations

from collections.abc import Sequence
import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from teaming.inference.cost import TRANSLATION_COST, DistanceCost, GoalTargets, check_position


def check_belief(belief: ArrayLike, n_goals: int, tolerance: float = 1e-6) -> NDArray[np.float64]:
    """Return ``belief`` as a float vector ``(n_goals,)`` after checking it is a distribution.

    Raises ValueError unless it has one finite entry >= 0 per goal and sums to
    1 within ``tolerance``.
    """
    array = np.asarray(belief, dtype=np.float64)
    if array.shape != (n_goals,):
        raise ValueError(f"belief has shape {array.shape}: expected ({n_goals},), one probability per goal")
    # ">= 0" is False for NaN, and an inf entry fails the sum.
    if not (array >= 0.0).all() or not abs(array.sum() - 1.0) <= tolerance:
        raise ValueError(f"belief = {array.tolist()}: expected finite probabilities >= 0 that sum to 1")
    return array


def check_speed(max_speed_mps: float) -> float:
    """Return ``max_speed_mps`` as a float after checking it is a finite speed >= 0 m/s."""
    if (
        isinstance(max_speed_mps, bool)
        or not isinstance(max_speed_mps, (int, float))
        or not math.isfinite(max_speed_mps)
        or max_speed_mps < 0.0
    ):
        raise ValueError(f"max_speed_mps = {max_speed_mps!r}: expected a speed >= 0 m/s")
    return float(max_speed_mps)


def action_from_gradient(gradient: NDArray[np.float64], cost: DistanceCost, max_speed_mps: float) -> NDArray[np.float64]:
    """Return the velocity ``-max_speed_mps * gradient / cost.far_slope`` clipped to norm ``max_speed_mps``, (dim,) m/s."""
    action = gradient * (-max_speed_mps / cost.far_slope)
    speed = math.sqrt(float(action @ action))
    if speed > max_speed_mps:
        action *= max_speed_mps / speed
    return action


def goal_values(x: ArrayLike, goal_targets: Sequence[ArrayLike] | GoalTargets, cost: DistanceCost = TRANSLATION_COST) -> NDArray[np.float64]:
    """Return ``V_g(x) = min_k V_k(x)`` for every goal, ``(n_goals,)`` (cost units)."""
    targets = GoalTargets.from_sequence(goal_targets)
    return targets.goal_values(x, cost)


def expected_value(
    belief: ArrayLike,
    x: ArrayLike,
    goal_targets: Sequence[ArrayLike] | GoalTargets,
    cost: DistanceCost = TRANSLATION_COST,
) -> float:
    """Return ``V_HS(b, x) = sum_g b(g) V_g(x)`` (cost units) with the hard min over targets."""
    targets = GoalTargets.from_sequence(goal_targets)
    weights = check_belief(belief, targets.n_goals)
    return float(weights @ targets.goal_values(x, cost))


def expected_value_gradient(
    belief: ArrayLike,
    x: ArrayLike,
    goal_targets: Sequence[ArrayLike] | GoalTargets,
    cost: DistanceCost = TRANSLATION_COST,
) -> NDArray[np.float64]:
    """Return ``grad_x sum_g b(g) V_g(x)``, shape ``(dim,)``, in cost units per m.

    Each goal contributes the gradient of its nearest target's value (the
    target ``k*`` of least value at ``x``).
    """
    targets = GoalTargets.from_sequence(goal_targets)
    weights = check_belief(belief, targets.n_goals)
    position = check_position("x", x, targets.dim)
    _, offsets = targets.nearest_offsets_m(position)
    return weights @ cost.value_gradient(offsets)


def hindsight_action(
    belief: ArrayLike,
    x: ArrayLike,
    goal_targets: Sequence[ArrayLike] | GoalTargets,
    cost: DistanceCost = TRANSLATION_COST,
    max_speed_mps: float = 1.0,
) -> NDArray[np.float64]:
    """Return the hindsight-optimisation robot velocity ``(dim,)`` in m/s.

    ``belief`` ``(n_goals,)`` over the goals of ``goal_targets``; ``x`` (dim,)
    the robot's position in m (after the user's input this tick, in
    teleoperation). The action descends ``E_b[V_g]`` at ``max_speed_mps`` when
    the gradient is the cost's full slope and is clipped to that speed.
    """
    speed = check_speed(max_speed_mps)
    gradient = expected_value_gradient(belief, x, goal_targets, cost)
    return action_from_gradient(gradient, cost, speed)
