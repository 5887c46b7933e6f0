"""Shared pytest set-up: the hypothesis profile every property test runs under.

Profile "ci" (the default): derandomized, so a failure replays on every run
and machine; no example database, no deadline (timing belongs to benchmarks/).
Choose another with HYPOTHESIS_PROFILE=dev (fewer examples, for quick edits).
"""

import os

from hypothesis import HealthCheck, settings

settings.register_profile(
    "ci",
    derandomize=True,
    max_examples=400,
    deadline=None,
    database=None,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile("dev", parent=settings.get_profile("ci"), max_examples=50)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))
