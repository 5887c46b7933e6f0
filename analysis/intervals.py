"""Who works on which box, and when, from a per-tick log: runs, intervals, completion events.

Pure functions of the log's columns (docs/interfaces.md): the robot's goal box, the
person's tying box, goal box and activity, and the tied / stamped counts.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray


@dataclass(frozen=True)
class Interval:
    """A stretch of time during which ``who`` works on, or heads for, box ``box``.

    ``kind``: "robot" (the robot's goal box), "tying", "waiting" or "heading"
    (the person's); ``start_s`` / ``end_s`` in trial time, seconds.
    """

    box: int
    kind: str
    start_s: float
    end_s: float


def runs(values: NDArray[Any]) -> list[tuple[Any, int, int]]:
    """Maximal runs of equal values as ``(value, first_index, stop_index)``, NaN runs skipped.

    ``values``: (n_ticks,); ``stop_index`` is one past the run's last tick.
    """
    values = np.asarray(values)
    if values.size == 0:
        return []
    if values.dtype.kind == "f":
        missing = np.isnan(values)
        same = (values[1:] == values[:-1]) | (missing[1:] & missing[:-1])
    else:
        missing = np.zeros(values.shape, dtype=bool)
        same = values[1:] == values[:-1]
    starts = np.r_[0, np.flatnonzero(~same) + 1]
    stops = np.r_[starts[1:], values.size]
    return [(values[s], int(s), int(e)) for s, e in zip(starts, stops) if not missing[s]]


def tick_spans(flags: NDArray[np.bool_], t_s: NDArray[np.float64], dt_s: float) -> list[tuple[float, float]]:
    """The runs of True in ``flags`` as ``(start_s, end_s)``; tick i covers ``[t_s[i] - dt_s, t_s[i]]``.

    ``flags`` and ``t_s``: (n_ticks,).
    """
    flags = np.asarray(flags, dtype=bool)
    return [(float(t_s[s] - dt_s), float(t_s[e - 1])) for value, s, e in runs(flags) if value]


def _person_kind(activity: NDArray[Any]) -> NDArray[Any]:
    kind = np.full(activity.shape, "heading", dtype=object)
    kind[activity == "tie"] = "tying"
    kind[activity == "wait"] = "waiting"
    return kind


def work_intervals(log: pd.DataFrame, dt_s: float) -> list[Interval]:
    """Who works on which box, as intervals: the robot from ``robot_goal_box``; the person
    from ``human_tying_box`` (tying) and ``human_goal_box`` (waiting / heading otherwise).

    ``dt_s``: the control period, s. Sorted by start time, then box.
    """
    t_s = log["t_s"].to_numpy(dtype=float)
    intervals = []
    robot = log["robot_goal_box"].to_numpy(dtype=float)
    for box, s, e in runs(robot):
        intervals.append(Interval(int(box), "robot", float(t_s[s] - dt_s), float(t_s[e - 1])))
    tying = log["human_tying_box"].to_numpy(dtype=float)
    goal = log["human_goal_box"].to_numpy(dtype=float)
    person_box = np.where(np.isfinite(tying), tying, goal)
    kind = np.where(np.isfinite(tying), "tying", _person_kind(log["human_activity"].to_numpy()))
    # A run is one box with one kind of work: encode the pair as one number per tick.
    kind_code = {"tying": 0, "waiting": 1, "heading": 2}
    code = person_box * 3 + np.array([kind_code[k] for k in kind], dtype=float)
    for value, s, e in runs(code):
        box, k = divmod(int(value), 3)
        intervals.append(Interval(box, ("tying", "waiting", "heading")[k], float(t_s[s] - dt_s), float(t_s[e - 1])))
    return sorted(intervals, key=lambda i: (i.start_s, i.box, i.kind))


def completion_events(log: pd.DataFrame, count_column: str, box_column: str) -> list[tuple[float, int | None]]:
    """``(t_s, box)`` at each tick where ``count_column`` (n_tied / n_stamped) goes up.

    ``box`` is that tick's ``box_column`` (the box being tied / the robot's goal),
    or the previous tick's when that one is empty, None if both are.
    """
    count = log[count_column].to_numpy(dtype=float)
    boxes = log[box_column].to_numpy(dtype=float)
    t_s = log["t_s"].to_numpy(dtype=float)
    events = []
    previous = np.r_[0.0, count[:-1]]
    for i in np.flatnonzero(count > previous):
        for j in (i, i - 1):
            if j >= 0 and np.isfinite(boxes[j]):
                events.append((float(t_s[i]), int(boxes[j])))
                break
        else:
            events.append((float(t_s[i]), None))
    return events


def belief_columns(log: pd.DataFrame) -> list[str]:
    """``belief_0 .. belief_{n-1}`` in box order."""
    cols = [c for c in log.columns if c.startswith("belief_") and c[len("belief_"):].isdigit()]
    return sorted(cols, key=lambda c: int(c[len("belief_"):]))


def n_boxes_of(log: pd.DataFrame) -> int:
    """The number of boxes: the belief columns, else one more than the highest box seen."""
    n = len(belief_columns(log))
    seen = pd.concat([log[c] for c in ("robot_goal_box", "human_goal_box", "human_tying_box")]).dropna()
    return max(n, int(seen.max()) + 1 if len(seen) else 0, 1)
