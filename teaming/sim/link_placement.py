"""Placing a body's fcl shapes and bounding spheres at its links' current poses, batched.

Every shape's frame and every bounding-sphere centre is a column in its link's
inertial frame; one batched product with the link transforms read from
PyBullet places them all. Links that cannot move (the base of a fixed-base
body and links joined to it by fixed joints only) are read once, at
construction, and never again.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import fcl
import numpy as np
import pybullet
from numpy.typing import NDArray

from teaming.sim.fcl_shapes import read_shapes

class BodyShapes:
    """One body's collision shapes: fcl objects, and the local geometry that places them.

    Every shape contributes four columns to a (3, n_columns) table in its
    link's inertial frame: the three axes of its frame (directions) and its
    origin (a point); each of its bounding spheres adds its centre (a point).
    ``Proximity.update`` places both bodies' tables with one batched product
    of link transforms and hands each body its rows back (``place``).
    ``static_links``: links the caller knows never move (see
    ``fixed_to_base_links``); their poses are read once, by the first
    ``link_poses(every_link=True)``, and their fcl objects placed once.
    """

    def __init__(
        self, client: int, body_id: int, links: Sequence[int] | None, mesh_dirs: Sequence[Path],
        static_links: Sequence[int] = (),
    ) -> None:
        self.client = client
        self.body_id = body_id
        if links is None:
            n_joints = pybullet.getNumJoints(body_id, physicsClientId=client)
            links = [-1, *range(n_joints)]
        shapes = read_shapes(client, body_id, links, mesh_dirs)
        if not shapes:
            raise ValueError(f"body {body_id}: no collision shapes on links {list(links)}")
        self.shape_links = np.array([s.link for s in shapes])
        self.links_with_shapes = sorted({s.link for s in shapes})
        static = set(static_links)
        self._has_base = self.links_with_shapes[0] == -1
        self._base_moves = self._has_base and -1 not in static
        self._links = [link for link in self.links_with_shapes if link != -1]
        self._moving_links = [link for link in self._links if link not in static]
        self.moving_link_rows = np.array(
            [i for i, link in enumerate(self.links_with_shapes) if link not in static], dtype=np.intp)
        """Rows (in ``links_with_shapes`` order) of the links ``link_poses()`` reads each update."""
        self.n_links = len(self.links_with_shapes)
        row = {link: i for i, link in enumerate(self.links_with_shapes)}
        self.objects = [fcl.CollisionObject(s.geometry) for s in shapes]
        frame_columns = [np.column_stack([s.local_rotation, s.local_position]) for s in shapes]
        sphere_columns = [(s.local_position + s.bound_centres @ s.local_rotation.T).T for s in shapes]
        self.columns = np.concatenate(frame_columns + sphere_columns, axis=1)
        self.column_link_row = np.concatenate(
            [np.full(4, row[s.link]) for s in shapes]
            + [np.full(len(s.bound_radii_m), row[s.link]) for s in shapes]
        )
        self.column_is_point = np.ones(self.columns.shape[1], dtype=bool)
        self.column_is_point[np.arange(len(shapes))[:, None] * 4 + np.arange(3)] = False
        self.n_frame_columns = 4 * len(shapes)
        self.sphere_radius_m = np.concatenate([s.bound_radii_m for s in shapes])
        self.sphere_starts = np.cumsum([0] + [len(s.bound_radii_m) for s in shapes[:-1]])
        self.sphere_stops = self.sphere_starts + [len(s.bound_radii_m) for s in shapes]
        self.world_columns = np.zeros((self.columns.shape[1], 3))
        self._pose_version = 0
        self._synced_version = np.full(len(shapes), -1)
        self._shape_moves = [s.link not in static for s in shapes]

    def shape_indices(self, links: Sequence[int], role: str) -> NDArray[np.intp]:
        """Indices of the shapes on ``links``; ValueError naming any link that has none."""
        missing = [link for link in links if link not in self.links_with_shapes]
        if missing:
            raise ValueError(
                f"{role} links {missing} of body {self.body_id} have no collision shape "
                f"(links with shapes: {self.links_with_shapes})"
            )
        return np.flatnonzero(np.isin(self.shape_links, list(links)))

    def link_poses(self, every_link: bool = False) -> list[tuple[Any, ...]]:
        """Inertial-frame (position, quaternion xyzw) of each link with shapes that can move
        (rows ``moving_link_rows``), or of every one (``every_link``), base first."""
        poses = []
        if self._base_moves or (every_link and self._has_base):
            poses.append(
                pybullet.getBasePositionAndOrientation(self.body_id, physicsClientId=self.client)
            )
        links = self._links if every_link else self._moving_links
        if links:
            poses.extend(pybullet.getLinkStates(
                self.body_id, links, computeForwardKinematics=1, physicsClientId=self.client,
            ))
        return poses

    def place(self, world_columns: NDArray[np.float64]) -> None:
        """Take this body's rows of the placed column table (n_columns, 3), world frame."""
        self.world_columns = world_columns
        self._pose_version += 1

    @property
    def sphere_centres_world(self) -> NDArray[np.float64]:
        """(n_spheres, 3) bounding-sphere centres in the world frame (m)."""
        return self.world_columns[self.n_frame_columns:]

    def synced_object(self, index: int) -> Any:
        """The fcl object of shape ``index``, its transform set from the latest placement."""
        synced = self._synced_version[index]
        if synced != self._pose_version and (synced < 0 or self._shape_moves[index]):
            obj = self.objects[index]
            frame = self.world_columns[4 * index: 4 * index + 4]
            obj.setRotation(frame[:3].T)
            obj.setTranslation(frame[3])
            self._synced_version[index] = self._pose_version
        return self.objects[index]


