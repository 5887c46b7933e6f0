"""A user's own scheduler, registered from outside the package through ``[study] plugins``, runs
through ``python -m teaming.run`` with its own config section, in worker processes too."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pandas as pd
import pytest

PLUGIN = textwrap.dedent('''
    """A lab's own scheduler: fixed's blind stamping, in an order its own config section gives."""
    from dataclasses import dataclass

    from teaming.schedulers import register, scheduler_class

    @dataclass(frozen=True)
    class GivenOrderConfig:
        order: tuple[int, ...] = (3, 2, 1, 0)

    @register("given_order")
    class GivenOrder(scheduler_class("fixed")):
        config_section = "given_order"
        config_class = GivenOrderConfig

        def __init__(self, motion=None, given_order=None, **_):
            super().__init__(motion)
            self.given = given_order or GivenOrderConfig()

        def reset(self, task, rng):
            super().reset(task, rng)
            self.order = list(self.given.order)
''')


def _cli(cwd: Path, *args: object) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    return subprocess.run([sys.executable, "-P", "-m", "teaming.run", *map(str, args)], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=900)


@pytest.fixture
def lab(tmp_path: Path) -> Path:
    """A user's folder outside the package: a plugin module beside an experiment that names it."""
    (tmp_path / "lab_schedulers.py").write_text(PLUGIN)
    (tmp_path / "study.toml").write_text(textwrap.dedent('''
        [study]
        participants = 1
        conditions = ["fixed", "given_order"]
        plugins = ["lab_schedulers"]

        [given_order]
        order = [1, 0, 3, 2]
    '''))
    return tmp_path


@pytest.mark.slow
def test_a_plugin_scheduler_runs_through_the_cli_in_worker_processes(lab: Path) -> None:
    out = lab / "results"
    done = _cli(lab, "study.toml", "--jobs", "2", "--quiet", "--out", out)
    assert done.returncode == 0, done.stderr[-3000:]
    episodes = pd.read_csv(out / "episodes.csv")
    assert sorted(episodes.condition) == ["fixed", "given_order"]
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["config"]["given_order"] == {"order": [1, 0, 3, 2]}
    assert manifest["config"]["study"]["plugins"] == [str((lab / "lab_schedulers.py").resolve())]
    log = pd.read_parquet(out / "steps" / "0-given_order.parquet")  # the boxes in the order the robot went
    assert list(dict.fromkeys(log.robot_goal_box.dropna().astype(int))) == [1, 0, 3, 2]


def test_a_plugin_that_cannot_be_imported_is_one_line_before_any_trial(tmp_path: Path) -> None:
    (tmp_path / "study.toml").write_text('[study]\nparticipants = 1\nplugins = ["no_such_lab_module"]\n')
    done = _cli(tmp_path, "study.toml", "--out", tmp_path / "out")
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "[study] plugins" in lines[0] and "cannot import 'no_such_lab_module'" in lines[0]
    assert not (tmp_path / "out").exists()


def test_a_section_of_an_unregistered_scheduler_is_unknown(tmp_path: Path) -> None:
    (tmp_path / "study.toml").write_text("[study]\nparticipants = 1\n[given_order]\norder = [0, 1, 2, 3]\n")
    done = _cli(tmp_path, "study.toml", "--out", tmp_path / "out")
    assert done.returncode == 2
    assert "[given_order]: unknown section" in done.stderr


SCENARIO_PLUGIN = textwrap.dedent('''
    """A lab's own scenario in one file: its trial, metrics and conditions, and one registration."""
    from dataclasses import dataclass

    import numpy as np
    import pandas as pd

    from teaming.scenarios import Scenario, register_scenario

    METRICS = ("reaction_s", "hit")
    HERE = __name__


    @dataclass(frozen=True)
    class ReactionConfig:
        mean_s: float = 0.3


    @dataclass
    class Result:
        metrics: dict
        log: pd.DataFrame
        sim_steps: int


    def conditions():
        return ("cue", "no_cue")


    def run_trial(config, participant, condition):
        rng = np.random.default_rng([config.study.seed, participant, len(condition)])
        reaction = config.reaction.mean_s * (0.8 if condition == "cue" else 1.0) + rng.normal(0, 0.01)
        log = pd.DataFrame({"t_s": [0.0, reaction]})
        return Result({"reaction_s": float(reaction), "hit": bool(reaction < 0.3)}, log, 2)


    register_scenario(Scenario(
        name="reaction", trial=f"{HERE}:run_trial", metrics=f"{HERE}:METRICS", summary=f"{HERE}:METRICS",
        conditions=f"{HERE}:conditions", condition_kind="reaction condition",
        sections=(("reaction", f"{HERE}:ReactionConfig"),), all_conditions_by_default=True))
''')


@pytest.mark.slow
def test_a_scenario_in_one_plugin_file_runs_through_the_cli_runner_and_workers(tmp_path: Path) -> None:
    (tmp_path / "reaction_task.py").write_text(SCENARIO_PLUGIN)
    (tmp_path / "study.toml").write_text(textwrap.dedent('''
        [study]
        scenario = "reaction"
        participants = 3
        plugins = ["reaction_task"]

        [reaction]
        mean_s = 0.4
    '''))
    out = tmp_path / "results"
    done = _cli(tmp_path, "study.toml", "--jobs", "2", "--quiet", "--out", out)
    assert done.returncode == 0, done.stderr[-3000:]
    episodes = pd.read_csv(out / "episodes.csv")
    assert len(episodes) == 6 and set(episodes.condition) == {"cue", "no_cue"}
    assert episodes.reaction_s.between(0.25, 0.5).all()
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["config"]["reaction"] == {"mean_s": 0.4} and manifest["metric_names"] == ["reaction_s", "hit"]
