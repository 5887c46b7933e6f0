"""analysis.safety_table: the scheduler x scene table and the goals, from hand-built trials (an oracle),
the folder reader, and the exit-2 paths of it and of tools/safety_study.py (subprocesses)."""

from __future__ import annotations

import importlib.util
import json
import math
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from analysis.safety_table import MAX_IDLE_S, goals_table, read_episodes, safety_table, write_tables
from teaming.metrics import METRIC_NAMES

REPO = Path(__file__).resolve().parent.parent
TOOL = REPO / "tools" / "safety_study.py"
NAN = math.nan


def trial(replicate: int, scheduler: str, participant: int, *, robot_s: float, idle_s: float = 0.2,
          contact: bool = False, kinect_m: float = 0.3, exact_m: float = 0.3, excluded: bool = False,
          stop_s: float = NAN, violations: float = NAN, scene: str = "default", end: str = "completed") -> dict:
    return {"scene": scene, "replicate": replicate, "scheduler": scheduler, "participant": participant,
            "contact": contact, "kinect_min_distance_m": kinect_m, "tracking_excluded": excluded,
            "min_distance_m": exact_m, "robot_duration_s": robot_s, "idle_s": idle_s,
            "protective_stop_s": stop_s, "ssm_violations": violations, "end_reason": end}


@pytest.fixture()
def episodes() -> pd.DataFrame:
    rows = [
        # study 0: fixed 40 s / 50 s, the safe scheduler 42 s / 40 s: ratio 82/90
        trial(0, "fixed", 0, robot_s=40.0, contact=True, exact_m=0.0, kinect_m=0.05),
        trial(0, "fixed", 1, robot_s=50.0, kinect_m=0.07, excluded=True),
        trial(0, "policy_fast+ssm", 0, robot_s=42.0, idle_s=0.4, stop_s=1.0, violations=0.0, kinect_m=0.07),
        trial(0, "policy_fast+ssm", 1, robot_s=40.0, idle_s=0.6, stop_s=3.0, violations=2.0, kinect_m=0.02),
        # study 1: fixed 30 s, the safe scheduler 36 s: ratio 1.2
        trial(1, "fixed", 0, robot_s=30.0),
        trial(1, "policy_fast+ssm", 0, robot_s=36.0, idle_s=0.2, stop_s=2.0, violations=0.0),
    ]
    return pd.DataFrame(rows)


def test_the_table_counts_trials_and_averages_study_means(episodes: pd.DataFrame) -> None:
    table = safety_table(episodes).set_index("scheduler")
    fixed, safe = table.loc["fixed"], table.loc["policy_fast+ssm"]
    assert (fixed.studies, fixed.trials, fixed.contact_trials, fixed.under_8cm_exact) == (2, 3, 1, 1)
    # participant 1 of study 0 is excluded for tracking (its fixed trial): none of their trials counts
    assert (fixed.under_8cm_paper, fixed.paper_trials) == (1, 2)
    assert (safe.under_8cm_paper, safe.paper_trials) == (1, 2)
    assert fixed.robot_time_ratio == pytest.approx(1.0)
    assert safe.robot_time_ratio == pytest.approx((82 / 90 + 36 / 30) / 2)
    assert safe.idle_s == pytest.approx((0.5 + 0.2) / 2)
    assert safe.protective_stop_s == pytest.approx((2.0 + 2.0) / 2)
    assert (safe.ssm_violations, safe.ssm_violation_trials) == (2, 1)
    # not monitored is not zero
    assert math.isnan(fixed.protective_stop_s) and math.isnan(fixed.ssm_violations)


def test_rows_come_in_scene_then_arm_order(episodes: pd.DataFrame) -> None:
    other = episodes.assign(scene="row_far")
    both = pd.concat([other, episodes], ignore_index=True)
    table = safety_table(both, scenes=["default", "row_far"])
    assert list(zip(table.scene, table.scheduler)) == [
        ("default", "fixed"), ("default", "policy_fast+ssm"), ("row_far", "fixed"), ("row_far", "policy_fast+ssm")]


def test_a_study_without_fixed_has_no_ratio(episodes: pd.DataFrame) -> None:
    table = safety_table(episodes[~((episodes.replicate == 1) & (episodes.scheduler == "fixed"))])
    safe = table.set_index("scheduler").loc["policy_fast+ssm"]
    assert safe.robot_time_ratio == pytest.approx(82 / 90)