def link_column_table(
    columns: NDArray[np.float64], link_row: NDArray[np.intp], is_point: NDArray[np.bool_]
) -> tuple[NDArray[np.float64], NDArray[np.intp]]:
    """Columns (3, n) regrouped link by link for one batched product with the link transforms.

    Returns the table (n_links, 4, width): each link's columns, homogeneous (a
    fourth row, 1 for a point and 0 for a direction), zero-padded to the link
    with the most; and, for each original column, its row in the flattened
    product (n_links * width, 3).
    """
    n_links = int(link_row.max()) + 1
    slot = np.zeros(len(link_row), dtype=np.intp)
    for row in range(n_links):
        mine = np.flatnonzero(link_row == row)
        slot[mine] = np.arange(len(mine))
    width = int(slot.max()) + 1
    table = np.zeros((n_links, 4, width))
    table[link_row, :3, slot] = columns.T
    table[link_row, 3, slot] = is_point
    return table, link_row * width + slot


# Bullet's btMatrix3x3::setRotation, entry by entry (row-major): the products below are
# p[a, b] = q_a * (2 q_b / |q|^2) for a in (x, y, z, w), b in (x, y, z), flattened a * 3 + b;
# entry = 1 - (first + second) on the diagonal, first + sign * second off it.
_FIRST = np.array([4, 1, 2, 1, 0, 5, 2, 5, 0])     # yy, xy, xz, xy, xx, yz, xz, yz, xx
_SECOND = np.array([8, 11, 10, 11, 8, 9, 10, 9, 4])  # zz, wz, wy, wz, zz, wx, wy, wx, yy
_SIGN = np.array([1.0, -1.0, 1.0, 1.0, 1.0, -1.0, -1.0, 1.0, 1.0])
_DIAGONAL = np.array([0, 4, 8])


def rotation_matrices(quaternions_xyzw: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotation matrices (n, 3, 3) of quaternions (n, 4), x y z w (need not be unit).

    The arithmetic of ``pybullet.getMatrixFromQuaternion`` (Bullet's btMatrix3x3::setRotation),
    vectorised: the same numbers to the last bit, without a PyBullet call per link.
    """
    q = np.asarray(quaternions_xyzw, dtype=np.float64)
    squares = q * q
    scale = 2.0 / (squares[:, 0] + squares[:, 1] + squares[:, 2] + squares[:, 3])
    products = (q[:, :, None] * (q[:, None, :3] * scale[:, None, None])).reshape(len(q), 12)
    entries = products[:, _FIRST] + products[:, _SECOND] * _SIGN
    entries[:, _DIAGONAL] = 1.0 - entries[:, _DIAGONAL]
    return entries.reshape(len(q), 3, 3)


def fixed_to_base_links(client: int, body_id: int) -> list[int]:
    """The base (-1) and every link joined to it through fixed joints only: the links of a
    fixed-base body that never move."""
    parents = {}
    for index in range(pybullet.getNumJoints(body_id, physicsClientId=client)):
        info = pybullet.getJointInfo(body_id, index, physicsClientId=client)
        parents[index] = (info[16], info[2] == pybullet.JOINT_FIXED)
    static = [-1]
    for index in parents:
        link, fixed = index, True
        while fixed and link != -1:
            link, fixed = parents[link]
        if fixed:
            static.append(index)
    return static
