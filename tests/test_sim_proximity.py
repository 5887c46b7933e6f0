"""Proximity: fcl distances against closed forms and against PyBullet's getClosestPoints."""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pybullet
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize
from scipy.spatial.transform import Rotation

from teaming.sim.fcl_shapes import spheres_along_z, spheres_in_box
from teaming.sim.proximity import Distance, Proximity, _signed_distance

EXACT = math.inf
"""Margin that makes every query exact: these tests compare distances at any range."""

ANALYTIC_TOLERANCE_M = 1e-4
PYBULLET_TOLERANCE_M = 1e-3
PYBULLET_MARGIN_M = 0.001
"""PyBullet's collision margin (getDynamicsInfo): it rounds box and cylinder edges by this radius."""

HYPOTHESIS = settings(max_examples=60, derandomize=True, deadline=None)


@pytest.fixture(scope="module")
def client():
    cid = pybullet.connect(pybullet.DIRECT)
    yield cid
    pybullet.disconnect(physicsClientId=cid)


def make_shape(client: int, kind: str, size: tuple[float, ...]) -> int:
    """A PyBullet collision shape: sphere (r), box (half extents), cylinder / capsule (r, length)."""
    if kind == "sphere":
        return pybullet.createCollisionShape(pybullet.GEOM_SPHERE, radius=size[0], physicsClientId=client)
    if kind == "box":
        return pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=list(size), physicsClientId=client)
    geom = pybullet.GEOM_CYLINDER if kind == "cylinder" else pybullet.GEOM_CAPSULE
    return pybullet.createCollisionShape(geom, radius=size[0], height=size[1], physicsClientId=client)


def make_body(client: int, kind: str, size: tuple[float, ...]) -> int:
    """A one-shape base-only body at the origin."""
    return pybullet.createMultiBody(0, make_shape(client, kind, size), physicsClientId=client)


def place(client: int, body: int, position, quaternion_xyzw=(0.0, 0.0, 0.0, 1.0)) -> None:
    pybullet.resetBasePositionAndOrientation(body, list(position), list(quaternion_xyzw), physicsClientId=client)


def pybullet_distance(client: int, a: int, b: int, link_a: int | None = None,
                      link_b: int | None = None) -> float:
    """Signed distance PyBullet reports between two bodies (or two of their links; inf if shapeless)."""
    kwargs = {}
    if link_a is not None:
        kwargs["linkIndexA"] = link_a
    if link_b is not None:
        kwargs["linkIndexB"] = link_b
    points = pybullet.getClosestPoints(a, b, 10.0, physicsClientId=client, **kwargs)
    return min((point[8] for point in points), default=math.inf)


def pair(client: int, human_kind, human_size, robot_kind, robot_size) -> tuple[int, int, Proximity]:
    human = make_body(client, human_kind, human_size)
    robot = make_body(client, robot_kind, robot_size)
    return human, robot, Proximity(client, human, [-1], robot, [-1], exact_within_m=EXACT)


@pytest.fixture
def fresh(client):
    pybullet.resetSimulation(physicsClientId=client)
    return client


# --- closed forms -----------------------------------------------------------------


def segment_distance(a0, a1, b0, b1) -> float:
    """Distance between two segments by convex minimisation over their parameters (oracle)."""
    def gap(st_):
        s, t = st_
        return float(np.sum((a0 + s * (a1 - a0) - b0 - t * (b1 - b0)) ** 2))
    # the squared gap is convex in (s, t): one local minimisation finds the global minimum
    best = minimize(gap, [0.5, 0.5], bounds=[(0, 1), (0, 1)], method="L-BFGS-B",
                    options={"ftol": 1e-15, "gtol": 1e-12})
    return math.sqrt(max(best.fun, 0.0))


def axis_ends(position, quaternion_xyzw, length):
    axis = Rotation.from_quat(quaternion_xyzw).apply([0.0, 0.0, 0.5 * length])
    return np.asarray(position) - axis, np.asarray(position) + axis


unit_quaternions = st.tuples(*[st.floats(-1.0, 1.0)] * 4).filter(
    lambda q: np.linalg.norm(q) > 0.1).map(lambda q: tuple(np.asarray(q) / np.linalg.norm(q)))
