"""Skipped exact queries can never change a threshold metric; static links placed once change nothing.

Over random poses of the gift-wrap scene (hypothesis, derandomised): the
bounding-sphere answer of a skipped query is at most the exact distance and
exceeds the margin, an exact answer is the exact distance to the bit, and so
every "distance under a threshold <= margin" decision is the same. Then the
same on a whole (short) trial's log.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from teaming.config import ExperimentConfig
from teaming.episode import build_trial, make_condition_scheduler, run_episode
from teaming.sim.link_placement import fixed_to_base_links
from teaming.sim.proximity import EXACT_WITHIN_M, Proximity
from teaming.sim.world import SceneConfig, World

HYPOTHESIS = settings(max_examples=40, derandomize=True, deadline=None)
THRESHOLDS_M = (0.0, 0.05, 0.08, 0.15, EXACT_WITHIN_M)
"""Thresholds at or below the margin, the metrics' 8 cm among them."""
FCL_SLACK_M = 1e-9
"""What the bound may exceed fcl's exact distance by: fcl's closed forms and GJK round off."""


@pytest.fixture(scope="module")
def lab():
    with World(SceneConfig(), control_hz=50.0) as world:
        exact = Proximity.from_world(world, exact_within_m=math.inf)
        bounded = Proximity.from_world(world)
        plain = Proximity(world.client, world.human.body_id, list(world.human.hand_link_indices),
                          world.robot.body_id, list(world.robot.end_effector_link_indices),
                          exact_within_m=math.inf)  # no static links
        yield world, exact, bounded, plain
        world.robot.reset_to_home()


def pose(world, seed: int) -> None:
    """Random arm joints within limits and a random hand target over the table or beyond."""
    rng = np.random.default_rng(seed)
    for arm in (world.robot.right, world.robot.left):
        arm.reset_joints(rng.uniform(arm.lower_limits_rad, arm.upper_limits_rad))
    centre = world.box_top_centres[rng.integers(len(world.box_top_centres))]
    world.human.set_hand_position(centre + rng.uniform([-0.2, -0.4, -0.05], [0.4, 0.4, 0.5]))


@HYPOTHESIS
@given(seed=st.integers(0, 2**32 - 1))
def test_a_skipped_query_is_a_lower_bound_above_the_margin(lab, seed: int) -> None:
    world, exact, bounded, _ = lab
    pose(world, seed)
    for proximity in (exact, bounded):
        proximity.update()
    for query in ("hand_to_end_effectors", "min_clearance"):
        true, answer = getattr(exact, query)(), getattr(bounded, query)()
        assert not true.is_bound
        if answer.is_bound:
            assert answer.distance_m > bounded.exact_within_m
            assert answer.distance_m <= true.distance_m + FCL_SLACK_M
        else:
            assert answer.distance_m == true.distance_m
        for threshold_m in THRESHOLDS_M:
            assert (answer.distance_m < threshold_m) == (true.distance_m < threshold_m)


def test_far_apart_the_queries_skip_fcl(lab) -> None:
    """Arms at home, hand at rest: a bound, with its points on the two closest spheres."""
    world, _, bounded, _ = lab
    world.robot.reset_to_home()
    world.human.set_hand_position(world.human.rest_hand_position + np.array([0.3, 0.0, 0.0]))
    bounded.update()
    answer = bounded.hand_to_end_effectors()
    assert answer.is_bound and answer.distance_m > EXACT_WITHIN_M
    assert np.linalg.norm(answer.robot_point - answer.human_point) == pytest.approx(answer.distance_m)


@HYPOTHESIS
@given(seed=st.integers(0, 2**32 - 1))
def test_static_links_placed_once_give_the_same_distances(lab, seed: int) -> None:
    world, exact, _, plain = lab
    pose(world, seed)
    for proximity in (exact, plain):
        proximity.update()
    for query in ("hand_to_end_effectors", "min_clearance"):
        a, b = getattr(exact, query)(), getattr(plain, query)()
        assert (a.distance_m, a.human_link, a.robot_link) == (b.distance_m, b.human_link, b.robot_link)
        np.testing.assert_array_equal(a.robot_point, b.robot_point)


def test_herbs_static_links_are_its_base_and_the_arm_mounts(lab) -> None:
    world = lab[0]
    names = {index: name for name, index in world.robot.link_indices.items()}
    static = fixed_to_base_links(world.client, world.robot.body_id)
    assert {names[k] for k in static} >= {"herb_base", "right_wam_base", "left_wam_base"}
    assert not any("link" in names[k] or "finger" in names[k] for k in static)


def test_a_negative_margin_is_refused(lab) -> None:
    world = lab[0]
    with pytest.raises(ValueError, match="exact_within_m = -0.1"):
        Proximity.from_world(world, exact_within_m=-0.1)


def test_a_trials_log_differs_from_the_exact_one_only_on_bound_ticks() -> None:
    """A short policy trial with and without the margin: every other column identical, and on bound
    ticks the logged distance is at most the exact one and over the margin."""
    config = ExperimentConfig()
    logs = []
    for margin in (None, math.inf):
        parts = build_trial(config, 0, "policy")
        try:
            if margin is not None:
                parts.trial.proximity = Proximity.from_world(parts.world, exact_within_m=margin)
            parts.trial.max_ticks = 1000  # 20 s: far apart for 15 s, then close
            logs.append(run_episode(parts.trial, make_condition_scheduler(config, "policy"),
                                    parts.scheduler_rng).log)
        finally:
            parts.world.close()
    bounded, exact = logs
    assert not exact["distance_is_bound"].any() and not exact["clearance_is_bound"].any()
    for column, flag in (("distance_m", "distance_is_bound"), ("clearance_m", "clearance_is_bound")):
        skipped = bounded[flag].to_numpy()
        assert skipped.any() and not skipped.all()
        np.testing.assert_array_equal(bounded[column][~skipped], exact[column][~skipped])
        assert (bounded[column][skipped] > EXACT_WITHIN_M).all()
        assert (bounded[column][skipped] <= exact[column][skipped] + FCL_SLACK_M).all()
    others = [c for c in exact.columns if c not in ("distance_m", "clearance_m", "distance_is_bound",
                                                     "clearance_is_bound")]
    assert bounded[others].equals(exact[others])
