"""Human-robot distances on python-fcl copies of the bodies' PyBullet collision shapes.

Paper, "Human-Robot Teaming Experiment", Metrics: fluency is measured by the
distance between the human hand and the robot's end effectors (a collision is
that distance under 8 cm). Beyond the paper, the minimum clearance between any
human link and any robot link. Both queries return the nearest points in the
world frame, for plots.

Sign convention: ``distance_m`` is a signed distance. When two shapes overlap
it is minus the penetration depth (the shortest translation that separates
them), so a deeper overlap reads as a smaller number, consistently with
``pybullet.getClosestPoints``.

Minimum over many shape pairs: a branch and bound on bounding spheres, which
on the gift-wrap scene (5 human and 31 robot shapes) needs about 2-3 fcl
calls per tick; measured there, it beat fcl's DynamicAABBTree broadphase
managers (which also stop at the first overlap, without its depth) by
1.5-2.5x and all pairs by 3-5x. Timings: ``benchmarks/world.py``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from itertools import chain
from pathlib import Path
from typing import Any

import fcl
import numpy as np
import pybullet
from numpy.typing import NDArray
from scipy.spatial.distance import cdist
from scipy.spatial.transform import Rotation

from teaming.assets import urdf_dir

_DISTANCE_REQUEST = fcl.DistanceRequest(enable_nearest_points=True)
"""Separation with nearest points (python-fcl 0.7 gives them in the world frame); closed
forms for sphere, box and capsule pairs, GJK for the rest; -1 for any overlap."""
_PENETRATION_REQUEST = fcl.DistanceRequest(enable_nearest_points=True, enable_signed_distance=True)
"""Signed distance (EPA), asked only for overlapping pairs: it is slower, and on separated
pairs less exact than the closed forms (python-fcl 0.7 then runs GJK on every pair)."""

_PYBULLET_MESH_WITHOUT_FILE = "unknown_file"
"""Name PyBullet gives a mesh it made itself (e.g. a URDF cylinder turned into a convex hull)."""


@dataclass(frozen=True)
class Distance:
    """The closest pair of points between a human shape and a robot shape.

    ``distance_m``: signed distance (m), negative when the shapes overlap (minus
    the penetration depth). ``human_point``, ``robot_point``: (3,) nearest points
    in the world frame (m); when overlapping, each is the other shape's deepest
    point inside it. ``human_link``, ``robot_link``: the PyBullet link indices
    (-1 = base) that hold the two shapes.
    """

    distance_m: float
    human_point: NDArray[np.float64]
    robot_point: NDArray[np.float64]
    human_link: int
    robot_link: int


@dataclass(frozen=True)
class _Shape:
    """One collision shape of a link: fcl geometry, its pose in the link's inertial frame, a bound."""

    link: int
    geometry: Any
    local_position: NDArray[np.float64]
    local_rotation: NDArray[np.float64]
    bound_centres: NDArray[np.float64]
    """(k, 3) centres of spheres that together enclose the shape, in the shape's own frame (m)."""
    bound_radii_m: NDArray[np.float64]
    """(k,) their radii (m)."""


BOUND_SPHERES_PER_SHAPE = 4
"""Most bounding spheres per shape: more make the pruning bound tighter (fewer fcl calls)
and the per-update bound matrix larger; see benchmarks/world.py."""

_Spheres = tuple[NDArray[np.float64], NDArray[np.float64]]
"""Sphere centres (k, 3) and radii (k,), m."""


def _spheres_along_z(radius_m: float, length_m: float, max_count: int) -> _Spheres:
    """At most ``max_count`` spheres enclosing a capsule (so also the cylinder inside it)
    of radius ``radius_m`` around a segment of ``length_m`` along z, centred.

    Centres every s along the segment (s <= radius when the count allows); any
    point of the capsule is within sqrt(r^2 + (s/2)^2) of one of them.
    """
    count = min(max_count, math.ceil(length_m / radius_m) + 1) if length_m > 0 else 1
    if count == 1:
        return np.zeros((1, 3)), np.array([radius_m + 0.5 * length_m])
    centres = np.zeros((count, 3))
    centres[:, 2] = np.linspace(-0.5 * length_m, 0.5 * length_m, count)
    spacing_m = length_m / (count - 1)
    return centres, np.full(count, math.hypot(radius_m, 0.5 * spacing_m))