def test_the_goals_say_which_are_missed_and_by_how_much(episodes: pd.DataFrame) -> None:
    goals = goals_table(safety_table(episodes)).iloc[0]
    assert not goals.goals_met and not goals.met
    assert "contact" not in goals.shortfall                       # no contact in the safe scheduler's trials
    assert "1 of 2 trials under 8 cm" in goals.shortfall
    ratio = (82 / 90 + 36 / 30) / 2
    assert f"robot time {ratio:.3f} x fixed, {ratio - 1.05:.3f} over 1.05" in goals.shortfall
    assert "idle" not in goals.shortfall                          # 0.35 s <= 0.46 s
    assert "2 of the 100 studies needed" in goals.shortfall



def test_the_goals_bound_each_rate_by_the_upper_end_of_its_wilson_interval(episodes: pd.DataFrame) -> None:
    from scipy.stats import binomtest

    goals = goals_table(safety_table(episodes)).iloc[0]  # the safe scheduler: 0 contacts in 3 trials,
    wilson_high = binomtest(0, 3).proportion_ci(confidence_level=0.95, method="wilson").high  # 1 of 2 under 8 cm
    assert goals.contact_rate_ci_high == pytest.approx(wilson_high)
    assert goals.under_8cm_paper_rate_ci_high == pytest.approx(
        binomtest(1, 2).proportion_ci(confidence_level=0.95, method="wilson").high)
    # the rule of three's neighbourhood: no event in 2,600 trials bounds the rate near 3 / 2,600
    rows = [trial(r, "policy_fast+ssm", p, robot_s=40.0, idle_s=0.3, stop_s=0.0, violations=0.0)
            for r in range(100) for p in range(26)]
    many = goals_table(safety_table(pd.DataFrame(rows))).iloc[0]
    assert 3 / 2600 < many.contact_rate_ci_high < 4 / 2600 and many.contact_rate_ci_high < goals.contact_rate_ci_high


def test_the_figure_draws_every_scheduler_in_every_scene_it_ran_and_the_goal_region(episodes: pd.DataFrame) -> None:
    from analysis.safety_figure import goals_figure

    table = safety_table(pd.concat([episodes, episodes.assign(scene="row_far")], ignore_index=True))
    rates, times = goals_figure(table, 1.05, MAX_IDLE_S).axes
    assert [t.get_text() for t in rates.get_legend().get_texts()] == ["fixed", "policy_fast+ssm"]
    assert [t.get_text() for t in rates.get_yticklabels()] == ["default", "row_far"]
    points = [container.lines[0].get_xdata() for container in rates.containers]
    assert [len(x) for x in points] == [2, 2]  # one point per scene, per scheduler
    assert any(len(c.get_offsets()) == 2 for c in times.collections)  # the safe scheduler in both scenes
    assert [c.get_label() for c in times.collections if c.get_label().startswith("goals:")] == [
        f"goals: ratio <= 1.05, idle <= {MAX_IDLE_S:g} s"]


def test_a_scheduler_meeting_every_goal_in_enough_studies_is_met() -> None:
    rows = [trial(r, s, 0, robot_s=40.0, idle_s=MAX_IDLE_S, stop_s=0.0, violations=0.0, scene="row_far")
            for r in range(20) for s in ("fixed", "policy_fast+ssm")]
    goals = goals_table(safety_table(pd.DataFrame(rows))).iloc[0]
    assert goals.goals_met and goals.met and goals.shortfall == "-" and goals.studies_needed == 20
    fewer = goals_table(safety_table(pd.DataFrame(rows[:-2]))).iloc[0]
    assert fewer.goals_met and not fewer.met and "19 of the 20 studies needed" in fewer.shortfall