offsets = st.tuples(*[st.floats(-0.6, 0.6)] * 3)


def test_sphere_sphere_distance_points_and_overlap_sign(fresh):
    human, robot, proximity = pair(fresh, "sphere", (0.1,), "sphere", (0.2,))
    place(fresh, human, (1.0, 2.0, 3.0))
    place(fresh, robot, (1.0, 2.5, 3.0))
    proximity.update()
    d = proximity.hand_to_end_effectors()
    assert isinstance(d, Distance)
    assert d.distance_m == pytest.approx(0.2, abs=1e-6)
    np.testing.assert_allclose(d.human_point, [1.0, 2.1, 3.0], atol=1e-6)
    np.testing.assert_allclose(d.robot_point, [1.0, 2.3, 3.0], atol=1e-6)
    assert (d.human_link, d.robot_link) == (-1, -1)
    place(fresh, robot, (1.0, 2.25, 3.0))  # overlap by 0.05 m
    proximity.update()
    d = proximity.hand_to_end_effectors()
    assert d.distance_m == pytest.approx(-0.05, abs=1e-6)
    assert proximity.min_clearance().distance_m == pytest.approx(-0.05, abs=1e-6)


@HYPOTHESIS
@given(box_q=unit_quaternions, local=offsets, radius=st.floats(0.01, 0.1))
def test_sphere_box_matches_closed_form_in_world_frame(client, box_q, local, radius):
    pybullet.resetSimulation(physicsClientId=client)
    half = np.array([0.08, 0.06, 0.04])
    human, robot, proximity = pair(client, "sphere", (radius,), "box", tuple(half))
    box_position = np.array([0.9, -0.2, 0.8])
    rotation = Rotation.from_quat(box_q)
    centre = box_position + rotation.apply(local)
    place(client, robot, box_position, box_q)
    place(client, human, centre)
    proximity.update()
    d = proximity.hand_to_end_effectors()
    local = np.asarray(local)
    outside = np.any(np.abs(local) > half)
    if outside:
        nearest_local = np.clip(local, -half, half)
        gap_m = np.linalg.norm(local - nearest_local)
        expected = gap_m - radius
    else:
        expected = -(np.min(half - np.abs(local)) + radius)
    assert d.distance_m == pytest.approx(expected, abs=ANALYTIC_TOLERANCE_M)
    if outside and gap_m > radius + 1e-3:
        box_point = box_position + rotation.apply(nearest_local)
        np.testing.assert_allclose(d.robot_point, box_point, atol=ANALYTIC_TOLERANCE_M)
        sphere_point = centre + radius * (box_point - centre) / np.linalg.norm(box_point - centre)
        np.testing.assert_allclose(d.human_point, sphere_point, atol=ANALYTIC_TOLERANCE_M)


@HYPOTHESIS
@given(q=unit_quaternions, local=offsets, radius=st.floats(0.01, 0.1))
def test_sphere_cylinder_matches_closed_form(client, q, local, radius):
    pybullet.resetSimulation(physicsClientId=client)
    cyl_radius, length = 0.05, 0.3
    human, robot, proximity = pair(client, "sphere", (radius,), "cylinder", (cyl_radius, length))
    origin = np.array([0.4, 0.3, 1.0])
    place(client, robot, origin, q)
    place(client, human, origin + Rotation.from_quat(q).apply(local))
    proximity.update()
    radial, axial = math.hypot(local[0], local[1]), abs(local[2])
    outside = max(radial - cyl_radius, 0.0), max(axial - 0.5 * length, 0.0)
    if outside == (0.0, 0.0):
        expected = -(min(cyl_radius - radial, 0.5 * length - axial) + radius)
    else:
        expected = math.hypot(*outside) - radius
    assert proximity.hand_to_end_effectors().distance_m == pytest.approx(expected, abs=ANALYTIC_TOLERANCE_M)


