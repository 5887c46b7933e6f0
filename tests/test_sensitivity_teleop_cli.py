"""``python -m analysis.sensitivity`` on a teleop config: the whole pipeline on a fake grasping study
whose answer is known, ``--list-factors`` and the one-line refusals through a subprocess, and one
tiny real grasping screen."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from analysis import sensitivity
from analysis.sensitivity_teleop import outcome_names
from teaming.seeds import trial_seed_sequence
from teaming.study.sensitivity.operator_table import OPERATOR_FACTORS
from teaming.teleop.tasks import GRASPING_METRIC_NAMES

REPO = Path(__file__).resolve().parent.parent
GRASPING = str(REPO / "experiments" / "teleop_grasping.toml")
FEEDING = str(REPO / "experiments" / "teleop_feeding.toml")
OBJECTS = ("canteen", "block", "glass")


def fake_grasp(config, participant: int, condition: str) -> SimpleNamespace:
    """A grasping study whose answer is known: blend's time grows 30 s per s of mean reaction time, its
    input 4 per unit of mean stick noise; policy reads neither; nothing reads the prediction scale.
    Noise from the trial's seed, the same at every point (common random numbers)."""
    noise = float(np.random.default_rng(trial_seed_sequence(config.study.seed, participant, condition)).normal())
    blend = condition == "blend"
    time_s = 15.0 + noise + (5.0 + 30.0 * config.operator.reaction_time_s_mean if blend else 0.0)
    input_ = 6.0 + 0.1 * noise + (4.0 * config.operator.input_noise_mean if blend else 0.0)
    metrics = {name: 0.0 for name in GRASPING_METRIC_NAMES}
    metrics.update(success_rate=1.0, completed_rate=1.0, total_time_s=time_s, total_input=input_,
                   time_to_first_assist_s=0.5)
    for i, name in enumerate(OBJECTS):
        metrics.update({f"{name}_total_time_s": time_s + i, f"{name}_total_input": input_ + 0.1 * i})
    return SimpleNamespace(metrics=metrics, log=pd.DataFrame({"t_s": [0.0, 0.02]}), sim_steps=2)


def test_a_fake_grasping_screen_finds_the_factor_each_effect_depends_on(tmp_path: Path) -> None:
    out = tmp_path / "out"
    args = [GRASPING, "--participants", "3", "--factors", "reaction_time_s,input_noise,prediction_scale",
            "--trajectories", "3", "--no-sobol", "--jobs", "1", "--seed", "5", "--quiet", "--out", str(out)]
    assert sensitivity.main(args, trial_fn=fake_grasp) == 0
    table = pd.read_csv(out / "sensitivity.csv").set_index(["outcome", "factor"])
    assert set(table.index.get_level_values("outcome")) == set(outcome_names("grasping"))
    assert table.loc[("g1_total_time_s", "reaction_time_s"), "mu_star"] == pytest.approx(30.0 * (0.6 - 0.2))
    assert table.loc[("g2_total_input", "input_noise"), "mu_star"] == pytest.approx(4.0 * (0.2 - 0.05))
    for outcome, other in (("g1_total_time_s", "input_noise"), ("g1_total_time_s", "prediction_scale"),
                           ("g2_total_input", "reaction_time_s"), ("g2_total_input", "prediction_scale")):
        assert table.loc[(outcome, other), "mu_star"] == pytest.approx(0.0, abs=1e-9)
    assert (out / "figures" / "tornado-g1_total_time_s.png").stat().st_size > 0
    assert (out / "figures" / "tornado-reproduced_G1.png").exists()


def _cli(*args: str, cwd: Path, timeout_s: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "analysis.sensitivity", *args], capture_output=True, text=True,
                          cwd=cwd, timeout=timeout_s)


@pytest.mark.parametrize("config, scenario", [(GRASPING, "teleop_grasping"), (FEEDING, "teleop_feeding")],
                         ids=["grasping", "feeding"])
def test_list_factors_prints_the_scenarios_operator_table(tmp_path: Path, config: str, scenario: str) -> None:
    run = _cli(config, "--list-factors", cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    lines = run.stdout.splitlines()
    assert [line.split()[0] for line in lines] == [f.name for f in OPERATOR_FACTORS[scenario]]
    assert all("source:" in line for line in lines)
    assert "[0.2, 0.6] s  [operator.reaction_time_s_mean" in lines[0]


@pytest.mark.parametrize("args, expected", [
    ((GRASPING, "--factors", "switch_prob"), "'switch_prob' is a factor of scenario 'gift_wrap'"),
    ((GRASPING, "--factors", "bite_localisation_error_m"), "of scenario 'teleop_feeding', not of 'teleop_grasping'"),
    ((FEEDING, "--factors", "reaction_tme_s"), "did you mean 'reaction_time_s'"),
    (("--factors", "speed_caps"), "'speed_caps' is a factor of scenario 'teleop_grasping'"),
    (("feedtwo.toml",), "missing policy, autonomy"),
    ((GRASPING, "--factors", "reliance,speed_caps", "--top", "3"), "--top 3"),
], ids=["gift-wrap-factor", "feeding-factor-for-grasping", "misspelt", "teleop-factor-for-gift-wrap",
        "teleop-conditions", "top-too-large"])
def test_a_mistake_exits_2_with_one_line_before_any_study(tmp_path: Path, args: tuple, expected: str) -> None:
    (tmp_path / "feedtwo.toml").write_text('[study]\nscenario = "teleop_feeding"\nconditions = ["direct", "blend"]\n')
    run = _cli(*args, "--out", "out", cwd=tmp_path)
    assert run.returncode == 2
    assert len(run.stderr.strip().splitlines()) == 1 and expected in run.stderr, run.stderr
    assert not (tmp_path / "out").exists()


@pytest.mark.slow
def test_a_tiny_real_grasping_screen_runs_end_to_end(tmp_path: Path) -> None:
    """Real trials: 2 participants, 2 trajectories of 3 factors (8 studies of 2 x 2 grasping trials)."""
    run = _cli(GRASPING, "--participants", "2", "--trajectories", "2", "--factors",
               "reaction_time_s,speed_caps,population", "--no-sobol", "--jobs", "2", "--quiet", "--out", "out",
               cwd=tmp_path, timeout_s=3600)  # 32 trials of 3 grasps: minutes on a busy machine
    assert run.returncode == 0, run.stderr
    table = pd.read_csv(tmp_path / "out" / "sensitivity.csv")
    assert len(table) == 3 * len(outcome_names("grasping"))
    effects = table[table["outcome"].isin(["g1_total_time_s", "g2_total_input"])]
    assert np.isfinite(effects["mu_star"]).all() and (effects["blocks"] == 2).all()