def test_a_stalled_trial_is_counted_and_misses_the_goal() -> None:
    rows = [trial(r, s, 0, robot_s=40.0, idle_s=0.3, stop_s=0.0, violations=0.0, scene="row_far")
            for r in range(20) for s in ("fixed", "policy_fast+ssm")]
    # odd rows are the safe scheduler's, even ones fixed's
    rows[3]["end_reason"], rows[7]["end_reason"], rows[0]["end_reason"] = "stalled", "time_limit", "stalled"
    table = safety_table(pd.DataFrame(rows)).set_index("scheduler")
    assert table.loc["policy_fast+ssm", "not_completed_trials"] == 2 and table.loc["fixed", "not_completed_trials"] == 1
    goals = goals_table(table.reset_index()).iloc[0]
    assert not goals.goals_met and goals.shortfall == "2 of 20 trials stalled or ran to the time limit (goal 0)"
    unknown = pd.DataFrame(rows).drop(columns="end_reason")  # a record without end reasons counts none
    assert (safety_table(unknown)["not_completed_trials"] == 0).all()


# --- the folder reader ---------------------------------------------------------------------------


def _study(folder: Path, rows: list[dict], conditions: list[str], status: str = "complete") -> None:
    folder.mkdir(parents=True)
    (folder / "manifest.json").write_text(json.dumps({"status": status, "conditions": conditions}))
    frame = pd.DataFrame(rows)
    frame.to_csv(folder / "episodes.csv", index=False)


def _evaluation(root: Path) -> None:
    root.mkdir()
    (root / "safety_study.json").write_text(json.dumps({"scenes": ["default"], "participants": 1, "seed": 0}))
    for arm, conditions, count in (("off", ["fixed", "policy"], 2), ("ssm", ["policy"], 2),
                                   ("safe", ["policy_fast"], 3)):
        parent = root / "default" / arm
        parent.mkdir(parents=True)
        studies = [{"replicate": r, "seed": 10 + r, "folder": f"replicate-{r:03d}-seed-{10 + r}"}
                   for r in range(count)]
        (parent / "replicates.json").write_text(json.dumps({"studies": studies}))
        for r, study in enumerate(studies):
            rows = [{"participant": 0, "condition": c, "contact": False, "kinect_min_distance_m": 0.2,
                     "tracking_excluded": False, "min_distance_m": 0.2, "robot_duration_s": 40.0 + r + i,
                     "idle_s": 0.1, "protective_stop_s": NAN if arm == "off" else 1.0,
                     "ssm_violations": NAN if arm == "off" else 0} for i, c in enumerate(conditions)]
            _study(parent / study["folder"], rows, conditions, "complete" if (arm, r) != ("ssm", 1) else "interrupted")


def test_the_reader_pairs_the_arms_of_a_replicate_and_leaves_out_unfinished_studies(tmp_path: Path) -> None:
    root = tmp_path / "eval"
    _evaluation(root)
    frame, scenes, left_out = read_episodes(root)
    assert scenes == ["default"] and left_out == 1
    assert sorted(frame.scheduler.unique()) == ["fixed", "policy", "policy+ssm", "policy_fast+ssm"]
    table = safety_table(frame, scenes).set_index("scheduler")
    assert table.loc["policy+ssm"].studies == 1
    assert table.loc["policy+ssm"].robot_time_ratio == pytest.approx(40.0 / 40.0)
    assert table.loc["policy"].robot_time_ratio == pytest.approx((41 / 40 + 42 / 41) / 2)
    # the goal arm's third replicate has no fixed beside it: counted, but not in the ratio
    assert table.loc["policy_fast+ssm"].studies == 3 and table.loc["policy_fast+ssm"].trials == 3
    assert table.loc["policy_fast+ssm"].robot_time_ratio == pytest.approx((40 / 40 + 41 / 41) / 2)
    assert table.loc["policy_fast+ssm"].ratio_studies == 2 and table.loc["policy"].ratio_studies == 2
    goals = goals_table(table.reset_index())
    assert goals.set_index("scheduler").loc["policy_fast+ssm", "ratio_studies"] == 2


