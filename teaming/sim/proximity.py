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

Far apart, no exact query at all: when the bounding spheres of every pair are
more than ``exact_within_m`` (default ``EXACT_WITHIN_M``, 0.30 m) apart, a
query answers their gap, a lower bound on the exact distance, with
``Distance.is_bound`` set. Any threshold at or below ``exact_within_m`` is
therefore decided exactly: a bound over it means the exact distance is over it.
Shapes (``teaming.sim.fcl_shapes``) and their placement
(``teaming.sim.link_placement``) have files of their own.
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
from numpy.typing import NDArray
from scipy.spatial.distance import cdist

from teaming.assets import urdf_dir
from teaming.sim.link_placement import BodyShapes, fixed_to_base_links, link_column_table, rotation_matrices

_DISTANCE_REQUEST = fcl.DistanceRequest(enable_nearest_points=True)
"""Separation with nearest points (python-fcl 0.7 gives them in the world frame); closed
forms for sphere, box and capsule pairs, GJK for the rest; -1 for any overlap."""
_PENETRATION_REQUEST = fcl.DistanceRequest(enable_nearest_points=True, enable_signed_distance=True)
"""Signed distance (EPA), asked only for overlapping pairs: it is slower, and on separated
pairs less exact than the closed forms (python-fcl 0.7 then runs GJK on every pair)."""

EXACT_WITHIN_M = 0.30
"""Default margin (m) under which a distance is exact: farther apart, a query answers the
bounding spheres' gap. Well above every distance threshold of the metrics (8 cm)."""


@dataclass(frozen=True)
class Distance:
    """The closest pair of points between a human shape and a robot shape.

    ``distance_m``: signed distance (m), negative when the shapes overlap (minus
    the penetration depth). ``human_point``, ``robot_point``: (3,) nearest points
    in the world frame (m); when overlapping, each is the other shape's deepest
    point inside it. ``human_link``, ``robot_link``: the PyBullet link indices
    (-1 = base) that hold the two shapes. ``is_bound``: ``distance_m`` is not the
    exact distance but the gap between the two shapes' closest bounding spheres,
    a lower bound on it above the query's margin (the points are then on those
    spheres).
    """

    distance_m: float
    human_point: NDArray[np.float64]
    robot_point: NDArray[np.float64]
    human_link: int
    robot_link: int
    is_bound: bool = False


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
    human: BodyShapes,
    human_shapes: NDArray[np.intp],
    robot: BodyShapes,
    robot_shapes: NDArray[np.intp],
    lower_bound: NDArray[np.float64],
    sphere_gaps: NDArray[np.float64],
    exact_within_m: float,
) -> Distance:
    """Minimum of the signed distance over human_shapes x robot_shapes: exact, or a bound above
    ``exact_within_m``.

    Branch and bound: ``lower_bound`` (len(human_shapes), len(robot_shapes))
    holds, for each pair, the least gap between the spheres enclosing the two
    shapes (centre distance minus both radii; it also bounds a penetration
    depth from below). Pairs are tried in order of that bound and the search
    stops once the bound reaches the best distance found, so only the pairs
    that could be closest meet fcl. If even the least bound exceeds
    ``exact_within_m``, no pair meets fcl: that bound is the answer
    (``is_bound``), its points on the two closest spheres (``sphere_gaps``:
    every human sphere against every robot sphere).
    """
    flat_bound = lower_bound.ravel()
    order = np.argsort(flat_bound, kind="stable")
    if flat_bound[order[0]] > exact_within_m:
        i, j = divmod(int(order[0]), len(robot_shapes))
        return _sphere_gap(human, int(human_shapes[i]), robot, int(robot_shapes[j]), sphere_gaps)
    best_m, best = math.inf, None
    for flat in order:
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


def _sphere_gap(human: BodyShapes, h: int, robot: BodyShapes, r: int,
                sphere_gaps: NDArray[np.float64]) -> Distance:
    """The gap between the closest bounding spheres of human shape ``h`` and robot shape ``r``."""
    block = sphere_gaps[human.sphere_starts[h]:human.sphere_stops[h], robot.sphere_starts[r]:robot.sphere_stops[r]]
    a, b = divmod(int(np.argmin(block)), block.shape[1])
    a, b = a + int(human.sphere_starts[h]), b + int(robot.sphere_starts[r])
    human_centre, robot_centre = human.sphere_centres_world[a], robot.sphere_centres_world[b]
    axis = robot_centre - human_centre
    axis = axis / max(float(np.linalg.norm(axis)), np.finfo(np.float64).tiny)
    return Distance(
        distance_m=float(sphere_gaps[a, b]),
        human_point=human_centre + human.sphere_radius_m[a] * axis,
        robot_point=robot_centre - robot.sphere_radius_m[b] * axis,
        human_link=int(human.shape_links[h]),
        robot_link=int(robot.shape_links[r]),
        is_bound=True,
    )


