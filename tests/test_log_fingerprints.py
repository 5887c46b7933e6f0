"""The reference trials' per-tick logs are the same as recorded: a refactor changes no number.

The reference (``tests/data/log_fingerprints.json``) is written by
``python tests/log_fingerprint.py --write``; a change that is meant to alter
what the simulator computes re-records it, and its commit says why.
"""

from __future__ import annotations

import json

import pytest

from log_fingerprint import REFERENCE, reference_fingerprints


@pytest.fixture(scope="module")
def now() -> dict:
    return reference_fingerprints()


@pytest.fixture(scope="module")
def recorded() -> dict:
    return json.loads(REFERENCE.read_text())


@pytest.mark.slow
def test_the_same_trials_are_fingerprinted(now: dict, recorded: dict) -> None:
    assert sorted(now) == sorted(recorded)


@pytest.mark.slow
@pytest.mark.parametrize("key", sorted(json.loads(REFERENCE.read_text())) if REFERENCE.exists() else [])
def test_log_is_unchanged(now: dict, recorded: dict, key: str) -> None:
    got, want = now[key], recorded[key]
    assert got["ticks"] == want["ticks"], f"{key}: {got['ticks']} ticks, recorded {want['ticks']}"
    moved = {c: (got["sums"][c], v) for c, v in want["sums"].items() if got["sums"].get(c) != v}
    assert got["sha256"] == want["sha256"], f"{key}: log differs; column sums that moved: {moved}"
