"""Bad data and unfinished folders, through the CLIs as a user runs them: a warning line for a study
that has not finished, exit status 2 and one line for a cell that is not a number or for folders
that are not one study, and never the pybullet banner on stderr."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from analysis_synthetic import assert_one_line_error, episodes_frame, run, write_results

from analysis.load import load_results, unfinished_reason

CLIS = ("analysis.stats", "analysis.figures", "analysis.report")
METRICS = ("--metrics", "robot_duration_s,idle_s")


def edit_manifest(folder: Path, **fields) -> None:
    path = folder / "manifest.json"
    manifest = json.loads(path.read_text())
    for key, value in fields.items():
        if key == "study":
            manifest["config"]["study"].update(value)
        elif key == "config":
            for section, body in value.items():
                manifest["config"].setdefault(section, {}).update(body)
        else:
            manifest[key] = value
    path.write_text(json.dumps(manifest))


def folder_of(tmp_path: Path, name: str = "r", n: int = 4, seed: int = 0, **manifest) -> Path:
    folder = write_results(tmp_path / name, episodes_frame(np.random.default_rng(seed), n))
    if manifest:
        edit_manifest(folder, **manifest)
    return folder


# --- a study that has not finished -----------------------------------------------------------------


UNFINISHED = {
    "running": ({"status": "running", "finished_at": None, "study": {"participants": 6}},
                ["status 'running'", "12 of 18 planned trials"]),
    "interrupted": ({"status": "interrupted"}, ["status 'interrupted'"]),
    "short": ({"study": {"participants": 5}}, ["12 of 15 planned trials"]),
}


@pytest.mark.parametrize(("module", "case"), [("analysis.stats", "running"), ("analysis.figures", "interrupted"),
                                               ("analysis.report", "short"), ("analysis.report", "running")])
def test_an_unfinished_study_is_one_warning_line(module: str, case: str, tmp_path: Path) -> None:
    fields, words = UNFINISHED[case]
    folder = folder_of(tmp_path, **fields)
    result = run(module, str(folder), *METRICS)
    assert result.returncode == 0, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.stderr, result.stderr
    assert lines[0].startswith(f"python -m {module}: warning: {folder}: the study is not finished")
    assert all(word in lines[0] for word in words), lines[0]
    if module == "analysis.report":
        top = (folder / "report.md").read_text().splitlines()[:3]
        assert top[0].startswith("# Study report") and top[2].startswith("Warning: ") and words[0] in top[2]
    if module == "analysis.stats":
        assert "Warning: " in result.stdout.splitlines()[1]
        assert "Warning: " in (folder / "stats.md").read_text().splitlines()[2]


def test_a_failed_trial_makes_the_study_unfinished(tmp_path: Path) -> None:
    episodes = episodes_frame(np.random.default_rng(0), 4)
    episodes = episodes[~((episodes["participant"] == 1) & (episodes["condition"] == "plan"))]
    folder = write_results(tmp_path / "r", episodes, failed=[(1, "plan", "RuntimeError: boom")], participants=4)
    assert unfinished_reason(load_results(folder).manifest, len(episodes)) == (
        "status 'incomplete'; 11 of 12 planned trials have results; 1 trial failed")


@pytest.mark.parametrize("module", (*CLIS, "analysis.seeds"))
def test_a_finished_study_writes_nothing_on_stderr_not_even_the_pybullet_banner(module: str, tmp_path: Path) -> None:
    folder = folder_of(tmp_path)
    result = run(module, str(folder), *(METRICS if module != "analysis.seeds" else ()))
    assert result.returncode == 0, result.stderr
    assert "pybullet build time" not in result.stderr and result.stderr == "", result.stderr


def test_a_folder_without_manifest_is_not_called_unfinished(tmp_path: Path) -> None:
    folder = folder_of(tmp_path)
    (folder / "manifest.json").unlink()
    assert load_results(folder).unfinished is None


# --- a cell that is not a number --------------------------------------------------------------------


@pytest.mark.parametrize("module", (*CLIS, "analysis.seeds"))
def test_a_cell_that_is_not_a_number_is_one_line_naming_file_row_and_column(module: str, tmp_path: Path) -> None:
    folder = folder_of(tmp_path)
    episodes = (folder / "episodes.csv").read_text().splitlines()
    header = episodes[0].split(",")
    row = episodes[3].split(",")  # the third data row
    row[header.index("idle_s")] = "n/a (video lost)"
    episodes[3] = ",".join(row)
    (folder / "episodes.csv").write_text("\n".join(episodes) + "\n")
    args = (str(folder),) if module == "analysis.seeds" else (str(folder), *METRICS)
    assert_one_line_error(run(module, *args), f"{folder / 'episodes.csv'}", "row 3", "column idle_s",
                          "'n/a (video lost)' is not a number")


def test_an_empty_cell_is_a_missing_value_not_an_error(tmp_path: Path) -> None:
    folder = folder_of(tmp_path)
    frame = load_results(folder).episodes
    assert frame["prediction_accuracy"].isna().sum() == 4  # fixed predicts nothing: empty cells load


# --- analysis.seeds: folders of one study ------------------------------------------------------------


DIFFERENT_STUDIES = {
    "scenario": ({"study": {"scenario": "teleop_feeding"}}, '[study] scenario: "gift_wrap" in the first, "teleop_feeding"'),
    "participants": ({"study": {"participants": 9}}, "[study] participants: 4 in the first, 9 in the second"),
    "scene": ({"config": {"scene": {"box_spacing_m": 0.35}}}, "[scene] box_spacing_m: 0.3 in the first, 0.35"),
    "new key": ({"config": {"human": {"speed_scale": 1.2}}}, "[human] speed_scale: missing in the first, 1.2"),
}


@pytest.mark.parametrize("case", sorted(DIFFERENT_STUDIES))
def test_seeds_refuses_folders_of_different_studies(case: str, tmp_path: Path) -> None:
    fields, words = DIFFERENT_STUDIES[case]
    first = folder_of(tmp_path, "seed0", seed=0)
    second = folder_of(tmp_path, "seed1", seed=1, **fields)
    assert_one_line_error(run("analysis.seeds", str(first), str(second)),
                          f"{first} and {second} are not the same study", words, "[study] seed only")


def test_seeds_takes_folders_that_differ_in_the_seed_only(tmp_path: Path) -> None:
    first = folder_of(tmp_path, "seed0", seed=0)
    second = folder_of(tmp_path, "seed1", seed=1)
    edit_manifest(second, seed=8, study={"seed": 8})
    result = run("analysis.seeds", str(first), str(second))
    assert result.returncode == 0 and result.stderr == "", result.stderr
    means = result.stdout.split("\n\n")[0].splitlines()[2:]
    assert [row.split("|")[1].strip() for row in means] == ["7"] * 3 + ["8"] * 3


def test_seeds_warns_once_per_unfinished_folder(tmp_path: Path) -> None:
    first = folder_of(tmp_path, "seed0", seed=0)
    second = folder_of(tmp_path, "seed1", seed=1, status="running")
    result = run("analysis.seeds", str(first), str(second))
    assert result.returncode == 0, result.stderr
    assert result.stderr.strip().splitlines() == [
        f"python -m analysis.seeds: warning: {second}: the study is not finished (status 'running'); "
        "the analysis covers the 12 trials with results only"]
