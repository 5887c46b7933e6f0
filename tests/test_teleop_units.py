"""Unit oracles of the teleoperation package: pose distances, twist control, the modal device."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from teaming.teleop.interface import FEEDING_MODES, ModalJoystick, OperatorAction, TranslationJoystick
from teaming.teleop.methods import AssistConfig
from teaming.teleop.operator import OperatorConfig, sample_operator
from teaming.teleop.pose import PoseTargets, pose_distances, rotation_angle_rad, yaw_rotation
from teaming.teleop.pose_inference import PosePredictor, TargetView, pack_pose, pose_assistance
from teaming.teleop.scene import TeleopConfig, TwistArm, GRASP_POINT_IN_PLATE_M, GRASP_START_RAD


def _targets() -> PoseTargets:
    return PoseTargets.from_goals([[(np.array([1.0, y, 0.8]), yaw_rotation(a)) for a in (-0.4, 0.0, 0.4)]
                                   for y in (-0.1, 0.0, 0.1)])


def test_pose_distance_matches_an_analytic_case() -> None:
    targets = PoseTargets.from_goals([[(np.array([0.3, 0.4, 0.0]), yaw_rotation(0.7))]])
    rotation = Rotation.from_rotvec([0.0, 0.0, 0.2]).as_matrix()
    distances, angles = pose_distances(np.zeros(3), rotation, targets)
    assert distances[0, 0] == pytest.approx(0.5)
    assert angles[0, 0] == pytest.approx(0.5)
    assert rotation_angle_rad(rotation, yaw_rotation(0.7)) == pytest.approx(0.5)


def test_trace_angles_agree_with_scipy_magnitude() -> None:
    rng = np.random.default_rng(3)
    targets = PoseTargets.from_goals([[(np.zeros(3), Rotation.random(random_state=rng.integers(1e9)).as_matrix())
                                       for _ in range(4)] for _ in range(3)])
    rotation = Rotation.random(random_state=7).as_matrix()
    expected = Rotation.from_matrix((targets.rotations @ rotation.T).reshape(-1, 3, 3)).magnitude()
    np.testing.assert_allclose(targets.rotation_angles_rad(rotation).ravel(), expected, atol=1e-6)


def test_twist_controller_moves_by_v_dt_away_from_limits() -> None:
    config = TeleopConfig(dls_damping=1e-3)   # damping trades tracking for robustness: near zero here
    arm = TwistArm(config, GRASP_POINT_IN_PLATE_M, GRASP_START_RAD)
    twist = np.array([0.05, 0.03, -0.04, 0.0, 0.0, 0.1])
    for _ in range(30):   # past the acceleration ramp
        arm.command(twist)
    position, rotation = arm.position_m.copy(), arm.rotation.copy()
    arm.command(twist)
    dt = config.control_dt_s
    np.testing.assert_allclose(arm.position_m - position, twist[:3] * dt, atol=2e-5)
    turn = Rotation.from_matrix(arm.rotation @ rotation.T).as_rotvec()
    np.testing.assert_allclose(turn, twist[3:] * dt, atol=2e-4)


def test_twist_controller_respects_joint_speed_limits() -> None:
    config = TeleopConfig()
    arm = TwistArm(config, GRASP_POINT_IN_PLATE_M, GRASP_START_RAD)
    for _ in range(100):
        arm.command(np.array([1.0, -1.0, 1.0, 2.0, 2.0, 2.0]))
        assert (np.abs(arm.qdot) <= np.asarray(arm.speeds) + 1e-9).all()
        assert (arm.q >= arm.lower - 1e-6).all() and (arm.q <= arm.upper + 1e-6).all()


def test_modal_input_moves_only_the_active_modes_two_components() -> None:
    device = ModalJoystick(0.1, 0.4, 0.4, 0.5, 0.02)
    for mode, components in enumerate(FEEDING_MODES):
        device.reset()
        device.mode = mode
        tick = device.step(OperatorAction(np.array([0.6, -0.8])))
        moved = np.flatnonzero(tick.twist)
        assert set(moved) == set(components)
        assert np.linalg.norm(tick.axes) <= 1.0 + 1e-12


def test_a_mode_switch_costs_the_configured_time() -> None:
    dt, switch_s = 0.02, 0.4
    device = ModalJoystick(0.1, 0.4, switch_s, 0.5, dt)
    first = device.step(OperatorAction(np.ones(2), switch=True))
    assert first.switched and first.busy and not first.twist.any()
    busy_ticks = 1
    while device.busy:
        tick = device.step(OperatorAction(np.ones(2)))
        assert not tick.twist.any()
        busy_ticks += 1
    assert busy_ticks * dt == pytest.approx(switch_s)
    assert device.mode == 1
    assert device.step(OperatorAction(np.array([1.0, 0.0]))).twist[FEEDING_MODES[1][0]] > 0


def test_holding_the_button_triggers_after_the_hold_time() -> None:
    device = ModalJoystick(0.1, 0.4, 0.4, 0.5, 0.02)
    triggers = [device.step(OperatorAction(np.zeros(2), hold=True)).trigger for _ in range(25)]
    assert triggers.index(True) == 24


def test_translation_joystick_saturates_and_never_rotates() -> None:
    tick = TranslationJoystick(0.1, 0.4, 0.02).step(OperatorAction(np.array([3.0, 4.0, 0.0]), close=True))
    assert np.linalg.norm(tick.twist[:3]) == pytest.approx(0.1)
    assert not tick.twist[3:].any() and tick.trigger


def test_predictor_shifts_belief_toward_the_goal_the_user_moves_to() -> None:
    predictor = PosePredictor(_targets())
    position, rotation = np.array([0.6, 0.1, 0.8]), np.eye(3)
    for _ in range(100):
        x = pack_pose(position, rotation)
        after = position + np.array([0.002, 0.0, 0.0])
        belief = predictor.update(x, pack_pose(after, rotation) - x)
        position = after
    assert belief.argmax() == 2


def test_pose_assistance_turns_toward_a_single_goals_target() -> None:
    targets = PoseTargets.from_goals([[(np.zeros(3), yaw_rotation(0.5))]])
    view = TargetView(targets, np.array([0.3, 0.0, 0.0]), np.eye(3))
    twist = pose_assistance(np.ones(1), targets, view.offsets_m, view.turns, 0.1, 0.4)
    assert twist[0] == pytest.approx(-0.1)
    assert twist[5] == pytest.approx(0.4)


def test_operator_sampling_is_deterministic_and_per_participant() -> None:
    config = OperatorConfig()
    assert sample_operator(config, 5, 2) == sample_operator(config, 5, 2)
    assert sample_operator(config, 5, 2) != sample_operator(config, 5, 3)


@pytest.mark.parametrize("make", [
    lambda: TeleopConfig(control_hz=-1.0), lambda: TeleopConfig(repetitions_feeding=0),
    lambda: TeleopConfig(grasp_yaw_offsets_rad=(0.3, 0.0)), lambda: AssistConfig(blend_cap=1.5),
    lambda: AssistConfig(blend_threshold=0.6), lambda: OperatorConfig(reliance_mean=2.0),
])
def test_configs_refuse_bad_values(make) -> None:
    with pytest.raises(ValueError, match=r"\w+Config\.\w+ = "):
        make()
