"""The inference core applied to pose targets: prediction and hindsight assistance in SE(3).

Paper sections "Shared Control Teleoperation" and "Multi-Target MDP". A target's cost
is the sum of a translation cost on the distance (``TRANSLATION_COST``) and a
rotation cost on the angle (``ROTATION_COST``), as in the authors' assistance code.
Prediction soft-mins ``V_t + V_r`` over a goal's targets (``PosePredictor``, the
core's ``GoalPredictor`` with its per-tick likelihood read on poses); assistance
takes each goal's least-value target and descends the belief-weighted value
(``pose_assistance``: the core's ``DistanceCost.value_gradient`` and
``action_from_gradient`` on the translation and on the rotation separately), each goal's
part fading out near its target: the paper's "when near a target that has high
probability, our system reduces assistance as it approaches the final target pose,
letting users adjust the final pose", with the fade distances of the authors' code.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from teaming.inference.cost import ROTATION_COST, TRANSLATION_COST, DistanceCost, soft_min
from teaming.inference.hindsight import action_from_gradient
from teaming.inference.predictor import GoalPredictor
from teaming.teleop.pose import PoseTargets, turn_vectors

ASSIST_FADE_DISTANCE_M = 0.02
"""Within this distance of a goal's target its assistance fades linearly to zero, m (the
constant of the authors' released assistance code, HuberAssistancePolicy: 2 cm)."""
ASSIST_FADE_ANGLE_RAD = math.pi / 12.0
"""... and within this angle its turn does (the authors' pi / 12 rad, 15 deg)."""


def pack_pose(position_m: NDArray[np.float64], rotation: NDArray[np.float64]) -> NDArray[np.float64]:
    """A pose as one vector (12,): position, then the rotation matrix row by row.

    The predictor adds a displacement to it (``x' = x + u``): with ``u = pack(p', R') -
    pack(p, R)`` that sum is exactly the pose after the tick."""
    return np.concatenate((position_m, rotation.reshape(9)))


class PosePredictor(GoalPredictor):
    """``GoalPredictor`` over pose targets: ``x`` and ``u`` are packed poses (``pack_pose``).

    The belief bookkeeping (prior, log-space update, cap, reset) is the core's; only
    the per-tick log-likelihood is read on poses: per target ``V = V_t(d) + V_r(theta)``
    and ``Q`` the same at the pose after the user's input (tick costs of both parts),
    soft-min over each goal's targets, times ``prediction_scale``.
    """

    def __init__(self, targets: PoseTargets, translation_cost: DistanceCost = TRANSLATION_COST,
                 rotation_cost: DistanceCost = ROTATION_COST, cap: float | None = None,
                 prediction_scale: float = 1.0) -> None:
        packed = [
            [pack_pose(targets.positions_m[g, k], targets.rotations[g, k]) for k in range(targets.max_targets)
             if targets.mask[g, k]]
            for g in range(targets.n_goals)
        ]
        super().__init__(packed, cost=translation_cost, cap=cap, prediction_scale=prediction_scale)
        self.pose_targets = targets
        self.rotation_cost = rotation_cost

    def _log_likelihoods(self, x: NDArray[np.float64], u: NDArray[np.float64]) -> NDArray[np.float64]:
        targets = self.pose_targets
        after = x + u
        positions = np.stack((x[:3], after[:3]))                      # (2, 3)
        offsets = positions[:, None, None, :] - targets.positions_m   # (2, G, K, 3)
        distances = np.sqrt(np.einsum("sgki,sgki->sgk", offsets, offsets))
        angles = targets.rotation_angles_rad(np.stack((x[3:].reshape(3, 3), after[3:].reshape(3, 3))))
        values = self.cost.tick_values(distances) + self.rotation_cost.tick_values(angles)
        values = soft_min(values + self.goal_targets.pad_penalty, axis=2)
        return self._scale * (values[0] - values[1])


def target_values(distances_m: NDArray[np.float64], angles_rad: NDArray[np.float64],
                  translation_cost: DistanceCost = TRANSLATION_COST,
                  rotation_cost: DistanceCost = ROTATION_COST) -> NDArray[np.float64]:
    """``V_t(d) + V_r(theta)`` per target, the shape of the inputs (cost units)."""
    return translation_cost.value(distances_m) + rotation_cost.value(angles_rad)


