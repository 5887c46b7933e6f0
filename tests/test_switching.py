"""A participant who switches to the box the robot is about to stamp.

The failure that separates the methods (paper, "Human-Robot Teaming
Experiment"): predict-then-act commits and stops watching, so a person who
moves onto its box meets the stamp; the policy keeps predicting and yields.
The intruder below waits at rest until the robot descends over a box, then
reaches for that box and stays there, tying.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from teaming.config import ExperimentConfig
from teaming.episode import EpisodeConfig, build_trial, make_condition_scheduler, run_episode
from teaming.human import HumanDecision, Participant, ParticipantLike
from teaming.human.reach import minimum_jerk_position

TIE_OFFSET = np.array([0.04, 0.0, 0.03])
REACH_S = 0.9


class Intruder:
    """Goes to a decoy box and ties there, until the robot heads for another box; then
    reaches for that box (the robot's) and ties there.

    "Heading for box B": the stamp tip within ``HEADING_RADIUS_M`` of B horizontally,
    still at transit height, and closing in on it. Before the switch the person is
    still at the decoy, so ``plan`` has the confidence it needs to commit.
    """

    HEADING_RADIUS_M = 0.25

    def __init__(self, box_top_centres, rest_hand_position, decoy: int = 3):
        self.boxes = np.asarray(box_top_centres)
        self.decoy = decoy
        self.target_box: int | None = None
        self.start_s = 0.0
        self.start = np.asarray(rest_hand_position, dtype=float)
        self.goal = self.boxes[decoy] + TIE_OFFSET

    def _heading_for(self, view) -> int | None:
        tool, velocity = view.robot_tool_positions[0], view.robot_tool_velocities[0]
        offset = self.boxes[:, :2] - tool[:2]
        horizontal = np.linalg.norm(offset, axis=1)
        closing = (offset @ velocity[:2]) / np.maximum(horizontal, 1e-9)
        high = tool[2] - self.boxes[:, 2] > 0.15
        for k in np.argsort(horizontal):
            if k != self.decoy and horizontal[k] < self.HEADING_RADIUS_M and high[k] and closing[k] > 0.05:
                return int(k)
        return None

    def decide(self, view) -> HumanDecision:
        if self.target_box is None:
            k = self._heading_for(view)
            if k is not None:
                self.target_box, self.start_s = k, view.t_s
                self.start = np.asarray(view.hand_position, dtype=float)
                self.goal = self.boxes[k] + TIE_OFFSET
        box = self.decoy if self.target_box is None else self.target_box
        elapsed = view.t_s + view.dt_s - self.start_s
        hand = minimum_jerk_position(self.start, self.goal, REACH_S, elapsed)
        activity = "reach" if elapsed < REACH_S else "tie"
        return HumanDecision(np.asarray(hand, float), activity, box,
                             box if activity == "tie" else None, None)


def intruded_trial(condition: str, participant: int = 0):
    config = dataclasses.replace(ExperimentConfig(), episode=EpisodeConfig(time_limit_s=30.0))
    parts = build_trial(config, participant, condition)
    intruder = Intruder(parts.world.box_top_centres, parts.world.human.rest_hand_position)
    parts.trial.participant = intruder
    try:
        result = run_episode(parts.trial, make_condition_scheduler(config, condition), parts.scheduler_rng)
    finally:
        parts.world.close()
    return intruder, result


@pytest.mark.parametrize("condition", ["fixed", "plan"])
def test_blind_methods_meet_the_person_who_switches_onto_their_box(condition):
    intruder, result = intruded_trial(condition)
    assert intruder.target_box is not None
    assert result.metrics["min_distance_m"] < 0.08


@pytest.mark.parametrize("condition", ["policy", "policy_fast"])
def test_the_policy_yields_to_the_person_who_switches_onto_its_box(condition):
    intruder, result = intruded_trial(condition)
    assert intruder.target_box is not None, "the robot never descended over a box"
    assert result.metrics["min_distance_m"] >= 0.08


def test_the_intruder_and_the_study_participant_both_meet_the_participant_protocol():
    # The episode needs only decide(view); a stand-in that lacks it is not a participant.
    config = ExperimentConfig()
    parts = build_trial(config, 0, "fixed")
    try:
        intruder = Intruder(parts.world.box_top_centres, parts.world.human.rest_hand_position)
        assert isinstance(parts.trial.participant, Participant)
        assert isinstance(parts.trial.participant, ParticipantLike)
        assert isinstance(intruder, ParticipantLike)
        assert not isinstance(object(), ParticipantLike)
    finally:
        parts.world.close()
