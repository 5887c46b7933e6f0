"""Every experiment file in experiments/ loads, and one short trial of it runs."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from teaming.assets import experiments_dir
from teaming.config import load_experiment
from teaming.episode import run_trial
from teaming.sim.world import substeps_per_tick
from teaming.metrics import METRIC_NAMES
from teaming.human.population import POPULATIONS
from teaming.teleop import run_teleop_trial

EXPERIMENTS = sorted(experiments_dir().glob("*.toml"))
TEAMING = [p for p in EXPERIMENTS if not p.stem.startswith("teleop_")]
TELEOP = [p for p in EXPERIMENTS if p.stem.startswith("teleop_")]
SHORT_S = 1.0


def test_the_bundled_folder_holds_the_required_experiments():
    names = {p.stem for p in EXPERIMENTS}
    assert {"gift_wrap", "gift_wrap_quick", "gift_wrap_six_boxes", "gift_wrap_noisy_tracking",
            "teleop_grasping", "teleop_feeding"} <= names
    for population in POPULATIONS:
        if population != "default":
            assert f"gift_wrap_{population}" in names, f"no experiment for population {population!r}"


@pytest.mark.parametrize("path", TEAMING, ids=lambda p: p.stem)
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


@pytest.mark.parametrize("path", TELEOP, ids=lambda p: p.stem)
def test_a_teleop_experiment_loads_and_a_short_trial_of_it_runs(path: Path):
    from teaming.teleop import TELEOP_METRIC_NAMES

    config = load_experiment(path)
    assert config.study.name == path.stem == config.study.scenario
    short = config.replace(teleop=dataclasses.replace(
        config.teleop, time_limit_s=SHORT_S, repetitions_grasping=1, repetitions_feeding=1))
    result = run_teleop_trial(short, 0, config.study.conditions[-1])
    assert set(TELEOP_METRIC_NAMES) <= set(result.metrics)
    assert 0 < len(result.log) <= round(SHORT_S * config.teleop.control_hz) + 1


def test_the_teleop_studies_are_the_papers():
    grasping = load_experiment(experiments_dir() / "teleop_grasping.toml")
    assert grasping.study.participants == 10 and set(grasping.study.conditions) == {"policy", "blend"}
    feeding = load_experiment(experiments_dir() / "teleop_feeding.toml")
    assert feeding.study.participants == 22
    assert set(feeding.study.conditions) == {"direct", "blend", "policy", "autonomy"}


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
