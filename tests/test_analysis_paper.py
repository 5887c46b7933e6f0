"""teaming.paper: the paper's numbers as data, and the seven outcome checks."""

from __future__ import annotations

import ast
import dataclasses
from pathlib import Path

import pytest

from teaming import paper


def paper_as_study() -> paper.StudySummary:
    """A study that reports exactly the paper's numbers (means, p-values, pairs, counts)."""
    mean, pair_p, main_p = {}, {}, {}
    for metric, reported in paper.TEAMING_METRICS.items():
        main_p[metric] = reported.anova.p * (0.5 if reported.anova.p_is_bound else 1.0)
        for condition, (m, _sd) in reported.mean_sd.items():
            mean[(metric, condition)] = m
        for pair in reported.significant_pairs:
            pair_p[(metric, pair.lower, pair.higher)] = pair.p * (0.5 if pair.p_is_bound else 1.0)
    # The paper's nulls (5, 6) made equivalent: every pair's TOST p well under alpha.
    nulls = ("human_duration_s", "min_distance_m")
    pairs = [("fixed", "plan"), ("fixed", "policy"), ("plan", "policy")]
    return paper.StudySummary(
        alpha=paper.ALPHA,
        mean=mean,
        maximum={("collision_pct", "policy"): 0.0},
        main_effect_p=main_p,
        pair_p=pair_p,
        collided_trials=dict(paper.COLLIDED_TRIALS),
        trials=dict.fromkeys(paper.TEAMING_CONDITIONS, paper.TRIALS_PER_CONDITION),
        equivalence_p={(m, a, b): 0.001 for m in nulls for a, b in pairs},
        equivalence_margin={"human_duration_s": 5.0, "min_distance_m": 0.02},
        power={"human_duration_s": 0.9, "min_distance_m": 0.42},
    )


def verdicts(summary: paper.StudySummary) -> dict[int, str]:
    return {v.outcome_id: v.verdict for v in paper.judge(summary)}


def test_the_paper_agrees_with_itself() -> None:
    assert verdicts(paper_as_study()) == dict.fromkeys(range(1, 8), "agrees")


def test_seven_outcomes_with_sentences_and_sections() -> None:
    assert [o.id for o in paper.OUTCOMES] == list(range(1, 8))
    for outcome in paper.OUTCOMES:
        assert outcome.sentence.endswith(".") and outcome.paper and "Sec. 5.1.6" in outcome.section


def test_reported_numbers() -> None:
    assert set(paper.TEAMING_METRICS) == set(paper.ANOVA_METRICS)
    assert dict(paper.COLLIDED_TRIALS) == {"fixed": 12, "plan": 8, "policy": 0}
    robot = paper.TEAMING_METRICS["robot_duration_s"]
    assert robot.mean_sd["fixed"] == (46.4, 3.5) and robot.anova.text() == "F(2, 50) = 79.653, p < 0.001"
    assert paper.TEAMING_METRICS["collision_pct"].anova.text() == "F(2, 40) = 3.639, p = 0.035"
    significant = {m for m, r in paper.TEAMING_METRICS.items() if r.significant}
    assert significant == {"collision_pct", "robot_duration_s", "total_duration_s", "idle_s", "idle_pct"}
    assert paper.TELEOPERATION["feeding"].anova["success_rate"].text() == "F(2.33, 49.00) = 4.57, p = 0.011"
    assert paper.TELEOPERATION["grasping"].anova["execution_time_s"].df2 == 9


def test_reported_data_is_read_only() -> None:
    with pytest.raises(TypeError):
        paper.TEAMING_METRICS["idle_s"].mean_sd["plan"] = (1.0, 1.0)  # type: ignore[index]
    with pytest.raises(dataclasses.FrozenInstanceError):
        paper.TEAMING_METRICS["idle_s"].unit = "min"  # type: ignore[misc]


def _update(name: str, **kw):
    """A change to a summary: merge ``kw["set"]`` into field ``name`` or drop ``kw["drop"]`` from it."""

    def change(s: paper.StudySummary) -> paper.StudySummary:
        value = dict(getattr(s, name))
        value.update(kw.get("set", {}))
        for key in kw.get("drop", ()):
            value.pop(key)
        return dataclasses.replace(s, **{name: value})

    return change


def _replace(**fields):
    return lambda s: dataclasses.replace(s, **fields)


