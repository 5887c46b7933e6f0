"""The sensitivity tool's parts without a simulation: the factor table against the config's own checks,
the designs and seeds, SALib's indices on functions whose answer is known, the effect definitions."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from analysis.sensitivity_effects import EFFECTS, OUTCOME_NAMES, episode_outcomes
from analysis.sensitivity_indices import morris_table, sensitivity_table, sobol_table, top_factors
from teaming.config import ExperimentConfig, load_experiment
from teaming.study.results import ResultsFolderError
from teaming.study.sensitivity import (
    DEFAULT_FACTORS, Factor, FactorError, analysis_seeds, apply_factors, check_factors, morris_samples,
    open_design, problem, select_factors, sobol_samples,
)


@pytest.fixture(scope="module")
def config() -> ExperimentConfig:
    return load_experiment(None, {"study": {"participants": 2}})


def test_the_default_table_screens_at_least_twelve_factors_across_the_sections() -> None:
    assert len(DEFAULT_FACTORS) >= 12
    assert {f.section for f in DEFAULT_FACTORS} >= {"human", "tracker", "predictor", "motion"}
    assert len({f.name for f in DEFAULT_FACTORS}) == len(DEFAULT_FACTORS)


def test_every_default_factor_range_passes_the_config_checks(config: ExperimentConfig) -> None:
    check_factors(DEFAULT_FACTORS, config)


@pytest.mark.parametrize("factor", DEFAULT_FACTORS, ids=lambda f: f.name)
def test_every_default_factor_has_a_source_and_a_unit(factor: Factor) -> None:
    assert "[prior]" in factor.source or any(word in factor.source for word in ("FACTS.md", "paper", "docs/"))
    assert factor.unit


@pytest.mark.parametrize("factor", [
    Factor("switch_prob", "human.switch_prob", 0.1, 1.2, "probability", "[prior]"),   # a beta mean past 1
    Factor("tie", "human.tie_duration_s", 5.0, 12.0, "s", "[prior]"),                   # mean under the normal's low
    Factor("rate", "tracker.rate_hz", 15.0, 80.0, "Hz", "[prior]"),                     # faster than control_hz
    Factor("latency", "tracker.latency_s", -0.1, 0.1, "s", "[prior]"),                  # a negative duration
    Factor("typo", "tracker.latncy_s", 0.0, 0.1, "s", "[prior]"),                       # no such key
], ids=lambda f: f.name)
def test_a_bad_factor_range_fails_at_declaration_naming_the_factor(config: ExperimentConfig, factor: Factor) -> None:
    with pytest.raises(FactorError, match=f"factor '{factor.name}'") as info:
        check_factors([DEFAULT_FACTORS[0], factor], config)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("kwargs", [dict(low=1.0, high=1.0), dict(low=0.0, high=math.inf), dict(key="nodot"),
                                    dict(source=" "), dict(choices=("a",), low=0.0, high=1.0)])
def test_a_malformed_factor_is_refused(kwargs: dict) -> None:
    fields = dict(name="f", key="motion.planning_time_s", low=0.0, high=1.0, unit="s", source="[prior]") | kwargs
    with pytest.raises(FactorError):
        Factor(**fields)


def test_human_traits_move_the_centre_of_their_spread(config: ExperimentConfig) -> None:
    names = ["switch_prob", "wait_patience_s", "wait_standoff_m", "order_habit", "reach_clearance_m"]
    factors = select_factors(DEFAULT_FACTORS, names)
    moved = apply_factors(config, factors, [0.7, 3.0, 0.12, 0.99, 0.05])
    base = config.human
    assert (moved.human.switch_prob.mean, moved.human.switch_prob.sd) == (0.7, base.switch_prob.sd)
    assert (moved.human.wait_patience_s.mean, moved.human.wait_patience_s.low) == (3.0, base.wait_patience_s.low)
    width = base.wait_standoff_m.high - base.wait_standoff_m.low
    assert moved.human.wait_standoff_m.high - moved.human.wait_standoff_m.low == pytest.approx(width)
    assert (moved.human.wait_standoff_m.low + moved.human.wait_standoff_m.high) / 2 == pytest.approx(0.12)
    assert moved.human.order_habit.value == "random"
    assert moved.human.reach_clearance_m.value == 0.05
    assert moved.tracker == config.tracker and moved.study == config.study


@given(st.floats(0.0, 1.0))
def test_a_switch_maps_the_unit_interval_onto_its_choices_in_equal_parts(x: float) -> None:
    factor = Factor("s", "human.order_habit", 0.0, 1.0, "-", "[prior]", choices=("a", "b", "c", "d"))
    assert factor.level(x) == "abcd"[min(int(x * 4), 3)]


def test_selecting_factors_keeps_the_order_given_and_refuses_unknown_names() -> None:
    assert [f.name for f in select_factors(DEFAULT_FACTORS, ["planning_time_s", "switch_prob"])] == \
        ["planning_time_s", "switch_prob"]
    with pytest.raises(FactorError, match="did you mean 'switch_prob'"):
        select_factors(DEFAULT_FACTORS, ["swich_prob"])


@settings(max_examples=20, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_seeds_are_deterministic_and_differ_by_seed(seed: int) -> None:
    assert analysis_seeds(seed) == analysis_seeds(seed)
    assert analysis_seeds(seed).study != analysis_seeds((seed + 1) % 2**32).study


def _factors(k: int) -> list[Factor]:
    return [Factor(f"x{i}", f"s.x{i}", 0.0, 1.0 + i, "-", "[prior]") for i in range(k)]


def test_the_designs_are_salibs_and_stay_in_the_ranges() -> None:
    factors = _factors(3)
    morris = morris_samples(factors, 5, 1)
    assert morris.shape == (5 * 4, 3)
    assert np.array_equal(morris, morris_samples(factors, 5, 1))
    sobol = sobol_samples(factors, 8, 1)
    assert sobol.shape == (8 * 5, 3)
    for x in (morris, sobol):
        assert (x >= 0).all() and (x <= np.array([1.0, 2.0, 3.0])).all()


def test_morris_finds_the_one_factor_an_outcome_depends_on() -> None:
    factors = _factors(4)
    x = morris_samples(factors, 8, 3)
    outcomes = pd.DataFrame({"only_x2": 5.0 * x[:, 2], "x0_and_x1": x[:, 0] + 3.0 * x[:, 1] ** 2})
    table = morris_table(problem(factors), x, outcomes, seed=3).set_index(["outcome", "factor"])
    assert table.loc[("only_x2", "x2"), "mu_star"] == pytest.approx(5.0 * 3.0)  # slope x range
    for other in ("x0", "x1", "x3"):
        assert table.loc[("only_x2", other), "mu_star"] == 0.0
    assert table.loc[("x0_and_x1", "x1"), "sigma"] > 0.1  # a curved effect varies along the range
    assert table.loc[("x0_and_x1", "x0"), "sigma"] == pytest.approx(0.0, abs=1e-9)  # a straight one does not
    # each leads one outcome (relative mu* 1), the tie in factor order; x0 trails in x0_and_x1
    assert top_factors(table.reset_index(), ["only_x2", "x0_and_x1"], 2) == ["x1", "x2"]
    assert top_factors(table.reset_index(), ["only_x2", "x0_and_x1"], 3) == ["x1", "x2", "x0"]


def test_a_trajectory_with_a_missing_point_is_dropped_not_guessed() -> None:
    factors = _factors(2)
    x = morris_samples(factors, 4, 5)
    y = 2.0 * x[:, 0]
    y[4] = np.nan  # the second trajectory (rows 3-5)
    table = morris_table(problem(factors), x, pd.DataFrame({"y": y}), seed=5).set_index("factor")
    assert (table["blocks"] == 3).all()
    assert table.loc["x0", "mu_star"] == pytest.approx(2.0)


def test_sobol_of_an_additive_function_has_first_order_equal_to_total() -> None:
    factors = [Factor(f"x{i}", f"s.x{i}", 0.0, 1.0, "-", "[prior]") for i in range(3)]
    x = sobol_samples(factors, 1024, 7)
    y = pd.DataFrame({"additive": 4.0 * x[:, 0] + 2.0 * x[:, 1], "product": x[:, 0] * x[:, 2]})
    table = sobol_table(problem(factors), y, seed=7).set_index(["outcome", "factor"])
    additive = table.loc["additive"]
    assert additive["S1"].to_numpy() == pytest.approx(additive["ST"].to_numpy(), abs=0.05)
    assert additive.loc["x0", "S1"] == pytest.approx(16 / 20, abs=0.05)  # variance shares 16:4:0
    assert additive.loc["x2", "ST"] == 0.0
    product = table.loc["product"]
    assert (product["ST"] - product["S1"]).loc[["x0", "x2"]].min() > 0.05  # an interaction


def test_sensitivity_csv_has_nan_where_sobol_did_not_run() -> None:
    morris = pd.DataFrame({"factor": ["a", "b"], "outcome": ["y", "y"], "mu_star": [1.0, 0.0],
                           "mu_star_conf": [0.1, 0.0], "mu": [1.0, 0.0], "sigma": [0.0, 0.0], "blocks": [4, 4]})
    sobol = pd.DataFrame({"factor": ["a"], "outcome": ["y"], "S1": [0.9], "S1_conf": [0.1], "ST": [1.0],
                          "ST_conf": [0.1], "sobol_blocks": [8]})
    table = sensitivity_table(morris, sobol).set_index("factor")
    assert table.loc["a", "ST"] == 1.0 and math.isnan(table.loc["b", "ST"])
    assert list(table.reset_index().columns[:10]) == ["factor", "outcome", "mu_star", "mu_star_conf", "mu", "sigma",
                                                      "S1", "S1_conf", "ST", "ST_conf"]


def _episodes() -> pd.DataFrame:
    rows = []
    for p in range(4):
        for c, robot, contact, idle in (("fixed", 46.0, True, 2.0), ("plan", 56.0, p < 2, 1.0),
                                        ("policy", 50.0, False, 0.5)):
            rows.append({"participant": p, "condition": c, "order": 0, "robot_duration_s": robot + p,
                         "total_duration_s": robot + 10.0, "human_duration_s": 55.0 + (c == "plan"),
                         "idle_s": idle, "kinect_collision_pct": 1.0 if c == "plan" else 0.0,
                         "kinect_min_distance_m": 0.2 + 0.01 * (c == "fixed"), "contact": contact,
                         "collision_pct": 2.0 if c == "plan" else float(p == 3 and c == "policy"),
                         "min_distance_m": 0.1 if c == "fixed" else 0.13, "collided": contact,
                         "untracked_pct": 30.0 if (p == 3 and c == "policy") else 1.0,
                         "tracking_excluded": p == 3 and c == "policy"})
    return pd.DataFrame(rows)


def test_the_effects_are_the_documented_differences_on_the_papers_measures() -> None:
    out = episode_outcomes(_episodes())
    assert set(out) == set(OUTCOME_NAMES)
    assert out["o1_collision_pct"] == 1.0          # plan - policy, participant 3 left out of fluency
    assert out["o2_contact_share"] == 1.0          # fixed 4/4 - policy 0/4
    assert out["o3_robot_duration_s"] == 10.0      # plan - fixed
    assert out["o4_idle_s"] == 1.5                 # fixed - policy
    assert out["o5_human_duration_s"] == 1.0       # plan one second longer than the others
    assert out["o6_min_distance_m"] == pytest.approx(0.01)
    assert out["o7_total_duration_s"] == 10.0
    assert out["o1_collision_pct_exact"] == pytest.approx(2.0 - 0.25)  # participant 3 kept: every participant
    assert out["o6_min_distance_m_exact"] == pytest.approx(0.03)
    assert out["policy_contact_share"] == 0.0
    assert out["policy_robot_time_ratio"] == pytest.approx(51.5 / 47.5)
    assert all(out[f"reproduced_{i}"] in (0.0, 1.0) or math.isnan(out[f"reproduced_{i}"]) for i in range(1, 8))
    assert [e.outcome for e in EFFECTS[:7]] == list(range(1, 8))


def test_a_design_folder_resumes_only_the_same_design(tmp_path) -> None:
    design = {"seed": 1, "morris": {"samples": [[0.1, 0.2]], "names": ["a", "b"]}}
    open_design(tmp_path / "out", design)
    open_design(tmp_path / "out", {**design, "created_at": "later"})
    open_design(tmp_path / "out", {"sobol": {"names": ["a"]}})  # a later stage is added
    assert json.loads((tmp_path / "out" / "design.json").read_text())["sobol"] == {"names": ["a"]}
    with pytest.raises(ResultsFolderError, match=r"morris.samples\[0\]\[1\]"):
        open_design(tmp_path / "out", {"seed": 1, "morris": {"samples": [[0.1, 0.3]], "names": ["a", "b"]}})
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "x.txt").write_text("x")
    with pytest.raises(ResultsFolderError, match="not empty"):
        open_design(tmp_path / "other", design)


def test_docs_list_every_default_factor_and_every_effect() -> None:
    from pathlib import Path

    doc = (Path(__file__).resolve().parent.parent / "docs" / "sensitivity.md").read_text()
    for factor in DEFAULT_FACTORS:
        assert f"| `{factor.name}` | `[{factor.section}] {factor.field}` |" in doc, factor.name
    for effect in EFFECTS:
        assert f"| `{effect.name}` |" in doc, effect.name


def test_the_report_says_when_morris_ranks_nothing_and_shows_sobols_rows() -> None:
    from analysis.sensitivity_report import factor_rows, report
    from analysis.sensitivity_screens import Screen

    nan = math.nan
    table = pd.DataFrame({"factor": ["a", "b", "c"], "outcome": ["y"] * 3, "mu_star": [nan] * 3,
                          "mu_star_conf": [nan] * 3, "mu": [nan] * 3, "sigma": [nan] * 3, "S1": [0.1, nan, 0.6],
                          "S1_conf": [0.1, nan, 0.1], "ST": [0.2, nan, 0.7], "ST_conf": [0.1, nan, 0.1],
                          "blocks": [0, 0, 0]})
    assert list(factor_rows(table, "y")["factor"]) == ["c", "a"]  # Sobol's factors by ST; b has neither
    screen = Screen("test", (), (), {"y": ("s", "a difference")}, ("y",), lambda folder: {}, "outcome",
                    frozenset({"y"}))
    text = report(table, pd.DataFrame({"y": [nan, 1.0, 2.0]}), screen, "h", "d")
    assert "over 2 points" in text and "No Morris trajectory has the outcome at all its points" in text
    assert "in the paper's direction (> 0) at 2 of 2 points" in text
