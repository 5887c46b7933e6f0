"""Routing a person's reach around the robot's hand: bend the path, and look again on the way.

A ``ReachRouter`` holds the robot hand points the person saw this tick. ``route``
enlarges a planned reach's bow until the path keeps ``reach_clearance_m`` from
every point (surface to surface, or centre to centre where the person's
``reach_clearance_is_gap`` is false); ``look`` re-checks the rest of a reach every
``REACH_LOOK_PERIOD_S`` and re-plans it if the robot's hand has come into its way.
Geometry only: no random draws, no choices. docs/participant.md, "Reaching".
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from teaming.human.perception import GAP_OFFSET_M
from teaming.human.reach import ReachPath, bump

TOWARD_PERSON = np.array([1.0, 0.0, 0.0])
"""The person sits at +x, facing -x (docs/interfaces.md): the way a hand pulls back."""
TOWARD_PERSON.setflags(write=False)

# How often a reaching person looks again at the robot's hand to bend the rest of the
# reach around it (online visual guidance of a reach, ~100 ms loops) [prior].
REACH_LOOK_PERIOD_S = 0.1
# Routing around the robot bends a reach by at most this fraction of its length, or
# MAX_BOW_M if that is longer [prior].
MAX_BOW_FRACTION = 0.5
MAX_BOW_M = 0.15
# A reach is bent again only with this much of it left (the last part runs as planned),
# and only for a clearance short by more than the tolerance [prior].
REACH_REPLAN_MIN_S = 0.35
REACH_REPLAN_TOLERANCE_M = 0.01
# A waiting hand that keeps a gap to the robot's hand steps back at most this far toward the
# person (about the reach from the boxes to the rest pose) [prior].
MAX_WAIT_STEP_M = 0.3


def _offsets_and_distances(points: NDArray, others: NDArray) -> tuple[NDArray, NDArray]:
    """``(offsets (n, m, 3), distances (n, m))`` from each of ``others`` (m, 3) to each of ``points`` (n, 3)."""
    offsets = points[:, None, :] - others[None, :, :]
    return offsets, np.sqrt((offsets * offsets).sum(axis=2))


class ReachRouter:
    """Bends one person's reaches to pass ``clearance_m`` (m; 0: off) from the robot's hand:
    a gap between the hands' surfaces (``gap``, the default), else centre to centre."""

    def __init__(self, clearance_m: float, *, gap: bool = True) -> None:
        self.clearance_m = clearance_m
        self.offset_m = GAP_OFFSET_M if gap else 0.0
        """Added to ``clearance_m`` to compare it with centre distances (``GAP_OFFSET_M`` or 0)."""
        self.points = np.empty((0, 3))
        """(m, 3) m: the robot hand points seen this tick."""
        self.next_look_s = 0.0
        """When a reach next checks its remaining path against the robot (``look``)."""

    def see(self, points: NDArray) -> None:
        """The robot hand points ``points`` (m, 3) m the person sees this tick."""
        self.points = points

    def _needed_m(self, end: NDArray) -> NDArray:
        """(m,) m: the centre distance a path ending at ``end`` keeps from each robot hand point:
        ``clearance_m`` (plus the gap offset), or, for a point nearer ``end`` than that, the end's own
        distance from it, along the whole path: a path whose end stays cannot keep more than that to
        its end. Asking the full clearance there made every look bend a reach to a box beside the
        robot's hand by the most it may, the hand's speed carried into the next bend, until the hand
        flew out past the person and back at up to 20 m/s (the safety evaluation's 8 touching boxes:
        docs/calibration.md); easing the cap only near the end (the end's distance plus the way still
        to go) still asked more than a bounded bend gives, and the hand still flew (to 3.3 m/s in the
        test). The start needs no cap: a hand leaving a point near it gains distance as it goes."""
        return np.minimum(self.clearance_m + self.offset_m, _offsets_and_distances(end[None, :], self.points)[1][0])

    def route(self, path: ReachPath, t_s: float) -> ReachPath:
        """``path`` bent (its bow enlarged) to pass ``clearance_m`` from every robot hand point
        seen now, or as far as its fixed end allows from a point nearer the end (:meth:`_needed_m`);
        the end points stay, so a hand at the target is not avoided here."""
        if not len(self.points) or self.clearance_m <= 0:
            return path
        taus = np.linspace(0.05, 0.95, 19)
        full_m = self.clearance_m + self.offset_m
        needed = self._needed_m(path.end)
        for _ in range(4):
            points = np.array([path.position(t_s + tau * path.duration_s) for tau in taus])
            offsets, distances = _offsets_and_distances(points, self.points)
            # the pair short by most; where nothing is capped (needed = full_m, the difference exactly
            # 0.0) this is the nearest pair itself, as before the cap
            i, j = np.unravel_index(np.argmin(distances + (full_m - needed)[None, :]), distances.shape)
            shortfall = needed[j] - distances[i, j]
            if shortfall <= 1e-4:
                return path
            away = offsets[i, j] / distances[i, j] if distances[i, j] > 1e-6 else TOWARD_PERSON
            extra = away * (shortfall / max(bump(float(taus[i]))[0], 0.25))
            bow = extra if path.bow is None else path.bow + extra
            start, velocity, acceleration = path.state(t_s)
            # A person bends a reach, not loops it: the bow stays within half the reach (or
            # MAX_BOW_M, whichever is longer: a short move still clears a hand beside it).
            limit = max(MAX_BOW_FRACTION * float(np.linalg.norm(path.end - start)), MAX_BOW_M)
            size = float(np.linalg.norm(bow))
            if size > limit:
                bow = bow * (limit / size)
            path = ReachPath(t_s, start, velocity, acceleration, path.end, path.duration_s, bow)
        return path

    def clear_of(self, point: NDArray, max_step_m: float = MAX_WAIT_STEP_M) -> NDArray:
        """``point`` (3,) m moved toward the person (+x) just far enough to keep ``clearance_m`` from
        every robot hand point seen now (at most ``max_step_m``): where a waiting hand keeps its gap
        (``wait_at = "gap"``); ``point`` itself (a copy) when it is clear or the clearance is off."""
        point = np.array(point, dtype=float)
        if not len(self.points) or self.clearance_m <= 0:
            return point
        needed_m = self.clearance_m + self.offset_m
        step_m = 0.0
        for _ in range(3):  # stepping back from one point can bring another (rarely) into range
            offsets = point + step_m * TOWARD_PERSON - self.points
            along = offsets @ TOWARD_PERSON
            discriminant = along * along - (offsets * offsets).sum(axis=1) + needed_m * needed_m
            # |offset + s e| = needed at s = -along + sqrt(discriminant): the step that clears each point
            steps = np.where(discriminant > 0, -along + np.sqrt(np.maximum(discriminant, 0.0)), 0.0)
            extra = float(steps.max())
            if extra <= 1e-6:
                break
            step_m = min(step_m + extra, max_step_m)
        return point + step_m * TOWARD_PERSON

    def look(self, path: ReachPath, t_s: float) -> ReachPath:
        """During a reach, every ``REACH_LOOK_PERIOD_S`` while at least ``REACH_REPLAN_MIN_S`` of
        it is left: if the robot's hand has come within ``clearance_m`` of the rest of the
        path, that rest re-planned (same end, same arrival time) from the hand's current
        state and routed around the hand; else ``path`` itself."""
        self.next_look_s = t_s + REACH_LOOK_PERIOD_S
        remaining_s = path.end_s - t_s
        if remaining_s < REACH_REPLAN_MIN_S or not len(self.points) or self.clearance_m <= 0:
            return path
        ahead = np.array([path.position(t_s + tau * remaining_s) for tau in np.linspace(0.1, 1.0, 10)])
        needed_m = self._needed_m(path.end) - REACH_REPLAN_TOLERANCE_M
        if (_offsets_and_distances(ahead, self.points)[1] >= needed_m).all():
            return path
        start, velocity, acceleration = path.state(t_s)
        return self.route(ReachPath(t_s, start, velocity, acceleration, path.end, remaining_s), t_s)
