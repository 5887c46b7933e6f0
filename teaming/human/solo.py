"""A participant with a scripted robot, no physics: the tick loop used to calibrate and test the model.

The episode (``teaming.episode``) is the real loop; this one drives a
``Participant`` alone at the 50 Hz control tick, with the robot's tools following
a script (parked, or a piecewise-linear path), the hand exactly at each
``hand_target``, and the participant's own ties as the task state. It answers
"how does this person behave when nothing else gets in the way" in pure numpy.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from teaming.human.participant import Participant
from teaming.human.protocol import ParticipantView

RobotScript = Callable[[float], tuple[NDArray[np.float64], NDArray[np.float64]]]
"""``t_s -> (tool positions (n_arms, 3) m, tool velocities (n_arms, 3) m/s)``."""

HERB_HOME_TOOLS = np.array([[0.585, -0.44, 1.31], [0.585, 0.44, 1.31]])
"""Both of HERB's palms at the "home" configuration (FACTS.md), far above and behind the boxes."""


def parked(positions: ArrayLike = HERB_HOME_TOOLS) -> RobotScript:
    """A robot whose tools stay at ``positions`` ((n_arms, 3) m) with zero velocity."""
    where = np.array(positions, dtype=float).reshape(-1, 3)
    still = np.zeros_like(where)
    return lambda t_s: (where, still)


def piecewise_linear(times_s: ArrayLike, positions: ArrayLike,
                     others: ArrayLike = HERB_HOME_TOOLS[1:]) -> RobotScript:
    """A first tool moving linearly between ``positions`` ((k, 3) m) at ``times_s`` ((k,) s,
    increasing), still before the first and after the last; ``others`` ((m, 3) m) stay parked."""
    times = np.asarray(times_s, dtype=float)
    points = np.asarray(positions, dtype=float).reshape(-1, 3)
    rest = np.asarray(others, dtype=float).reshape(-1, 3)
    if len(times) != len(points) or np.any(np.diff(times) <= 0):
        raise ValueError("piecewise_linear: expected one position per time and increasing times")

    def script(t_s: float) -> tuple[NDArray, NDArray]:
        i = int(np.searchsorted(times, t_s, side="right")) - 1
        if i < 0 or i >= len(times) - 1:
            where = points[0] if i < 0 else points[-1]
            velocity = np.zeros(3)
        else:
            velocity = (points[i + 1] - points[i]) / (times[i + 1] - times[i])
            where = points[i] + (t_s - times[i]) * velocity
        return np.vstack([where, rest]), np.vstack([velocity, np.zeros_like(rest)])

    return script


@dataclass(frozen=True)
class SoloLog:
    """Per-tick record of a solo run (n ticks).

    ``t_s`` (n,) s, the tick times; ``hand_position`` (n + 1, 3) m, the hand at each
    tick and after the last; ``hand_speed_mps`` (n,) m/s, over each tick;
    ``tool_positions`` (n, n_arms, 3) m; ``activity`` (n,) str; ``goal_box``,
    ``tying_box``, ``tied_now`` (n,) int, -1 for None; ``tie_count`` (n_boxes,) int,
    completed ties per box; ``finish_s``: end time of the tick that completed the
    last tie (nan if not all boxes were tied).
    """

    t_s: NDArray[np.float64]
    hand_position: NDArray[np.float64]
    hand_speed_mps: NDArray[np.float64]
    tool_positions: NDArray[np.float64]
    activity: NDArray[np.str_]
    goal_box: NDArray[np.int64]
    tying_box: NDArray[np.int64]
    tied_now: NDArray[np.int64]
    tie_count: NDArray[np.int64]
    finish_s: float


def run_solo(participant: Participant, robot: RobotScript | None = None, duration_s: float = 90.0,
             dt_s: float = 0.02, stop_when_done: bool = True) -> SoloLog:
    """Run ``participant`` from its rest position for up to ``duration_s`` at ticks of ``dt_s``.

    The robot follows ``robot`` (default: parked at home); ticks start at t = 0.
    With ``stop_when_done`` the run ends on the tick the participant reports "done".
    """
    robot = robot or parked()
    n_boxes = participant.n_boxes
    boxes = participant.box_top_centres
    hand = participant.rest_hand_position.copy()
    tied = np.zeros(n_boxes, dtype=bool)
    stamped = np.zeros(n_boxes, dtype=bool)
    n_max = int(round(duration_s / dt_s))
    t_log, hands, tools_log, activity = [], [hand], [], []
    ints = np.full((n_max, 3), -1, dtype=np.int64)
    tie_count = np.zeros(n_boxes, dtype=np.int64)
    finish_s = float("nan")
    for i in range(n_max):
        t = i * dt_s
        tools, velocities = robot(t)
        view = ParticipantView(t_s=t, dt_s=dt_s, hand_position=hand, robot_tool_positions=tools,
                               robot_tool_velocities=velocities, box_top_centres=boxes,
                               tied=tied.copy(), stamped=stamped, robot_done=False)
        decision = participant.decide(view)
        t_log.append(t)
        tools_log.append(tools)
        activity.append(decision.activity)
        for j, box in enumerate((decision.goal_box, decision.tying_box, decision.tied_now)):
            if box is not None:
                ints[i, j] = box
        if decision.tied_now is not None:
            tied[decision.tied_now] = True
            tie_count[decision.tied_now] += 1
            if tied.all():
                finish_s = t + dt_s
        hand = np.asarray(decision.hand_target, dtype=float)
        hands.append(hand)
        if stop_when_done and decision.activity == "done":
            break
    n = len(t_log)
    hand_positions = np.array(hands)
    return SoloLog(
        t_s=np.array(t_log), hand_position=hand_positions,
        hand_speed_mps=np.linalg.norm(np.diff(hand_positions, axis=0), axis=1) / dt_s,
        tool_positions=np.array(tools_log), activity=np.array(activity),
        goal_box=ints[:n, 0], tying_box=ints[:n, 1], tied_now=ints[:n, 2],
        tie_count=tie_count, finish_s=finish_s)
