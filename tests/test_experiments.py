"""Every experiment file in experiments/ loads, and one short trial of it runs."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from teaming.assets import experiments_dir
from teaming.config import load_experiment
from teaming.episode import run_trial, substeps_per_tick
from teaming.metrics import METRIC_NAMES
from teaming.population import POPULATIONS

EXPERIMENTS = sorted(experiments_dir().glob("*.toml"))
SHORT_S = 1.0


def test_the_bundled_folder_holds_the_required_experiments():
    names = {p.stem for p in EXPERIMENTS}
    assert {"gift_wrap", "gift_wrap_quick", "gift_wrap_six_boxes", "gift_wrap_noisy_tracking"} <= names
    for population in POPULATIONS:
        if population != "default":
            assert f"gift_wrap_{population}" in names, f"no experiment for population {population!r}"


@pytest.mark.parametrize("path", EXPERIMENTS, ids=lambda p: p.stem)
def test_an_experiment_loads_and_a_short_trial_of_it_runs(path: Path):
    config = load_experiment(path)
    assert config.study.name == path.stem
    short = dataclasses.replace(config, episode=dataclasses.replace(config.episode, time_limit_s=SHORT_S))
    condition = config.study.conditions[-1]
    result = run_trial(short, 0, condition)
    assert set(METRIC_NAMES) <= set(result.metrics)
    ticks = round(SHORT_S * config.episode.control_hz)
    assert 0 < len(result.log) <= ticks
    assert result.sim_steps == len(result.log) * substeps_per_tick(config.scene.physics_hz,
                                                                  config.episode.control_hz)
    beliefs = [c for c in result.log.columns if c.startswith("belief_")]
    assert len(beliefs) == config.scene.n_boxes


def test_the_paper_study_is_the_papers():
    config = load_experiment(experiments_dir() / "gift_wrap.toml")
    assert config.study.participants == 26
    assert config.study.conditions == ("fixed", "plan", "policy")
    assert config.study.counterbalance
    assert config.scene.n_boxes == 4 and config.scene.box_spacing_m == 0.30
    assert config.tracker.rate_hz == 30.0
    assert config.metrics.collision_threshold_m == 0.08
    assert config.episode.control_hz == 50.0


@pytest.mark.parametrize("population", [p for p in POPULATIONS if p != "default"])
def test_a_population_experiment_uses_its_population(population):
    config = load_experiment(experiments_dir() / f"gift_wrap_{population}.toml")
    assert config.study.population == population
    assert config.human == POPULATIONS[population]


def test_the_variations_change_what_their_names_say():
    paper = load_experiment(experiments_dir() / "gift_wrap.toml")
    quick = load_experiment(experiments_dir() / "gift_wrap_quick.toml")
    six = load_experiment(experiments_dir() / "gift_wrap_six_boxes.toml")
    noisy = load_experiment(experiments_dir() / "gift_wrap_noisy_tracking.toml")
    assert quick.study.participants == 6
    assert six.scene.n_boxes == 6
    assert noisy.tracker.noise_m > paper.tracker.noise_m
    assert noisy.tracker.dropout_prob > paper.tracker.dropout_prob
    for variation in (quick, six, noisy):
        assert variation.human == paper.human and variation.robot == paper.robot
