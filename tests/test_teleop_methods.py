"""Contract and behaviour tests of the four teleoperation methods, determinism, end to end."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from teaming.teleop import TASKS, AssistConfig, OperatorConfig, TeleopConfig, available, make, run_teleop_trial, teleop_task
from teaming.teleop.methods import MethodObservation, TeleopTask
from teaming.teleop.pose import PoseTargets, yaw_rotation
from teaming.teleop.scene import TeleopScene

TELEOP_SCENARIOS = tuple(TASKS)

METHODS = ("autonomy", "blend", "direct", "policy")


def _observation(position, rotation, user_twist, trigger=False) -> MethodObservation:
    return MethodObservation(np.asarray(position, float), rotation, np.asarray(user_twist, float), trigger)


def _row_targets(x: float = 1.0) -> PoseTargets:
    return PoseTargets.from_goals([[(np.array([x, y, 0.8]), np.eye(3))] for y in (-0.15, 0.0, 0.15)])


def test_conditions_are_the_four_methods() -> None:
    assert tuple(available()) == METHODS


@pytest.mark.parametrize("scenario", TELEOP_SCENARIOS)
def test_every_method_returns_a_finite_twist_every_tick(scenario: str) -> None:
    scene = TeleopScene(TeleopConfig(), teleop_task(scenario))
    try:
        layout = scene.new_layout(np.random.default_rng(1))
        rng = np.random.default_rng(2)
        for name in METHODS:
            method = make(name, AssistConfig())
            method.reset(TeleopTask(layout.robot_targets, 0.02), np.random.default_rng(0))
            scene.arm.reset()
            for _ in range(60):
                user = np.concatenate((rng.uniform(-0.1, 0.1, 3), rng.uniform(-0.4, 0.4, 3)))
                command = method.act(_observation(scene.arm.position_m, scene.arm.rotation, user))
                assert command.twist.shape == (6,) and np.isfinite(command.twist).all()
                assert command.belief.shape == (3,) and abs(command.belief.sum() - 1) < 1e-9
                assert 0.0 <= command.alpha <= 1.0 and 0.0 <= command.confidence <= 1.0
                scene.arm.command(command.twist)
    finally:
        scene.close()


def test_direct_never_moves_without_input() -> None:
    method = make("direct", AssistConfig())
    method.reset(TeleopTask(_row_targets(), 0.02), np.random.default_rng(0))
    for position in ([0.5, 0.0, 1.0], [1.0, 0.0, 0.81], [0.9, 0.1, 0.8]):
        assert not method.act(_observation(position, np.eye(3), np.zeros(6))).twist.any()


def test_autonomy_ignores_input() -> None:
    commands = []
    for user in (np.zeros(6), np.array([0.1, -0.1, 0.05, 0.3, 0.0, -0.3])):
        method = make("autonomy", AssistConfig())
        method.reset(TeleopTask(_row_targets(), 0.02), np.random.default_rng(0))
        commands.append([method.act(_observation([0.5, -0.1 + 0.01 * t, 1.0], np.eye(3), user)).twist
                         for t in range(10)])
    np.testing.assert_array_equal(np.array(commands[0]), np.array(commands[1]))
    assert np.linalg.norm(commands[0][0]) > 0


def test_blend_gives_no_assistance_below_its_confidence_threshold() -> None:
    config = AssistConfig(blend_distance_m=0.2, blend_threshold=0.3)
    method = make("blend", config)
    method.reset(TeleopTask(_row_targets(), 0.02), np.random.default_rng(0))
    user = np.array([0.1, 0.0, 0.0, 0.0, 0.0, 0.0])
    # 0.16 m from the row: confidence 1 - 0.16 / 0.2 = 0.2 < 0.3 whatever the predicted goal.
    for _ in range(20):
        command = method.act(_observation([0.84, 0.0, 0.8], np.eye(3), user))
        assert command.confidence < 0.3 and command.alpha == 0.0
        np.testing.assert_array_equal(command.twist, user)
    # Close to the middle goal: confidence above the threshold, so the robot's action enters.
    command = method.act(_observation([0.98, 0.0, 0.8], np.eye(3), user))
    assert command.alpha > 0.0 and not np.array_equal(command.twist, user)


def test_blend_distance_counts_orientation() -> None:
    method = make("blend", AssistConfig())
    method.reset(TeleopTask(_row_targets(), 0.02), np.random.default_rng(0))
    aligned = method.act(_observation([0.99, 0.0, 0.8], np.eye(3), np.zeros(6))).confidence
    method.reset(TeleopTask(_row_targets(), 0.02), np.random.default_rng(0))
    turned = method.act(_observation([0.99, 0.0, 0.8], yaw_rotation(1.6), np.zeros(6))).confidence
    assert aligned > 0.5 and turned == 0.0


def test_policy_moves_toward_every_goal_when_the_belief_is_uniform_and_goals_lie_ahead() -> None:
    targets = _row_targets()
    method = make("policy", AssistConfig())
    method.reset(TeleopTask(targets, 0.02), np.random.default_rng(0))
    position = np.array([0.5, 0.0, 0.8])
    twist = method.act(_observation(position, np.eye(3), np.zeros(6))).twist
    for goal in range(3):
        toward = targets.positions_m[goal, 0] - position
        assert twist[:3] @ toward / np.linalg.norm(toward) > 0.01


def _config(scenario: str, operator: OperatorConfig | None = None, **teleop) -> SimpleNamespace:
    return SimpleNamespace(study=SimpleNamespace(seed=0, scenario=scenario), teleop=TeleopConfig(**teleop),
                           operator=operator or OperatorConfig(), assist=AssistConfig())


# An easy case: a steady operator who sees the target as it is and a robot that detects the bites exactly.
STEADY = OperatorConfig(input_noise_mean=0.0, input_noise_sd=0.0, perception_error_m_mean=0.0,
                        perception_error_m_sd=0.0, perception_error_rad_mean=0.0, perception_error_rad_sd=0.0)


def test_same_arguments_give_the_same_log_tick_by_tick() -> None:
    config = _config("teleop_feeding", repetitions_feeding=1, time_limit_s=6.0)
    first = run_teleop_trial(config, 3, "policy")
    second = run_teleop_trial(config, 3, "policy")
    pd.testing.assert_frame_equal(first.log, second.log)
    assert first.metrics == pytest.approx(second.metrics, nan_ok=True)
    other = run_teleop_trial(config, 4, "policy")
    assert not first.log[["x_m", "y_m"]].equals(other.log[["x_m", "y_m"]])


def test_every_method_of_a_participant_faces_the_same_goals() -> None:
    config = _config("teleop_grasping", repetitions_grasping=2, time_limit_s=2.0)
    goals = {name: run_teleop_trial(config, 1, name).log.groupby("repetition")["goal"].first().tolist()
             for name in ("direct", "blend", "policy")}
    assert goals["direct"] == goals["blend"] == goals["policy"]


@pytest.mark.parametrize("scenario", TELEOP_SCENARIOS)
@pytest.mark.parametrize("method", METHODS)
def test_a_short_trial_succeeds_for_an_easy_goal(scenario: str, method: str) -> None:
    config = _config(scenario, STEADY, repetitions_grasping=1, repetitions_feeding=1, time_limit_s=40.0,
                     bite_localisation_error_m=0.0)
    result = run_teleop_trial(config, 2, method)
    assert result.metrics["n_success"] == 1, result.metrics
    assert result.sim_steps == len(result.log)
    log = result.log
    assert {"t_s", "x_m", "rz_rad", "input_0", "mode", "alpha", "confidence", "belief_0",
            "goal_distance_m", "executed_vx", "user_wz", "event"} <= set(log.columns)
    assert all(isinstance(v, (float, int, bool)) for v in result.metrics.values())
