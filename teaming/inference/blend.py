"""The predict-then-act baseline (blend): confidence, arbitration and the blended action.

Paper section "Shared Control Teleoperation" (the blend method of Dragan and
Srinivasa 2013): a confidence in the predicted goal sets an arbitration weight
``alpha`` and the executed action is ``alpha * a + (1 - alpha) * u``. Two
confidences: the distance form ``max(0, 1 - d / D)`` the paper used, and the
probability margin ``p1 - p2`` between the two most likely goals (the paper's
two-goal figure plots ``max p - min p``, which is the same for two goals).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray


def _check_fraction(name: str, value: float, low_open: bool, high_open: bool) -> float:
    ok = isinstance(value, (int, float, np.floating)) and not isinstance(value, bool) and math.isfinite(value)
    if ok:
        ok = (value > 0.0 if low_open else value >= 0.0) and (value < 1.0 if high_open else value <= 1.0)
    if not ok:
        interval = ("(" if low_open else "[") + "0, 1" + (")" if high_open else "]")
        raise ValueError(f"{name} = {value!r}: expected a number in {interval}")
    return float(value)


def distance_confidence(distance_m: ArrayLike, threshold_m: float) -> NDArray[np.float64]:
    """Return ``max(0, 1 - d / D)`` for distances ``d`` (any shape) and threshold ``D`` > 0 m.

    Dimensionless, in [0, 1]: 1 at the target, 0 at ``D`` and beyond (and for
    an infinite distance, i.e. no target).
    """
    if isinstance(threshold_m, bool) or not isinstance(threshold_m, (int, float)) or not math.isfinite(threshold_m) or threshold_m <= 0.0:
        raise ValueError(f"threshold_m = {threshold_m!r}: expected a distance > 0 m")
    distance = np.asarray(distance_m, dtype=np.float64)
    if not (distance >= 0.0).all():
        raise ValueError(f"distance_m = {distance.tolist()}: expected distances >= 0 m (no NaN)")
    return np.maximum(0.0, 1.0 - distance / threshold_m)


def margin_confidence(belief: ArrayLike) -> float:
    """Return ``p1 - p2``, the most likely goal's lead over the second, in [0, 1].

    ``belief`` is ``(n_goals,)``; with one goal the margin is its probability.
    """
    probabilities = np.asarray(belief, dtype=np.float64)
    if probabilities.ndim != 1 or probabilities.size == 0:
        raise ValueError(f"belief has shape {probabilities.shape}: expected (n_goals >= 1,)")
    if not (probabilities >= 0.0).all() or not abs(probabilities.sum() - 1.0) <= 1e-6:
        raise ValueError(f"belief = {probabilities.tolist()}: expected finite probabilities >= 0 that sum to 1")
    if probabilities.size == 1:
        return float(probabilities[0])
    top_two = np.partition(probabilities, probabilities.size - 2)[-2:]
    return float(top_two[1] - top_two[0])


def arbitration(
    confidence: ArrayLike,
    threshold: float = 0.0,
    cap: float = 1.0,
    full_confidence: float = 1.0,
) -> NDArray[np.float64]:
    """Return the arbitration weight ``alpha`` for ``confidence`` (any shape, values in [0, 1]).

    Piecewise linear: 0 up to ``threshold``, rising linearly to ``cap`` at
    ``full_confidence``, flat at ``cap`` from there to 1. With the defaults of
    ``full_confidence = 1`` the rise ends at confidence 1; the paper's blend
    figure draws ``threshold = 0``, ``full_confidence = 0.5``, ``cap = 2/3``.
    Needs ``0 <= threshold < full_confidence <= 1`` and ``0 < cap <= 1``.
    """
    threshold = _check_fraction("arbitration threshold", threshold, low_open=False, high_open=True)
    cap = _check_fraction("arbitration cap", cap, low_open=True, high_open=False)
    full_confidence = _check_fraction("arbitration full_confidence", full_confidence, low_open=True, high_open=False)
    if full_confidence <= threshold:
        raise ValueError(
            f"arbitration full_confidence = {full_confidence!r}: expected > threshold = {threshold!r}"
        )
    conf = np.asarray(confidence, dtype=np.float64)
    if not ((conf >= 0.0) & (conf <= 1.0)).all():
        raise ValueError(f"confidence = {conf.tolist()}: expected values in [0, 1]")
    rise = (conf - threshold) / (full_confidence - threshold)
    return cap * np.clip(rise, 0.0, 1.0)


def blend(user_action: ArrayLike, robot_action: ArrayLike, alpha: float) -> NDArray[np.float64]:
    """Return ``alpha * robot_action + (1 - alpha) * user_action``, shape of the actions.

    ``alpha`` in [0, 1]; the two actions must have the same shape and units.
    """
    if np.ndim(alpha) != 0:
        raise ValueError(f"blend alpha has shape {np.shape(alpha)}: expected one number in [0, 1]")
    alpha = _check_fraction("blend alpha", float(alpha), low_open=False, high_open=False)
    user = np.asarray(user_action, dtype=np.float64)
    robot = np.asarray(robot_action, dtype=np.float64)
    if user.shape != robot.shape:
        raise ValueError(f"blend: user_action shape {user.shape} != robot_action shape {robot.shape}: expected equal shapes")
    if not (np.isfinite(user).all() and np.isfinite(robot).all()):
        raise ValueError("blend: actions hold NaN or inf: expected finite actions")
    return alpha * robot + (1.0 - alpha) * user