def _spheres_in_box(lower: NDArray[np.float64], upper: NDArray[np.float64], max_count: int) -> _Spheres:
    """At most ``max_count`` spheres enclosing the box [lower, upper]: a grid of cells
    (the longest cell side halved while the count allows), one sphere around each cell."""
    lower = np.asarray(lower, dtype=np.float64)
    extent = np.asarray(upper, dtype=np.float64) - lower
    counts = np.ones(3, dtype=int)
    while True:
        axis = int(np.argmax(extent / counts))
        split = counts.copy()
        split[axis] *= 2
        if np.prod(split) > max_count:
            break
        counts = split
    size = extent / counts
    grid = np.stack(np.meshgrid(*[np.arange(n) for n in counts], indexing="ij"), axis=-1).reshape(-1, 3)
    centres = lower + (grid + 0.5) * size
    return centres, np.full(len(centres), 0.5 * float(np.linalg.norm(size)))


def _convex_geometry(
    points: NDArray[np.float64],
) -> tuple[Any, NDArray[np.float64], NDArray[np.float64]]:
    """fcl.Convex of the convex hull of ``points`` (n, 3), with spheres enclosing its bounding box."""
    import trimesh  # here, not at the top: it takes ~0.4 s to import and most scenes have no mesh

    hull = trimesh.convex.convex_hull(np.asarray(points, dtype=np.float64))
    faces = np.column_stack([np.full(len(hull.faces), 3), hull.faces]).ravel()
    vertices = np.asarray(hull.vertices, dtype=np.float64)
    centres, radii = _spheres_in_box(vertices.min(axis=0), vertices.max(axis=0), BOUND_SPHERES_PER_SHAPE)
    return fcl.Convex(vertices, len(hull.faces), faces), centres, radii


def _resolve_mesh(name: str, mesh_dirs: Sequence[Path], where: str) -> Path:
    """Path of the mesh file ``name`` as PyBullet reports it (absolute, or relative to a mesh dir)."""
    name = name.removeprefix("package://")
    candidates = [Path(name)] if Path(name).is_absolute() else [Path(d) / name for d in mesh_dirs]
    for path in candidates:
        if path.is_file():
            return path
    raise FileNotFoundError(f"{where}: collision mesh {name!r} not found in {list(map(str, mesh_dirs))}")


