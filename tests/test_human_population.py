"""Participant parameters and populations: validation, the [human] mapping, seeded sampling."""

from __future__ import annotations

import ast
import dataclasses
import inspect
import textwrap
from pathlib import Path

import numpy as np
import pytest

from teaming.human import POPULATIONS, ParticipantParams, Population, PopulationConfig, population_config
from teaming.human.population import HABITS, PARAMETER_NAMES
from teaming.human.spread import Spread, beta, choice, fixed, normal, uniform

DURATIONS = [f.name for f in dataclasses.fields(ParticipantParams) if f.name.endswith("_s")]
PROBABILITIES = [f.name for f in dataclasses.fields(ParticipantParams) if f.name.endswith("_prob")]


# --- ParticipantParams ---------------------------------------------------------------------------


def test_every_parameter_has_a_docstring_with_its_unit_or_source():
    tree = ast.parse(textwrap.dedent(inspect.getsource(ParticipantParams)))
    body = tree.body[0].body
    documented = {}
    for node, after in zip(body, body[1:]):
        if isinstance(node, ast.AnnAssign) and isinstance(after, ast.Expr) \
                and isinstance(after.value, ast.Constant) and isinstance(after.value.value, str):
            documented[node.target.id] = after.value.value
    assert set(documented) == set(PARAMETER_NAMES)


def test_docs_page_names_every_parameter():
    page = (Path(__file__).resolve().parent.parent / "docs" / "participant.md").read_text()
    missing = [name for name in PARAMETER_NAMES if f"`{name}`" not in page]
    assert not missing


@pytest.mark.parametrize("name", DURATIONS)
def test_negative_durations_are_refused_naming_the_field(name):
    with pytest.raises(ValueError, match=rf"^ParticipantParams\.{name} = -1\.0: expected a duration"):
        ParticipantParams(**{name: -1.0})


@pytest.mark.parametrize("name", PROBABILITIES + ["switch_prob"])
@pytest.mark.parametrize("bad", [-0.1, 1.5, float("nan")])
def test_probabilities_outside_0_1_are_refused_naming_the_field(name, bad):
    with pytest.raises(ValueError, match=rf"^ParticipantParams\.{name} = .*: expected a probability in \[0, 1\]"):
        ParticipantParams(**{name: bad})


@pytest.mark.parametrize("name, bad, expected", [
    ("order_habit", "left-to-right", "one of"),
    ("tie_offset_m", (0.04, 0.0), "three finite numbers"),
    ("mind_change_window_fraction", (0.7, 0.2), "0 <= first <= last <= 1"),
    ("tie_motion_frequency_hz", 0.0, "frequency"),
    ("robot_heading_angle_deg", 180.0, "angle"),
    ("retreat_step_m", 0.0, "length > 0 m"),
    ("tie_duration_s", True, "duration"),
    ("tie_duration_s", float("inf"), "duration"),
])
def test_other_bad_values_are_refused(name, bad, expected):
    with pytest.raises(ValueError, match=rf"^ParticipantParams\.{name} = .*expected.*{expected}"):
        ParticipantParams(**{name: bad})


def test_boundary_values_are_accepted():
    ParticipantParams(switch_prob=0.0, mind_change_prob=1.0, decision_pause_s=0.0,
                      mind_change_window_fraction=(0.5, 0.5), tie_offset_m=[0.0, 0.0, 0.0])


def test_reach_law_of_the_default_person_matches_facts_md():
    p = ParticipantParams()
    for distance_m in (0.3, 0.45, 0.6):
        duration_s = p.reach_duration_intercept_s + p.reach_duration_slope_s_per_m * distance_m
        assert 0.9 <= duration_s <= 1.3  # FACTS.md: 0.3-0.6 m reaches take 0.9-1.3 s


# --- Spread ------------------------------------------------------------------------------------


@pytest.mark.parametrize("spread", [
    normal(12.8, 1.6, 8.0, 20.0), uniform(1.0, 2.0), beta(0.4, 0.2), fixed(0.3),
    choice(left_to_right=1.0, random=3.0)])
def test_spread_quantiles_stay_in_support_and_are_monotone(spread):
    qs = [spread.quantile(u) for u in np.linspace(0.0, 0.999999, 50)]
    edges = spread.extremes()
    if spread.dist in ("normal", "uniform", "beta"):
        assert min(edges) <= min(qs) and max(qs) <= max(edges)
        assert np.all(np.diff(qs) >= 0)
    else:
        assert set(qs) <= set(edges)


