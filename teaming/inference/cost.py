"""The distance cost of the paper and its closed-form value; goals made of targets.

Paper sections "Shared Control Teleoperation" and "Human-Robot Teaming" (the
alpha/delta cost: constant cost per unit of progress far from a target, linear
in the distance within ``delta`` of it) and "Multi-Target MDP" (a goal is one
or more targets; prediction soft-mins over them, assistance takes the hard min).

How this module reads the cost (a per-tick cost, decided for this project):
``step_m`` is the nominal largest displacement of the user (or robot) in one
control tick (0.02 m = 1 m/s at 50 Hz). A tick that ends at ``x'``, at distance
``d' = |x' - target|``, costs ``C(x, u) = step_m * slope(d')`` with

    slope(d) = weight * ((L / delta) * d + c)   for d <= delta
    slope(d) = weight * (L + c)                 for d >  delta

and the value is the integral of the slope (Huber-like, continuous with a
continuous first derivative):

    V(d) = weight * (L / (2 delta) * d**2 + c * d)          for d <= delta
    V(d) = weight * ((L + c) * d - L * delta / 2)           for d >  delta

``V`` is the exact cost-to-go of moving straight to the target at ``step_m``
per tick in the limit of small steps, which is what value iteration with moves
of length <= ``step_m`` at that per-tick cost converges to. The paper's alpha is
``weight * (L + c)`` per unit of progress. ``Q(x, u) = C(x, u) + V(x')``.
Consequences: a full step straight at a far target leaves ``V - Q`` at zero; a
still hand (``u = 0``) far from every target loses the same ``step_m * weight *
(L + c)`` for every goal, so the belief does not move; a still hand within
``delta`` of a target pays less for that target, so belief shifts to it: the
behaviour the paper describes for a user who lingers near a target.

Defaults are the constants of the authors' released assistance code for
translation: ``L = 2.25``, ``delta = 0.07 m``, ``c = 0.2``; for rotation
``L = 0.2``, ``delta = pi / 32 rad``, ``c = 0.01`` and weight ``0.07``
(``ROTATION_COST``; its fields are then read in radians).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
import math
import numbers

import numpy as np
from numpy.typing import ArrayLike, NDArray


def check_position(name: str, position: ArrayLike, dim: int | None = None) -> NDArray[np.float64]:
    """Return ``position`` as a finite float vector of shape ``(dim,)``.

    Raises ValueError naming ``name`` if it is not 1-D, has the wrong length,
    or holds NaN or infinity.
    """
    array = np.asarray(position, dtype=np.float64)
    if array.ndim != 1 or array.shape[0] == 0:
        raise ValueError(f"{name} has shape {array.shape}: expected a vector (dim,)")
    if dim is not None and array.shape[0] != dim:
        raise ValueError(f"{name} has {array.shape[0]} coordinates: expected {dim} (the targets' dimension)")
    if not np.isfinite(array).all():
        raise ValueError(f"{name} = {array.tolist()}: expected finite coordinates (no NaN or inf)")
    return array


def soft_min(values: ArrayLike, axis: int = -1) -> NDArray[np.float64]:
    """Return ``-log sum exp(-values)`` along ``axis`` (the paper's soft-min).

    ``+inf`` entries contribute nothing (they are how padded targets are left
    out). Uses ``numpy.logaddexp.reduce``, which is exact in the same sense as
    ``scipy.special.logsumexp`` (each pairwise step is overflow-safe) but costs
    under a microsecond on a handful of values where scipy 1.17's version costs
    about 60 us, more than the whole 50 Hz decision budget allows; the tests
    check it against scipy.
    """
    return -np.logaddexp.reduce(-np.asarray(values, dtype=np.float64), axis=axis)


@dataclass(frozen=True)
class DistanceCost:
    """The paper's alpha/delta cost on the distance to one target, per control tick.

    Fields (see the module docstring for the formulas):
    ``linear_slope`` (L, cost per metre far away, before ``constant_slope``),
    ``delta_m`` (the switch distance delta), ``constant_slope`` (c, added to the
    slope everywhere), ``weight`` (overall scale), ``step_m`` (the nominal
    largest displacement per tick). All methods broadcast over any array shape.
    """

    linear_slope: float = 2.25
    delta_m: float = 0.07
    constant_slope: float = 0.2
    weight: float = 1.0
    step_m: float = 0.02

    def __post_init__(self) -> None:
        checks = (
            ("linear_slope", self.linear_slope, lambda v: v >= 0.0, "a slope >= 0"),
            ("delta_m", self.delta_m, lambda v: v > 0.0, "a distance > 0 m"),
            ("constant_slope", self.constant_slope, lambda v: v >= 0.0, "a slope >= 0"),
            ("weight", self.weight, lambda v: v > 0.0, "a weight > 0"),
            ("step_m", self.step_m, lambda v: v > 0.0, "a length > 0 m"),
        )
        for field, value, ok, expected in checks:
            if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value) or not ok(value):
                raise ValueError(f"DistanceCost.{field} = {value!r}: expected {expected}")
        if self.linear_slope + self.constant_slope <= 0.0:
            raise ValueError(
                f"DistanceCost.linear_slope + constant_slope = {self.linear_slope + self.constant_slope!r}:"
                " expected > 0 (a cost that never grows has no goal)"
            )

    @property
    def far_slope(self) -> float:
        """The paper's alpha: cost per metre of progress beyond delta, ``weight * (L + c)``."""
        return self.weight * (self.linear_slope + self.constant_slope)

    def slope(self, distance_m: ArrayLike) -> NDArray[np.float64]:
        """Return dV/dd at ``distance_m`` (same shape), cost per metre."""
        d = np.asarray(distance_m, dtype=np.float64)
        return self.weight * (self.linear_slope / self.delta_m * np.minimum(d, self.delta_m) + self.constant_slope)

    def value(self, distance_m: ArrayLike) -> NDArray[np.float64]:
        """Return the closed-form cost-to-go V(d) at ``distance_m`` (same shape)."""
        d = np.asarray(distance_m, dtype=np.float64)
        near = np.minimum(d, self.delta_m)
        return self.weight * (
            self.linear_slope * (near * near / (2.0 * self.delta_m) + (d - near)) + self.constant_slope * d
        )

    def tick_cost(self, distance_after_m: ArrayLike) -> NDArray[np.float64]:
        """Return the cost C of one tick that ends at ``distance_after_m`` (same shape)."""
        return self.step_m * self.slope(distance_after_m)

    def q_value(self, distance_after_m: ArrayLike) -> NDArray[np.float64]:
        """Return Q = C + V(x') for a tick ending at ``distance_after_m`` (same shape)."""
        d = np.asarray(distance_after_m, dtype=np.float64)
        return self.tick_cost(d) + self.value(d)

    def tick_values(self, distances_m: NDArray[np.float64]) -> NDArray[np.float64]:
        """Return ``[V(d), Q(d')]`` from ``distances_m = [d, d']``, both ``(2, ...)``.

        ``d`` is the distance before a tick and ``d'`` after it. The same numbers
        as :meth:`value` and :meth:`q_value`, in one pass (the predictor's hot
        path), using ``V(d) = A d - B + K e**2`` with ``e = max(delta - d, 0)``,
        ``A = weight (L + c)``, ``B = weight L delta / 2``, ``K = weight L / (2 delta)``.
        """
        far_slope = self.far_slope
        curvature = self.weight * self.linear_slope / (2.0 * self.delta_m)
        inside = np.maximum(self.delta_m - distances_m, 0.0)
        values = far_slope * distances_m
        values += curvature * inside * inside
        values -= 0.5 * self.weight * self.linear_slope * self.delta_m
        # slope(d') = A - 2 K e'; Q(d') = V(d') + step * slope(d').
        values[1] += self.step_m * (far_slope - 2.0 * curvature * inside[1])
        return values

    def value_gradient(self, offset_m: ArrayLike) -> NDArray[np.float64]:
        """Return the gradient of V(|offset|) with respect to the position, shape of ``offset_m``.

        ``offset_m`` is ``position - target``, shape ``(..., dim)``. At the
        target itself (offset 0, where V has a kink if c > 0) the gradient is 0.
        """
        return self.value_and_gradient(offset_m)[1]

    def value_and_gradient(self, offset_m: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Return V(|offset|) ``(...)`` and its gradient ``(..., dim)`` for ``offset_m`` ``(..., dim)``.

        ``offset_m`` is ``position - target`` in m; the gradient is with respect
        to the position, ``slope(d) * offset / d``, and 0 at the target itself.
        """
        offset = np.asarray(offset_m, dtype=np.float64)
        d = np.sqrt(np.einsum("...i,...i->...", offset, offset))
        near = np.minimum(d, self.delta_m)
        linear = self.weight * self.linear_slope
        slope = (linear / self.delta_m) * near + self.weight * self.constant_slope
        value = (linear / (2.0 * self.delta_m)) * (near * near) + linear * (d - near) + (self.weight * self.constant_slope) * d
        # offset is exactly 0 wherever d < tiny, so the floor only avoids 0/0.
        scale = slope / np.maximum(d, np.finfo(np.float64).tiny)
        return value, offset * scale[..., None]


TRANSLATION_COST = DistanceCost()
"""The authors' translation constants: L = 2.25, delta = 0.07 m, c = 0.2."""

ROTATION_COST = DistanceCost(linear_slope=0.2, delta_m=math.pi / 32.0, constant_slope=0.01, weight=0.07, step_m=0.02)
"""The authors' rotation constants (fields in radians; step 0.02 rad = 1 rad/s at 50 Hz, our choice)."""


@dataclass(frozen=True, eq=False)
class GoalTargets:
    """Goals, each with one or more targets, stored padded for vectorised distances.

    ``targets_m`` has shape ``(n_goals, max_targets, dim)``; ``mask`` (bool,
    ``(n_goals, max_targets)``) is True for real targets. A padded slot holds a
    copy of its goal's first target, so hard minima need no mask;
    ``pad_penalty`` (0 for real targets, +inf for padding) is added to values
    before a soft-min. Build one with :meth:`from_sequence`.
    """

    targets_m: NDArray[np.float64]
    mask: NDArray[np.bool_]
    pad_penalty: NDArray[np.float64]

    @classmethod
    def from_sequence(cls, goal_targets: Sequence[ArrayLike] | GoalTargets) -> GoalTargets:
        """Return the padded form of ``goal_targets``: one array per goal, ``(n_targets, dim)``.

        A 1-D array is read as a single target, so an array ``(n_goals, dim)``
        gives one target per goal and ``(n_goals, n_targets, dim)`` works as is.
        Raises ValueError for an empty
        goal set, a goal without targets, mixed dimensions or non-finite values.
        """
        if isinstance(goal_targets, GoalTargets):
            return goal_targets
        goals = list(goal_targets)
        if not goals:
            raise ValueError("goal_targets is empty: expected at least one goal")
        arrays = []
        for index, goal in enumerate(goals):
            array = np.asarray(goal, dtype=np.float64)
            if array.ndim == 1:
                array = array[None, :]
            if array.ndim != 2 or array.shape[0] == 0 or array.shape[1] == 0:
                raise ValueError(
                    f"goal_targets[{index}] has shape {array.shape}: expected (n_targets >= 1, dim >= 1)"
                )
            if not np.isfinite(array).all():
                raise ValueError(f"goal_targets[{index}] holds NaN or inf: expected finite target positions")
            arrays.append(array)
        dims = {array.shape[1] for array in arrays}
        if len(dims) != 1:
            raise ValueError(
                f"goal_targets mix dimensions {sorted(dims)}: expected every target to have the same dim"
            )
        max_targets = max(array.shape[0] for array in arrays)
        dim = arrays[0].shape[1]
        targets = np.empty((len(arrays), max_targets, dim))
        mask = np.zeros((len(arrays), max_targets), dtype=bool)
        for index, array in enumerate(arrays):
            targets[index] = array[0]
            targets[index, : array.shape[0]] = array
            mask[index, : array.shape[0]] = True
        pad_penalty = np.where(mask, 0.0, np.inf)
        for array in (targets, mask, pad_penalty):
            array.setflags(write=False)
        return cls(targets, mask, pad_penalty)

    @property
    def n_goals(self) -> int:
        """Number of goals."""
        return self.targets_m.shape[0]

    @property
    def max_targets(self) -> int:
        """Largest number of targets of any goal (the padded width)."""
        return self.targets_m.shape[1]

    @property
    def dim(self) -> int:
        """Dimension of a position."""
        return self.targets_m.shape[2]

    @property
    def n_targets(self) -> NDArray[np.int64]:
        """Number of real targets of each goal, ``(n_goals,)``."""
        return self.mask.sum(axis=1)

    def offsets_m(self, position: NDArray[np.float64]) -> NDArray[np.float64]:
        """Return ``position - target`` for every slot, ``(n_goals, max_targets, dim)`` in m."""
        return position - self.targets_m

    def distances_m(self, position: NDArray[np.float64]) -> NDArray[np.float64]:
        """Return the distance from ``position`` to every slot, ``(n_goals, max_targets)`` in m."""
        offset = position - self.targets_m
        return np.sqrt(np.einsum("gki,gki->gk", offset, offset))

    def goal_values(self, position: ArrayLike, cost: DistanceCost) -> NDArray[np.float64]:
        """Return V_g(x) = min over the goal's targets of V_k(x), ``(n_goals,)``.

        The hard min of the paper's multi-target assistance theorem.
        """
        x = check_position("position", position, self.dim)
        return cost.value(self.distances_m(x).min(axis=1))

    def nearest_offsets_m(self, position: NDArray[np.float64]) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
        """Return each goal's nearest target index ``(n_goals,)`` and ``position - that target`` ``(n_goals, dim)``.

        Nearest in distance is least in value, since V increases with d.
        """
        offset = position - self.targets_m
        if offset.shape[1] == 1:
            return np.zeros(offset.shape[0], dtype=np.intp), offset[:, 0]
        squared = np.einsum("gki,gki->gk", offset, offset)
        nearest = squared.argmin(axis=1)
        return nearest, offset[np.arange(offset.shape[0]), nearest]