def _read_shapes(
    client: int, body_id: int, links: Sequence[int], mesh_dirs: Sequence[Path]
) -> list[_Shape]:
    """The collision shapes of ``links`` of ``body_id``, as fcl geometry (read once, at construction).

    PyBullet reports each shape's frame relative to its link's inertial (centre
    of mass) frame, for the base as for the other links; box dimensions are full
    extents; cylinders and capsules are (length, radius) along local z, the
    same axis as fcl's. A URDF cylinder loaded without
    ``URDF_USE_IMPLICIT_CYLINDER`` is a convex mesh PyBullet made, whose
    vertices ``getMeshData`` gives already in the inertial frame.
    """
    shapes: list[_Shape] = []
    for link in links:
        entries = pybullet.getCollisionShapeData(body_id, link, physicsClientId=client)
        for index, entry in enumerate(entries):
            geom_type, dims, filename = entry[2], entry[3], entry[4].decode()
            position = np.asarray(entry[5], dtype=np.float64)
            rotation = Rotation.from_quat(entry[6]).as_matrix()
            where = f"body {body_id} link {link} shape {index}"
            if geom_type == pybullet.GEOM_SPHERE:
                geometry, bounds = fcl.Sphere(dims[0]), (np.zeros((1, 3)), np.array([dims[0]]))
            elif geom_type == pybullet.GEOM_BOX:
                half = 0.5 * np.asarray(dims, dtype=np.float64)
                geometry, bounds = fcl.Box(*dims), _spheres_in_box(-half, half, BOUND_SPHERES_PER_SHAPE)
            elif geom_type == pybullet.GEOM_CYLINDER:
                geometry = fcl.Cylinder(dims[1], dims[0])
                bounds = _spheres_along_z(dims[1], dims[0], BOUND_SPHERES_PER_SHAPE)
            elif geom_type == pybullet.GEOM_CAPSULE:
                geometry = fcl.Capsule(dims[1], dims[0])
                bounds = _spheres_along_z(dims[1], dims[0], BOUND_SPHERES_PER_SHAPE)
            elif geom_type == pybullet.GEOM_MESH and filename == _PYBULLET_MESH_WITHOUT_FILE:
                _, vertices = pybullet.getMeshData(
                    body_id, link, collisionShapeIndex=index, physicsClientId=client
                )
                if len(vertices) < 4:
                    raise ValueError(f"{where}: PyBullet gives no vertices for this mesh")
                geometry, *bounds = _convex_geometry(np.asarray(vertices))
                position, rotation = np.zeros(3), np.eye(3)  # vertices are in the inertial frame
            elif geom_type == pybullet.GEOM_MESH:
                # PyBullet collides a moving link's mesh as its convex hull; so do we.
                import trimesh

                mesh = trimesh.load(_resolve_mesh(filename, mesh_dirs, where), force="mesh")
                geometry, *bounds = _convex_geometry(np.asarray(mesh.vertices) * np.asarray(dims))
            else:
                raise ValueError(
                    f"{where}: collision geometry type {geom_type} is not supported "
                    "(expected sphere, box, cylinder, capsule or mesh)"
                )
            shapes.append(_Shape(link, geometry, position, rotation, *bounds))
    return shapes


