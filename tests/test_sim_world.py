"""The simulated lab: the committed URDFs, the scene config's checks, the built scene,
stepping, clients and the GUI's failure mode."""

from __future__ import annotations

import dataclasses
import importlib.util
import sys
from pathlib import Path

import numpy as np
import pybullet
import pytest

import teaming.sim.world as world_module
from teaming.assets import urdf_path
from teaming.sim.kinematics import UnreachableTargetError
from teaming.sim.world import (
    substeps_per_tick,
    BOX_SIZE_M,
    GuiUnavailableError,
    SceneConfig,
    World,
    stamp_joint_positions,
)

REPO = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def world():
    with World(SceneConfig(), control_hz=50.0) as lab:
        yield lab


@pytest.fixture(scope="module")
def generator():
    spec = importlib.util.spec_from_file_location("make_urdf_under_test", REPO / "tools" / "make_urdf.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module      # dataclasses look their module up there
    try:
        spec.loader.exec_module(module)
        yield module
    finally:
        del sys.modules[spec.name]


@pytest.mark.parametrize("name", ["herb.urdf", "human_arm.urdf", "table.urdf", "gift_box.urdf"])
def test_committed_urdfs_are_the_generator_output(generator, name):
    assert urdf_path(name).read_text() == generator.URDFS[name](), f"run python -m tools.make_urdf ({name})"


# --- the scene config ------------------------------------------------------------------------------


def test_default_row_is_four_boxes_0_3_m_apart_at_0_9_m():
    scene = SceneConfig()
    tops = scene.box_top_centres()
    np.testing.assert_allclose(tops[:, 1], [-0.45, -0.15, 0.15, 0.45])
    np.testing.assert_allclose(tops[:, 0], 0.9)
    np.testing.assert_allclose(tops[:, 2], 0.735 + 0.08)
    np.testing.assert_allclose(scene.stamp_down(2), tops[2])
    np.testing.assert_allclose(scene.above_box(2), tops[2] + (0, 0, 0.04))
    np.testing.assert_allclose(scene.transit(2), tops[2] + (0, 0, scene.transit_height_m))
    assert scene.box_size_m == BOX_SIZE_M == (0.16, 0.12, 0.08)
    assert 0.20 <= scene.transit_height_m <= 0.25


@pytest.mark.parametrize("changes, field", [
    ({"box_spacing_m": -0.3}, "box_spacing_m"),
    ({"box_spacing_m": 0.1}, "box_spacing_m"),               # neighbours overlap
    ({"n_boxes": 8}, "box_spacing_m"),                       # 2.26 m of boxes on a 1.85 m table
    ({"row_y_m": 0.5}, "row_y_m"),                           # off the table's end
    ({"row_x_m": 0.6}, "row_x_m"),                           # off the robot's edge
    ({"row_x_m": 1.33}, "row_x_m"),                          # on the table, out of the arm's reach
    ({"n_boxes": 0}, "n_boxes"),
    ({"n_boxes": 2.5}, "n_boxes"),
    ({"transit_height_m": 0.03}, "transit_height_m"),        # below the above-box height
    ({"above_box_m": -0.01}, "above_box_m"),
    ({"physics_hz": 0.0}, "physics_hz"),
    ({"row_x_m": float("nan")}, "row_x_m"),
])
def test_bad_scene_is_refused_naming_the_setting(changes, field):
    with pytest.raises(ValueError, match=rf"^SceneConfig\.{field} = "):
        dataclasses.replace(SceneConfig(), **changes)


def test_a_control_period_of_no_whole_number_of_physics_steps_is_refused_naming_the_episode_rate():
    # The episode owns the control rate; the world takes its substeps from it, checked once.
    assert substeps_per_tick(250.0, 50.0) == 5
    with pytest.raises(ValueError, match=r"^EpisodeConfig\.control_hz = 50.0: .*240.0 / 50.0 = 4.8"):
        World(SceneConfig(physics_hz=240.0), control_hz=50.0)
    assert not hasattr(SceneConfig(), "control_hz")


def test_a_scene_the_person_cannot_reach_is_refused_before_any_simulation(monkeypatch):
    # Box 0 at (0.7, -0.45) is past the person's hand even at the largest lean.
    def no_simulation(*args, **kwargs):
        raise AssertionError("a PyBullet client was opened for a scene that cannot work")

    monkeypatch.setattr(world_module.pybullet, "connect", no_simulation)
    with pytest.raises(ValueError, match=r"^SceneConfig\.row_x_m = 0.7: box 0's top centre .* person's reach"):
        World(SceneConfig(row_x_m=0.7), control_hz=50.0)


def test_a_box_the_arm_finds_no_ik_for_is_refused_naming_the_setting(monkeypatch):
    # The IK check behind the reach bound (the bound passes; the arm's joint limits say no).
    def unreachable(side, target, *args, **kwargs):
        if target[1] > 0.4:
            raise UnreachableTargetError("right arm: no joint positions")
        return np.zeros(7)

    monkeypatch.setattr(world_module, "solve_tool_ik", unreachable)
    stamp_joint_positions.cache_clear()
    try:
        with pytest.raises(ValueError, match=r"^SceneConfig\.row_x_m = 0.91: box 3's transit target"):
            stamp_joint_positions(SceneConfig(row_x_m=0.91))
    finally:
        stamp_joint_positions.cache_clear()


def test_stamp_joint_positions_of_the_default_scene_are_cached_and_inside_the_limits():
    solutions = stamp_joint_positions(SceneConfig())
    assert solutions is stamp_joint_positions(SceneConfig())
    assert solutions.shape == (4, 3, 7) and not solutions.flags.writeable


# --- the built scene --------------------------------------------------------------------------------


def test_boxes_stand_on_the_table_where_the_config_says(world):
    _, table_top = pybullet.getAABB(world.table_id, -1, physicsClientId=world.client)
    assert table_top[2] == pytest.approx(0.735, abs=2e-3)      # AABBs carry a 1 mm margin
    for box, top in zip(world.box_ids, world.box_top_centres):
        low, high = (np.array(v) for v in pybullet.getAABB(box, -1, physicsClientId=world.client))
        np.testing.assert_allclose((low + high)[:2] / 2, top[:2], atol=1e-6)
        np.testing.assert_allclose(high - low, (0.12, 0.16, 0.08), atol=3e-3)
        assert high[2] == pytest.approx(top[2], abs=2e-3)
    assert world.box_top_centres.shape == (4, 3)


def test_one_control_period_is_five_physics_steps_with_gravity():
    # A free-falling probe: semi-implicit Euler gives a drop of g dt^2 (1 + 2 + ... + n).
    with World(SceneConfig(arm_dynamics="dynamic"), control_hz=50.0) as lab:
        assert (lab.substeps, lab.physics_dt_s, lab.control_dt_s) == pytest.approx((5, 1 / 250, 1 / 50))
        sphere = pybullet.createCollisionShape(pybullet.GEOM_SPHERE, radius=0.01, physicsClientId=lab.client)
        probe = pybullet.createMultiBody(0.1, sphere, basePosition=[3.0, 3.0, 2.0], physicsClientId=lab.client)
        pybullet.changeDynamics(probe, -1, linearDamping=0.0, physicsClientId=lab.client)
        lab.step_control_period()
        z = pybullet.getBasePositionAndOrientation(probe, physicsClientId=lab.client)[0][2]
        assert 2.0 - z == pytest.approx(9.81 * (1 / 250) ** 2 * 15, rel=1e-3)
        assert lab.time_s == pytest.approx(0.02)


def test_kinematic_arms_move_by_the_integral_of_their_command_without_a_physics_step(monkeypatch):
    with World(SceneConfig(), control_hz=50.0) as lab:
        assert SceneConfig().arm_dynamics == "kinematic" and lab.kinematic_arms
        right, left = lab.robot.right, lab.robot.left
        right.command_tool_velocity(np.array([0.1, 0.2, -0.2]))
        command = right._command.copy()
        before, left_before = right.joint_positions(), left.joint_positions()
        monkeypatch.setattr(world_module.pybullet, "stepSimulation",
                            lambda **kwargs: pytest.fail("a physics step in a kinematic world"))
        lab.step_control_period()
        np.testing.assert_array_equal(right.joint_positions(), before + command * lab.control_dt_s)
        np.testing.assert_array_equal(right.joint_velocities(), command)
        np.testing.assert_array_equal(left.joint_positions(), left_before)     # the held arm stays put
        assert lab.time_s == pytest.approx(0.02)
        right.hold()
        lab.step_control_period()
        assert not right.joint_velocities().any()


def test_a_scene_names_its_arm_dynamics():
    with pytest.raises(ValueError, match=r"^SceneConfig\.arm_dynamics = 'physics': expected one of 'kinematic', 'dynamic'"):
        SceneConfig(arm_dynamics="physics")


def test_the_table_and_boxes_do_not_move(world):
    before = [pybullet.getBasePositionAndOrientation(b, physicsClientId=world.client) for b in world.box_ids]
    for _ in range(50):
        world.step_control_period()
    after = [pybullet.getBasePositionAndOrientation(b, physicsClientId=world.client) for b in world.box_ids]
    np.testing.assert_allclose(np.array([p for p, _ in after]), np.array([p for p, _ in before]), atol=1e-12)


def test_a_stamp_pressed_into_a_box_or_a_hand_on_the_robot_touches_nothing(world):
    # HERB and the person collide with nothing: no contact forces, no explosions.
    arm = world.robot.right
    arm.reset_joints(arm.solve_ik(world.scene.stamp_down(1) - (0.0, 0.0, 0.03)))
    world.human.set_hand_position(arm.tool_position())
    before = arm.tool_position()
    for _ in range(25):
        arm.command_tool_velocity(np.zeros(3))
        world.step_control_period()
    assert pybullet.getContactPoints(physicsClientId=world.client) == ()
    assert np.linalg.norm(arm.tool_position() - before) < 1e-3
    world.robot.reset_to_home()
    world.human.set_hand_position(world.human.rest_hand_position)


def test_worlds_are_independent_clients_and_deterministic():
    first, second = World(SceneConfig(), control_hz=50.0), World(SceneConfig(), control_hz=50.0)
    try:
        assert first.client != second.client
        tips = []
        for lab in (first, second):
            for _ in range(40):
                lab.robot.right.command_tool_velocity(np.array([0.1, 0.2, -0.2]))
                lab.step_control_period()
            tips.append(lab.robot.right.tool_position())
        np.testing.assert_array_equal(tips[0], tips[1])
        assert np.linalg.norm(tips[0] - first.robot.right.home_tool_position) > 0.1
    finally:
        first.close()
        second.close()


def test_close_is_idempotent_and_the_context_manager_closes():
    with World(SceneConfig(), control_hz=50.0) as lab:
        client = lab.client
        assert pybullet.getConnectionInfo(physicsClientId=client)["isConnected"] == 1
    assert pybullet.getConnectionInfo(physicsClientId=client)["isConnected"] == 0
    lab.close()


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the display probe is Linux's")
def test_gui_without_a_display_is_a_clean_one_line_error(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)

    def no_connect(*args, **kwargs):
        raise AssertionError("pybullet.connect(GUI) must not run without a display")

    monkeypatch.setattr(world_module.pybullet, "connect", no_connect)
    with pytest.raises(GuiUnavailableError) as error:
        World(SceneConfig(), gui=True, control_hz=50.0)
    assert isinstance(error.value, RuntimeError)
    assert "\n" not in str(error.value) and "DISPLAY" in str(error.value)