class Proximity:
    """Distances between a human body and a robot body, on fcl copies of their collision shapes.

    Shapes are read once, here; ``update()`` reads the current link poses from
    PyBullet (call it after the bodies move, e.g. once per control tick);
    the queries answer for the poses of the latest ``update()``: exactly
    within ``exact_within_m``, beyond it possibly with a lower bound
    (``Distance.is_bound``).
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
        exact_within_m: float = EXACT_WITHIN_M,
        robot_static_links: Sequence[int] = (),
    ) -> None:
        """Build the fcl shapes.

        ``human_hand_links`` / ``robot_end_effector_links``: link indices (-1 =
        base) whose shapes the paper's hand-to-end-effector distance uses.
        ``human_links`` / ``robot_links``: links taking part in the clearance
        query, besides the hand / end-effector links (default: every link of
        the body that has a collision shape).
        ``mesh_dirs``: where relative mesh file names are looked up (default:
        the package's ``urdf/`` folder). ``exact_within_m``: distances up to
        this (m) are exact; ``math.inf``: always exact. ``robot_static_links``:
        robot links that never move (e.g. ``fixed_to_base_links`` of a
        fixed-base robot), read once here and never again. ValueError if a hand
        or end-effector link has no collision shape, or for a margin that is
        not a length >= 0.
        """
        if not exact_within_m >= 0.0:  # NaN fails too
            raise ValueError(f"Proximity.exact_within_m = {exact_within_m!r}: expected a length >= 0 m")
        self.exact_within_m = float(exact_within_m)
        dirs = [urdf_dir()] if mesh_dirs is None else [Path(d) for d in mesh_dirs]
        self.client = client
        self._human = BodyShapes(client, human_body_id, _with(human_links, human_hand_links), dirs)
        self._robot = BodyShapes(
            client, robot_body_id, _with(robot_links, robot_end_effector_links), dirs, robot_static_links
        )
        hand = self._human.shape_indices(human_hand_links, "human hand")
        end_effector = self._robot.shape_indices(robot_end_effector_links, "robot end-effector")
        human_all, robot_all = np.arange(len(self._human.objects)), np.arange(len(self._robot.objects))
        self._clearance_shapes = (human_all, robot_all)
        self._hand_shapes = (hand, end_effector)
        self._hand_block = np.ix_(hand, end_effector)
        human, robot = self._human, self._robot
        self._link_columns, self._placed_index = link_column_table(
            np.concatenate([human.columns, robot.columns], axis=1),
            np.concatenate([human.column_link_row, robot.column_link_row + human.n_links]),
            np.concatenate([human.column_is_point, robot.column_is_point]),
        )
        self._link_transforms = np.zeros((human.n_links + robot.n_links, 3, 4))
        self._moving_rows = np.concatenate([human.moving_link_rows, robot.moving_link_rows + human.n_links])
        self._n_human_columns = human.columns.shape[1]
        self._lower_bound = np.zeros((len(human_all), len(robot_all)))
        self._sphere_gaps = np.zeros((len(human.sphere_radius_m), len(robot.sphere_radius_m)))
        self._place(human.link_poses(every_link=True) + robot.link_poses(every_link=True),
                    np.arange(len(self._link_transforms)))

    @classmethod
    def from_world(cls, world: Any, exact_within_m: float = EXACT_WITHIN_M) -> Proximity:
        """Proximity of ``world.human`` (its hand links) to ``world.robot`` (its end effectors);
        the robot has a fixed base, so its links joined to it by fixed joints are static."""
        return cls(
            client=world.client,
            human_body_id=world.human.body_id,
            human_hand_links=list(world.human.hand_link_indices),
            robot_body_id=world.robot.body_id,
            robot_end_effector_links=list(world.robot.end_effector_link_indices),
            exact_within_m=exact_within_m,
            robot_static_links=fixed_to_base_links(world.client, world.robot.body_id),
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
        """Read both bodies' moving link poses from PyBullet (forward kinematics recomputed);
        place the shapes."""
        self._place(self._human.link_poses() + self._robot.link_poses(), self._moving_rows)

    def _place(self, poses: list[tuple[Any, ...]], rows: NDArray[np.intp]) -> None:
        """Set the link transforms ``rows`` from ``poses``; place every shape and bounding sphere."""
        human, robot = self._human, self._robot
        n_links = len(poses)
        # a flat iterator into numpy: building arrays from nested tuples costs more than the maths
        pose_rows = np.fromiter(
            chain.from_iterable(pose[0] + pose[1] for pose in poses), np.float64, 7 * n_links
        ).reshape(n_links, 7)  # position (3), quaternion xyzw (4)
        transforms = self._link_transforms  # (n_links, 3, 4): [rotation | position]
        transforms[rows, :, :3] = rotation_matrices(pose_rows[:, 3:])
        transforms[rows, :, 3] = pose_rows[:, :3]
        placed = (transforms @ self._link_columns).transpose(0, 2, 1).reshape(-1, 3)[self._placed_index]
        human.place(placed[: self._n_human_columns])
        robot.place(placed[self._n_human_columns:])
        sphere_gaps = self._sphere_gaps = (
            cdist(human.sphere_centres_world, robot.sphere_centres_world)
            - human.sphere_radius_m[:, None] - robot.sphere_radius_m[None, :]
        )
        # a shape pair's bound: the least gap between their spheres
        self._lower_bound = np.minimum.reduceat(
            np.minimum.reduceat(sphere_gaps, human.sphere_starts, axis=0), robot.sphere_starts, axis=1
        )

    def hand_to_end_effectors(self) -> Distance:
        """The paper's metric: signed distance (m) from the hand shapes to the end-effector shapes
        (a lower bound, ``is_bound``, when every pair's spheres are over ``exact_within_m`` apart)."""
        hand, end_effector = self._hand_shapes
        bound = self._lower_bound[self._hand_block]
        return _closest_pair(self._human, hand, self._robot, end_effector, bound, self._sphere_gaps,
                             self.exact_within_m)

    def min_clearance(self) -> Distance:
        """Signed distance (m) between the closest human link and robot link, any links
        (a lower bound, ``is_bound``, when every pair's spheres are over ``exact_within_m`` apart)."""
        human_all, robot_all = self._clearance_shapes
        return _closest_pair(self._human, human_all, self._robot, robot_all, self._lower_bound,
                             self._sphere_gaps, self.exact_within_m)


def _with(links: Sequence[int] | None, extra: Sequence[int]) -> list[int] | None:
    """``links`` plus ``extra`` (None stays None: every link)."""
    return None if links is None else sorted({*links, *extra})
