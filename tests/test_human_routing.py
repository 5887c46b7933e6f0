"""teaming.human.routing's cap at the reach's end: where no robot hand point is nearer the end than the
clearance, ``route`` and ``look`` are the routing before the cap to the bit (an oracle written out here);
where one is, the path keeps from it no more than the end does, and no look bends it further."""

from __future__ import annotations

import numpy as np
import pytest

from teaming.human.reach import ReachPath, bump
from teaming.human.routing import MAX_BOW_FRACTION, MAX_BOW_M, REACH_LOOK_PERIOD_S, REACH_REPLAN_MIN_S, ReachRouter

TAUS = np.linspace(0.05, 0.95, 19)


def uncapped_route(router: ReachRouter, path: ReachPath, t_s: float) -> ReachPath:
    """The routing before the cap: the full clearance from every point, the nearest pair first."""
    for _ in range(4):
        samples = np.array([path.position(t_s + tau * path.duration_s) for tau in TAUS])
        offsets = samples[:, None, :] - router.points[None, :, :]
        distances = np.sqrt((offsets * offsets).sum(axis=2))
        i, j = np.unravel_index(np.argmin(distances), distances.shape)
        shortfall = router.clearance_m + router.offset_m - distances[i, j]
        if shortfall <= 1e-4:
            return path
        away = offsets[i, j] / distances[i, j]
        extra = away * (shortfall / max(bump(float(TAUS[i]))[0], 0.25))
        bow = extra if path.bow is None else path.bow + extra
        start, velocity, acceleration = path.state(t_s)
        limit = max(MAX_BOW_FRACTION * float(np.linalg.norm(path.end - start)), MAX_BOW_M)
        size = float(np.linalg.norm(bow))
        if size > limit:
            bow = bow * (limit / size)
        path = ReachPath(t_s, start, velocity, acceleration, path.end, path.duration_s, bow)
    return path


def _reach(rng: np.random.Generator) -> ReachPath:
    start = np.array([1.3, 0.2, 0.76]) + rng.normal(0, 0.05, 3)
    end = np.array([0.9, rng.uniform(-0.5, 0.5), 0.85])
    return ReachPath(0.0, start, np.zeros(3), np.zeros(3), end, float(rng.uniform(0.8, 1.6)))


@pytest.mark.parametrize("seed", range(40))
def test_with_every_point_farther_from_the_end_than_the_clearance_routing_is_as_before(seed: int) -> None:
    rng = np.random.default_rng(seed)
    router = ReachRouter(float(rng.uniform(0.05, 0.2)))
    path = _reach(rng)
    full = router.clearance_m + router.offset_m
    points = []
    while len(points) < 4:  # robot hand points about the path's middle, none within the clearance of its end
        p = path.position(rng.uniform(0.2, 0.8) * path.duration_s) + rng.normal(0, 0.12, 3)
        if np.linalg.norm(p - path.end) > full:
            points.append(p)
    router.see(np.array(points))
    routed, expected = router.route(path, 0.0), uncapped_route(router, path, 0.0)
    assert (routed.bow is None) == (expected.bow is None)
    if expected.bow is not None:
        assert np.array_equal(routed.bow, expected.bow)
    for t in (0.3, 0.5):
        looked = router.look(path, t)
        remaining = path.end_s - t
        start, velocity, acceleration = path.state(t)
        rest = ReachPath(t, start, velocity, acceleration, path.end, remaining)
        ahead = np.array([path.position(t + tau * remaining) for tau in np.linspace(0.1, 1.0, 10)])
        far = np.sqrt(((ahead[:, None, :] - router.points[None]) ** 2).sum(axis=2)).min() >= full - 0.01
        if far or remaining < REACH_REPLAN_MIN_S:
            assert looked is path
        else:
            before = uncapped_route(router, rest, t)
            assert (looked.bow is None) == (before.bow is None)
            if before.bow is not None:
                assert np.array_equal(looked.bow, before.bow)


def test_a_point_beside_the_end_is_kept_as_far_as_the_end_is_and_looks_do_not_bend_further() -> None:
    router = ReachRouter(0.12)
    end = np.array([0.9, -0.40, 0.85])
    beside = end + [0.0, -0.16, 0.0]  # the robot's hand on the next box, 0.16 m away: within the clearance
    router.see(beside[None, :])
    path = ReachPath(0.0, np.array([0.95, 0.40, 0.85]), np.zeros(3), np.zeros(3), end, 1.2)
    routed = router.route(path, 0.0)
    samples = np.array([routed.position(tau * 1.2) for tau in TAUS])
    assert np.linalg.norm(samples - beside, axis=1).min() >= 0.16 - 1e-3  # the end's distance, kept
    # a hand following the route and looking every 0.1 s stays at a human speed
    t, positions, motion = 0.0, [], routed
    while t < 1.2:
        if t >= router.next_look_s:
            motion = router.look(motion, t)
        positions.append(motion.position(t))
        t += 0.02
    speeds = np.linalg.norm(np.diff(positions, axis=0), axis=1) / 0.02
    assert speeds.max() < 2.0 and REACH_LOOK_PERIOD_S == 0.1
