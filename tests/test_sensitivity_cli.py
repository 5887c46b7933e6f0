"""``python -m analysis.sensitivity``: the whole pipeline on a fake study whose answer is known, resuming
without running a point twice, the one-line refusals, ``--list-factors``, and one tiny real run."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from analysis import sensitivity, sensitivity_effects
from teaming.metrics import METRIC_NAMES
from teaming.seeds import trial_seed_sequence
from teaming.study.sensitivity import DEFAULT_FACTORS

CALLS: list[tuple[int, int, str]] = []
"""(study seed, participant, condition) of every fake trial run in this process."""
FACTORS = "planning_time_s,switch_prob,tracker_noise_m"
ARGS = ("--participants", "2", "--factors", FACTORS, "--trajectories", "3", "--sobol-samples", "4", "--top", "2",
        "--jobs", "1", "--seed", "5", "--quiet")


def fake_trial(config, participant: int, condition: str) -> SimpleNamespace:
    """A study whose answer is known: plan's robot time grows 20 s per s of planning time, plan's
    collision time 2 % per unit of the mean switch_prob; nothing reads the tracker noise. The
    per-trial noise comes from the trial's seed, the same at every point (common random numbers)."""
    CALLS.append((config.study.seed, participant, condition))
    noise = float(np.random.default_rng(trial_seed_sequence(config.study.seed, participant, condition)).normal())
    plan = condition == "plan"
    robot = 46.0 + noise + (20.0 * config.motion.planning_time_s if plan else 0.0)
    metrics: dict = {name: 0.0 for name in METRIC_NAMES}
    metrics.update(robot_duration_s=robot, total_duration_s=robot + 10.0, human_duration_s=55.0 + noise,
                   idle_s=1.0 + noise, kinect_collision_pct=2.0 * config.human.switch_prob.mean if plan else 0.0,
                   collision_pct=0.0, kinect_min_distance_m=0.2 + 0.01 * noise, min_distance_m=0.1,
                   collided=False, contact=plan and participant == 0, tracking_excluded=False, completed=True,
                   untracked_pct=1.0, end_reason="done")
    return SimpleNamespace(metrics=metrics, log=pd.DataFrame({"t_s": [0.0, 0.02]}), sim_steps=2)


@pytest.fixture(scope="module")
def analysed(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("sens") / "out"
    CALLS.clear()
    assert sensitivity.main([*ARGS, "--out", str(out)], trial_fn=fake_trial) == 0
    return out


def _table(out: Path) -> pd.DataFrame:
    return pd.read_csv(out / "sensitivity.csv").set_index(["outcome", "factor"])


def test_morris_finds_the_one_factor_each_outcome_depends_on(analysed: Path) -> None:
    table = _table(analysed)
    assert table.loc[("o3_robot_duration_s", "planning_time_s"), "mu_star"] == pytest.approx(20.0 * (1.5 - 0.25))
    assert table.loc[("o1_collision_pct", "switch_prob"), "mu_star"] == pytest.approx(2.0 * (0.8 - 0.15))
    for outcome, other in (("o3_robot_duration_s", "switch_prob"), ("o3_robot_duration_s", "tracker_noise_m"),
                           ("o1_collision_pct", "planning_time_s"), ("o1_collision_pct", "tracker_noise_m")):
        assert table.loc[(outcome, other), "mu_star"] == pytest.approx(0.0, abs=1e-9)


def test_sobol_runs_on_the_top_factors_and_finds_the_same_answer(analysed: Path) -> None:
    table = _table(analysed)
    design = json.loads((analysed / "design.json").read_text())
    assert sorted(design["sobol"]["names"]) == ["planning_time_s", "switch_prob"]
    assert table.loc[("o3_robot_duration_s", "switch_prob"), "ST"] == pytest.approx(0.0, abs=1e-9)
    assert table.loc[("o3_robot_duration_s", "planning_time_s"), "ST"] > 0.5
    assert table.loc[("o1_collision_pct", "planning_time_s"), "ST"] == pytest.approx(0.0, abs=1e-9)
    assert table.loc[("o1_collision_pct", "tracker_noise_m"), ["S1", "ST"]].isna().all()  # not in Sobol


def test_the_outputs_are_written(analysed: Path) -> None:
    design = json.loads((analysed / "design.json").read_text())
    assert design["common_random_numbers"] and design["morris"]["points"] == 3 * 4
    assert np.array(design["morris"]["samples"]).shape == (12, 3)
    assert (analysed / "morris" / "point-0011" / "episodes.csv").exists()
    assert len(pd.read_csv(analysed / "sobol" / "outcomes.csv")) == 4 * (2 + 2)
    assert (analysed / "figures" / "tornado-o3_robot_duration_s.png").stat().st_size > 0
    seeds = {json.loads((p / "manifest.json").read_text())["seed"] for p in (analysed / "morris").glob("point-*")}
    assert seeds == {design["study_seed"]}  # common random numbers: one study seed


def test_the_report_ranks_each_outcomes_factors_from_the_table(analysed: Path) -> None:
    text = (analysed / "sensitivity.md").read_text()
    section = text.split("## `o3_robot_duration_s`")[1].split("\n## ")[0]
    rows = [line for line in section.splitlines() if line.startswith("| `")]
    assert rows[0].startswith("| `planning_time_s` | 25 +- ")  # 20 s per s over 1.25 s, first
    assert "in the paper's direction (> 0) at 12 of 12 points" in section  # plan slower at every point
    assert "Sobol over `planning_time_s`, `switch_prob`" in text or "Sobol over `switch_prob`, `planning_time_s`" in text
    assert "![tornado](figures/tornado-o3_robot_duration_s.png)" in section
    null = text.split("## `o5_human_duration_s`")[1].split("\n## ")[0]
    assert "paper's direction" not in null  # a null's |difference| has no direction


def test_a_rerun_runs_no_point_twice_and_resumes_a_broken_one(analysed: Path) -> None:
    before = (analysed / "sensitivity.csv").read_text()
    CALLS.clear()
    assert sensitivity.main([*ARGS, "--out", str(analysed)], trial_fn=fake_trial) == 0
    assert CALLS == []
    trial = next((analysed / "morris" / "point-0004").glob("trials/*.json"))
    trial.unlink()
    manifest = analysed / "morris" / "point-0004" / "manifest.json"
    manifest.write_text(json.dumps({**json.loads(manifest.read_text()), "status": "interrupted"}))
    assert sensitivity.main([*ARGS, "--out", str(analysed)], trial_fn=fake_trial) == 0
    assert len(CALLS) == 1
    assert (analysed / "sensitivity.csv").read_text() == before


def test_a_rerun_with_another_design_is_refused(analysed: Path, capsys: pytest.CaptureFixture) -> None:
    args = [a if a != "5" else "6" for a in ARGS]
    assert sensitivity.main([*args, "--out", str(analysed)], trial_fn=fake_trial) == 2
    assert "disagrees at" in capsys.readouterr().err


def _cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "analysis.sensitivity", *args], capture_output=True, text=True,
                          cwd=cwd, timeout=300)


