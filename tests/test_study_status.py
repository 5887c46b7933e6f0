"""teaming.study.results.study_status: the one reader of a results folder's manifest status, which
resume, the kept summaries, the sensitivity sweep and analysis all go by."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from teaming.study.results import (
    MANIFEST_FILE,
    STATUS_COMPLETE,
    STATUS_INCOMPLETE,
    STATUS_INTERRUPTED,
    STATUS_RUNNING,
    study_status,
)


@pytest.mark.parametrize("status", [STATUS_RUNNING, STATUS_COMPLETE, STATUS_INTERRUPTED, STATUS_INCOMPLETE])
def test_a_manifest_says_its_status(tmp_path: Path, status: str) -> None:
    (tmp_path / MANIFEST_FILE).write_text(json.dumps({"status": status}))
    assert study_status(tmp_path) == status


@pytest.mark.parametrize(("manifest", "expected"), [
    (None, "missing"),
    ("{not json", "unreadable"),
    ("[1, 2]", "unreadable"),  # JSON, but not an object
    ("{}", "unknown"),
])
def test_a_folder_without_a_readable_status_says_why(tmp_path: Path, manifest: str | None, expected: str) -> None:
    if manifest is not None:
        (tmp_path / MANIFEST_FILE).write_text(manifest)
    assert study_status(tmp_path) == expected
    assert expected != STATUS_COMPLETE  # none of them counts as finished on --resume
