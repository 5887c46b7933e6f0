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


def _installed_copy_problem() -> str | None:
    """Why the tests would not see what users see, or None.

    The suite must exercise the installed package. With a regular (non-editable)
    install, ``teaming`` must come from site-packages; run the suite as
    ``python -P -m pytest`` so that the checkout's folder cannot shadow it.
    """
    import importlib.metadata
    import importlib.util
    import json
    from pathlib import Path

    spec = importlib.util.find_spec("teaming")
    if spec is None or spec.origin is None:
        return "teaming is not installed: pip install \".[test]\""
    repo = Path(__file__).resolve().parent.parent
    if not Path(spec.origin).resolve().is_relative_to(repo):
        return None
    installs = [d for d in importlib.metadata.distributions() if d.metadata["Name"] == "teaming"]
    if not installs:
        return "teaming is imported from the checkout but not installed: pip install \".[test]\""
    for install in installs:
        direct = json.loads(install.read_text("direct_url.json") or "{}")
        editable_files = any("__editable__" in str(f) for f in (install.files or ()))
        if direct.get("dir_info", {}).get("editable") or editable_files:
            return None  # an editable install is the checkout, on purpose
    return ("teaming is imported from the checkout, not the installed package; run the tests as "
            "python -P -m pytest")


_problem = _installed_copy_problem()
if _problem is not None:
    import pytest

    pytest.exit(_problem, returncode=4)
