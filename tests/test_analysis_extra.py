"""Without the ``analysis`` extra, every analysis CLI stops before any work: exit 2 and one line naming
the missing module and the install command, never a traceback after the reading or the running."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from analysis import cli, populations, replicate, safety_table, sensitivity, stats, teleop_kinds

REAL_FIND_SPEC = importlib.util.find_spec


@pytest.fixture
def without_pingouin(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "pingouin" else REAL_FIND_SPEC(name, *a))


def test_the_complaint_names_the_missing_module_and_the_extra(without_pingouin: None) -> None:
    message = cli.missing_extra()
    assert message is not None and "pingouin" in message and 'pip install "teaming[analysis]"' in message
    assert "matplotlib" not in message


def test_with_the_extra_installed_there_is_no_complaint() -> None:
    assert cli.missing_extra() is None


@pytest.mark.parametrize("main, argv", [
    (stats.main, ["{folder}"]),
    (replicate.main, ["{folder}"]),
    (populations.main, ["{folder}", "--out", "{folder}/out"]),
    (safety_table.main, ["{folder}"]),
    (teleop_kinds.main, ["{folder}"]),
])
def test_an_analysis_cli_stops_in_one_line_before_reading(without_pingouin: None, tmp_path: Path, main, argv,
                                                          capsys: pytest.CaptureFixture) -> None:
    status = main([a.format(folder=tmp_path / "nothing-here") for a in argv])
    err = capsys.readouterr().err
    assert status == 2
    assert err.count("\n") == 1 and "pingouin not installed" in err and "Traceback" not in err
    assert not (tmp_path / "nothing-here").exists()  # the folder was never looked at: no other complaint came first


def test_the_sensitivity_sweep_runs_no_study_without_the_extra(without_pingouin: None, tmp_path: Path,
                                                                capsys: pytest.CaptureFixture) -> None:
    def no_trial(*args, **kwargs):
        raise AssertionError("a trial ran")

    status = sensitivity.main(["--participants", "2", "--factors", "switch_prob,planning_time_s", "--trajectories",
                               "2", "--no-sobol", "--jobs", "1", "--quiet", "--out", str(tmp_path / "out")],
                              trial_fn=no_trial)
    err = capsys.readouterr().err
    assert status == 2 and err.count("\n") == 1 and "pingouin" in err
    assert not (tmp_path / "out").exists()


def test_listing_the_factors_needs_no_extra(without_pingouin: None, capsys: pytest.CaptureFixture) -> None:
    assert sensitivity.main(["--list-factors"]) == 0
    assert capsys.readouterr().out.startswith("switch_prob")