@HYPOTHESIS
@given(qa=unit_quaternions, qb=unit_quaternions, offset=offsets)
def test_capsule_capsule_matches_segment_distance(client, qa, qb, offset):
    pybullet.resetSimulation(physicsClientId=client)
    (ra, la), (rb, lb) = (0.04, 0.25), (0.05, 0.4)
    human, robot, proximity = pair(client, "capsule", (ra, la), "capsule", (rb, lb))
    pa, pb = np.array([0.8, 0.0, 1.0]), np.array([0.8, 0.0, 1.0]) + np.asarray(offset)
    place(client, human, pa, qa)
    place(client, robot, pb, qb)
    proximity.update()
    axis_gap = segment_distance(*axis_ends(pa, qa, la), *axis_ends(pb, qb, lb))
    d = proximity.hand_to_end_effectors()
    if axis_gap > ra + rb:  # penetration depth of capsules has no simple closed form
        assert d.distance_m == pytest.approx(axis_gap - ra - rb, abs=ANALYTIC_TOLERANCE_M)
        assert np.linalg.norm(d.human_point - d.robot_point) == pytest.approx(d.distance_m, abs=ANALYTIC_TOLERANCE_M)
    else:
        assert d.distance_m <= ANALYTIC_TOLERANCE_M


@pytest.mark.parametrize(
    ("local", "expected_m"),
    [
        ((0.05, 0.0, 0.0), -(0.03 + 0.02)),
        ((0.0, 0.05, 0.01), -(0.01 + 0.02)),
        ((0.0, 0.0, 0.0), -(0.04 + 0.02)),
    ],
)
def test_sphere_centre_inside_box_reports_penetration_depth(fresh, local, expected_m):
    human, robot, proximity = pair(fresh, "sphere", (0.02,), "box", (0.08, 0.06, 0.04))
    place(fresh, robot, (0.5, 0.5, 0.5))
    place(fresh, human, np.add((0.5, 0.5, 0.5), local))
    proximity.update()
    assert proximity.hand_to_end_effectors().distance_m == pytest.approx(expected_m, abs=ANALYTIC_TOLERANCE_M)


def test_rotated_box_nearest_points_are_in_world_frame(fresh):
    """python-fcl 0.7 must give nearest points in the world frame, not the shapes' frames."""
    human, robot, proximity = pair(fresh, "sphere", (0.05,), "box", (0.1, 0.2, 0.3))
    quarter_turn_z = Rotation.from_euler("z", 90, degrees=True).as_quat()
    place(fresh, robot, (2.0, 1.0, 0.5), quarter_turn_z)  # box x half-extent 0.1 now along world y
    place(fresh, human, (2.0, 1.5, 0.5))
    proximity.update()
    d = proximity.hand_to_end_effectors()
    assert d.distance_m == pytest.approx(0.5 - 0.1 - 0.05, abs=1e-6)
    np.testing.assert_allclose(d.robot_point, [2.0, 1.1, 0.5], atol=1e-6)
    np.testing.assert_allclose(d.human_point, [2.0, 1.45, 0.5], atol=1e-6)


def test_update_follows_the_bodies(fresh):
    human, robot, proximity = pair(fresh, "sphere", (0.1,), "capsule", (0.05, 0.4))
    place(fresh, robot, (0.0, 0.0, 0.0))
    place(fresh, human, (1.0, 0.0, 0.0))
    proximity.update()
    assert proximity.hand_to_end_effectors().distance_m == pytest.approx(0.85, abs=1e-6)
    place(fresh, human, (0.0, 0.0, 0.6))  # 0.6 above, capsule cap top at 0.25
    assert proximity.hand_to_end_effectors().distance_m == pytest.approx(0.85, abs=1e-6)  # not yet updated
    proximity.update()
    assert proximity.hand_to_end_effectors().distance_m == pytest.approx(0.25, abs=1e-6)


# --- against PyBullet -------------------------------------------------------------

KINDS = {
    "sphere": (0.06,),
    "box": (0.08, 0.05, 0.12),
    "cylinder": (0.05, 0.3),
    "capsule": (0.04, 0.25),
}
CORNER_ROUNDING_M = {
    "sphere": 0.0,
    "capsule": 0.0,
    "cylinder": (math.sqrt(2) - 1) * PYBULLET_MARGIN_M,
    "box": (math.sqrt(3) - 1) * PYBULLET_MARGIN_M,
}
"""How far PyBullet's margin-rounded edges and corners sit inside the exact shape (m)."""


