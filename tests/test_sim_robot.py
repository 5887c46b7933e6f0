"""HERB's arms: the URDF against the WAM's DH table, IK to every stamp target, and tool
velocity control (straight lines, joint position / velocity / acceleration limits)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pybullet
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from teaming.sim.herb_geometry import HAND_LINKS, POSTURE_JOINT_POSITIONS_RAD, RobotConfig
from teaming.sim.kinematics import (
    UnreachableTargetError,
    solve_tool_ik,
    stamp_reach_shortfall_m,
    tool_frame,
    tool_jacobian,
    tool_pose,
)
from teaming.sim.heading import hand_heading_rad, heading_error_rad, heading_weight, wanted_heading_rad
from teaming.sim.velocity_control import (
    joint_velocity_bounds,
    joint_velocity_command,
    largest_fraction,
    limit_acceleration,
    posture_velocity,
)
from teaming.sim.world import ARM_DYNAMICS, SceneConfig, World

# The WAM's standard DH table and limits as FACTS.md states them, typed in again here
# so the URDF is checked against the facts, not against the code that wrote it.
DH_A_ALPHA_D = [(0, -np.pi / 2, 0), (0, np.pi / 2, 0), (0.045, -np.pi / 2, 0.55), (-0.045, np.pi / 2, 0),
                (0, -np.pi / 2, 0.30), (0, np.pi / 2, 0), (0, 0, 0.06)]
LIMITS = np.array([(-2.6, 2.6), (-2.0, 2.0), (-2.8, 2.8), (-0.9, 3.1), (-4.76, 1.24), (-1.6, 1.6), (-3.0, 3.0)])
SPEEDS = np.array([0.75, 0.75, 2.0, 2.0, 2.5, 2.5, 2.5])
SHOULDERS = {"right": (0.351, -0.191, 0.913), "left": (0.351, 0.216, 0.913)}
# Frame 0 on HERB: z0 (J1) forward, x0 down (the mount chosen in teaming/sim/herb_geometry.py).
FRAME0 = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])


def dh_forward(side: str, q: np.ndarray) -> list[np.ndarray]:
    """World poses (4, 4) of DH frames 0..7 by the textbook product of standard DH links."""
    frame = np.eye(4)
    frame[:3, :3], frame[:3, 3] = FRAME0, SHOULDERS[side]
    frames = [frame]
    for (a, alpha, d), theta in zip(DH_A_ALPHA_D, q):
        rz = np.array([[np.cos(theta), -np.sin(theta), 0, 0], [np.sin(theta), np.cos(theta), 0, 0],
                       [0, 0, 1, 0], [0, 0, 0, 1]])
        tz = np.eye(4)
        tz[2, 3] = d
        tx = np.eye(4)
        tx[0, 3] = a
        rx = np.array([[1, 0, 0, 0], [0, np.cos(alpha), -np.sin(alpha), 0], [0, np.sin(alpha), np.cos(alpha), 0],
                       [0, 0, 0, 1]])
        frames.append(frames[-1] @ rz @ tz @ tx @ rx)
    return frames


def link_pose(world: World, link: int) -> tuple[np.ndarray, np.ndarray]:
    state = pybullet.getLinkState(world.robot.body_id, link, computeForwardKinematics=1,
                                  physicsClientId=world.client)
    matrix = np.array(pybullet.getMatrixFromQuaternion(state[5], physicsClientId=world.client)).reshape(3, 3)
    return np.array(state[4]), matrix


def tilt_deg(axis: np.ndarray) -> float:
    return float(np.degrees(np.arccos(np.clip(-axis[2], -1.0, 1.0))))


@pytest.fixture(scope="module", params=ARM_DYNAMICS)
def world(request):
    """The default scene, once with kinematic arms and once with physics-driven ones."""
    with World(SceneConfig(arm_dynamics=request.param), control_hz=50.0) as lab:
        yield lab


@pytest.fixture()
def fresh(world):
    """The module's world with both arms back at home, at rest."""
    world.robot.reset_to_home()
    return world


# --- the URDF against the DH table -----------------------------------------------------------------


