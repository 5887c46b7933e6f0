"""teaming.inference stands alone: numpy (and scipy) only, nothing else of the project, no PyBullet."""

import subprocess
import sys


def test_inference_imports_no_other_part_of_the_project():
    code = (
        "import sys, teaming.inference\n"
        "loaded = sorted(m for m in sys.modules if m.startswith(('teaming', 'pybullet', 'fcl')))\n"
        "print(' '.join(loaded))\n"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    loaded = set(result.stdout.split())
    allowed = {"teaming", "teaming.inference"} | {f"teaming.inference.{m}" for m in ("blend", "cost", "hindsight", "predictor", "restriction")}
    assert loaded <= allowed, loaded - allowed
