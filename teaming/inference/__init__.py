"""The paper's mathematics, pure numpy/scipy: costs, prediction, hindsight optimisation.

Javdani et al. 2018, sections "Framework", "Multi-Target MDP", "Shared Control
Teleoperation" and "Human-Robot Teaming". Nothing here imports PyBullet or any
other part of ``teaming``, and nothing does I/O.
"""

from teaming.inference.blend import arbitration, blend, distance_confidence, margin_confidence
from teaming.inference.cost import ROTATION_COST, TRANSLATION_COST, DistanceCost, GoalTargets, soft_min
from teaming.inference.hindsight import expected_value, expected_value_gradient, goal_values, hindsight_action
from teaming.inference.predictor import GoalPredictor
from teaming.inference.restriction import (
    STANDOFF,
    RestrictionSet,
    TeamingAction,
    gift_wrap_restriction,
    robot_values,
    teaming_action,
)

__all__ = [
    "ROTATION_COST",
    "STANDOFF",
    "TRANSLATION_COST",
    "DistanceCost",
    "GoalPredictor",
    "GoalTargets",
    "RestrictionSet",
    "TeamingAction",
    "arbitration",
    "blend",
    "distance_confidence",
    "expected_value",
    "expected_value_gradient",
    "gift_wrap_restriction",
    "goal_values",
    "hindsight_action",
    "margin_confidence",
    "robot_values",
    "soft_min",
    "teaming_action",
]
