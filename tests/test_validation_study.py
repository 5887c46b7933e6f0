"""A reduced paper study (12 participants, the three methods) and the outcomes the methods
are built to produce (issue 9): the policy never comes under the collision threshold,
fixed and plan do, and plan's robot takes longer than fixed's. Slow (about two minutes on
two cores) but run in CI: it is the end-to-end check that the world, the person, the
tracker, the schedulers and the metrics still fit together."""

from __future__ import annotations

import dataclasses

import pytest

from teaming.config import load_experiment
from teaming.study import default_jobs, run_study

PARTICIPANTS = 12
SEED = 0


@pytest.fixture(scope="module")
def reduced_study(tmp_path_factory):
    config = load_experiment(None)
    config = dataclasses.replace(config, study=dataclasses.replace(config.study, participants=PARTICIPANTS,
                                                                    seed=SEED))
    outcome = run_study(config, out_dir=tmp_path_factory.mktemp("study") / "out", jobs=min(2, default_jobs()))
    assert outcome.ok, outcome.errors
    return outcome.episodes


@pytest.mark.slow
def test_every_trial_of_the_reduced_study_completes(reduced_study):
    assert len(reduced_study) == 3 * PARTICIPANTS
    assert reduced_study.completed.all()


@pytest.mark.slow
def test_the_policy_never_comes_under_the_collision_threshold(reduced_study):
    policy = reduced_study[reduced_study.condition == "policy"]
    assert not policy.collided.any(), policy[["participant", "min_distance_m"]].to_string()
    assert (policy.collision_pct == 0).all()


@pytest.mark.slow
def test_fixed_and_plan_have_trials_with_a_collision(reduced_study):
    collided = reduced_study.groupby("condition").collided.sum()
    assert collided["fixed"] > 0 and collided["plan"] > 0
    assert collided["fixed"] >= collided["plan"] >= collided["policy"]


@pytest.mark.slow
def test_plans_robot_takes_longer_than_fixeds(reduced_study):
    robot_s = reduced_study.groupby("condition").robot_duration_s.mean()
    assert robot_s["plan"] > robot_s["fixed"]
