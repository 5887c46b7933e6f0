"""Kinematic arms (the default) against physics-driven ones: the same trials, bounded differences.

The same participants and conditions (seed 0) run once with ``[scene] arm_dynamics =
"dynamic"`` (500 N m joint motors, five physics steps per tick) and once with
``"kinematic"`` (the commanded joint velocities integrated, no physics step). Measured
on 20 trials (participants 0-4 x the four built-in schedulers, seed 0): min distance
moved by at most 4.9e-5 m, human, robot and total durations by at most two ticks
(0.04 s, one trial; 17 of 20 identical), no collided flag changed. The motors track
their commands to ~1e-5 rad, so the arms' paths differ by tens of micrometres, and a
duration moves only where that shifts a threshold crossing (a stamp touch, a tie
start) by a tick. The bounds are about twice the measured worst cases: 1e-4 m and
three ticks; a collided flag may only differ where a trial's min distance lies within
that 1e-4 m of the collision threshold.
"""

from __future__ import annotations

import pytest

from teaming.config import experiment_from_dict
from teaming.episode import run_trial

MIN_DISTANCE_BOUND_M = 1e-4
DURATION_BOUND_TICKS = 3
# Every built-in scheduler; among them the trials that differed most in the measurement above.
TRIALS = [(2, "policy_fast"), (3, "policy_fast"), (4, "policy"), (0, "fixed"), (1, "plan")]


def config(arm_dynamics: str):
    return experiment_from_dict({"study": {"participants": 5, "seed": 0}, "scene": {"arm_dynamics": arm_dynamics}})


@pytest.mark.slow
@pytest.mark.parametrize("participant, condition", TRIALS, ids=[f"{p}-{c}" for p, c in TRIALS])
def test_kinematic_and_dynamic_arms_give_the_same_trial_within_the_bounds(participant, condition):
    dynamic, kinematic = (run_trial(config(mode), participant, condition).metrics
                          for mode in ("dynamic", "kinematic"))
    tick_s = 1.0 / config("kinematic").episode.control_hz
    assert abs(dynamic["min_distance_m"] - kinematic["min_distance_m"]) <= MIN_DISTANCE_BOUND_M
    for name in ("human_duration_s", "robot_duration_s", "total_duration_s"):
        assert abs(dynamic[name] - kinematic[name]) <= DURATION_BOUND_TICKS * tick_s + 1e-9, name
    assert dynamic["completed"] == kinematic["completed"]
    threshold_m = config("kinematic").metrics.collision_threshold_m
    if abs(dynamic["min_distance_m"] - threshold_m) > MIN_DISTANCE_BOUND_M:
        assert dynamic["collided"] == kinematic["collided"]
