"""The simulated participant: the mind, what it sees of the robot, its reaches, and who it is.

- ``protocol``: the contract with the episode (``ParticipantView`` in, ``HumanDecision``
  out, ``ParticipantLike``: anything with ``decide``) and the ``ACTIVITIES``;
- ``participant``: ``Participant``, the study's model of a person (choose, reach, tie,
  wait, switch, pull back);
- ``perception``: whether the robot is at a box, heading into one, closing in on the hand;
- ``routing``: bending a reach around the robot's hand;
- ``reach``: minimum-jerk hand paths and the tying loops;
- ``population`` and ``spread``: one person's traits and how they vary across people;
- ``solo``: a person alone with a scripted robot, no physics (calibration and tests).

Pure numpy (scipy for the spreads' quantiles); nothing here touches PyBullet. The
model and its sources: docs/participant.md.
"""

from teaming.human.participant import Participant
from teaming.human.perception import GAP_OFFSET_M
from teaming.human.population import (
    HABITS,
    POPULATIONS,
    ParticipantParams,
    Population,
    PopulationConfig,
    population_config,
)
from teaming.human.protocol import ACTIVITIES, HumanDecision, ParticipantLike, ParticipantView
from teaming.human.spread import Spread

__all__ = [
    "ACTIVITIES", "GAP_OFFSET_M", "HABITS", "POPULATIONS", "HumanDecision", "Participant",
    "ParticipantLike", "ParticipantParams", "ParticipantView", "Population", "PopulationConfig",
    "Spread", "population_config",
]