def test_truncated_normal_quantiles_match_its_moments():
    spread = normal(12.8, 1.6, 8.0, 20.0)
    draws = np.array([spread.quantile(u) for u in np.random.default_rng(3).random(2000)])
    assert draws.mean() == pytest.approx(12.8, abs=0.1)
    assert draws.std() == pytest.approx(1.6, abs=0.1)


def test_beta_spread_has_the_given_mean_and_sd():
    spread = beta(0.4, 0.2)
    draws = np.array([spread.quantile(u) for u in np.random.default_rng(4).random(4000)])
    assert draws.mean() == pytest.approx(0.4, abs=0.015)
    assert draws.std() == pytest.approx(0.2, abs=0.015)


def test_choice_follows_its_weights():
    spread = choice(a=1.0, b=3.0)
    draws = [spread.quantile(u) for u in np.random.default_rng(5).random(4000)]
    assert draws.count("b") / len(draws) == pytest.approx(0.75, abs=0.03)


@pytest.mark.parametrize("kwargs, message", [
    (dict(dist="normal", mean=1.0, sd=-1.0, low=0.0, high=2.0), r"Spread\.sd = -1\.0"),
    (dict(dist="normal", mean=3.0, sd=1.0, low=0.0, high=2.0), r"Spread\.mean = 3\.0"),
    (dict(dist="uniform", low=2.0, high=1.0), r"Spread\.high = 1\.0"),
    (dict(dist="beta", mean=1.2, sd=0.1), r"Spread\.mean = 1\.2"),
    (dict(dist="beta", mean=0.5, sd=0.6), r"Spread\.sd = 0\.6"),
    (dict(dist="normal", mean=1.0, sd=0.1), r"Spread\.low = None"),
    (dict(dist="choice", weights={"a": -1.0}), r"Spread\.weights"),
    (dict(dist="gauss"), r"Spread\.dist = 'gauss'"),
])
def test_bad_spreads_are_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Spread(**kwargs)


def test_changing_the_kind_drops_the_old_parameters():
    moved = dataclasses.replace(normal(1.0, 0.1, 0.0, 2.0), dist="uniform", low=0.5, high=0.7)
    assert moved == uniform(0.5, 0.7)


# --- PopulationConfig ----------------------------------------------------------------------------


def test_population_config_has_one_field_per_participant_parameter():
    assert tuple(f.name for f in dataclasses.fields(PopulationConfig)) == PARAMETER_NAMES


@pytest.mark.parametrize("name", sorted(POPULATIONS))
def test_named_populations_are_valid_and_hashable(name):
    config = population_config(name)
    assert isinstance(hash(config), int)
    for trait in PARAMETER_NAMES:
        assert isinstance(config.spread(trait), Spread)


def test_population_spreads_outside_the_parameter_range_are_refused():
    with pytest.raises(ValueError, match=r"^PopulationConfig\.tie_duration_s = normal\(.*\): expected every "
                                         r"value to be a duration > 0 s, but it can give -1\.0"):
        PopulationConfig(tie_duration_s=normal(10.0, 1.0, -1.0, 20.0))
    with pytest.raises(ValueError, match=r"^PopulationConfig\.switch_prob = uniform.*probability"):
        PopulationConfig(switch_prob=uniform(0.5, 1.5))
    with pytest.raises(ValueError, match=r"^PopulationConfig\.order_habit = choice.*one of"):
        PopulationConfig(order_habit=choice(left_to_right=1.0, zigzag=1.0))


def test_unknown_population_name_suggests_a_close_one():
    with pytest.raises(ValueError, match=r"'hurry' is unknown \(did you mean 'hurried'\?\)"):
        population_config("hurry")


def test_from_mapping_overrides_only_the_given_traits():
    config = PopulationConfig.from_mapping(
        {"tie_duration_s": {"mean": 14.0}, "decision_pause_s": 0.5, "order_habit": "nearest_first",
         "switch_prob": {"dist": "uniform", "low": 0.2, "high": 0.3},
         "tie_offset_m": [0.05, 0.0, 0.03]}, base="hesitant")
    base = population_config("hesitant")
    assert config.tie_duration_s == dataclasses.replace(base.tie_duration_s, mean=14.0)
    assert config.decision_pause_s == fixed(0.5)
    assert config.order_habit == fixed("nearest_first")
    assert config.switch_prob == uniform(0.2, 0.3)
    assert config.tie_offset_m == fixed((0.05, 0.0, 0.03))
    changed = {"tie_duration_s", "decision_pause_s", "order_habit", "switch_prob", "tie_offset_m"}
    for trait in set(PARAMETER_NAMES) - changed:
        assert getattr(config, trait) == getattr(base, trait), trait


