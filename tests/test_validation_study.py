"""A reduced paper study (6 participants, the three methods) as a smoke test: every trial runs to
the end and every metric is a number in its physical range. It asserts no outcome (which method
collides less, which is faster): outcomes are findings, judged over replicated studies, never
specifications a test could push the model toward."""

from __future__ import annotations

import math

import pytest

from teaming.config import load_experiment
from teaming.study import default_jobs, run_study

PARTICIPANTS = 6
SEED = 0


@pytest.fixture(scope="module")
def reduced_study(tmp_path_factory):
    config = load_experiment(None, {"study": {"participants": PARTICIPANTS, "seed": SEED}})
    outcome = run_study(config, out_dir=tmp_path_factory.mktemp("study") / "out", jobs=min(2, default_jobs()))
    assert outcome.ok, outcome.errors
    return config, outcome.episodes


@pytest.mark.slow
def test_every_trial_of_the_reduced_study_completes(reduced_study):
    config, episodes = reduced_study
    assert len(episodes) == len(config.study.conditions) * PARTICIPANTS
    assert episodes.completed.all() and (episodes.end_reason == "completed").all()


@pytest.mark.slow
def test_every_metric_is_a_number_in_its_range(reduced_study):
    config, episodes = reduced_study
    limit_s = config.episode.time_limit_s
    for column in ("robot_duration_s", "human_duration_s", "total_duration_s"):
        assert episodes[column].between(0, limit_s).all(), column
    assert (episodes.idle_s >= 0).all() and (episodes.idle_s <= episodes.total_duration_s).all()
    assert episodes.collision_pct.between(0, 100).all()
    assert episodes.min_distance_m.map(math.isfinite).all() and (episodes.min_distance_m > -0.05).all()
    assert (episodes.collided == (episodes.min_distance_m < config.metrics.collision_threshold_m)).all()
