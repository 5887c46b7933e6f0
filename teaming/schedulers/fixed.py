"""The paper's ``fixed`` method: a random order of the boxes, stamped back to back, blind.

Paper, "Human-Robot Teaming Experiment", Implementation: "the system simply
calculated a random ordering of the four boxes, then performed a stamping
action for each box". It never reads the tracker.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from teaming.schedulers.base import Observation, TaskView
from teaming.schedulers.motion import MotionConfig
from teaming.schedulers.registry import register
from teaming.schedulers.sequence import StampingSequence


@register("fixed")
class FixedScheduler(StampingSequence):
    """Stamps the boxes in a random order drawn at reset from the trial's generator."""

    def __init__(self, motion: MotionConfig | None = None, **_: object):
        super().__init__(motion)

    def reset(self, task: TaskView, rng: np.random.Generator) -> None:
        """Draw this trial's order of boxes."""
        super().reset(task, rng)
        self.order = [int(k) for k in rng.permutation(task.n_boxes)]

    def choose_box(self, obs: Observation, unstamped: NDArray[np.bool_]) -> int | None:
        """The first box of the order not yet stamped."""
        for k in self.order:
            if unstamped[k]:
                return k
        return None