def test_the_paper_exclusion_is_per_study_not_pooled_over_the_arms(tmp_path: Path) -> None:
    """A participant whose off-arm trial lost the hand too long leaves that study's paper count, not
    the goal arm's (the arms run other replicate counts: pooling would let those decide the goal)."""
    root = tmp_path / "eval"
    _evaluation(root)
    off = root / "default" / "off" / "replicate-000-seed-10" / "episodes.csv"
    table = pd.read_csv(off)
    table["tracking_excluded"] = True
    table.to_csv(off, index=False)
    safe = root / "default" / "safe" / "replicate-000-seed-10" / "episodes.csv"
    near = pd.read_csv(safe).assign(kinect_min_distance_m=0.05)
    near.to_csv(safe, index=False)
    frame, scenes, _ = read_episodes(root)
    result = safety_table(frame, scenes).set_index("scheduler")
    assert result.loc["fixed"].paper_trials == 1 and result.loc["fixed"].under_8cm_paper == 0  # replicate 1 only
    assert result.loc["policy_fast+ssm"].paper_trials == 3 and result.loc["policy_fast+ssm"].under_8cm_paper == 1
    line = write_tables(root, root)
    assert "(6 studies, 1 not complete left out)" in line  # off 2 + ssm 1 + safe 3: a study is an arm of a replicate
    assert {"safety_table.csv", "safety_goals.csv", "safety_table.md", "safety_goals.png"} <= {
        p.name for p in root.iterdir()}
    assert (root / "safety_goals.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "policy_fast+ssm" in (root / "safety_table.md").read_text()


# --- exit status 2, one line --------------------------------------------------------------------


def _run(*args: object) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, *map(str, args)], capture_output=True, text=True, timeout=600, cwd=REPO)


def _one_line_error(result: subprocess.CompletedProcess, *words: str) -> None:
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.stderr, result.stderr
    for word in words:
        assert word in lines[0]


def test_the_table_of_a_folder_that_is_not_an_evaluation_exits_2(tmp_path: Path) -> None:
    _one_line_error(_run("-m", "analysis.safety_table", tmp_path), "safety_study.json")


@pytest.mark.parametrize(("args", "words"), [
    (("--scenes", "default,nowhere"), ("'nowhere'", "is not a scene", "boxes_8_tight")),
    (("--replicates-default", "0"), ("--replicates-default", "0")),
    (("--participants", "two"), ("--participants", "'two'")),
])
def test_a_mistake_in_the_options_exits_2_before_any_study(tmp_path: Path, args, words) -> None:
    out = tmp_path / "eval"
    _one_line_error(_run(TOOL, "--out", out, *args), *words)
    assert not out.exists()


def test_an_occupied_folder_or_other_options_exit_2(tmp_path: Path) -> None:
    occupied = tmp_path / "occupied"
    occupied.mkdir()
    (occupied / "notes.txt").write_text("mine")
    _one_line_error(_run(TOOL, "--out", occupied, "--scenes", "default"), "not empty", str(occupied))
    earlier = tmp_path / "earlier"
    earlier.mkdir()
    (earlier / "safety_study.json").write_text(json.dumps({"participants": 26, "seed": 0, "scenes": []}))
    _one_line_error(_run(TOOL, "--out", earlier, "--participants", "3", "--scenes", "default"),
                    "participants = 26, this call 3")


# --- the runner, with a stand-in trial: resumable, table at the end -------------------------------


@pytest.fixture(scope="module")
def tool():
    spec = importlib.util.spec_from_file_location("safety_study_under_test", TOOL)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def stand_in_trial(config, participant: int, condition: str) -> SimpleNamespace:
    """Every metric, from the condition and the seed (no simulation)."""
    rng = np.random.default_rng([config.study.seed, participant])
    metrics = {name: 0.0 for name in METRIC_NAMES}
    metrics.update(robot_duration_s=40.0 + 5.0 * (condition != "fixed") + rng.random(), idle_s=0.3,
                   kinect_min_distance_m=0.2, min_distance_m=0.2, contact=False, collided=False,
                   tracking_excluded=False, completed=True, end_reason="completed",
                   protective_stop_s=1.0 if config.safety.on else NAN,
                   ssm_violations=0 if config.safety.on else NAN)
    return SimpleNamespace(metrics=metrics, log=pd.DataFrame({"t_s": [0.0, 0.02]}), sim_steps=2)


def failing_trial(config, participant: int, condition: str) -> SimpleNamespace:
    if participant == 1:
        raise RuntimeError("participant 1 fell over")
    return stand_in_trial(config, participant, condition)


