"""The teleoperation half of the paper: shared-control grasping and feeding.

Paper sections "Shared Control Teleoperation", "Grasping Experiment" and "Feeding
Experiment", built on the inference core (``teaming.inference``) and HERB's arm
(``teaming.sim.robot``). ``run_teleop_trial`` is the trial function.
"""

from teaming.teleop.methods import AssistConfig, available, make, register
from teaming.teleop.metrics import TELEOP_METRIC_NAMES
from teaming.teleop.operator import OperatorConfig, OperatorParams, sample_operator
from teaming.teleop.scene import TeleopConfig
from teaming.teleop.tasks import TASKS, teleop_task
from teaming.teleop.trial import run_teleop_trial

__all__ = [
    "TASKS", "TELEOP_METRIC_NAMES", "AssistConfig", "OperatorConfig", "OperatorParams",
    "TeleopConfig", "available", "make", "register", "run_teleop_trial", "sample_operator", "teleop_task",
]