@pytest.mark.parametrize("side", ["right", "left"])
def test_urdf_forward_kinematics_matches_the_dh_table(fresh, side):
    arm = getattr(fresh.robot, side)
    rng = np.random.default_rng(20260 + (side == "left"))
    links = fresh.robot.link_indices
    worst_m, worst_rad = 0.0, 0.0
    for _ in range(25):
        q = rng.uniform(LIMITS[:, 0], LIMITS[:, 1])
        arm.reset_joints(q)
        frames = dh_forward(side, q)
        # URDF link i (i = 1..7) sits at DH frame i-1 turned by joint i; the palm at frame 7.
        for i in range(1, 8):
            position, _ = link_pose(fresh, links[f"{side}_wam_link{i}"])
            worst_m = max(worst_m, np.linalg.norm(position - frames[i - 1][:3, 3]))
        position, rotation = link_pose(fresh, links[f"{side}_hand_palm"])
        worst_m = max(worst_m, np.linalg.norm(position - frames[7][:3, 3]))
        worst_rad = max(worst_rad, np.arccos(np.clip((np.trace(rotation.T @ frames[7][:3, :3]) - 1) / 2, -1, 1)))
    assert worst_m < 1e-3
    assert worst_rad < 1e-3


@pytest.mark.parametrize("side", ["right", "left"])
def test_tool_point_and_axis_follow_the_model(fresh, side):
    arm = getattr(fresh.robot, side)
    rng = np.random.default_rng(7)
    for _ in range(10):
        q = rng.uniform(LIMITS[:, 0], LIMITS[:, 1])
        arm.reset_joints(q)
        position, axis = tool_pose(side, q)
        np.testing.assert_allclose(arm.tool_position(), position, atol=1e-5)
        np.testing.assert_allclose(arm.tool_axis(), axis, atol=1e-5)
        np.testing.assert_allclose(arm.joint_positions(), q, atol=1e-9)


def test_stamp_tip_is_the_lower_end_of_the_marker(fresh):
    robot = fresh.robot
    tip, _ = link_pose(fresh, robot.right.tool_link_index)
    centre, rotation = link_pose(fresh, robot.link_indices["right_stamp"])
    (shape,) = pybullet.getCollisionShapeData(robot.body_id, robot.link_indices["right_stamp"],
                                              physicsClientId=fresh.client)
    assert shape[2] == pybullet.GEOM_CYLINDER
    assert shape[3][:2] == pytest.approx((0.10, 0.02))   # length, radius (FACTS.md)
    np.testing.assert_allclose(tip, centre + rotation[:, 2] * 0.05, atol=1e-6)


def test_urdf_limits_are_the_facts(fresh):
    robot = fresh.robot
    for side in ("right", "left"):
        for i in range(7):
            info = pybullet.getJointInfo(robot.body_id, robot.joint_indices[f"{side}_j{i + 1}"],
                                         physicsClientId=fresh.client)
            assert info[2] == pybullet.JOINT_REVOLUTE
            assert (info[8], info[9], info[11]) == pytest.approx((*LIMITS[i], SPEEDS[i]))


# --- names and shapes for proximity -----------------------------------------------------------------


def test_end_effector_links_have_primitive_collision_shapes(world):
    robot = world.robot
    names = {index: name for name, index in robot.link_indices.items()}
    expected = {f"{side}_{part}" for side in ("right", "left") for part in HAND_LINKS} | {"right_stamp"}
    assert {names[i] for i in robot.end_effector_link_indices} == expected
    primitives = {pybullet.GEOM_BOX, pybullet.GEOM_SPHERE, pybullet.GEOM_CYLINDER, pybullet.GEOM_CAPSULE}
    for link in [-1, *robot.link_indices.values()]:
        for shape in pybullet.getCollisionShapeData(robot.body_id, link, physicsClientId=world.client):
            assert shape[2] in primitives, names.get(link)
    for link in robot.end_effector_link_indices:
        assert pybullet.getCollisionShapeData(robot.body_id, link, physicsClientId=world.client)


# --- home and the stamp targets ----------------------------------------------------------------------


@pytest.mark.parametrize("side, y", [("right", -0.44), ("left", 0.44)])
def test_home_puts_the_palms_where_herb_keeps_them(fresh, side, y):
    arm = getattr(fresh.robot, side)
    palm, rotation = link_pose(fresh, fresh.robot.link_indices[f"{side}_hand_palm"])
    palm_centre = palm + rotation[:, 2] * 0.087
    np.testing.assert_allclose(palm_centre, (0.585, y, 1.31), atol=0.01)
    assert tilt_deg(arm.tool_axis()) < 0.5
    np.testing.assert_allclose(arm.tool_position(), arm.home_tool_position, atol=1e-5)
    joints = arm.joint_positions()
    assert np.all(joints > LIMITS[:, 0] + 0.1) and np.all(joints < LIMITS[:, 1] - 0.1)