def test_list_factors_prints_one_factor_a_line_name_first(tmp_path: Path) -> None:
    run = _cli("--list-factors", cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    lines = run.stdout.splitlines()
    assert [line.split()[0] for line in lines] == [f.name for f in DEFAULT_FACTORS]
    assert all("source:" in line for line in lines)
    assert "[0.033, 0.1] s" in lines[[f.name for f in DEFAULT_FACTORS].index("tracker_latency_s")]


def test_help_names_every_option(tmp_path: Path) -> None:
    run = _cli("--help", cwd=tmp_path)
    assert run.returncode == 0
    for option in ("--list-factors", "--factors", "--trajectories", "--participants", "--seed", "--jobs", "--executor",
                   "--out", "--sobol-samples", "--no-sobol", "--top"):
        assert option in run.stdout


@pytest.mark.parametrize("args, expected", [
    (("--factors", "swich_prob"), "did you mean 'switch_prob'"),
    (("--trajectories", "1"), "--trajectories"),
    (("--sobol-samples", "6"), "power of 2"),
    (("--factors", "switch_prob,planning_time_s", "--top", "3"), "--top 3"),
    (("missing.toml",), "no such experiment file"),
    (("bad.toml",), "[tracker] latency_s"),
    (("twoconditions.toml",), "missing policy"),
    (("--seed", "-1"), "--seed -1"),
], ids=["unknown-factor", "one-trajectory", "sobol-not-power-of-2", "top-too-large", "no-config", "bad-config",
        "conditions", "seed"])
def test_a_mistake_exits_2_with_one_line_before_any_work(tmp_path: Path, args: tuple, expected: str) -> None:
    (tmp_path / "bad.toml").write_text("[tracker]\nlatency_s = -1.0\n")
    (tmp_path / "twoconditions.toml").write_text('[study]\nconditions = ["fixed", "plan"]\n')
    run = _cli(*args, "--out", "out", cwd=tmp_path)
    assert run.returncode == 2
    assert len(run.stderr.strip().splitlines()) == 1 and expected in run.stderr, run.stderr
    assert not (tmp_path / "out").exists()


@pytest.mark.slow
def test_a_tiny_real_analysis_runs_end_to_end(tmp_path: Path) -> None:
    """Real trials: 1 participant, 2 trajectories of 3 factors (8 studies of 3 trials), no Sobol."""
    run = _cli("--participants", "1", "--trajectories", "2", "--factors",
               "switch_prob,tracker_latency_s,planning_time_s", "--no-sobol", "--jobs", "2", "--quiet",
               "--out", "out", cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    table = pd.read_csv(tmp_path / "out" / "sensitivity.csv")
    assert len(table) == 3 * len(sensitivity_effects.OUTCOME_NAMES)
    assert table["S1"].isna().all()
    durations = table[table["outcome"] == "o3_robot_duration_s"]
    assert durations["mu_star"].notna().all() and (durations["blocks"] == 2).all()
