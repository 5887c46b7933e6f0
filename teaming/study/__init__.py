"""The study: its design (participants x conditions, counterbalanced), where its trials run,
and the resumable results folder they are written to.

``design`` plans the trials, ``executors`` runs them (in this process, worker
processes or Ray), ``results`` owns the folder's layout and manifest, ``runner``
puts the three together in ``run_study``, and ``replicates`` runs K studies of one
design under one parent folder.
"""

from teaming.study.design import (
    PlannedTrial,
    StudyConfig,
    balanced_latin_square,
    condition_orders,
    counterbalanced_orders,
    plan_trials,
)
from teaming.study.executors import ExecutorUnavailable, TrialFn, TrialOutcome, default_jobs, execute_trial
from teaming.study.results import ResultsFolderError, episode_columns, episodes_table
from teaming.study.runner import StudyOutcome, run_study

__all__ = [
    "ExecutorUnavailable", "PlannedTrial", "ResultsFolderError", "StudyConfig", "StudyOutcome", "TrialFn",
    "TrialOutcome", "balanced_latin_square", "condition_orders", "counterbalanced_orders", "default_jobs",
    "episode_columns", "episodes_table", "execute_trial", "plan_trials", "run_study",
]
