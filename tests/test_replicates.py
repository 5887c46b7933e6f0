"""``--replicates K``: K studies with derived seeds under one parent folder, resumable as a whole,
the same numbers whichever way they were run."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
from hypothesis import given
from hypothesis import strategies as st

from teaming.study.replicates import replicate_folder, replicate_seeds

ARGS = ("--participants", "1", "--conditions", "fixed,policy", "--seed", "11", "--replicates", "3", "--quiet")


@given(st.integers(0, 2**32 - 1), st.integers(1, 300))
def test_replicate_seeds_are_distinct_valid_and_extend_with_k(seed: int, count: int) -> None:
    seeds = replicate_seeds(seed, count)
    assert len(seeds) == len(set(seeds)) == count
    assert all(0 <= s < 2**32 for s in seeds)
    assert replicate_seeds(seed, count + 5)[:count] == seeds


def test_replicate_seeds_differ_between_study_seeds() -> None:
    assert replicate_seeds(0, 10) != replicate_seeds(1, 10)


def test_a_bad_count_is_refused() -> None:
    with pytest.raises(ValueError, match="--replicates 0"):
        replicate_seeds(0, 0)


def _cli(*args: object, **kwargs) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "teaming.run", *map(str, args)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, **kwargs)


def _tables(parent: Path) -> dict[str, pd.DataFrame]:
    index = json.loads((parent / "replicates.json").read_text())
    return {s["folder"]: pd.read_csv(parent / s["folder"] / "episodes.csv").drop(columns=["wall_time_s"])
            for s in index["studies"]}


@pytest.fixture(scope="module")
def whole(tmp_path_factory: pytest.TempPathFactory) -> Path:
    parent = tmp_path_factory.mktemp("whole") / "reps"
    run = _cli(*ARGS, "--jobs", "2", "--out", parent)
    _, stderr = run.communicate(timeout=900)
    assert run.returncode == 0, stderr
    return parent


@pytest.mark.slow
def test_replicates_write_one_folder_per_derived_seed(whole: Path) -> None:
    index = json.loads((whole / "replicates.json").read_text())
    seeds = replicate_seeds(11, 3)
    assert [s["seed"] for s in index["studies"]] == seeds
    for r, seed in enumerate(seeds):
        folder = replicate_folder(whole, r, seed)
        manifest = json.loads((folder / "manifest.json").read_text())
        assert manifest["status"] == "complete" and manifest["config"]["study"]["seed"] == seed
        assert len(pd.read_csv(folder / "episodes.csv")) == 2


@pytest.mark.slow
def test_replicates_resume_after_sigkill_with_the_same_numbers(whole: Path, tmp_path: Path) -> None:
    parent = tmp_path / "reps"
    run = _cli(*ARGS, "--jobs", "2", "--out", parent, start_new_session=True)
    deadline = time.monotonic() + 600
    while len(list(parent.glob("replicate-*/trials/*.json"))) < 2:
        assert time.monotonic() < deadline and run.poll() is None
        time.sleep(0.05)
    os.killpg(run.pid, signal.SIGKILL)  # nothing is cleaned up: only whole trials may remain
    run.communicate(timeout=60)
    resumed = _cli(*ARGS, "--jobs", "2", "--out", parent, "--resume")
    _, stderr = resumed.communicate(timeout=900)
    assert resumed.returncode == 0, stderr
    got, want = _tables(parent), _tables(whole)
    assert sorted(got) == sorted(want)
    for folder in want:
        pd.testing.assert_frame_equal(got[folder], want[folder])


def test_a_used_parent_folder_needs_resume(whole: Path) -> None:
    run = _cli(*ARGS, "--out", whole)
    _, stderr = run.communicate(timeout=120)
    assert run.returncode == 2
    assert stderr.strip().splitlines() == [f"python -m teaming.run: error: {whole}: the replicates folder is not "
                                           "empty; pass --resume to finish its studies or --out to write somewhere "
                                           "else"]


@pytest.mark.slow
def test_replicates_kept_as_summaries_resume_elsewhere_with_the_same_numbers(whole: Path, tmp_path: Path) -> None:
    kept = tmp_path / "kept"
    done = subprocess.run([sys.executable, "-m", "teaming.summaries", whole, kept], capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert not list(kept.rglob("steps")) and not list(kept.rglob("trials"))
    lost = replicate_folder(kept, 1, replicate_seeds(11, 3)[1])
    for path in lost.iterdir():  # one replicate lost in the move: it runs again, the others do not
        path.unlink()
    lost.rmdir()
    resumed = _cli(*ARGS, "--jobs", "2", "--out", kept, "--resume")
    _, stderr = resumed.communicate(timeout=900)
    assert resumed.returncode == 0, stderr
    assert [p.parent.parent.name for p in kept.glob("replicate-*/trials/*.json")] == [lost.name] * 2
    got, want = _tables(kept), _tables(whole)
    assert sorted(got) == sorted(want)
    for folder in want:
        pd.testing.assert_frame_equal(got[folder], want[folder])


def _with_k(count: int) -> list[str]:
    args = list(ARGS)
    args[args.index("--replicates") + 1] = str(count)
    return args


@pytest.mark.slow
def test_a_larger_k_on_resume_adds_studies_and_a_smaller_one_is_refused(whole: Path, tmp_path: Path) -> None:
    parent = tmp_path / "reps"
    shutil.copytree(whole, parent)
    old_trials = {p: p.stat().st_mtime_ns for p in parent.glob("replicate-*/trials/*.json")}
    first_index = (parent / "replicates.json").read_text()
    other = _cli(*_with_k(4), "--participants", "2", "--out", parent, "--resume")  # the old studies refuse it
    _, stderr = other.communicate(timeout=120)
    assert other.returncode == 2 and "disagrees" in stderr, stderr
    assert (parent / "replicates.json").read_text() == first_index and not replicate_folder(
        parent, 3, replicate_seeds(11, 4)[3]).joinpath("trials").exists()
    grown = _cli(*_with_k(4), "--jobs", "2", "--out", parent, "--resume")
    _, stderr = grown.communicate(timeout=900)
    assert grown.returncode == 0, stderr
    index = json.loads((parent / "replicates.json").read_text())
    assert index["replicates"] == 4 and [s["seed"] for s in index["studies"]] == replicate_seeds(11, 4)
    assert index["created_at"] == json.loads(first_index)["created_at"] and "grown_at" in index
    assert {p: p.stat().st_mtime_ns for p in old_trials} == old_trials  # the three studies did not run again
    new = replicate_folder(parent, 3, replicate_seeds(11, 4)[3])
    assert sorted(p.parent.parent for p in parent.glob("replicate-*/trials/*.json") if p not in old_trials) == [new] * 2
    got, want = _tables(parent), _tables(whole)
    for folder in want:
        pd.testing.assert_frame_equal(got[folder], want[folder])
    shrunk = _cli(*_with_k(2), "--out", parent, "--resume")
    _, stderr = shrunk.communicate(timeout=120)
    assert shrunk.returncode == 2
    assert stderr.strip().splitlines() == [
        f"python -m teaming.run: error: {parent}: cannot --resume, replicates.json has replicates = 4, now 2; a "
        "replicates folder grows but does not shrink: pass --replicates 4 or more, or --out for a new folder"]


def test_an_index_whose_studies_its_seed_would_not_give_is_refused(whole: Path, tmp_path: Path) -> None:
    from teaming.study.replicates import INDEX_FILE, _check_index
    from teaming.study.results import ResultsFolderError

    index = json.loads((whole / INDEX_FILE).read_text())
    tampered = tmp_path / "reps"
    tampered.mkdir()
    wrong = {**index, "studies": [{**index["studies"][0], "seed": index["studies"][0]["seed"] + 1},
                                  *index["studies"][1:]]}
    (tampered / INDEX_FILE).write_text(json.dumps(wrong))
    with pytest.raises(ResultsFolderError, match="lists other studies than its base seed gives"):
        _check_index(tampered, {**index, "replicates": 4}, resume=True)
    (tampered / INDEX_FILE).write_text(json.dumps({**index, "name": "another"}))
    with pytest.raises(ResultsFolderError, match="holds study 'another'"):
        _check_index(tampered, {**index, "replicates": 4}, resume=True)
    assert _check_index(whole, index, resume=True) == index
