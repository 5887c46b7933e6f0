"""Pose targets and pose distances for teleoperation: translation in m, rotation angle in rad.

Paper section "Shared Control Teleoperation": the state is the end effector's pose
and each target a pose (a pre-grasp pose, a fork pose above a bite). A pose is a
position ``(3,)`` m and a rotation matrix ``(3, 3)`` (world frame). The distance
to a target has two parts, the translation distance and the rotation angle of
``R_target R^T``, both computed with ``scipy.spatial.transform.Rotation``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation


@dataclass(frozen=True, eq=False)
class PoseTargets:
    """Goals of pose targets, padded: ``positions_m`` ``(n_goals, K, 3)``, ``rotations``
    ``(n_goals, K, 3, 3)``, ``mask`` ``(n_goals, K)`` True for real targets (a padded slot
    repeats its goal's first target). Build with :meth:`from_goals`."""

    positions_m: NDArray[np.float64]
    rotations: NDArray[np.float64]
    mask: NDArray[np.bool_]

    @classmethod
    def from_goals(cls, goals: Sequence[Sequence[tuple[ArrayLike, ArrayLike]]]) -> PoseTargets:
        """From one list per goal of ``(position (3,), rotation (3, 3))`` targets."""
        if not goals or any(len(goal) == 0 for goal in goals):
            raise ValueError("PoseTargets.from_goals: expected at least one goal, each with >= 1 target")
        width = max(len(goal) for goal in goals)
        positions = np.empty((len(goals), width, 3))
        rotations = np.empty((len(goals), width, 3, 3))
        mask = np.zeros((len(goals), width), dtype=bool)
        for g, goal in enumerate(goals):
            for k in range(width):
                position, rotation = goal[k] if k < len(goal) else goal[0]
                positions[g, k] = np.asarray(position, dtype=float)
                rotations[g, k] = Rotation.from_matrix(np.asarray(rotation, dtype=float)).as_matrix()
            mask[g, : len(goal)] = True
        if not np.isfinite(positions).all():
            raise ValueError("PoseTargets.from_goals: target positions hold NaN or inf")
        for array in (positions, rotations, mask):
            array.setflags(write=False)
        return cls(positions, rotations, mask)

    @property
    def n_goals(self) -> int:
        """Number of goals."""
        return self.positions_m.shape[0]

    @property
    def max_targets(self) -> int:
        """Padded number of targets per goal."""
        return self.positions_m.shape[1]

    def translation_offsets_m(self, position_m: NDArray[np.float64]) -> NDArray[np.float64]:
        """``position - target`` for every slot, ``(n_goals, K, 3)`` m."""
        return position_m - self.positions_m

    def rotation_angles_rad(self, rotations: NDArray[np.float64]) -> NDArray[np.float64]:
        """Angle (rad) of ``R_target R^T`` for every slot and every rotation of ``rotations``
        ``(..., 3, 3)``, shape ``(..., n_goals, K)``: ``arccos((trace - 1) / 2)`` from one
        einsum (the tests check it against ``Rotation.magnitude``; this runs every tick)."""
        traces = np.einsum("gkij,...ij->...gk", self.rotations, rotations)
        return np.arccos(np.clip(0.5 * (traces - 1.0), -1.0, 1.0))

    def rotation_vectors(self, rotation: NDArray[np.float64]) -> NDArray[np.float64]:
        """World-frame rotation vector of ``R_target R^T`` (the turn from ``rotation`` to each
        target) for every slot, ``(n_goals, K, 3)``; its norm is the rotation angle in rad
        (products of rotation matrices: ``assume_valid``, as in :func:`turn_vectors`)."""
        relative = self.rotations @ rotation.T
        flat = Rotation.from_matrix(relative.reshape(-1, 3, 3), assume_valid=True).as_rotvec()
        return flat.reshape(self.n_goals, self.max_targets, 3)


def rotation_angle_rad(rotation_a: ArrayLike, rotation_b: ArrayLike) -> float:
    """The angle (rad, in [0, pi]) of the rotation taking ``rotation_a`` to ``rotation_b``."""
    a = np.asarray(rotation_a, dtype=float)
    b = np.asarray(rotation_b, dtype=float)
    return float(Rotation.from_matrix(b @ a.T).magnitude())


def pose_distances(position_m: ArrayLike, rotation: ArrayLike, targets: PoseTargets,
                   ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(translation distances (n_goals, K) m, rotation angles (n_goals, K) rad)`` from a pose."""
    position = np.asarray(position_m, dtype=float)
    offsets = targets.translation_offsets_m(position)
    angles = targets.rotation_angles_rad(np.asarray(rotation, dtype=float))
    return np.sqrt(np.einsum("gki,gki->gk", offsets, offsets)), angles


def turn_vectors(rotation: NDArray[np.float64], targets: NDArray[np.float64]) -> NDArray[np.float64]:
    """World-frame rotation vectors of ``targets[i] R^T`` for ``targets`` ``(n, 3, 3)``, ``(n, 3)``.

    ``rotation`` and ``targets`` are rotation matrices (orthonormal to rounding), so their
    products are too: scipy's orthogonalisation is skipped (``assume_valid``, 6x faster per
    call; this runs twice a tick)."""
    return Rotation.from_matrix(targets @ rotation.T, assume_valid=True).as_rotvec()


def integrate_twist(position_m: NDArray[np.float64], rotation: NDArray[np.float64],
                    twist: NDArray[np.float64], dt_s: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The pose after moving at ``twist`` (6,) = (linear m/s, angular rad/s, world frame) for ``dt_s``."""
    turn = Rotation.from_rotvec(np.asarray(twist[3:], dtype=float) * dt_s).as_matrix()
    return position_m + np.asarray(twist[:3], dtype=float) * dt_s, turn @ rotation


def yaw_rotation(yaw_rad: float) -> NDArray[np.float64]:
    """The rotation matrix (3, 3) of a turn by ``yaw_rad`` about the world z axis."""
    return Rotation.from_euler("z", yaw_rad).as_matrix()
