"""The reference trials' per-tick logs are the same as recorded: a refactor changes no number.

The reference (``tests/data/log_fingerprints.json``) is written by
``python tests/log_fingerprint.py --write``; a change that is meant to alter
what the simulator computes re-records it, and its commit says why.

On the platform the reference was written on (``log_fingerprint.platform_key``)
every log must be bit-identical. Elsewhere (other SIMD extensions, other library
versions round differently) every tick and every column that is not a float must
be identical, and every float column's sum within ``SUM_RTOL`` of the recorded.
"""

from __future__ import annotations

import json
import math

import pytest

from log_fingerprint import REFERENCE, platform_key, reference_fingerprints

SUM_RTOL = 1e-6
"""Float column sums on another platform: seen within 5e-8 relative on the reference trials; a
change to what is computed moves them by far more (a tick of a 3,000-tick trial is 3e-4)."""
SUM_ATOL = 1e-9
"""For columns that sum to about zero."""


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
    moved = {c: (got["sums"].get(c), v) for c, v in want["sums"].items() if got["sums"].get(c) != v}
    assert got["discrete_sha256"] == want["discrete_sha256"], f"{key}: a decision differs (states, goals, flags)"
    if want["platform"] == platform_key():
        assert got["sha256"] == want["sha256"], f"{key}: log differs; column sums that moved: {moved}"
    far = {c: pair for c, pair in moved.items()
           if pair[0] is None or not math.isclose(pair[0], pair[1], rel_tol=SUM_RTOL, abs_tol=SUM_ATOL)}
    assert not far, f"{key}: float columns moved beyond {SUM_RTOL:g} relative: {far}"


def test_the_platform_key_names_the_libraries_and_the_simd() -> None:
    key = platform_key()
    assert all(name in key for name in ("numpy", "scipy", "pybullet", "python-fcl", "avx512["))