@pytest.mark.parametrize(
    ("outcome_id", "change", "expected"),
    [
        (1, _update("maximum", set={("collision_pct", "policy"): 0.2}), "disagrees"),
        (1, _update("main_effect_p", set={"collision_pct": 0.2}), "disagrees"),
        (1, _update("pair_p", drop=[("collision_pct", "policy", "plan")]), "disagrees"),
        (1, _update("pair_p", set={("collision_pct", "policy", "plan"): 0.06}), "disagrees"),
        (1, _update("mean", set={("collision_pct", "policy"): 0.5}), "disagrees"),
        (1, _replace(constant_metrics=frozenset({"collision_pct"})), "disagrees"),
        (1, _replace(maximum={}), "not testable"),
        (2, _replace(collided_trials={"fixed": 3, "plan": 8, "policy": 0}), "disagrees"),
        (2, _replace(collided_trials={"fixed": 0, "plan": 0, "policy": 0}), "disagrees"),
        (2, _replace(collided_trials={"fixed": 5, "plan": 0, "policy": 0}), "agrees"),
        (2, _replace(collided_trials={"fixed": 5, "policy": 0}), "not testable"),
        (3, _update("mean", set={("robot_duration_s", "fixed"): 60.0}), "disagrees"),
        (3, _update("mean", drop=[("robot_duration_s", "plan")]), "not testable"),
        (4, _update("main_effect_p", set={"idle_s": 0.3}), "disagrees"),
        (4, _update("main_effect_p", drop=["idle_s"]), "not testable"),
        (5, _update("main_effect_p", set={"human_duration_s": 0.01}), "disagrees"),
        (5, _replace(constant_metrics=frozenset({"human_duration_s"})), "agrees"),
        (6, _update("main_effect_p", set={"min_distance_m": 0.049}), "disagrees"),
        (6, _update("main_effect_p", drop=["min_distance_m"]), "not testable"),
        (5, _update("equivalence_p", set={("human_duration_s", "plan", "policy"): 0.2}), "not significant"),
        (6, _update("equivalence_p", set={("min_distance_m", "fixed", "plan"): 0.06}), "not significant"),
        (6, _update("equivalence_p", drop=[("min_distance_m", "fixed", "plan")]), "not significant"),
        (6, _update("equivalence_margin", drop=["min_distance_m"]), "not significant"),
        (7, _update("mean", set={("total_duration_s", "fixed"): 61.0}), "disagrees"),
        (7, _update("mean", set={("total_duration_s", "fixed"): 60.6}), "agrees"),
    ],
)
def test_each_check_turns_on_its_own_evidence(outcome_id: int, change, expected: str) -> None:
    result = verdicts(change(paper_as_study()))
    assert result[outcome_id] == expected
    assert {v for i, v in result.items() if i != outcome_id} == {"agrees"}


def test_a_null_not_shown_equivalent_says_its_power() -> None:
    changed = _update("equivalence_p", set={("min_distance_m", "fixed", "plan"): 0.3})(paper_as_study())
    verdict = paper.judge(changed)[5]
    assert verdict.verdict == "not significant" and verdict.label == "not significant (power 0.42)"
    assert "TOST" in verdict.reason and verdict.metric == "min_distance_m"


def test_each_verdict_names_its_measure() -> None:
    exact = paper.judge(paper_as_study())
    assert [v.metric for v in exact] == [o.metric for o in paper.OUTCOMES]
    assert all(v.reason.startswith(f"[{v.metric}]") and v.measures == "exact" for v in exact)
    on_paper = paper.judge(dataclasses.replace(paper_as_study(), measures="paper"))
    columns = {v.outcome_id: v.metric for v in on_paper}
    assert columns == {1: "kinect_collision_pct", 2: "contact", 3: "robot_duration_s", 4: "idle_s",
                       5: "human_duration_s", 6: "kinect_min_distance_m", 7: "total_duration_s"}
    # The summary carries exact-column numbers only: the paper's set finds no Kinect values.
    assert {v.outcome_id: v.verdict for v in on_paper}[1] == "not testable"


def test_alpha_is_the_studys() -> None:
    # At alpha 0.3 the paper's own min-distance p (0.257) would be significant.
    assert verdicts(dataclasses.replace(paper_as_study(), alpha=0.3))[6] == "disagrees"


@pytest.mark.parametrize("module", sorted(p.name for p in Path(paper.__file__).parent.glob("*.py")))
def test_paper_package_imports_nothing_of_the_project(module: str) -> None:
    tree = ast.parse((Path(paper.__file__).parent / module).read_text())
    imported = {alias.name for node in ast.walk(tree) if isinstance(node, ast.Import) for alias in node.names}
    imported |= {node.module or "" for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)}
    project = {m for m in imported if m.split(".")[0] in {"teaming", "analysis"}}
    assert all(m.startswith("teaming.paper.") for m in project), project
    assert imported - project <= {"__future__", "math", "dataclasses", "types", "typing"}


def test_the_metrics_collision_threshold_is_the_papers() -> None:
    from teaming.metrics import MetricsConfig

    assert MetricsConfig().collision_threshold_m == paper.COLLISION_THRESHOLD_M == 0.08
    assert "8 cm" in paper.TEAMING_METRICS["collision_pct"].label and "8 cm" in paper.OUTCOMES[0].sentence


# --- the two further findings (significant results the seven leave out) ------------------------


def further(summary: paper.StudySummary) -> dict[int, str]:
    return {v.outcome_id: v.verdict for v in paper.judge_further(summary)}


def test_the_paper_agrees_with_its_two_further_findings() -> None:
    assert [f.id for f in paper.FURTHER_FINDINGS] == [8, 9]
    assert further(paper_as_study()) == {8: "agrees", 9: "agrees"}


def test_a_further_finding_needs_every_named_pair() -> None:
    study = paper_as_study()
    total_pair = dataclasses.replace(study, pair_p={**study.pair_p, ("total_duration_s", "plan", "policy"): 0.2})
    assert further(total_pair) == {8: "disagrees", 9: "agrees"}
    reason = paper.judge_further(total_pair)[0].reason
    assert "pair is n.s. (p = 0.200)" in reason and "fixed 58.6 vs policy 65.9" in reason
    fast_policy = dataclasses.replace(study, mean={**study.mean, ("robot_duration_s", "policy"): 45.0})
    assert further(fast_policy) == {8: "agrees", 9: "disagrees"}
    assert "direction reversed: plan 56.7 vs policy 45" in paper.judge_further(fast_policy)[1].reason


def test_a_further_finding_without_a_condition_is_not_testable() -> None:
    study = paper_as_study()
    no_plan = dataclasses.replace(study, mean={k: v for k, v in study.mean.items() if k != ("total_duration_s", "plan")},
                                  pair_p={**study.pair_p, ("total_duration_s", "fixed", "policy"): 0.3})
    assert further(no_plan)[8] == "not testable"  # not testable wins over a failed pair: the study cannot judge it
