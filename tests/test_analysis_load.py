"""analysis.load: reading results folders, and one clear error for each broken one."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from analysis_synthetic import episodes_frame, write_results

from analysis.load import ResultsError, load_results


@pytest.fixture
def folder(tmp_path: Path) -> Path:
    return write_results(tmp_path / "study", episodes_frame(np.random.default_rng(1), 4))


def test_reads_manifest_and_episodes(folder: Path) -> None:
    results = load_results(folder)
    assert results.conditions == ("fixed", "plan", "policy")
    assert results.name == "synthetic" and results.source == "episodes.csv"
    assert len(results.episodes) == 12
    assert results.episodes["collided"].dtype == bool
    assert results.episodes["condition"].tolist()[:3] == ["fixed", "plan", "policy"]


def test_conditions_follow_the_manifest_order(tmp_path: Path) -> None:
    episodes = episodes_frame(np.random.default_rng(1), 3)
    folder = write_results(tmp_path / "s", episodes.sample(frac=1.0, random_state=3), conditions=("policy", "fixed", "plan"))
    results = load_results(folder)
    assert results.conditions == ("policy", "fixed", "plan")
    assert results.episodes["condition"].tolist()[:3] == ["policy", "fixed", "plan"]
    assert results.episodes["participant"].is_monotonic_increasing


def test_condition_without_any_trial_is_reported(tmp_path: Path) -> None:
    episodes = episodes_frame(np.random.default_rng(1), 3)
    folder = write_results(tmp_path / "s", episodes[episodes["condition"] != "plan"])
    results = load_results(folder)
    assert results.conditions == ("fixed", "policy") and results.empty_conditions == ("plan",)


def test_failed_trials_come_from_the_manifest(tmp_path: Path) -> None:
    episodes = episodes_frame(np.random.default_rng(1), 3)
    folder = write_results(tmp_path / "s", episodes.iloc[1:], failed=[(0, "fixed", "boom")])
    assert [t["error"] for t in load_results(folder).failed_trials] == ["boom"]


def test_parquet_is_preferred_when_present(folder: Path) -> None:
    pytest.importorskip("pyarrow")
    episodes = pd.read_csv(folder / "episodes.csv")
    episodes["idle_s"] = 123.0
    episodes.to_parquet(folder / "episodes.parquet")
    results = load_results(folder)
    assert results.source == "episodes.parquet" and (results.episodes["idle_s"] == 123.0).all()


def test_without_manifest_conditions_come_from_the_data(folder: Path) -> None:
    (folder / "manifest.json").unlink()
    results = load_results(folder)
    assert results.conditions == ("fixed", "plan", "policy") and results.manifest == {}


def test_text_booleans_are_parsed(folder: Path) -> None:
    episodes = pd.read_csv(folder / "episodes.csv")
    episodes["collided"] = np.where(episodes["collided"], "true", "false")
    episodes.to_csv(folder / "episodes.csv", index=False)
    assert load_results(folder).episodes["collided"].sum() == episodes["collided"].eq("true").sum()


@pytest.mark.parametrize(
    ("breakage", "message"),
    [
        ("missing_folder", "no such results folder"),
        ("a_file", "not a folder"),
        ("no_episodes", "no episodes.csv"),
        ("bad_manifest", "not readable JSON"),
        ("no_condition_column", "missing column(s) condition"),
        ("no_rows", "no trials"),
        ("duplicate_trial", "more than one 'plan' trial"),
        ("one_condition", "needs at least 2"),
        ("bad_bool", "column collided holds"),
    ],
)
def test_broken_folders_raise_one_line(folder: Path, breakage: str, message: str) -> None:
    target = folder
    episodes = pd.read_csv(folder / "episodes.csv")
    if breakage == "missing_folder":
        target = folder / "nope"
    elif breakage == "a_file":
        target = folder / "manifest.json"
    elif breakage == "no_episodes":
        (folder / "episodes.csv").unlink()
    elif breakage == "bad_manifest":
        (folder / "manifest.json").write_text("{not json")
    elif breakage == "no_condition_column":
        episodes.drop(columns="condition").to_csv(folder / "episodes.csv", index=False)
    elif breakage == "no_rows":
        episodes.iloc[:0].to_csv(folder / "episodes.csv", index=False)
    elif breakage == "duplicate_trial":
        pd.concat([episodes, episodes.iloc[[1]]]).to_csv(folder / "episodes.csv", index=False)
    elif breakage == "one_condition":
        episodes[episodes["condition"] == "plan"].to_csv(folder / "episodes.csv", index=False)
        (folder / "manifest.json").write_text(json.dumps({"conditions": ["plan"]}))
    elif breakage == "bad_bool":
        episodes.assign(collided="maybe").to_csv(folder / "episodes.csv", index=False)
    with pytest.raises(ResultsError) as error:
        load_results(target)
    assert message in str(error.value)
    assert "\n" not in str(error.value)