class _BodyShapes:
    """One body's collision shapes: fcl objects, and the local geometry that places them.

    Every shape contributes four columns to a (3, n_columns) table in its
    link's inertial frame: the three axes of its frame (directions) and its
    origin (a point); each of its bounding spheres adds its centre (a point).
    ``Proximity.update`` places both bodies' tables with one batched product
    of link transforms and hands each body its rows back (``place``).
    """

    def __init__(
        self, client: int, body_id: int, links: Sequence[int] | None, mesh_dirs: Sequence[Path]
    ) -> None:
        self.client = client
        self.body_id = body_id
        if links is None:
            n_joints = pybullet.getNumJoints(body_id, physicsClientId=client)
            links = [-1, *range(n_joints)]
        shapes = _read_shapes(client, body_id, links, mesh_dirs)
        if not shapes:
            raise ValueError(f"body {body_id}: no collision shapes on links {list(links)}")
        self.shape_links = np.array([s.link for s in shapes])
        self.links_with_shapes = sorted({s.link for s in shapes})
        self._has_base = self.links_with_shapes[0] == -1
        self._moving_links = [link for link in self.links_with_shapes if link != -1]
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
        self.world_columns = np.zeros((self.columns.shape[1], 3))
        self._pose_version = 0
        self._synced_version = np.full(len(shapes), -1)

    def shape_indices(self, links: Sequence[int], role: str) -> NDArray[np.intp]:
        """Indices of the shapes on ``links``; ValueError naming any link that has none."""
        missing = [link for link in links if link not in self.links_with_shapes]
        if missing:
            raise ValueError(
                f"{role} links {missing} of body {self.body_id} have no collision shape "
                f"(links with shapes: {self.links_with_shapes})"
            )
        return np.flatnonzero(np.isin(self.shape_links, list(links)))

    def link_poses(self) -> list[tuple[Any, ...]]:
        """Inertial-frame (position, quaternion xyzw) of each link with shapes, base first."""
        poses = []
        if self._has_base:
            poses.append(
                pybullet.getBasePositionAndOrientation(self.body_id, physicsClientId=self.client)
            )
        if self._moving_links:
            poses.extend(pybullet.getLinkStates(
                self.body_id, self._moving_links, computeForwardKinematics=1,
                physicsClientId=self.client,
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
        if self._synced_version[index] != self._pose_version:
            obj = self.objects[index]
            frame = self.world_columns[4 * index: 4 * index + 4]
            obj.setRotation(frame[:3].T)
            obj.setTranslation(frame[3])
            self._synced_version[index] = self._pose_version
        return self.objects[index]


def _link_column_table(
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


def _signed_distance(human_object: Any, robot_object: Any) -> tuple[float, list[NDArray[np.float64]]]:
    """Signed distance (m) of two placed fcl objects and their nearest points [human, robot] (world)."""
    result = fcl.DistanceResult()
    distance_m = fcl.distance(human_object, robot_object, _DISTANCE_REQUEST, result)
    if distance_m < 0.0:
        result = fcl.DistanceResult()
        distance_m = fcl.distance(human_object, robot_object, _PENETRATION_REQUEST, result)
        # the overlap test said overlap: a hair's separation from EPA still counts as touching
        distance_m = min(distance_m, 0.0)
    return distance_m, result.nearest_points


def _closest_pair(
    human: _BodyShapes,
    human_shapes: NDArray[np.intp],
    robot: _BodyShapes,
    robot_shapes: NDArray[np.intp],
    lower_bound: NDArray[np.float64],
) -> Distance:
    """Exact minimum of the signed distance over human_shapes x robot_shapes.

    Branch and bound: ``lower_bound`` (len(human_shapes), len(robot_shapes))
    holds, for each pair, the least gap between the spheres enclosing the two
    shapes (centre distance minus both radii; it also bounds a penetration
    depth from below). Pairs are tried in order of that bound and the search
    stops once the bound reaches the best distance found, so only the pairs
    that could be closest meet fcl.
    """
    flat_bound = lower_bound.ravel()
    best_m, best = math.inf, None
    for flat in np.argsort(flat_bound, kind="stable"):
        if flat_bound[flat] >= best_m:
            break
        i, j = divmod(int(flat), len(robot_shapes))
        h, r = int(human_shapes[i]), int(robot_shapes[j])
        distance_m, points = _signed_distance(human.synced_object(h), robot.synced_object(r))
        if distance_m < best_m:
            best_m, best = distance_m, (h, r, points)
    assert best is not None  # the first pair's bound is finite and below inf
    h, r, points = best
    return Distance(
        distance_m=float(best_m),
        human_point=np.asarray(points[0], dtype=np.float64),
        robot_point=np.asarray(points[1], dtype=np.float64),
        human_link=int(human.shape_links[h]),
        robot_link=int(robot.shape_links[r]),
    )


class Proximity:
    """Distances between a human body and a robot body, on fcl copies of their collision shapes.

    Shapes are read once, here; ``update()`` reads the current link poses from
    PyBullet (call it after the bodies move, e.g. once per control tick);
    the queries answer for the poses of the latest ``update()``.
    """

    def __init__(
        self,
        client: int,
        human_body_id: int,
        human_hand_links: Sequence[int],
        robot_body_id: int,
        robot_end_effector_links: Sequence[int],
        human_links: Sequence[int] | None = None,
        robot_links: Sequence[int] | None = None,
        mesh_dirs: Sequence[Path] | None = None,
    ) -> None:
        """Build the fcl shapes.

        ``human_hand_links`` / ``robot_end_effector_links``: link indices (-1 =
        base) whose shapes the paper's hand-to-end-effector distance uses.
        ``human_links`` / ``robot_links``: links taking part in the clearance
        query, besides the hand / end-effector links (default: every link of
        the body that has a collision shape).
        ``mesh_dirs``: where relative mesh file names are looked up (default:
        the package's ``urdf/`` folder). ValueError if a hand or end-effector
        link has no collision shape.
        """
        dirs = [urdf_dir()] if mesh_dirs is None else [Path(d) for d in mesh_dirs]
        self.client = client
        self._human = _BodyShapes(client, human_body_id, _with(human_links, human_hand_links), dirs)
        self._robot = _BodyShapes(
            client, robot_body_id, _with(robot_links, robot_end_effector_links), dirs
        )
        hand = self._human.shape_indices(human_hand_links, "human hand")
        end_effector = self._robot.shape_indices(robot_end_effector_links, "robot end-effector")
        human_all, robot_all = np.arange(len(self._human.objects)), np.arange(len(self._robot.objects))
        self._clearance_shapes = (human_all, robot_all)
        self._hand_shapes = (hand, end_effector)
        self._hand_block = np.ix_(hand, end_effector)
        human, robot = self._human, self._robot
        self._link_columns, self._placed_index = _link_column_table(
            np.concatenate([human.columns, robot.columns], axis=1),
            np.concatenate([human.column_link_row, robot.column_link_row + human.n_links]),
            np.concatenate([human.column_is_point, robot.column_is_point]),
        )
        self._link_transforms = np.zeros((human.n_links + robot.n_links, 3, 4))
        self._n_human_columns = human.columns.shape[1]
        self._lower_bound = np.zeros((len(human_all), len(robot_all)))
        self.update()

    @classmethod
    def from_world(cls, world: Any) -> Proximity:
        """Proximity of ``world.human`` (its hand links) to ``world.robot`` (its end effectors)."""
        return cls(
            client=world.client,
            human_body_id=world.human.body_id,
            human_hand_links=list(world.human.hand_link_indices),
            robot_body_id=world.robot.body_id,
            robot_end_effector_links=list(world.robot.end_effector_link_indices),
        )

    @property
    def n_human_shapes(self) -> int:
        """Number of human collision shapes taking part in the clearance query."""
        return len(self._clearance_shapes[0])

    @property
    def n_robot_shapes(self) -> int:
        """Number of robot collision shapes taking part in the clearance query."""
        return len(self._clearance_shapes[1])

    def update(self) -> None:
        """Read both bodies' link poses from PyBullet (forward kinematics recomputed); place the shapes."""
        human, robot = self._human, self._robot
        poses = human.link_poses() + robot.link_poses()
        n_links = len(poses)
        # a flat iterator into numpy: building arrays from nested tuples costs more than the maths
        pose_rows = np.fromiter(
            chain.from_iterable(pose[0] + pose[1] for pose in poses), np.float64, 7 * n_links
        ).reshape(n_links, 7)  # position (3), quaternion xyzw (4)
        transforms = self._link_transforms  # (n_links, 3, 4): [rotation | position]
        transforms[:, :, :3] = rotation_matrices(pose_rows[:, 3:])
        transforms[:, :, 3] = pose_rows[:, :3]
        placed = (transforms @ self._link_columns).transpose(0, 2, 1).reshape(-1, 3)[self._placed_index]
        human.place(placed[: self._n_human_columns])
        robot.place(placed[self._n_human_columns:])
        sphere_gaps = (
            cdist(human.sphere_centres_world, robot.sphere_centres_world)
            - human.sphere_radius_m[:, None] - robot.sphere_radius_m[None, :]
        )
        # a shape pair's bound: the least gap between their spheres
        self._lower_bound = np.minimum.reduceat(
            np.minimum.reduceat(sphere_gaps, human.sphere_starts, axis=0), robot.sphere_starts, axis=1
        )

    def hand_to_end_effectors(self) -> Distance:
        """The paper's metric: signed distance (m) from the hand shapes to the end-effector shapes."""
        hand, end_effector = self._hand_shapes
        bound = self._lower_bound[self._hand_block]
        return _closest_pair(self._human, hand, self._robot, end_effector, bound)

    def min_clearance(self) -> Distance:
        """Signed distance (m) between the closest human link and robot link, any links."""
        human_all, robot_all = self._clearance_shapes
        return _closest_pair(self._human, human_all, self._robot, robot_all, self._lower_bound)


def _with(links: Sequence[int] | None, extra: Sequence[int]) -> list[int] | None:
    """``links`` plus ``extra`` (None stays None: every link)."""
    return None if links is None else sorted({*links, *extra})