def nearest_targets(targets: PoseTargets, distances_m: NDArray[np.float64], angles_rad: NDArray[np.float64],
                    translation_cost: DistanceCost = TRANSLATION_COST,
                    rotation_cost: DistanceCost = ROTATION_COST) -> NDArray[np.intp]:
    """Each goal's target of least value ``k*`` (the hard min of multi-target assistance), (n_goals,)."""
    values = target_values(distances_m, angles_rad, translation_cost, rotation_cost)
    return np.where(targets.mask, values, np.inf).argmin(axis=1)


def near_target_fade(distances: NDArray[np.float64], fade_distance: float) -> NDArray[np.float64]:
    """The factor (same shape) on a goal's assistance at ``distances`` from its target:
    ``min(1, distance / fade_distance)`` (1 everywhere if ``fade_distance`` is 0)."""
    if fade_distance <= 0.0:
        return np.ones_like(distances)
    return np.minimum(1.0, distances / fade_distance)


def pose_assistance(belief: NDArray[np.float64], targets: PoseTargets, offsets_m: NDArray[np.float64],
                    rotvecs: NDArray[np.float64], max_linear_mps: float, max_angular_rad_s: float,
                    translation_cost: DistanceCost = TRANSLATION_COST,
                    rotation_cost: DistanceCost = ROTATION_COST,
                    fade_distance_m: float = ASSIST_FADE_DISTANCE_M,
                    fade_angle_rad: float = ASSIST_FADE_ANGLE_RAD) -> NDArray[np.float64]:
    """The hindsight-optimisation twist (6,) (m/s, rad/s) that descends ``E_b[V_g]``.

    ``offsets_m`` ``(G, 3)`` is ``position - target`` and ``rotvecs`` ``(G, 3)`` the turn
    (world-frame rotation vector) to each goal's least-value target (``TargetView``).
    The rotation's "offset" is minus the turn, so its gradient points away from the
    target as a position's does. Each goal's part fades linearly to zero within
    ``fade_distance_m`` / ``fade_angle_rad`` of its target (``near_target_fade``; 0 turns
    the fade off), so the user can adjust the final pose against a small pull."""
    translation_parts = translation_cost.value_gradient(offsets_m)
    translation_parts *= near_target_fade(np.linalg.norm(offsets_m, axis=-1), fade_distance_m)[..., None]
    rotation_parts = rotation_cost.value_gradient(-rotvecs)
    rotation_parts *= near_target_fade(np.linalg.norm(rotvecs, axis=-1), fade_angle_rad)[..., None]
    translation_gradient = belief @ translation_parts
    rotation_gradient = belief @ rotation_parts
    return np.concatenate((
        action_from_gradient(translation_gradient, translation_cost, max_linear_mps),
        action_from_gradient(rotation_gradient, rotation_cost, max_angular_rad_s),
    ))


class TargetView:
    """Everything a tick needs about one pose against one ``PoseTargets``, computed once.

    ``distances_m`` and ``angles_rad`` ``(G, K)``; ``values`` ``(G, K)`` (``V_t + V_r``,
    +inf on padding); ``nearest`` ``(G,)`` each goal's least-value target; ``offsets_m``
    ``(G, 3)`` position minus that target; ``turns`` ``(G, 3)`` the world-frame rotation
    vector from the pose to it; ``nearest_distances_m`` and ``nearest_angles_rad`` ``(G,)``.
    """

    def __init__(self, targets: PoseTargets, position_m: NDArray[np.float64], rotation: NDArray[np.float64],
                 translation_cost: DistanceCost = TRANSLATION_COST,
                 rotation_cost: DistanceCost = ROTATION_COST) -> None:
        offsets = position_m - targets.positions_m
        self.distances_m = np.sqrt(np.einsum("gki,gki->gk", offsets, offsets))
        self.angles_rad = targets.rotation_angles_rad(rotation)
        values = target_values(self.distances_m, self.angles_rad, translation_cost, rotation_cost)
        self.values = np.where(targets.mask, values, np.inf)
        self.nearest = self.values.argmin(axis=1)
        rows = np.arange(targets.n_goals)
        self.offsets_m = offsets[rows, self.nearest]
        self.turns = turn_vectors(rotation, targets.rotations[rows, self.nearest])
        self.nearest_distances_m = self.distances_m[rows, self.nearest]
        self.nearest_angles_rad = self.angles_rad[rows, self.nearest]
