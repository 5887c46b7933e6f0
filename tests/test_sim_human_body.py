"""The participant's kinematic body: the hand goes where it is put, the arm keeps its
lengths and a natural elbow, the seated trunk leans just enough for far targets."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pybullet
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from teaming.sim.human_body import (
    ARM_REACH_M,
    FOREARM_TO_HAND_POINT_M,
    SITTING_SHOULDER_HEIGHT_M,
    UPPER_ARM_LENGTH_M,
    HumanBodyConfig,
    lean_for,
    reach_shortfall_m,
)
from teaming.sim.world import TABLE_HEIGHT_M, SceneConfig, World

CONFIG = HumanBodyConfig()
UPRIGHT = np.array(CONFIG.shoulder_position_m)


@pytest.fixture(scope="module")
def world():
    with World(SceneConfig(), control_hz=50.0) as lab:
        yield lab


def link_position(world, name):
    state = pybullet.getLinkState(world.human.body_id, world.human.link_indices[name],
                                  computeForwardKinematics=1, physicsClientId=world.client)
    return np.array(state[4])


points_over_the_table = st.tuples(st.floats(0.8, 1.45), st.floats(-0.6, 0.6), st.floats(0.76, 1.1))


@settings(max_examples=60)
@given(points_over_the_table)
def test_the_hand_goes_where_it_is_put(world, point):
    target = np.array(point)
    placed = world.human.set_hand_position(target)
    if reach_shortfall_m(CONFIG, target) <= 0:
        np.testing.assert_allclose(placed, target, atol=1e-9)
    np.testing.assert_allclose(world.human.hand_position(), placed, atol=1e-6)


@settings(max_examples=60)
@given(points_over_the_table)
def test_the_arm_keeps_its_lengths_and_its_elbow_down_and_out(world, point):
    world.human.set_hand_position(np.array(point))
    shoulder = world.human.shoulder_position()
    elbow = link_position(world, "human_forearm")
    hand = world.human.hand_position()
    assert np.linalg.norm(elbow - shoulder) == pytest.approx(UPPER_ARM_LENGTH_M, abs=1e-6)
    assert np.linalg.norm(hand - elbow) == pytest.approx(FOREARM_TO_HAND_POINT_M, abs=1e-6)
    # the elbow lies off the shoulder-hand line toward down-and-right, never up
    line = (hand - shoulder) / np.linalg.norm(hand - shoulder)
    bend = (elbow - shoulder) - ((elbow - shoulder) @ line) * line
    assert bend @ np.array([0.0, 0.4, -1.0]) >= -1e-9


def test_the_person_sits_upright_for_near_targets(world):
    placed = world.human.set_hand_position(world.human.rest_hand_position)
    np.testing.assert_allclose(world.human.shoulder_position(), UPRIGHT, atol=1e-9)
    np.testing.assert_allclose(placed, world.human.rest_hand_position, atol=1e-9)


@settings(max_examples=100)
@given(points_over_the_table)
def test_the_lean_is_the_smallest_that_brings_the_hand_within_comfortable_reach(point):
    # Oracle: scan lean angles toward the target; the first one within comfortable reach.
    target = np.array(point)
    angle, direction = lean_for(CONFIG, target)
    pivot = UPRIGHT - (0.0, 0.0, SITTING_SHOULDER_HEIGHT_M)

    scan = np.linspace(0.0, CONFIG.max_lean_rad, 7001)
    shoulders = pivot + SITTING_SHOULDER_HEIGHT_M * (np.sin(scan)[:, None] * direction
                                                     + np.cos(scan)[:, None] * (0.0, 0.0, 1.0))
    distance = np.linalg.norm(target - shoulders, axis=1)
    within = np.flatnonzero(distance <= CONFIG.comfortable_reach_m)
    expected = scan[within[0]] if within.size else scan[np.argmin(distance)]
    assert 0.0 <= angle <= CONFIG.max_lean_rad
    assert angle == pytest.approx(expected, abs=2e-3)


def test_a_far_target_leans_and_stretches_the_arm_toward_it(world):
    target = np.array([0.3, -0.9, 0.8])    # well beyond the person, on the robot's side
    placed = world.human.set_hand_position(target)
    shoulder = world.human.shoulder_position()
    assert np.linalg.norm(shoulder[:2] - UPRIGHT[:2]) == pytest.approx(
        SITTING_SHOULDER_HEIGHT_M * math.sin(CONFIG.max_lean_rad), abs=1e-6)
    assert np.linalg.norm(placed - shoulder) == pytest.approx(ARM_REACH_M, abs=1e-6)
    along = (target - shoulder) / np.linalg.norm(target - shoulder)
    np.testing.assert_allclose((placed - shoulder) / ARM_REACH_M, along, atol=1e-6)


@pytest.mark.parametrize("k", range(4))
def test_every_default_box_is_within_reach(world, k):
    top = world.box_top_centres[k]
    for target in (top, top + (0.06, 0.0, 0.02)):     # the top centre, the near edge
        assert reach_shortfall_m(CONFIG, target) < 0
        np.testing.assert_allclose(world.human.set_hand_position(target), target, atol=1e-9)


def test_a_slow_reach_moves_the_joints_smoothly(world):
    # Kinematic placement has no memory: nearby targets must give nearby joint angles.
    joints = [world.human.link_indices[n] for n in ("human_shoulder_pitch_link", "human_shoulder_yaw_link",
                                                    "human_upper_arm", "human_forearm")]
    path = np.linspace(world.human.rest_hand_position, world.box_top_centres[0] + (0.06, 0.0, 0.03), 200)
    previous = None
    for point in path:
        world.human.set_hand_position(point)
        q = np.array([s[0] for s in pybullet.getJointStates(world.human.body_id, joints,
                                                             physicsClientId=world.client)])
        if previous is not None:
            assert np.abs(q - previous).max() < 0.1
        previous = q


def test_the_rest_hand_lies_on_the_table_in_front_of_the_person(world):
    rest = world.human.rest_hand_position
    assert TABLE_HEIGHT_M < rest[2] < TABLE_HEIGHT_M + 0.05
    assert 1.0 + 0.37 - 0.1 < rest[0] < 1.0 + 0.37
    assert 0.2 < UPRIGHT[0] - rest[0] < 0.3 and abs(rest[1] - UPRIGHT[1]) < 0.05


def test_the_body_stays_put_while_the_physics_runs(world):
    world.human.set_hand_position(world.box_top_centres[2] + (0.06, 0.0, 0.03))
    before = world.human.hand_position()
    world.step_control_period()
    assert np.linalg.norm(world.human.hand_position() - before) < 1e-4


def test_links_and_collision_shapes_for_proximity(world):
    human = world.human
    assert human.link_indices["human_torso"] == -1
    assert human.hand_link_indices == [human.link_indices["human_hand"]] == [human.hand_link_index]
    (hand,) = pybullet.getCollisionShapeData(human.body_id, human.hand_link_index, physicsClientId=world.client)
    assert hand[2] == pybullet.GEOM_BOX and max(hand[3][1:]) == pytest.approx(0.085)
    primitives = {pybullet.GEOM_BOX, pybullet.GEOM_SPHERE, pybullet.GEOM_CAPSULE, pybullet.GEOM_CYLINDER}
    for link in human.link_indices.values():
        for shape in pybullet.getCollisionShapeData(human.body_id, link, physicsClientId=world.client):
            assert shape[2] in primitives


@pytest.mark.parametrize("field, value", [
    ("comfortable_reach_m", 0.9), ("comfortable_reach_m", 0.1), ("max_lean_rad", -0.1),
    ("shoulder_position_m", (1.6, 0.2)), ("rest_hand_position_m", (1.0, 0.2, 0.76)),
])
def test_bad_human_body_config_is_refused_naming_the_field(field, value):
    with pytest.raises(ValueError, match=rf"^HumanBodyConfig\.{field} = "):
        dataclasses.replace(HumanBodyConfig(), **{field: value})