@pytest.mark.parametrize("human_kind", sorted(KINDS))
@pytest.mark.parametrize("robot_kind", sorted(KINDS))
def test_primitive_pairs_agree_with_pybullet(fresh, human_kind, robot_kind):
    human, robot, proximity = pair(fresh, human_kind, KINDS[human_kind], robot_kind, KINDS[robot_kind])
    rng = np.random.default_rng(7)
    tolerance = PYBULLET_TOLERANCE_M + CORNER_ROUNDING_M[human_kind] + CORNER_ROUNDING_M[robot_kind]
    probe = make_body(fresh, "sphere", (1e-4,))
    n_overlapping = 0
    for _ in range(60):
        place(fresh, human, rng.uniform(-0.12, 0.12, 3), Rotation.random(rng=rng).as_quat())
        place(fresh, robot, rng.uniform(-0.12, 0.12, 3), Rotation.random(rng=rng).as_quat())
        proximity.update()
        d = proximity.hand_to_end_effectors()
        assert d.distance_m == pytest.approx(pybullet_distance(fresh, human, robot), abs=tolerance)
        n_overlapping += d.distance_m < 0
        if d.distance_m > 2e-3:  # the nearest points lie on the two surfaces, d apart
            assert np.linalg.norm(d.human_point - d.robot_point) == pytest.approx(d.distance_m, abs=1e-6)
            for body, point in ((human, d.human_point), (robot, d.robot_point)):
                place(fresh, probe, point)
                assert pybullet_distance(fresh, probe, body) == pytest.approx(-1e-4, abs=tolerance)
    assert 10 <= n_overlapping <= 50, "the poses must cover both separated and overlapping shapes"


ARM_URDF = """<robot name="{name}">
 <link name="base">
  <inertial><origin xyz="0.1 0.2 0.3" rpy="0.3 0 0"/><mass value="1"/>
   <inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial>
  <collision><origin xyz="0.2 0 0.1" rpy="0 0.4 0"/><geometry><box size="0.2 0.3 0.2"/></geometry></collision>
  <collision><origin xyz="0 0.3 0" rpy="0 0 0"/><geometry><sphere radius="0.1"/></geometry></collision>
 </link>
 <link name="upper">
  <inertial><origin xyz="0.05 -0.1 0.02" rpy="0 0.5 0.2"/><mass value="1"/>
   <inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial>
  <collision><origin xyz="0 0 0.25" rpy="0.2 0 0"/><geometry><cylinder radius="0.05" length="0.4"/></geometry></collision>
 </link>
 <link name="hand">
  <inertial><origin xyz="0.0 0.03 0.05" rpy="0.4 0 0"/><mass value="0.5"/>
   <inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial>
  <collision><origin xyz="0 0 0.1" rpy="0 0.3 0"/><geometry><capsule radius="0.04" length="0.15"/></geometry></collision>
  <collision><origin xyz="0.06 0 0.2" rpy="0 0 0"/><geometry><mesh filename="{mesh}" scale="1.5 1 0.5"/></geometry></collision>
 </link>
 <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
  <origin xyz="0 0 0.3" rpy="0 0 0.3"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
 <joint name="wrist" type="revolute"><parent link="upper"/><child link="hand"/>
  <origin xyz="0 0 0.5" rpy="0.1 0 0"/><axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
</robot>
"""


@pytest.fixture
def two_arms(fresh, tmp_path: Path):
    """Two 3-link URDF bodies with offset inertial frames, compound links and a scaled OBJ mesh.

    The human loads cylinders as PyBullet's own convex meshes, the robot as implicit cylinders.
    """
    mesh = trimesh.creation.box(extents=[0.06, 0.08, 0.1])
    mesh.apply_translation([0.02, 0.0, 0.03])
    mesh.export(tmp_path / "block.obj")
    for name in ("human", "robot"):
        (tmp_path / f"{name}.urdf").write_text(ARM_URDF.format(name=name, mesh="block.obj"))
    human = pybullet.loadURDF(str(tmp_path / "human.urdf"), basePosition=[0, 0, 0], physicsClientId=fresh)
    robot = pybullet.loadURDF(
        str(tmp_path / "robot.urdf"), basePosition=[0.9, 0, 0], baseOrientation=[0, 0, 1, 0],
        flags=pybullet.URDF_USE_IMPLICIT_CYLINDER, physicsClientId=fresh,
    )
    proximity = Proximity(fresh, human, [1], robot, [0, 1], mesh_dirs=[tmp_path], exact_within_m=EXACT)
    return fresh, human, robot, proximity


