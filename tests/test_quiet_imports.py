"""No import prints pybullet's build-time banner: a module a user imports, or a command line's
one-line error, must leave stderr clean (each import in a fresh interpreter)."""

from __future__ import annotations

import subprocess
import sys

import pytest

MODULES = ("teaming", "teaming.sim", "teaming.teleop", "teaming.teleop.scene", "teaming.envs", "teaming.viewing",
           "teaming.run", "teaming.view", "teaming.episode", "teaming.study", "analysis.report", "analysis.seeds",
           "analysis.timeline", "analysis.stats")


@pytest.mark.parametrize("module", MODULES)
def test_importing_prints_nothing(module: str) -> None:
    done = subprocess.run([sys.executable, "-P", "-c", f"import {module}"], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stderr == "" and done.stdout == ""
