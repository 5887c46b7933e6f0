"""Gift-wrap task rules: which boxes are stamped and tied, who works where, when each is done.

Paper, "Human-Robot Teaming Experiment": the robot stamps the top of every box,
the person ties a bow around every box, in any order; the goal restriction set
forbids both working on the same box at once (built here with
``teaming.inference.restriction``). A box counts as stamped when the stamp
tip touches its top: inside the top's footprint and within
``touch_tolerance_m`` of the surface. The robot's work ends when every box is
stamped and the arm is back home (every stamping action in the paper ends
there); the person's with their last tie.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from teaming.inference.restriction import gift_wrap_restriction
from teaming.schema import Range, check_fields, param


_LENGTH = Range(0, math.inf, "m", "a length", open_low=True)


@dataclass(frozen=True)
class TaskConfig:
    """Tolerances of the task rules ([task] section)."""

    touch_tolerance_m: float = param(0.006, _LENGTH)
    """How close to the box top the stamp tip must come to count as a stamp (m)."""
    home_tolerance_m: float = param(0.03, _LENGTH)
    """How close to home the tool must be for the robot's work to be over (m)."""
    working_height_m: float = param(0.12, _LENGTH)
    """A tool this high or lower above a box top, over its footprint, is working on it (m)."""

    def __post_init__(self) -> None:
        check_fields(self)


class GiftWrapTask:
    """Progress of one trial. ``update`` is called once per control tick."""

    def __init__(self, box_top_centres: NDArray[np.float64], box_size_m: tuple[float, float, float],
                 home_tool_position: NDArray[np.float64], config: TaskConfig | None = None):
        self.config = config or TaskConfig()
        self.box_top_centres = np.asarray(box_top_centres, dtype=float)
        n = self.box_top_centres.shape[0]
        # box_size_m is (along y, along x, height): see docs/interfaces.md.
        self.half_footprint_xy = np.array([box_size_m[1] / 2.0, box_size_m[0] / 2.0])
        self.home_tool_position = np.asarray(home_tool_position, dtype=float)
        # the per-tick test as floats: numpy's overhead dwarfs the arithmetic on 4 boxes
        self._tops = [tuple(float(v) for v in top) for top in self.box_top_centres]
        self._half_x, self._half_y = (float(v) for v in self.half_footprint_xy)
        self._home = tuple(float(v) for v in self.home_tool_position)
        self._n_stamped = self._n_tied = 0
        self.restricted = gift_wrap_restriction(n)
        self.stamped = np.zeros(n, dtype=bool)
        self.tied = np.zeros(n, dtype=bool)
        self.stamp_times_s = np.full(n, np.nan)
        self.tie_times_s = np.full(n, np.nan)
        self.robot_done_s: float | None = None
        self.human_done_s: float | None = None

    @property
    def n_boxes(self) -> int:
        """Number of boxes."""
        return int(self.stamped.shape[0])

    @property
    def n_stamped(self) -> int:
        """Boxes stamped so far."""
        return self._n_stamped

    @property
    def n_tied(self) -> int:
        """Boxes tied so far."""
        return self._n_tied

    @property
    def robot_done(self) -> bool:
        """Every box stamped and the arm back home."""
        return self.robot_done_s is not None

    @property
    def human_done(self) -> bool:
        """Every box tied."""
        return self.human_done_s is not None

    @property
    def done(self) -> bool:
        """Both the robot's and the person's work are over."""
        return self.robot_done and self.human_done

    def box_under_tool(self, tool_position: NDArray[np.float64]) -> int | None:
        """The box whose footprint the tool is over, at working height or lower; else None
        (the first such box by index)."""
        x, y, z = (float(v) for v in tool_position)
        height_m = self.config.working_height_m
        for k, (top_x, top_y, top_z) in enumerate(self._tops):
            if abs(x - top_x) <= self._half_x and abs(y - top_y) <= self._half_y and z - top_z <= height_m:
                return k
        return None

    def update(self, t_s: float, tool_position: NDArray[np.float64], tied_now: int | None) -> None:
        """Register a stamp if the tip touches a box top, a tie the person completed, completion."""
        k = self.box_under_tool(tool_position)
        if k is not None and not self.stamped[k]:
            if float(tool_position[2]) - self._tops[k][2] <= self.config.touch_tolerance_m:
                self.stamped[k] = True
                self.stamp_times_s[k] = t_s
                self._n_stamped += 1
        if tied_now is not None:
            if self.tied[tied_now]:
                raise RuntimeError(f"box {tied_now} tied twice at t = {t_s:.2f} s")
            self.tied[tied_now] = True
            self.tie_times_s[tied_now] = t_s
            self._n_tied += 1
        n = len(self._tops)
        if self.human_done_s is None and self._n_tied == n:
            self.human_done_s = t_s
        if self.robot_done_s is None and self._n_stamped == n:
            if math.dist(tool_position, self._home) <= self.config.home_tolerance_m:
                self.robot_done_s = t_s