def test_urdf_bodies_read_every_shape(two_arms):
    _, _, _, proximity = two_arms
    assert proximity.n_human_shapes == 5 and proximity.n_robot_shapes == 5


def test_urdf_bodies_agree_with_pybullet_over_random_postures(two_arms):
    client, human, robot, proximity = two_arms
    rng = np.random.default_rng(3)
    tolerance = PYBULLET_TOLERANCE_M + 2 * CORNER_ROUNDING_M["box"]
    for _ in range(40):
        for body in (human, robot):
            for joint in (0, 1):
                pybullet.resetJointState(body, joint, rng.uniform(-1.5, 1.5), physicsClientId=client)
        place(client, human, rng.uniform(-0.2, 0.2, 3), Rotation.random(rng=rng).as_quat())
        proximity.update()
        hand = proximity.hand_to_end_effectors()
        expected_hand = min(pybullet_distance(client, human, robot, 1, link) for link in (0, 1))
        assert hand.distance_m == pytest.approx(expected_hand, abs=tolerance)
        assert hand.human_link == 1 and hand.robot_link in (0, 1)
        clearance = proximity.min_clearance()
        assert clearance.distance_m == pytest.approx(pybullet_distance(client, human, robot), abs=tolerance)
        assert clearance.distance_m <= hand.distance_m


@HYPOTHESIS
@given(seed=st.integers(0, 2**32 - 1))
def test_pruned_search_equals_brute_force_over_all_pairs(client, seed):
    """The bounding-sphere pruning returns exactly the minimum over every shape pair."""
    pybullet.resetSimulation(physicsClientId=client)
    rng = np.random.default_rng(seed)
    kinds = sorted(KINDS)
    shapes = [make_shape(client, kind, KINDS[kind]) for kind in (kinds[i] for i in rng.integers(0, 4, 8))]
    bodies = []
    for group in (shapes[:4], shapes[4:]):
        bodies.append(pybullet.createMultiBody(
            0, group[0], basePosition=list(rng.uniform(-0.2, 0.2, 3)),
            linkMasses=[0.0] * 3, linkCollisionShapeIndices=group[1:], linkVisualShapeIndices=[-1] * 3,
            linkPositions=[list(rng.uniform(-0.3, 0.3, 3)) for _ in range(3)],
            linkOrientations=[list(Rotation.random(rng=rng).as_quat()) for _ in range(3)],
            linkInertialFramePositions=[list(rng.uniform(-0.05, 0.05, 3)) for _ in range(3)],
            linkInertialFrameOrientations=[[0, 0, 0, 1]] * 3, linkParentIndices=[0, 1, 2],
            linkJointTypes=[pybullet.JOINT_REVOLUTE] * 3, linkJointAxis=[[0, 0, 1]] * 3,
            physicsClientId=client,
        ))
    proximity = Proximity(client, bodies[0], [1, 2], bodies[1], [0, 1], exact_within_m=EXACT)
    got = proximity.min_clearance()
    human, robot = proximity._human, proximity._robot
    brute = min(
        _signed_distance(human.synced_object(i), robot.synced_object(j))[0]
        for i in range(len(human.objects)) for j in range(len(robot.objects))
    )
    assert got.distance_m == brute
    tolerance = PYBULLET_TOLERANCE_M + 2 * CORNER_ROUNDING_M["box"]
    assert got.distance_m == pytest.approx(pybullet_distance(client, *bodies), abs=tolerance)


def assert_covered(points, centres, radii):
    """Every point lies in at least one of the spheres."""
    gaps = np.linalg.norm(points[:, None, :] - centres[None], axis=2) - radii[None]
    assert np.all(gaps.min(axis=1) <= 1e-12), gaps.min(axis=1).max()


