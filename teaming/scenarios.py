"""The scenarios a study can run (``[study] scenario``): for each, its trial function,
metric names, the metrics its summary prints and the condition names it accepts.

``gift_wrap`` is the teaming study (``teaming.episode.run_trial``, the schedulers of
``teaming.schedulers``); ``teleop_grasping`` and ``teleop_feeding`` are the paper's
shared-control studies (``teaming.teleop.run_teleop_trial``, the methods of
``teaming.teleop.methods``). The runner, the results folder and ``analysis`` are the
same for all three. Imports are lazy: choosing a scenario loads only its modules.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

SCENARIOS: tuple[str, ...] = ("gift_wrap", "teleop_grasping", "teleop_feeding")
"""Every value ``[study] scenario`` accepts."""


def _check(name: str) -> None:
    if name not in SCENARIOS:
        raise ValueError(f"scenario = {name!r}: expected one of {', '.join(SCENARIOS)}")


def trial_function(name: str) -> Callable[[Any, int, str], Any]:
    """The module-level trial function ``(config, participant, condition) -> TrialResult``."""
    _check(name)
    if name == "gift_wrap":
        from teaming.episode import run_trial

        return run_trial
    from teaming.teleop import run_teleop_trial

    return run_teleop_trial


def metric_names(name: str) -> tuple[str, ...]:
    """Every metric a trial of the scenario returns (the columns of episodes.csv)."""
    _check(name)
    if name == "gift_wrap":
        from teaming.metrics import METRIC_NAMES

        return METRIC_NAMES
    from teaming.teleop import TELEOP_METRIC_NAMES

    return TELEOP_METRIC_NAMES


def summary_metrics(name: str) -> tuple[str, ...]:
    """The metrics ``python -m teaming.run`` prints beside the paper's."""
    _check(name)
    if name == "gift_wrap":
        from teaming.metrics import PAPER_METRICS

        return PAPER_METRICS
    return metric_names(name)


def condition_names(name: str) -> tuple[str, ...]:
    """The registered condition names of the scenario (schedulers or teleop methods)."""
    _check(name)
    if name == "gift_wrap":
        from teaming.schedulers.registry import available

        return tuple(available())
    from teaming.teleop import teleop_conditions

    return tuple(teleop_conditions(name))