@pytest.mark.parametrize("mapping, message", [
    ({"tie_duraton_s": 12.0}, r"^PopulationConfig\.tie_duraton_s: unknown .*did you mean 'tie_duration_s'"),
    ({"tie_duration_s": {"meen": 12.0}}, r"^PopulationConfig\.tie_duration_s\.meen: unknown key .*'mean'"),
    ({"tie_duration_s": -3.0}, r"^PopulationConfig\.tie_duration_s = -3\.0: expected a duration > 0 s$"),
    ({"switch_prob": 1.2}, r"^PopulationConfig\.switch_prob = 1\.2: expected a probability in \[0, 1\]$"),
    ({"mind_change_prob": {"dist": "beta", "mean": 1.5, "sd": 0.1}}, r"^PopulationConfig\.mind_change_prob"),
    ({"tie_duration_s": {"dist": "uniform", "low": 1.0}}, r"^PopulationConfig\.tie_duration_s.*Spread\.high"),
])
def test_from_mapping_refuses_mistakes_naming_the_trait(mapping, message):
    with pytest.raises(ValueError, match=message):
        PopulationConfig.from_mapping(mapping)


@pytest.mark.parametrize("name", sorted(POPULATIONS))
def test_as_mapping_round_trips(name):
    config = population_config(name)
    assert PopulationConfig.from_mapping(config.as_mapping(), base="default") == config


# --- Population ---------------------------------------------------------------------------------


def test_the_same_seed_and_index_give_the_same_person():
    a = Population(population_config("default")).sample(1, 7)
    b = Population(PopulationConfig()).sample(1, 7)
    assert a == b


@pytest.mark.parametrize("other", [(1, 8), (2, 7), (0, 7)])
def test_different_seeds_or_indices_give_different_people(other):
    population = Population(PopulationConfig())
    a, b = population.sample(1, 7), population.sample(*other)
    spread_traits = [n for n in PARAMETER_NAMES if PopulationConfig().spread(n).dist != "fixed"]
    differing = [n for n in spread_traits if getattr(a, n) != getattr(b, n)]
    assert len(differing) >= len(spread_traits) - 1  # only a choice can coincide by chance


def test_changing_one_spread_leaves_the_other_traits_of_a_person_alone():
    base = Population(PopulationConfig()).sample(3, 11)
    shifted = Population(PopulationConfig.from_mapping({"tie_duration_s": {"mean": 16.0}})).sample(3, 11)
    assert shifted.tie_duration_s > base.tie_duration_s
    assert dataclasses.replace(shifted, tie_duration_s=base.tie_duration_s) == base


def test_a_population_spreads_people_as_configured():
    population = Population(PopulationConfig())
    people = [population.sample(5, i) for i in range(200)]
    ties = np.array([p.tie_duration_s for p in people])
    assert ties.mean() == pytest.approx(12.8, abs=0.3)
    assert 8.0 <= ties.min() and ties.max() <= 20.0
    habits = {p.order_habit for p in people}
    assert habits == set(HABITS)


def test_hurried_people_are_quicker_and_switch_more_than_hesitant_ones():
    people = {name: [Population(population_config(name)).sample(1, i) for i in range(40)]
              for name in ("hurried", "default", "hesitant")}

    def mean(name, trait):
        return np.mean([getattr(person, trait) for person in people[name]])

    for trait in ("tie_duration_s", "decision_pause_s", "reach_duration_intercept_s", "wait_patience_s"):
        assert mean("hurried", trait) < mean("default", trait) < mean("hesitant", trait), trait
    assert mean("hurried", "switch_prob") > mean("default", "switch_prob") > mean("hesitant", "switch_prob")
    assert mean("hesitant", "mind_change_prob") > mean("default", "mind_change_prob")


@pytest.mark.parametrize("seed, index", [(-1, 0), (0, -3), (2**32, 0)])
def test_seeds_outside_32_bits_are_refused(seed, index):
    with pytest.raises(ValueError):
        Population(PopulationConfig()).sample(seed, index)