@HYPOTHESIS
@given(radius=st.floats(0.005, 0.2), length=st.floats(0.0, 1.0), max_count=st.integers(1, 12),
       seed=st.integers(0, 1000))
def test_bounding_spheres_cover_a_capsule(radius, length, max_count, seed):
    """Pruning is exact only if the spheres enclose the shape: check on points filling the capsule."""
    rng = np.random.default_rng(seed)
    centres, radii = spheres_along_z(radius, length, max_count)
    assert 1 <= len(radii) <= max_count
    box = rng.uniform(-1, 1, (4000, 3)) * [radius, radius, radius + 0.5 * length]
    axial = np.clip(box[:, 2], -0.5 * length, 0.5 * length)
    inside = box[np.hypot(np.hypot(box[:, 0], box[:, 1]), box[:, 2] - axial) <= radius]
    assert_covered(inside, centres, radii)
    if len(radii) < max_count:  # not capped: centres at most a radius apart
        assert np.all(radii <= math.hypot(radius, 0.5 * radius) + 1e-12)


@HYPOTHESIS
@given(extent=st.tuples(*[st.floats(0.0, 1.0)] * 3), max_count=st.integers(1, 12), seed=st.integers(0, 1000))
def test_bounding_spheres_cover_a_box(extent, max_count, seed):
    rng = np.random.default_rng(seed)
    lower = rng.uniform(-0.5, 0.5, 3)
    upper = lower + np.asarray(extent)
    centres, radii = spheres_in_box(lower, upper, max_count)
    assert 1 <= len(radii) <= max_count
    points = lower + rng.uniform(0, 1, (3000, 3)) * np.asarray(extent)
    corners = lower + np.array(np.meshgrid([0, 1], [0, 1], [0, 1])).reshape(3, -1).T * np.asarray(extent)
    assert_covered(np.vstack([points, corners]), centres, radii)


def test_from_world_reads_the_bodies_and_links_the_world_names(two_arms):
    client, human, robot, _ = two_arms
    world = SimpleNamespace(
        client=client,
        human=SimpleNamespace(body_id=human, hand_link_indices=[1]),
        robot=SimpleNamespace(body_id=robot, end_effector_link_indices=[0, 1]),
    )
    pybullet.resetJointState(human, 0, 0.7, physicsClientId=client)
    # the fixture's mesh lives in tmp_path: from_world must find it by the absolute path PyBullet keeps
    proximity = Proximity.from_world(world, exact_within_m=EXACT)
    hand = proximity.hand_to_end_effectors()
    expected = min(pybullet_distance(client, human, robot, 1, link) for link in (0, 1))
    assert hand.distance_m == pytest.approx(expected, abs=PYBULLET_TOLERANCE_M + 2 * CORNER_ROUNDING_M["box"])
    assert (proximity.n_human_shapes, proximity.n_robot_shapes) == (5, 5)


# --- the gift-wrap scene ------------------------------------------------------------


@pytest.fixture(scope="module")
def lab():
    from teaming.sim.world import SceneConfig, World

    with World(SceneConfig(), control_hz=50.0) as world:
        yield world, Proximity.from_world(world, exact_within_m=EXACT)


def hand_targets(world) -> dict[str, np.ndarray]:
    """Where the person's hand goes in a trial: rest, tying at each box, beside and on the stamp."""
    tool = world.robot.right.tool_position()
    targets = {"rest": world.human.rest_hand_position}
    targets |= {f"tying box {k}": centre + (0.06, 0.0, 0.03) for k, centre in enumerate(world.box_top_centres)}
    targets |= {"beside the stamp": tool + (0.1, 0.0, 0.0), "on the stamp": tool}
    return targets


SCENE_TOLERANCE_M = PYBULLET_TOLERANCE_M + 2 * CORNER_ROUNDING_M["box"]


