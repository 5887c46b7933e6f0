"""Interrupted and damaged studies: SIGTERM ends the workers and marks the manifest, ``--resume``
finishes with the same results, and a truncated trial file is run again, not trusted."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

pytestmark = pytest.mark.slow

ARGS = ("--participants", "3", "--conditions", "fixed,policy", "--seed", "5", "--quiet")
"""A 6-trial study: long enough to interrupt after its first trial."""


def _cli(*args: object, **kwargs) -> subprocess.Popen:
    env = {**os.environ, "MPLBACKEND": "Agg"}
    return subprocess.Popen([sys.executable, "-m", "teaming.run", *map(str, args)], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kwargs)


def _episodes(folder: Path) -> pd.DataFrame:
    """episodes.csv without the columns that measure the machine, not the simulation."""
    return pd.read_csv(folder / "episodes.csv").drop(columns=["wall_time_s"])


def _group_alive(pgid: int) -> bool:
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    return True


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("whole") / "study"
    done = _cli(*ARGS, "--jobs", "2", "--out", out)
    _, stderr = done.communicate(timeout=600)
    assert done.returncode == 0, stderr
    return out


def test_sigterm_ends_the_workers_marks_the_manifest_and_resume_finishes_the_same_study(tmp_path, uninterrupted):
    out = tmp_path / "study"
    run = _cli(*ARGS, "--jobs", "2", "--out", out, start_new_session=True)
    deadline = time.monotonic() + 300
    while not list((out / "trials").glob("*.json")) if (out / "trials").is_dir() else True:
        assert time.monotonic() < deadline and run.poll() is None, "the study ended before a trial was written"
        time.sleep(0.05)
    run.send_signal(signal.SIGTERM)
    _, stderr = run.communicate(timeout=60)
    assert run.returncode == 130, stderr
    assert "interrupted" in stderr and "Traceback" not in stderr
    for _ in range(100):  # the workers (and multiprocessing's helpers) go with the main process
        if not _group_alive(run.pid):
            break
        time.sleep(0.1)
    assert not _group_alive(run.pid), "a process of the interrupted study is still running"
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["status"] == "interrupted"
    finished = len(list((out / "trials").glob("*.json")))
    assert 1 <= finished < 6

    resumed = _cli(*ARGS, "--jobs", "2", "--out", out, "--resume")
    _, stderr = resumed.communicate(timeout=600)
    assert resumed.returncode == 0, stderr
    assert json.loads((out / "manifest.json").read_text())["status"] == "complete"
    pd.testing.assert_frame_equal(_episodes(out), _episodes(uninterrupted))


def test_resume_runs_a_truncated_trial_again_and_says_so_in_one_line(tmp_path, uninterrupted):
    out = tmp_path / "study"
    subprocess.run(["cp", "-r", str(uninterrupted), str(out)], check=True)
    damaged = sorted((out / "trials").glob("*.json"))[0]
    damaged.write_text(damaged.read_text()[:25])  # a trial file cut short
    resumed = _cli(*ARGS, "--jobs", "1", "--out", out, "--resume")
    _, stderr = resumed.communicate(timeout=600)
    assert resumed.returncode == 0, stderr
    lines = [line for line in stderr.splitlines() if line.strip()]
    assert lines == [f"resume: trials/{damaged.name} is truncated or corrupt; running trial {damaged.stem} again"]
    pd.testing.assert_frame_equal(_episodes(out), _episodes(uninterrupted))


def test_resume_runs_a_trial_whose_log_is_corrupt_again(tmp_path, uninterrupted):
    out = tmp_path / "study"
    subprocess.run(["cp", "-r", str(uninterrupted), str(out)], check=True)
    log = sorted((out / "steps").iterdir())[0]
    log.write_bytes(log.read_bytes()[:100])
    resumed = _cli(*ARGS, "--jobs", "1", "--out", out, "--resume")
    _, stderr = resumed.communicate(timeout=600)
    assert resumed.returncode == 0, stderr
    assert f"running trial {log.name.split('.')[0]} again" in stderr and "Traceback" not in stderr
    pd.testing.assert_frame_equal(_episodes(out), _episodes(uninterrupted))
