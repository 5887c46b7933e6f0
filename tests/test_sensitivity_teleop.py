"""The teleop sensitivity screen's parts without a simulation: the operator tables against both teleop
configs' own checks, each factor written where it says (down to the drawn OperatorParams), and the
outcome extraction against hand-built episodes frames whose answers are known."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from analysis.sensitivity_screens import screen_for
from analysis.sensitivity_teleop import episode_outcomes, outcome_names, teleop_effects
from analysis.teleop_findings import FINDINGS
from teaming.config import ExperimentConfig, load_experiment
from teaming.study.sensitivity import DEFAULT_FACTORS, apply_factors, check_factors
from teaming.study.sensitivity.operator_table import COMMON_FACTORS, FEEDING_ONLY_FACTORS, OPERATOR_FACTORS
from teaming.teleop.operator_population import draw_kind, sample_operator

REPO = Path(__file__).resolve().parent.parent
SCENARIOS = ("teleop_grasping", "teleop_feeding")
ALL_FACTORS = {f.name: f for f in (*COMMON_FACTORS, *FEEDING_ONLY_FACTORS)}


@pytest.fixture(scope="module", params=SCENARIOS)
def config(request: pytest.FixtureRequest) -> ExperimentConfig:
    return load_experiment(REPO / "experiments" / f"{request.param}.toml", {"study": {"participants": 2}})


@pytest.fixture(scope="module")
def feeding() -> ExperimentConfig:
    return load_experiment(REPO / "experiments" / "teleop_feeding.toml", {"study": {"participants": 2}})


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_each_teleop_table_screens_at_least_ten_operator_factors(scenario: str) -> None:
    table = OPERATOR_FACTORS[scenario]
    assert len({f.name for f in table}) == len(table)
    assert sum(f.section == "operator" for f in table) >= 10
    assert {"assist.speed_caps", "assist.prediction_scale"} <= {f.key for f in table}


def test_every_range_passes_the_config_checks(config: ExperimentConfig) -> None:
    check_factors(OPERATOR_FACTORS[config.study.scenario], config)


@pytest.mark.parametrize("factor", ALL_FACTORS.values(), ids=lambda f: f.name)
def test_every_factor_has_a_source_and_a_unit(factor) -> None:
    assert factor.source.strip() and (factor.unit.strip() or factor.is_switch)


@pytest.mark.parametrize("name", ALL_FACTORS, ids=str)
def test_a_factor_value_is_written_into_its_key_alone(feeding: ExperimentConfig, name: str) -> None:
    """At 0.7 of its range (a two-way switch's second choice); the ends are check_factors' test."""
    factor = ALL_FACTORS[name]
    sample = factor.low + 0.7 * (factor.high - factor.low)
    moved = apply_factors(feeding, [factor], [sample])
    assert getattr(getattr(moved, factor.section), factor.field) == factor.level(sample)
    for other in (f for f in ALL_FACTORS.values() if f.key != factor.key):
        assert getattr(getattr(moved, other.section), other.field) == getattr(getattr(feeding, other.section),
                                                                            other.field)


def _params(config: ExperimentConfig, participants: range):
    return [sample_operator(config.operator, config.study.seed, p) for p in participants]


@pytest.mark.parametrize("name, parameter", [("reaction_time_s", "reaction_time_s"), ("input_noise", "input_noise"),
                                             ("switch_effort_s", "switch_effort_s"),
                                             ("align_tolerance_m", "align_tolerance_m")])
def test_a_mean_factor_moves_every_drawn_operator_by_its_kinds_scale(feeding: ExperimentConfig, name: str,
                                                                     parameter: str) -> None:
    """Same participants, same draws (common random numbers): each unclipped draw moves by the change of
    the mean times its kind's scale (laggy doubles reaction times, noisy the stick noise...)."""
    from teaming.teleop.operator_population import _BOUNDS, KINDS

    factor = ALL_FACTORS[name]
    low, high = apply_factors(feeding, [factor], [factor.low]), apply_factors(feeding, [factor], [factor.high])
    bounds = _BOUNDS[parameter]
    moved = 0
    for a, b in zip(_params(low, range(40)), _params(high, range(40))):
        assert a.kind == b.kind
        kind = KINDS[a.kind]
        if parameter in kind.means or (parameter == "switch_effort_s" and not kind.effort):
            continue
        va, vb = getattr(a, parameter), getattr(b, parameter)
        if bounds[0] < va < bounds[1] and bounds[0] < vb < bounds[1]:
            scale = kind.scales.get(parameter, 1.0)
            assert vb - va == pytest.approx(scale * (factor.high - factor.low), rel=1e-9)
            moved += 1
    assert moved >= 10


def test_the_reliance_factor_moves_the_kinds_without_their_own_mean(feeding: ExperimentConfig) -> None:
    factor = ALL_FACTORS["reliance"]
    low, high = apply_factors(feeding, [factor], [0.2]), apply_factors(feeding, [factor], [0.8])
    for a, b in zip(_params(low, range(40)), _params(high, range(40))):
        if a.kind in ("fights_it", "lets_robot_work"):
            assert a.reliance == b.reliance
        elif 0.0 < a.reliance and b.reliance < 1.0:
            assert b.reliance - a.reliance == pytest.approx(0.6)


def test_a_weight_factor_moves_its_kinds_share_of_participants(feeding: ExperimentConfig) -> None:
    factor = ALL_FACTORS["weight_fights_it"]
    none, most = apply_factors(feeding, [factor], [0.0]), apply_factors(feeding, [factor], [0.45])
    people = range(400)
    assert not any(draw_kind(none.operator, 7, p).name == "fights_it" for p in people)
    share = np.mean([draw_kind(most.operator, 7, p).name == "fights_it" for p in people])
    assert share == pytest.approx(0.45 / 1.3, abs=0.06)


def test_the_population_switch_makes_everyone_near_optimal(feeding: ExperimentConfig) -> None:
    factor = ALL_FACTORS["population"]
    mixture, one = apply_factors(feeding, [factor], [0.25]), apply_factors(feeding, [factor], [0.75])
    assert len({draw_kind(mixture.operator, 7, p).name for p in range(60)}) > 1
    assert {draw_kind(one.operator, 7, p).name for p in range(60)} == {"near_optimal"}


def test_a_config_picks_its_scenarios_table() -> None:
    assert screen_for("teleop_grasping").factors == COMMON_FACTORS
    assert screen_for("teleop_feeding").factors == COMMON_FACTORS + FEEDING_ONLY_FACTORS
    assert screen_for("gift_wrap").factors == DEFAULT_FACTORS
    with pytest.raises(ValueError, match="scenario = 'nope'"):
        screen_for("nope")


# ---- outcomes against hand-built episodes frames ----

FEEDING_MEANS = {  # condition -> column -> value (participant offsets added below)
    "direct": {"success_rate": 0.6, "total_time_s": 30.0, "mode_switches": 6.0, "total_input": 25.0,
               "assisted_pct": 0.0, "time_to_first_assist_s": math.nan},
    "blend": {"success_rate": 0.7, "total_time_s": 29.0, "mode_switches": 5.8, "total_input": 22.0,
              "assisted_pct": 10.0, "time_to_first_assist_s": 21.0},
    "policy": {"success_rate": 0.9, "total_time_s": 18.0, "mode_switches": 2.0, "total_input": 12.0,
               "assisted_pct": 80.0, "time_to_first_assist_s": 0.5},
    "autonomy": {"success_rate": 0.8, "total_time_s": 10.0, "mode_switches": 0.0, "total_input": 0.0,
                 "assisted_pct": 100.0, "time_to_first_assist_s": 0.0},
}


def _feeding_frame(participants: int = 8) -> pd.DataFrame:
    rng = np.random.default_rng(3)
    rows = []
    for p in range(participants):
        offset = rng.normal(0.0, 0.5)
        for condition, means in FEEDING_MEANS.items():
            row = {"participant": p, "condition": condition}
            for column, value in means.items():
                noise = rng.normal(0.0, 0.05)  # small, so every difference is known to +- 0.1
                row[column] = value if math.isnan(value) else value + (offset if column == "total_time_s" else 0) + noise
            rows.append(row)
    rows.append({"participant": 99, "condition": "policy", **{c: 1000.0 for c in FEEDING_MEANS["policy"]}})
    return pd.DataFrame(rows)


def test_feeding_effects_are_the_documented_differences_of_the_complete_participants() -> None:
    out = episode_outcomes(_feeding_frame(), "feeding")  # participant 99 (policy only) is left out
    assert list(out) == list(outcome_names("feeding"))
    expected = {"f6_total_time_s": 29.0 - 18.0, "f3_total_time_s": 18.0 - 10.0, "f1_success_rate": 0.9 - 0.7,
                "f10_mode_switches": 5.8 - 2.0, "f17_total_input": 25.0 - 22.0, "f21_assisted_pct": 80.0 - 10.0,
                "f18_total_time_s": 1.0, "f20_mode_switches": 2.0, "f22_time_to_first_assist_s": 21.0 - 18.0,
                "autonomy_success_rate": 0.8, "policy_mode_switches": 2.0}
    for name, value in expected.items():
        assert out[name] == pytest.approx(value, abs=0.1), name


def test_feeding_verdicts_are_judge_studys() -> None:
    out = episode_outcomes(_feeding_frame(), "feeding")
    assert out["reproduced_F6"] == 1.0  # policy 11 s below blend, SD ~0.07: significant
    assert out["reproduced_F18"] == 1.0  # blend and direct 1 s apart: equivalent at +-2 s
    assert out["reproduced_F20"] == 0.0  # policy and autonomy 2 switches apart: not shown equivalent
    assert out["reproduced_F3"] == 1.0  # autonomy 8 s below policy
    assert set(np.unique([v for k, v in out.items() if k.startswith("reproduced_")])) <= {0.0, 1.0}


def test_a_lower_effect_is_positive_in_the_papers_direction() -> None:
    for effect in teleop_effects("feeding"):
        finding = next((f for f in FINDINGS if f.id == effect.finding), None)
        if finding is not None and finding.kind == "lower":
            assert effect.definition == f"{finding.b} - {finding.a} mean {finding.column}"


def _grasping_frame(with_objects: bool) -> pd.DataFrame:
    rows = []
    for p in range(6):
        for condition, time_s, input_ in (("policy", 12.0, 5.0), ("blend", 20.0 + 0.3 * p, 9.0 + 0.1 * p)):
            row = {"participant": p, "condition": condition, "total_time_s": time_s + 0.2 * (p % 3),
                   "total_input": input_, "success_rate": 1.0 if condition == "policy" else 2 / 3}
            if with_objects:
                for i, name in enumerate(("canteen", "block", "glass")):
                    row[f"{name}_total_time_s"] = time_s + i + 0.1 * p + (0.3 * p if condition == "blend" else 0.0)
                    row[f"{name}_total_input"] = input_ + 0.5 * i + (0.05 * p if condition == "policy" else 0.0)
            rows.append(row)
    return pd.DataFrame(rows)


def test_grasping_effects_and_the_method_by_object_verdicts() -> None:
    out = episode_outcomes(_grasping_frame(with_objects=True), "grasping")
    assert out["g1_total_time_s"] == pytest.approx(np.mean([20.0 + 0.3 * p for p in range(6)]) - 12.0)
    assert out["g2_total_input"] == pytest.approx(np.mean([9.0 + 0.1 * p for p in range(6)]) - 5.0)
    assert out["policy_success_rate"] == 1.0
    assert out["reproduced_G1"] == 1.0 and out["reproduced_G2"] == 1.0


def test_without_the_per_object_columns_the_grasping_verdicts_are_not_testable() -> None:
    out = episode_outcomes(_grasping_frame(with_objects=False), "grasping")
    assert out["g1_total_time_s"] > 0
    assert math.isnan(out["reproduced_G1"]) and math.isnan(out["reproduced_G2"])


def test_docs_list_every_operator_factor_and_every_teleop_effect() -> None:
    doc = (REPO / "docs" / "sensitivity.md").read_text()
    assert "## Operator factors (teleoperation)" in doc
    for factor in ALL_FACTORS.values():
        assert f"| `{factor.name}` | `[{factor.section}] {factor.field}` |" in doc, factor.name
    for study in ("grasping", "feeding"):
        for effect in teleop_effects(study):
            assert f"| `{effect.name}` | {study} |" in doc, effect.name


def test_an_operator_mean_factor_says_it_moves_the_population_mean(feeding: ExperimentConfig) -> None:
    from teaming.study.sensitivity.factors import what_moves

    moves = {f.key: what_moves(f, feeding) for f in OPERATOR_FACTORS["teleop_feeding"]}
    assert moves["operator.reaction_time_s_mean"].startswith("population mean")
    assert moves["assist.prediction_scale"] == "value"