@pytest.mark.parametrize("where", ["rest", "tying box 0", "tying box 3", "beside the stamp", "on the stamp"])
def test_scene_distances_agree_with_pybullet(lab, where):
    world, proximity = lab
    world.robot.reset_to_home()
    world.human.set_hand_position(hand_targets(world)[where])
    proximity.update()
    client, human, robot = world.client, world.human.body_id, world.robot.body_id
    hand = proximity.hand_to_end_effectors()
    expected = min(pybullet_distance(client, human, robot, h, e)
                   for h in world.human.hand_link_indices for e in world.robot.end_effector_link_indices)
    assert hand.distance_m == pytest.approx(expected, abs=SCENE_TOLERANCE_M)
    assert hand.human_link in world.human.hand_link_indices
    assert hand.robot_link in world.robot.end_effector_link_indices
    clearance = proximity.min_clearance()
    assert clearance.distance_m == pytest.approx(pybullet_distance(client, human, robot), abs=SCENE_TOLERANCE_M)
    assert clearance.distance_m <= hand.distance_m
    if where == "on the stamp":
        assert hand.distance_m < 0  # the hand overlaps the marker


def test_scene_clearance_follows_the_arms_over_random_postures(lab):
    world, proximity = lab
    client, human, robot = world.client, world.human.body_id, world.robot.body_id
    rng = np.random.default_rng(21)
    for _ in range(15):
        for arm in (world.robot.right, world.robot.left):
            arm.reset_joints(rng.uniform(arm.lower_limits_rad, arm.upper_limits_rad))
        world.human.set_hand_position(world.box_top_centres[rng.integers(4)] + rng.uniform(-0.1, 0.1, 3))
        proximity.update()
        clearance = proximity.min_clearance()
        assert clearance.distance_m == pytest.approx(pybullet_distance(client, human, robot), abs=SCENE_TOLERANCE_M)
    world.robot.reset_to_home()


# --- refusals ---------------------------------------------------------------------


def test_hand_link_without_shape_is_refused(fresh):
    shape = make_shape(fresh, "sphere", (0.1,))
    human = pybullet.createMultiBody(
        0, shape, linkMasses=[0.1], linkCollisionShapeIndices=[-1], linkVisualShapeIndices=[-1],
        linkPositions=[[0, 0, 0.2]], linkOrientations=[[0, 0, 0, 1]], linkInertialFramePositions=[[0, 0, 0]],
        linkInertialFrameOrientations=[[0, 0, 0, 1]], linkParentIndices=[0],
        linkJointTypes=[pybullet.JOINT_FIXED], linkJointAxis=[[0, 0, 1]], physicsClientId=fresh,
    )
    robot = make_body(fresh, "box", (0.1, 0.1, 0.1))
    with pytest.raises(ValueError, match=r"human hand links \[0\]"):
        Proximity(fresh, human, [0], robot, [-1])


def test_unsupported_geometry_is_refused(fresh):
    plane = pybullet.createMultiBody(
        0, pybullet.createCollisionShape(pybullet.GEOM_PLANE, physicsClientId=fresh), physicsClientId=fresh
    )
    robot = make_body(fresh, "box", (0.1, 0.1, 0.1))
    with pytest.raises(ValueError, match="not supported"):
        Proximity(fresh, plane, [-1], robot, [-1])


def test_missing_mesh_file_is_refused(fresh, tmp_path: Path):
    (tmp_path / "arm.urdf").write_text(ARM_URDF.format(name="arm", mesh="absent.obj"))
    trimesh.creation.box(extents=[0.1, 0.1, 0.1]).export(tmp_path / "absent.obj")
    arm = pybullet.loadURDF(str(tmp_path / "arm.urdf"), physicsClientId=fresh)
    (tmp_path / "absent.obj").unlink()  # gone after loading: neither its path nor mesh_dirs finds it
    robot = make_body(fresh, "box", (0.1, 0.1, 0.1))
    with pytest.raises(FileNotFoundError, match="absent.obj"):
        Proximity(fresh, arm, [1], robot, [-1], mesh_dirs=[tmp_path / "elsewhere"])


def test_batched_rotation_matrices_equal_pybullets_exactly():
    """The batched quaternion->matrix conversion is Bullet's own arithmetic (seeded quaternions)."""
    import pybullet

    from teaming.sim.link_placement import rotation_matrices

    rng = np.random.default_rng(7)
    q = rng.normal(size=(500, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    ours = rotation_matrices(q)
    theirs = np.array([np.reshape(pybullet.getMatrixFromQuaternion(x), (3, 3)) for x in q])
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-15)
