"""``policy_fast``'s way from one stamp to the next: straight on (its own motion) or, with
``return_home_between_stamps`` (the fast safe scheduler), via home as the paper's policy goes."""

from __future__ import annotations

import numpy as np

from scheduler_harness import DT, HOME, Hand, KinematicRobot, observation, task_view
from teaming.schedulers.policy_fast import FastPolicyConfig, FastPolicyScheduler
from teaming.study.scenes import ARMS

FAR_HAND = np.array([1.35, 0.0, 0.9])
"""A hand at rest on the person's side, away from every box."""


def _path_between_stamps(config: FastPolicyConfig, stamped: list[bool]) -> np.ndarray:
    """The tool's path from the first stamp of the two boxes left to the second (the hand far away)."""
    s = FastPolicyScheduler(policy_fast=config)
    s.reset(task_view(), np.random.default_rng(0))
    robot = KinematicRobot()
    robot.stamped[:] = stamped
    path, started = [], False
    for i in range(1, 3000):
        robot.apply(s.act(observation(i * DT, robot, Hand(FAR_HAND))).tool_velocity_mps)
        started = started or int(robot.stamped.sum()) > sum(stamped)
        if started:
            path.append(robot.tool.copy())
        if robot.stamped.all():
            return np.array(path)
    raise AssertionError("the robot did not stamp both boxes")


def _closest_to_home_m(path: np.ndarray) -> float:
    return float(np.min(np.linalg.norm(path - HOME, axis=1)))


def test_by_default_it_goes_straight_on_to_the_next_box():
    for stamped in ([False, True, True, False], [False, False, True, True]):   # 0.90 m and 0.30 m apart
        assert _closest_to_home_m(_path_between_stamps(FastPolicyConfig(), stamped)) > 0.2


def test_with_the_switch_it_goes_home_after_every_stamp():
    config = FastPolicyConfig(return_home_between_stamps=True)
    for stamped in ([False, True, True, False], [False, False, True, True]):
        assert _closest_to_home_m(_path_between_stamps(config, stamped)) < 0.03


def test_the_fast_safe_scheduler_goes_home_between_stamps_and_the_comparison_policy_fast_does_not():
    assert ARMS["safe"].overrides["policy_fast"]["return_home_between_stamps"] is True
    assert "policy_fast" not in ARMS["off"].overrides
    assert FastPolicyScheduler().config.return_home_between_stamps is False