def test_home_is_clear_above_the_boxes(fresh):
    tip = fresh.robot.right.home_tool_position
    assert tip[2] > fresh.box_top_centres[:, 2].max() + fresh.scene.transit_height_m
    assert tip[0] < fresh.box_top_centres[:, 0].min() - 0.12


@pytest.mark.parametrize("k", range(4))
@pytest.mark.parametrize("target", ["transit", "above_box", "stamp_down"])
def test_every_default_stamp_target_is_reachable_inside_the_joint_limits(fresh, k, target):
    arm = fresh.robot.right
    goal = getattr(fresh.scene, target)(k)
    q = arm.solve_ik(goal)
    assert np.all(q >= LIMITS[:, 0]) and np.all(q <= LIMITS[:, 1])
    arm.reset_joints(q)          # checked in PyBullet, not in the model that solved it
    assert np.linalg.norm(arm.tool_position() - goal) < 0.005
    assert tilt_deg(arm.tool_axis()) < 1.0


def test_ik_refuses_a_target_out_of_reach(fresh):
    with pytest.raises(UnreachableTargetError, match="right arm"):
        fresh.robot.right.solve_ik((1.6, 0.0, 0.9))


@settings(max_examples=60)
@given(st.lists(st.floats(-1.0, 1.0), min_size=7, max_size=7))
def test_reach_bound_never_refuses_a_pose_the_arm_has(fractions):
    # Any joint vector, turned by IK so the stamp points down, gives a reachable tip.
    q = np.mean(LIMITS, axis=1) + np.asarray(fractions) * np.ptp(LIMITS, axis=1) / 2
    position, _ = tool_pose("right", q)
    try:
        q_down = solve_tool_ik("right", position, q, margin_rad=0.0, max_iterations=100)
    except UnreachableTargetError:
        return
    assert stamp_reach_shortfall_m(tool_pose("right", q_down)[0]) <= 1e-9


def test_reach_bound_refuses_points_beyond_the_stretched_arm():
    # grip level with the shoulder, 1.149 m ahead; the wrist 0.27 m back up the hand
    # (30 deg down): 0.234 m nearer and 0.135 m higher, 0.925 m from the shoulder
    assert stamp_reach_shortfall_m((1.5, -0.191, 0.913 - 0.075)) == pytest.approx(0.925 - 0.855, abs=1e-3)
    assert stamp_reach_shortfall_m((0.9, 0.0, 0.9)) < 0


# --- velocity control ------------------------------------------------------------------------------


def run(world, arm, velocity_of, seconds):
    """Command ``velocity_of(tool_position)`` every tick; per-tick tool positions, axes,
    joint positions and velocities."""
    record = {"tool": [], "axis": [], "q": [], "qd": []}
    for _ in range(int(round(seconds / world.control_dt_s))):
        arm.command_tool_velocity(velocity_of(arm.tool_position()))
        world.step_control_period()
        record["tool"].append(arm.tool_position())
        record["axis"].append(arm.tool_axis())
        record["q"].append(arm.joint_positions())
        record["qd"].append(arm.joint_velocities())
    return {key: np.array(value) for key, value in record.items()}


def assert_inside_joint_limits(record, config=RobotConfig()):
    assert np.all(record["q"] >= LIMITS[:, 0]) and np.all(record["q"] <= LIMITS[:, 1])
    # the motors' solver lets a joint's speed overshoot its target by a hair
    assert np.all(np.abs(record["qd"]) <= np.asarray(config.joint_speed_limits_rad_s) * 1.01 + 1e-3)


