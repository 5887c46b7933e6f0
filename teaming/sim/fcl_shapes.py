"""Collision shapes of PyBullet links as python-fcl geometry, each enclosed in a few spheres.

Read once per body (``read_shapes``); ``teaming.sim.proximity`` measures
distances on them. The bounding spheres give a lower bound on any pair's
distance (centre distance minus both radii) that the distance search prunes
with and that stands in for the exact distance when it exceeds a margin.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import fcl
import numpy as np
import pybullet
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

_PYBULLET_MESH_WITHOUT_FILE = "unknown_file"
"""Name PyBullet gives a mesh it made itself (e.g. a URDF cylinder turned into a convex hull)."""


@dataclass(frozen=True)
class Shape:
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


def spheres_along_z(radius_m: float, length_m: float, max_count: int) -> _Spheres:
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


def spheres_in_box(lower: NDArray[np.float64], upper: NDArray[np.float64], max_count: int) -> _Spheres:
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
    centres, radii = spheres_in_box(vertices.min(axis=0), vertices.max(axis=0), BOUND_SPHERES_PER_SHAPE)
    return fcl.Convex(vertices, len(hull.faces), faces), centres, radii


def _resolve_mesh(name: str, mesh_dirs: Sequence[Path], where: str) -> Path:
    """Path of the mesh file ``name`` as PyBullet reports it (absolute, or relative to a mesh dir)."""
    name = name.removeprefix("package://")
    candidates = [Path(name)] if Path(name).is_absolute() else [Path(d) / name for d in mesh_dirs]
    for path in candidates:
        if path.is_file():
            return path
    raise FileNotFoundError(f"{where}: collision mesh {name!r} not found in {list(map(str, mesh_dirs))}")


def read_shapes(
    client: int, body_id: int, links: Sequence[int], mesh_dirs: Sequence[Path]
) -> list[Shape]:
    """The collision shapes of ``links`` of ``body_id``, as fcl geometry (read once, at construction).

    PyBullet reports each shape's frame relative to its link's inertial (centre
    of mass) frame, for the base as for the other links; box dimensions are full
    extents; cylinders and capsules are (length, radius) along local z, the
    same axis as fcl's. A URDF cylinder loaded without
    ``URDF_USE_IMPLICIT_CYLINDER`` is a convex mesh PyBullet made, whose
    vertices ``getMeshData`` gives already in the inertial frame.
    """
    shapes: list[Shape] = []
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
                geometry, bounds = fcl.Box(*dims), spheres_in_box(-half, half, BOUND_SPHERES_PER_SHAPE)
            elif geom_type == pybullet.GEOM_CYLINDER:
                geometry = fcl.Cylinder(dims[1], dims[0])
                bounds = spheres_along_z(dims[1], dims[0], BOUND_SPHERES_PER_SHAPE)
            elif geom_type == pybullet.GEOM_CAPSULE:
                geometry = fcl.Capsule(dims[1], dims[0])
                bounds = spheres_along_z(dims[1], dims[0], BOUND_SPHERES_PER_SHAPE)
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
            shapes.append(Shape(link, geometry, position, rotation, *bounds))
    return shapes