def test_a_second_call_finishes_what_is_missing_and_writes_the_table(tool, tmp_path: Path, capsys) -> None:
    out = tmp_path / "eval"
    args = ["--out", str(out), "--scenes", "default,row_far", "--comparison-default", "1", "--comparison-varied", "1",
            "--replicates-default", "2", "--replicates-varied", "1", "--participants", "2", "--jobs", "1"]
    assert tool.main(args, trial_fn=failing_trial) == 1
    assert tool.main(args, trial_fn=stand_in_trial) == 0
    table = pd.read_csv(out / "safety_table.csv")
    trials = table.set_index(["scene", "scheduler"])["trials"]
    assert trials[("default", "fixed")] == 2 and trials[("default", "policy_fast+ssm")] == 4
    assert trials[("row_far", "policy_fast+ssm")] == 2
    assert set(table.scheduler) == {"fixed", "plan", "policy", "policy_fast", "policy+ssm", "policy_fast+ssm"}
    index = json.loads((out / "safety_study.json").read_text())
    assert index["scenes"] == ["default", "row_far"]
    assert index["replicates"] == {"default": {"off": 1, "ssm": 1, "safe": 2}, "row_far": {"off": 1, "ssm": 1, "safe": 1}}
    seeds = {arm: [s["seed"] for s in json.loads((out / "default" / arm / "replicates.json").read_text())["studies"]]
             for arm in ("off", "ssm", "safe")}
    assert seeds["off"] == seeds["ssm"] == seeds["safe"][:1]  # the first replicates pair across arms
    fewer = [*args, "--replicates-default", "1"]  # the last of a repeated option counts
    assert tool.main(fewer, trial_fn=stand_in_trial) == 2
    error = capsys.readouterr().err
    assert ("default/safe: cannot finish or grow it, replicates.json has replicates = 2, now 1; a replicates "
            "folder grows but does not shrink: pass --replicates-default 2 or more" in error)
    row_far = out / "row_far" / "safe" / "replicates.json"
    before = json.loads(row_far.read_text())["studies"]
    grown = [*args, "--replicates-varied", "2"]  # a larger K adds a study after the one there
    assert tool.main(grown, trial_fn=stand_in_trial) == 0
    after = json.loads(row_far.read_text())["studies"]
    assert len(before) == 1 and after[:1] == before and len(after) == 2
    table = pd.read_csv(out / "safety_table.csv").set_index(["scene", "scheduler"])["trials"]
    assert table[("row_far", "policy_fast+ssm")] == 4 and table[("default", "policy_fast+ssm")] == 4
    tampered = json.loads(row_far.read_text())
    tampered["studies"][0]["seed"] += 1
    row_far.write_text(json.dumps(tampered))
    assert tool.main(grown, trial_fn=stand_in_trial) == 2  # refused before the default scene's studies
    assert ("row_far/safe: cannot finish or grow it, replicates.json lists other studies than its base seed gives"
            in capsys.readouterr().err)


def test_a_shrunk_arm_is_refused_naming_the_option_that_sets_it(tool, tmp_path: Path) -> None:
    from teaming.study.replicates import planned_index

    out = tmp_path / "eval"

    def batches(*counts: str) -> list:
        return tool.plan(tool.build_parser().parse_args(["--out", str(out), "--scenes", "row_far", "--participants",
                                                         "2", *counts]))

    for scene, arm, config, count in batches("--comparison-varied", "2", "--replicates-varied", "3"):
        (out / scene / arm).mkdir(parents=True)
        (out / scene / arm / "replicates.json").write_text(json.dumps(planned_index(config, count, out / scene / arm)))
    (out / "safety_study.json").write_text(json.dumps({"participants": 2, "seed": 0, "scenes": ["row_far"]}))
    record = {"participants": 2, "seed": 0}
    tool.check_folder(out, batches("--comparison-varied", "2", "--replicates-varied", "4"), record)  # grows: fine
    with pytest.raises(ValueError, match=r"row_far/off: .* pass --comparison-varied 2 or more"):
        tool.check_folder(out, batches("--comparison-varied", "1", "--replicates-varied", "3"), record)
    with pytest.raises(ValueError, match=r"row_far/safe: .* pass --replicates-varied 3 or more"):
        tool.check_folder(out, batches("--comparison-varied", "2", "--replicates-varied", "2"), record)
    with pytest.raises(ValueError, match="seed = 0, this call 5"):
        tool.check_folder(out, batches("--comparison-varied", "2"), {"participants": 2, "seed": 5})