def test_tool_tracks_a_straight_line_at_0_3_m_per_s(fresh):
    # From above box 1, 0.2 m along +y over the row at 0.3 m/s. The test closes the
    # loop toward the line (cross-track feedback 5/s); command_tool_velocity does not.
    arm, scene = fresh.robot.right, fresh.scene
    start = scene.transit(1)
    arm.reset_joints(arm.solve_ik(start, tolerance_m=1e-5))
    direction = np.array([0.0, 1.0, 0.0])

    def along_the_line(tip):
        off_line = (tip - start) - ((tip - start) @ direction) * direction
        return 0.3 * direction - 5.0 * off_line

    record = run(fresh, arm, along_the_line, 0.2 / 0.3 + 0.5)
    progress = (record["tool"] - start) @ direction
    cross = np.linalg.norm((record["tool"] - start) - progress[:, None] * direction, axis=1)
    assert progress[-1] > 0.2
    assert cross.max() < 0.01
    speed = np.diff(progress) / fresh.control_dt_s
    assert np.median(speed[len(speed) // 2:]) == pytest.approx(0.3, abs=0.01)
    assert max(tilt_deg(a) for a in record["axis"]) < 3.0
    assert_inside_joint_limits(record)


@pytest.mark.parametrize("k", range(4))
def test_velocity_control_takes_the_stamp_from_home_to_a_box_and_down(fresh, k):
    # A stamping action by feedback on the tool position only: transit, above-box, touch.
    arm, scene = fresh.robot.right, fresh.scene
    records = []
    for goal in (scene.transit(k), scene.above_box(k), scene.stamp_down(k)):
        records.append(run(fresh, arm, lambda tip, goal=goal: 2.0 * (goal - tip), 6.0))
        assert np.linalg.norm(arm.tool_position() - goal) < 0.005
    record = {key: np.concatenate([r[key] for r in records]) for key in records[0]}
    assert max(tilt_deg(a) for a in record["axis"]) < 3.0
    assert_inside_joint_limits(record)
    # Stamping box k, the right hand hangs over box k alone, its tool plate well above it.
    robot = fresh.robot
    for link in [robot.link_indices[f"right_{part}"] for part in HAND_LINKS] + [robot.link_indices["right_stamp"]]:
        low, high = pybullet.getAABB(robot.body_id, link, physicsClientId=fresh.client)
        for j, top in enumerate(fresh.box_top_centres):
            over = (low[0] < top[0] + 0.06 and high[0] > top[0] - 0.06
                    and low[1] < top[1] + 0.08 and high[1] > top[1] - 0.08)
            assert not over or j == k
    plate, _ = link_pose(fresh, robot.link_indices["right_hand_palm"])
    assert plate[2] > scene.stamp_down(k)[2] + 0.15


def test_left_palm_follows_velocity_commands_too(fresh):
    arm = fresh.robot.left
    goal = arm.home_tool_position + (0.1, -0.1, -0.1)
    record = run(fresh, arm, lambda tip: 2.0 * (goal - tip), 4.0)
    assert np.linalg.norm(arm.tool_position() - goal) < 0.005
    assert max(tilt_deg(a) for a in record["axis"]) < 3.0
    assert_inside_joint_limits(record)


def test_commanded_speed_is_clipped_to_the_tool_speed_limit(fresh):
    arm = fresh.robot.right
    record = run(fresh, arm, lambda tip: np.array([0.0, 3.0, -3.0]), 0.6)
    speeds = np.linalg.norm(np.diff(record["tool"], axis=0), axis=1) / fresh.control_dt_s
    assert speeds.max() <= RobotConfig().max_tool_speed_mps * 1.02


def test_joints_stop_at_their_limits_when_pushed_out_of_reach(fresh):
    # Drive the stamp toward an unreachable point for 8 s: joints brake before their
    # limits, keep their speed limits and never change speed faster than allowed.
    arm, config = fresh.robot.right, RobotConfig()
    target = np.array([1.6, 0.8, 0.4])
    record = run(fresh, arm, lambda tip: 10.0 * (target - tip), 8.0)
    assert_inside_joint_limits(record)
    margin = LIMITS.copy()
    margin[:, 0] += config.joint_limit_margin_rad - 0.01
    margin[:, 1] -= config.joint_limit_margin_rad - 0.01
    assert np.all(record["q"] >= margin[:, 0]) and np.all(record["q"] <= margin[:, 1])
    change = np.abs(np.diff(record["qd"], axis=0)).max()
    assert change <= config.joint_acceleration_limit_rad_s2 * fresh.control_dt_s * 1.5 + 1e-3


def test_zero_command_holds_the_tool_still(fresh):
    arm = fresh.robot.right
    start = arm.tool_position()
    record = run(fresh, arm, lambda tip: np.zeros(3), 4.0)
    assert np.linalg.norm(record["tool"] - start, axis=1).max() < 1e-3


# --- the pure pieces ------------------------------------------------------------------------------


@settings(max_examples=100)
@given(st.floats(-3.0, 3.0), st.floats(0.5, 3.0))
def test_velocity_bounds_never_let_a_joint_cross_its_limit(position, speed_limit):
    # A joint that always moves at its upper bound comes to rest at the upper limit.
    lower, upper, acceleration, dt = np.array([-3.2]), np.array([3.2]), 2.0, 0.02
    q = np.array([position])
    for _ in range(1000):
        low, high = joint_velocity_bounds(q, lower, upper, np.array([speed_limit]), acceleration, dt)
        assert low[0] <= 0.0 <= high[0] <= speed_limit
        q = q + high * dt
        assert q[0] <= upper[0] + 1e-12
    assert q[0] == pytest.approx(upper[0], abs=1e-3)


@settings(max_examples=100)
@given(st.floats(0.0, 0.75), st.floats(0.1, 1.0))
def test_braking_at_the_acceleration_limit_stops_before_the_limit(speed, distance):
    # Joint moving toward its limit, commanded at most its bound, changing speed by at
    # most a * dt per period: it never passes the limit.
    a, dt = 2.0, 0.02
    q, v = np.array([3.2 - distance]), np.array([speed])
    for _ in range(500):
        low, high = joint_velocity_bounds(q, np.array([-3.2]), np.array([3.2]), np.array([0.75]), a, dt)
        v = np.clip(np.clip(np.array([0.75]), v - a * dt, v + a * dt), low, high)
        q = q + v * dt
        assert q[0] <= 3.2 + 1e-12


@settings(max_examples=200)
@given(st.lists(st.floats(-3, 3), min_size=7, max_size=7), st.lists(st.floats(-3, 3), min_size=7, max_size=7),
       st.floats(0.001, 0.1))
def test_acceleration_limit_caps_every_joint(task, null, step):
    change = limit_acceleration(np.array(task), np.array(null), step)
    assert np.all(np.abs(change) <= step * (1 + 1e-9))


@settings(max_examples=200)
@given(st.lists(st.floats(-1, 1), min_size=7, max_size=7), st.lists(st.floats(-5, 5), min_size=7, max_size=7))
def test_largest_fraction_is_the_most_of_a_step_that_fits(base_fraction, step):
    low, high = -np.full(7, 1.0), np.full(7, 1.0)
    base, step = np.array(base_fraction), np.array(step)
    s = largest_fraction(base, step, low, high)
    moved = base + s * step
    assert 0.0 <= s <= 1.0
    assert np.all(moved >= low - 1e-9) and np.all(moved <= high + 1e-9)
    # maximal: the whole step fits, or some joint ends on a bound
    assert s == 1.0 or np.isclose(np.abs(moved).max(), 1.0)


@pytest.mark.parametrize("field, value", [
    ("joint_speed_limits_rad_s", (0.75,) * 6), ("joint_speed_limits_rad_s", (0.75, 0, 2, 2, 2.5, 2.5, 2.5)),
    ("joint_acceleration_limit_rad_s2", -2.0), ("max_tool_speed_mps", 0.0), ("dls_damping", 0.0),
    ("orientation_gain_per_s", float("nan")), ("posture_gain_per_s", -1.0), ("joint_limit_margin_rad", 0.5),
    ("drift_gain_per_s", -0.1), ("motor_max_torque_n_m", 0.0),
])
def test_bad_robot_config_is_refused_naming_the_field(field, value):
    with pytest.raises(ValueError, match=rf"^RobotConfig\.{field} = "):
        dataclasses.replace(RobotConfig(), **{field: value})


def test_quaternion_z_axis_equals_pybullets_third_column():
    """The tool axis shortcut is the third column of Bullet's rotation matrix (seeded quaternions)."""
    import pybullet

    from teaming.sim.kinematics import quaternion_z_axis

    rng = np.random.default_rng(11)
    for q in rng.normal(size=(300, 4)):
        q = q / np.linalg.norm(q)
        expected = np.reshape(pybullet.getMatrixFromQuaternion(q), (3, 3))[:, 2]
        np.testing.assert_allclose(quaternion_z_axis(q), expected, rtol=0, atol=1e-15)


# --- the stamp hand's heading, and a joint held at its limit ----------------------------------------


HOME_TOOL = (0.658, -0.518, 1.173)   # the stamp tip at home


def test_the_heading_is_held_over_the_table_and_free_near_home():
    assert heading_weight("left", (0.9, 0.0, 1.0)) == 0.0
    assert heading_weight("right", HOME_TOOL) == 0.0
    assert heading_weight("right", (0.9, 0.0, 1.0)) == 1.0
    assert 0.0 < heading_weight("right", (0.76, 0.0, 1.0)) < 1.0
    assert wanted_heading_rad("left", (0.9, 0.0, 1.0)) is None
    # radial from the right shoulder: straight ahead of it, and 45 deg to its left
    shoulder = np.array(SHOULDERS["right"])
    assert wanted_heading_rad("right", shoulder + (0.5, 0.0, -0.1)) == pytest.approx(0.0)
    assert wanted_heading_rad("right", shoulder + (0.4, 0.4, -0.1)) == pytest.approx(np.pi / 4)


@pytest.mark.parametrize("k", range(4))
def test_the_stamp_hand_meets_each_box_from_the_robots_side(fresh, k):
    arm, scene = fresh.robot.right, fresh.scene
    for goal in (scene.transit(k), scene.above_box(k), scene.stamp_down(k)):
        run(fresh, arm, lambda tip, goal=goal: 2.0 * (goal - tip), 6.0)
    heading = hand_heading_rad(arm.tool_rotation())
    assert np.degrees(abs(heading - wanted_heading_rad("right", arm.tool_position()))) < 2.0
    # the whole hand stays behind the box's far half (the person's side) and inside
    # its neighbours' gaps: no hand point over a neighbouring box
    points = fresh.robot.hand_points()[0]
    top = fresh.box_top_centres[k]
    assert np.all(points[:, 0] <= top[0] + 0.01)
    assert np.all(np.abs(points[:, 1] - top[1]) < scene.box_spacing_m - 0.08)


@pytest.mark.parametrize("held", [True, False], ids=["taken-out", "kept-in"])
def test_a_joint_held_at_its_limit_no_longer_stops_the_whole_arm(monkeypatch, held):
    # Where a transit from box 3 toward home once stopped for good at 0.5 m/s: J2 at its
    # lower limit (less the margin), and the tool asked to go on toward home. Kept in the
    # task, the held joint scales every joint's velocity to zero; taken out, the other six
    # carry the tool on.
    import teaming.sim.velocity_control as control_module

    if not held:
        monkeypatch.setattr(control_module, "_STUCK_RAD_S", -1.0)   # never take a joint out
    config = RobotConfig()
    q = np.array([0.16, -1.95, -0.19, 2.34, -0.28, 0.15, 1.61])
    position, rotation = tool_frame("right", q)
    jacobian = tool_jacobian("right", q)
    velocity = 0.5 * np.array([-0.36, -1.43, 0.32]) / np.linalg.norm([-0.36, -1.43, 0.32])
    heading_error = heading_error_rad(wanted_heading_rad("right", position),
                                                   hand_heading_rad(rotation))
    command = np.zeros(7)
    for _ in range(50):   # from rest, through the acceleration limit
        command, _ = joint_velocity_command(
            jacobian, rotation[:, 2], velocity, q, command, q, posture_velocity("right", q, config),
            config, 0.02, heading_error, heading_weight("right", position))
    progress = (jacobian[:3] @ command) @ velocity / (velocity @ velocity)
    assert command[1] >= -1e-12                                 # J2 never goes past its limit
    if held:
        assert progress > 0.5
    else:
        assert progress == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("passes", [3, 1])
def test_two_joints_held_at_their_limits_are_both_taken_out(monkeypatch, passes):
    # Where a policy trial once stopped for good on its way to box 3: J5 and J6 both at
    # their upper limits (less the margin). Taking out J6 alone leaves J5 asking to go
    # further, so one pass still stops the arm; a second takes J5 out as well.
    import teaming.sim.velocity_control as control_module

    monkeypatch.setattr(control_module, "_MAX_HELD_JOINTS", passes)
    config = RobotConfig()
    q = np.array([-0.233, -1.461, -1.087, 2.258, 1.19, 1.55, -0.592])
    position, rotation = tool_frame("right", q)
    jacobian = tool_jacobian("right", q)
    velocity = np.array([0.113, 0.421, -0.058])
    heading_error = heading_error_rad(wanted_heading_rad("right", position),
                                                   hand_heading_rad(rotation))
    command = np.zeros(7)
    for _ in range(50):
        command, _ = joint_velocity_command(
            jacobian, rotation[:, 2], velocity, q, command, q, posture_velocity("right", q, config),
            config, 0.02, heading_error, heading_weight("right", position))
    progress = (jacobian[:3] @ command) @ velocity / (velocity @ velocity)
    assert command[4] <= 1e-12 and command[5] <= 1e-12        # neither goes past its upper limit
    if passes == 3:
        assert progress > 0.3
    else:
        assert progress == pytest.approx(0.0, abs=1e-9)
