"""The participant's contract with the episode: what a person sees each tick and what they answer.

The episode (``teaming.episode.Trial``) talks to any object that has ``decide``
(``ParticipantLike``); ``teaming.human.Participant`` is the study's model of a
person, and a test or a user may put another in its place (an intruder who
switches onto the robot's box, a replayed human recording). Pure data, no numpy
beyond array fields.

Each 50 Hz control tick, the episode:

1. moves the kinematic body to last tick's ``HumanDecision.hand_target`` and
   steps the world;
2. builds a ``ParticipantView`` of the true world (where the hand really is,
   the robot's tools and hand points, which boxes are tied and stamped) and
   calls ``decide(view)`` once, before the scheduler acts;
3. reads back the ``HumanDecision``: ``hand_target`` (where the body goes next
   tick), ``tied_now`` (a finished bow, handed to the task), ``activity``,
   ``goal_box`` and ``tying_box`` (logged per tick).

The person sits at +x, facing -x, so +x is "toward the person" and their left is
-y (docs/interfaces.md). ``decide`` must return a decision every tick, also
after the person is done (activity "done", hand at rest).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

ACTIVITIES: tuple[str, ...] = ("rest", "hesitate", "reach", "tie", "wait", "retreat", "done")
"""Every value ``HumanDecision.activity`` takes.

- ``rest``: before the first choice (reaction time after the start);
- ``hesitate``: the short pause, hand settling, between finishing a bow and choosing the next box;
- ``reach``: moving to a box's tying point;
- ``tie``: at the box, tying (small loops); the box's tie progresses on these ticks only;
- ``wait``: hand stopping or still, a tie not progressing: waiting short of a box the
  robot is at or heading into, or a tie paused while a robot tool is at the box;
- ``retreat``: pulling the hand back toward the person from an approaching robot tool;
- ``done``: every box tied; the hand returns to rest (stays ``done`` for ever).
"""


@dataclass(frozen=True)
class ParticipantView:
    """What the participant perceives on one tick: the true world and the task state.

    ``hand_position`` (3,) m; ``robot_tool_positions`` / ``robot_tool_velocities``
    (n_arms, 3) m and m/s (stamp tip of the right arm, palm of the left);
    ``box_top_centres`` (n_boxes, 3) m; ``tied`` / ``stamped`` (n_boxes,) bool.
    ``robot_hand_points`` (n_arms, k, 3) m: points along each robot hand (for the stamp
    hand: tip, grip, knuckles, tool plate) that the person keeps their hand clear of, as
    one sees the whole hand and not its control point; None stands for the tool
    positions alone. The study's model reacts to the arms' motion, not to the robot's
    bookkeeping: it reads neither ``stamped`` nor ``robot_done`` (they are there for
    other participant models).
    """

    t_s: float
    dt_s: float
    hand_position: NDArray[np.float64]
    robot_tool_positions: NDArray[np.float64]
    robot_tool_velocities: NDArray[np.float64]
    box_top_centres: NDArray[np.float64]
    tied: NDArray[np.bool_]
    stamped: NDArray[np.bool_]
    robot_done: bool
    robot_hand_points: NDArray[np.float64] | None = None


@dataclass(frozen=True)
class HumanDecision:
    """The participant's choice on one tick.

    ``hand_target`` (3,) m: where the hand is at the next tick (``t_s + dt_s``);
    ``activity``: one of ``ACTIVITIES``; ``goal_box``: the box the person is heading
    for, waiting for or working on (None while choosing, resting or done);
    ``tying_box``: the box whose tie progressed this tick (set iff activity is
    "tie"); ``tied_now``: the box whose tie completed this tick (once per box; that
    tick reports "tie").
    """

    hand_target: NDArray[np.float64]
    activity: str
    goal_box: int | None
    tying_box: int | None
    tied_now: int | None


@runtime_checkable
class ParticipantLike(Protocol):
    """Anything the episode can run as the person: one ``decide`` per control tick.

    ``decide(view)`` is called once per tick, in tick order, with ``view.t_s``
    increasing by ``view.dt_s``; it returns where the hand goes next and what the
    person is doing (see the module docstring for what the episode does with it).
    A participant owns its own random stream and state; the episode never reads
    anything else of it.
    """

    def decide(self, view: ParticipantView) -> HumanDecision:
        """The person's ``HumanDecision`` for the tick ``view`` describes."""
        ...
