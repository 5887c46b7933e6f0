"""The teleop findings' machine checks on synthetic studies whose answer is known by construction."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from analysis.teleop_findings import (
    FINDINGS, GRASP_OBJECTS, judge_study, method_object_anova, replication_table,
)
from teaming.teleop.tasks import FEEDING_METRIC_NAMES, GRASPING_METRIC_NAMES

FEEDING = ("direct", "blend", "policy", "autonomy")
# Per method: mean time, input, switches, success, assisted %, first assist (s).
FEED_MEANS = {"direct": (30, 12, 8, 0.8, 0, math.nan), "blend": (30, 9, 8, 0.8, 30, 25.0),
              "policy": (18, 5, 3, 0.95, 95, 0.0), "autonomy": (8, 0, 3, 0.9, 100, 0.0)}


def _feeding(seed: int, n: int = 16, flip: bool = False) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    rows = []
    for p in range(n):
        person = rng.normal(0, 1)
        for c in FEEDING:
            time, effort, switches, success, assisted, first = FEED_MEANS[c]
            if flip and c == "policy":
                time = 40
            rows.append({"participant": p, "condition": c, "total_time_s": time + 2 * person + rng.normal(0, 1),
                         "total_input": effort + person + rng.normal(0, 0.5),
                         "mode_switches": switches + rng.normal(0, 0.2),
                         "success_rate": min(1.0, success + rng.normal(0, 0.03)),
                         "assisted_pct": assisted + rng.normal(0, 1), "time_to_first_assist_s": first + rng.normal(0, 1)})
    return pd.DataFrame(rows)


def test_every_finding_has_a_unique_id_and_a_paper_statement() -> None:
    assert len({f.id for f in FINDINGS}) == len(FINDINGS)
    assert all(f.paper for f in FINDINGS)


def test_every_finding_reads_a_column_the_scenario_writes() -> None:
    columns = {"grasping": GRASPING_METRIC_NAMES, "feeding": FEEDING_METRIC_NAMES}
    assert all(f.column in columns[f.study] for f in FINDINGS)


def test_a_study_built_like_the_paper_agrees_on_its_lower_findings() -> None:
    verdicts = {r["finding"]: r["verdict"] for r in judge_study(_feeding(0), "feeding")}
    time_findings = [f.id for f in FINDINGS if f.study == "feeding" and f.column == "total_time_s" and f.kind == "lower"]
    assert {verdicts[i] for i in time_findings} == {"agrees"}


def test_a_reversed_effect_disagrees() -> None:
    verdicts = {r["finding"]: (r["verdict"], r["reason"]) for r in judge_study(_feeding(0, flip=True), "feeding")}
    finding = next(f for f in FINDINGS if f.study == "feeding" and f.column == "total_time_s" and (f.a, f.b) == ("policy", "blend"))
    assert verdicts[finding.id][0] == "disagrees" and "reversed" in verdicts[finding.id][1]


def test_a_null_is_reproduced_only_when_shown_equivalent() -> None:
    finding = next(f for f in FINDINGS if f.kind == "null" and f.column == "mode_switches" and f.a == "blend")
    tight = {r["finding"]: r["verdict"] for r in judge_study(_feeding(1), "feeding")}
    assert tight[finding.id] == "agrees"   # both at 8 switches, SD 0.2: within the 1-switch margin
    few = {r["finding"]: r["verdict"] for r in judge_study(_feeding(1, n=3), "feeding")}
    assert few[finding.id] in ("agrees", "not significant")


def test_a_null_between_methods_that_clearly_differ_disagrees() -> None:
    finding = next(f for f in FINDINGS if f.kind == "null" and (f.a, f.b) == ("policy", "autonomy"))
    data = _feeding(3)
    data.loc[data["condition"] == "autonomy", "mode_switches"] = 0.0   # policy about 3 switches, autonomy none
    verdict = next(r for r in judge_study(data, "feeding") if r["finding"] == finding.id)
    assert verdict["verdict"] == "disagrees" and "the two differ" in verdict["reason"]
    same = _feeding(3)   # both at 3 switches, SD 0.2: equivalent within the margin
    assert next(r for r in judge_study(same, "feeding") if r["finding"] == finding.id)["verdict"] == "agrees"


def test_first_assistance_later_than_policy_trial_agrees_when_it_is() -> None:
    finding = next(f for f in FINDINGS if f.kind == "exceeds")
    verdicts = {r["finding"]: r["verdict"] for r in judge_study(_feeding(2), "feeding")}
    assert verdicts[finding.id] == "agrees"   # blend's first assist 25 s vs policy's 18 s trial


def test_first_assistance_finding_reports_policy_trial_time_not_its_first_assistance() -> None:
    finding = next(f for f in FINDINGS if f.kind == "exceeds")
    episodes = _feeding(2)
    row = next(r for r in judge_study(episodes, "feeding") if r["finding"] == finding.id)
    policy = episodes[episodes["condition"] == "policy"]
    blend = episodes[episodes["condition"] == "blend"]
    assert row["mean_b"] == pytest.approx(policy["total_time_s"].mean())   # about 18 s, not policy's 0 s
    assert row["mean_a"] == pytest.approx(blend["time_to_first_assist_s"].mean())


def _grasping(seed: int, effect_s: float, n: int = 10) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    rows = []
    for p in range(n):
        for c in ("policy", "blend"):
            row = {"participant": p, "condition": c}
            for k, o in enumerate(GRASP_OBJECTS):
                time = 5.0 + k + (0.0 if c == "policy" else effect_s) + rng.normal(0, 0.3)
                row[f"{o}_total_time_s"], row[f"{o}_total_input"] = time, 0.8 * time
            row["total_time_s"] = np.mean([row[f"{o}_total_time_s"] for o in GRASP_OBJECTS])
            row["total_input"] = 0.8 * row["total_time_s"]
            rows.append(row)
    return pd.DataFrame(rows)


def test_method_by_object_anova_matches_pingouin_two_way() -> None:
    import pingouin

    frame = _grasping(3, 1.0)
    result = method_object_anova(frame, "total_time_s", ("policy", "blend"))
    long = frame.melt(id_vars=["participant", "condition"], value_vars=[f"{o}_total_time_s" for o in GRASP_OBJECTS],
                      var_name="object", value_name="value")
    table = pingouin.rm_anova(data=long, dv="value", within=["condition", "object"], subject="participant")
    assert result["F"] == pytest.approx(float(table.loc[table["Source"] == "condition", "F"].iloc[0]))
    assert (result["df1"], result["df2"]) == (1.0, 9.0)


@pytest.mark.parametrize("effect_s, verdict", [(1.0, "agrees"), (-1.0, "disagrees")])
def test_grasping_time_finding_follows_the_method_effect(effect_s: float, verdict: str) -> None:
    rows = {r["finding"]: r["verdict"] for r in judge_study(_grasping(4, effect_s), "grasping")}
    assert rows["G1"] == verdict


def test_replication_table_counts_and_wilson_interval() -> None:
    studies = [judge_study(_feeding(s), "feeding") for s in range(3)] + [judge_study(_feeding(9, flip=True), "feeding")]
    finding = next(f for f in FINDINGS if f.study == "feeding" and f.column == "total_time_s" and (f.a, f.b) == ("policy", "blend"))
    table = replication_table(studies, "feeding")
    row = table[table["finding"] == finding.id].iloc[0]
    assert (row["studies"], row["reproduced"], row["disagreed"]) == (4, 3, 1)
    assert row["probability"] == 0.75 and row["ci_low"] < 0.75 < row["ci_high"]


def test_the_method_x_object_anova_of_two_participants_is_not_computed_not_a_crash() -> None:
    """pingouin's sphericity test divides by zero at 2 participants: the ANOVA is NaN, as documented."""
    import math

    import numpy as np
    import pandas as pd

    from analysis.teleop_findings import GRASP_OBJECTS, method_object_anova

    rng = np.random.default_rng(3)
    rows = [{"participant": p, "condition": c, **{f"{o}_total_time_s": float(rng.uniform(5, 20)) for o in GRASP_OBJECTS}}
            for p in range(2) for c in ("direct", "blend", "policy", "autonomy")]
    result = method_object_anova(pd.DataFrame(rows), "total_time_s", ("direct", "blend", "policy", "autonomy"))
    assert all(math.isnan(v) for v in result.values())
