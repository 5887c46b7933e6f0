"""Results kept as their summaries (``teaming.study.summary``, ``python -m teaming.summaries``):
what is copied, what is left out, and ``--resume`` treating a kept study as finished, never re-run."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from teaming.study import ResultsFolderError
from teaming.study.runner import run_studies
from teaming.study.summary import is_summary, keep_summaries
from test_study import FAKE_METRICS, experiment, failing_for_participant_1, fake_trial, run


def _never(config, participant, condition):
    raise AssertionError(f"trial {participant}-{condition} ran again")


def _files(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


@pytest.fixture
def finished(tmp_path: Path) -> Path:
    out = tmp_path / "study"
    assert run(experiment(), out).ok
    return out


def test_a_kept_study_holds_only_its_manifest_and_table(finished: Path, tmp_path: Path) -> None:
    kept = keep_summaries(finished, tmp_path / "kept")
    assert kept.kept == (Path("."),) and kept.skipped == () and kept.not_replaced == ()
    assert sorted(_files(tmp_path / "kept")) == ["episodes.csv", "manifest.json"]
    assert _files(tmp_path / "kept")["episodes.csv"] == (finished / "episodes.csv").read_bytes()
    assert is_summary(tmp_path / "kept") and not is_summary(finished)


def test_resume_treats_a_kept_study_as_finished_and_leaves_it_untouched(finished: Path, tmp_path: Path) -> None:
    keep_summaries(finished, tmp_path / "kept")
    before = _files(tmp_path / "kept")
    outcome = run(experiment(), tmp_path / "kept", trial_fn=_never, resume=True)
    assert outcome.ok and outcome.trials_run == 0
    pd.testing.assert_frame_equal(outcome.episodes, pd.read_csv(finished / "episodes.csv"))
    assert _files(tmp_path / "kept") == before  # no run record, no trials/ or steps/ folder


def test_a_kept_study_still_checks_the_config(finished: Path, tmp_path: Path) -> None:
    keep_summaries(finished, tmp_path / "kept")
    with pytest.raises(ResultsFolderError, match=r"disagrees with the config at .*gain"):
        run(experiment(gain=2.0), tmp_path / "kept", trial_fn=_never, resume=True)


def test_a_kept_table_missing_a_trial_is_refused(finished: Path, tmp_path: Path) -> None:
    keep_summaries(finished, tmp_path / "kept")
    table = pd.read_csv(tmp_path / "kept" / "episodes.csv")
    table.iloc[1:].to_csv(tmp_path / "kept" / "episodes.csv", index=False)
    with pytest.raises(ResultsFolderError, match=r"8 rows for 9 planned trials \(missing: 0-"):
        run(experiment(), tmp_path / "kept", trial_fn=_never, resume=True)


def test_an_unfinished_study_is_left_out_and_runs_again_whole(tmp_path: Path) -> None:
    parent = tmp_path / "parent"
    (parent).mkdir()
    (parent / "index.json").write_text(json.dumps({"studies": ["a", "b"]}))
    studies = [(experiment(seed=1), parent / "a"), (experiment(seed=2), parent / "b")]
    run_studies(studies[:1], fake_trial, metric_names=FAKE_METRICS)
    run_studies(studies[1:], failing_for_participant_1, metric_names=FAKE_METRICS)  # 'b' incomplete
    kept = keep_summaries(parent, tmp_path / "kept")
    assert kept.kept == (Path("a"),) and kept.skipped == ((Path("b"), "incomplete"),)
    assert kept.index_files == (Path("index.json"),)
    assert not (tmp_path / "kept" / "b").exists()
    moved = [(config, tmp_path / "kept" / out.name) for config, out in studies]
    outcomes = run_studies(moved, fake_trial, resume=True, metric_names=FAKE_METRICS)
    assert [o.trials_run for o in outcomes] == [0, 9]
    fresh = run_studies([(experiment(seed=2), tmp_path / "fresh")], fake_trial, metric_names=FAKE_METRICS)
    drop = ["wall_time_s"]
    pd.testing.assert_frame_equal(outcomes[1].episodes.drop(columns=drop), fresh[0].episodes.drop(columns=drop))


def test_keeping_into_the_source_or_above_it_or_onto_a_file_is_refused(finished: Path, tmp_path: Path) -> None:
    with pytest.raises(ResultsFolderError, match="inside the source"):
        keep_summaries(finished, finished / "kept")
    with pytest.raises(ResultsFolderError, match="holds the source"):
        keep_summaries(finished, finished.parent)
    (tmp_path / "a-file").write_text("")
    with pytest.raises(ResultsFolderError, match="is a file"):
        keep_summaries(finished, tmp_path / "a-file")
    assert not (finished.parent / "manifest.json").exists()


def test_restoring_over_a_full_results_folder_leaves_it_alone(tmp_path: Path) -> None:
    """The campaign restores its archive over the machine's results: a study there with its own
    per-trial records (here interrupted, one trial short) must keep them and resume as before."""
    archive_source = tmp_path / "elsewhere" / "s"
    assert run(experiment(), archive_source).ok
    keep_summaries(tmp_path / "elsewhere", tmp_path / "archive")
    local = tmp_path / "results" / "s"
    assert run(experiment(), local).ok
    (local / "trials" / "0-a.json").unlink()  # one trial to run again on --resume
    before = _files(local)
    kept = keep_summaries(tmp_path / "archive", tmp_path / "results")
    assert kept.kept == () and kept.not_replaced == (Path("s"),)
    assert _files(local) == before
    assert run(experiment(), local, resume=True).trials_run == 1


def _cli(*args: object) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "teaming.summaries", *map(str, args)], capture_output=True,
                          text=True, timeout=120)


def test_the_command_line_keeps_and_reports(finished: Path, tmp_path: Path) -> None:
    done = _cli(finished, tmp_path / "kept")
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == f"kept 1 complete study and 0 index files in {tmp_path / 'kept'}"
    assert "--resume" in _cli("--help").stdout


def test_the_command_line_names_the_studies_it_left_out_in_one_line(tmp_path: Path) -> None:
    studies = [(experiment(seed=s), tmp_path / "parent" / f"s{s}") for s in range(5)]
    run_studies(studies[:1], fake_trial, metric_names=FAKE_METRICS)
    run_studies(studies[1:], failing_for_participant_1, metric_names=FAKE_METRICS)
    done = _cli(tmp_path / "parent", tmp_path / "kept")
    assert done.returncode == 0 and done.stdout.startswith("kept 1 complete study")
    assert done.stderr.strip().splitlines() == [
        "left out 4 studies that are not complete (4 incomplete: s1, s2, s3, ...); each runs again, whole, "
        "on --resume"]


def test_a_write_error_is_one_line_with_exit_2(finished: Path, tmp_path: Path, monkeypatch, capsys) -> None:
    import teaming.study.summary as summary
    from teaming import summaries

    def denied(source, dest):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(summary, "keep_summaries", denied)
    assert summaries.main([str(finished), str(tmp_path / "kept")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"python -m teaming.summaries: error: {tmp_path / 'kept'}: cannot write there (Permission denied); "
                   "expected a folder this user can create and write"]


def test_the_command_line_refuses_a_file_as_destination_in_one_line(finished: Path, tmp_path: Path) -> None:
    (tmp_path / "a-file").write_text("")
    done = _cli(finished, tmp_path / "a-file")
    assert done.returncode == 2 and len(done.stderr.strip().splitlines()) == 1 and "is a file" in done.stderr


@pytest.mark.parametrize("case", ["missing", "empty"])
def test_the_command_line_refuses_a_folder_without_studies_in_one_line(tmp_path: Path, case: str) -> None:
    source = tmp_path / "source"
    if case == "empty":
        source.mkdir()
    done = _cli(source, tmp_path / "kept")
    assert done.returncode == 2 and done.stdout == ""
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("python -m teaming.summaries: error: ")
    assert ("not a folder" if case == "missing" else "holds no manifest.json") in lines[0]
    assert not (tmp_path / "kept").exists()
