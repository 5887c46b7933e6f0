"""Fingerprints of per-tick logs: a hash of every trial's log, so a refactor can show it computes the same.

``python tests/log_fingerprint.py --write`` records the fingerprints of the
reference trials (a 6-participant gift-wrap study in every condition, seed 0,
and a 2-participant teleop feeding study in every method) into
``tests/data/log_fingerprints.json``; ``tests/test_log_fingerprints.py``
recomputes them and compares. Besides the exact hash, each float column keeps
its sum and the columns that are not floats their own hash, so a change that moves
only the last bits can be told from one that changes what is computed. The exact
hash holds only on the platform the reference was written on (``platform_key``):
the same code on an AVX-512 machine moved column sums by up to 5e-8 relative, with
every tick and every decision the same.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

REFERENCE = Path(__file__).parent / "data" / "log_fingerprints.json"

GIFT_WRAP = {"study": {"participants": 6, "seed": 0,
                       "conditions": ["fixed", "plan", "policy", "policy_fast"]},
             "scene": {"arm_dynamics": "dynamic"}}
"""The reference gift-wrap trials: 6 participants x every built-in scheduler, seed 0, physics-driven arms."""
TELEOP = {"study": {"scenario": "teleop_feeding", "participants": 2, "seed": 0,
                    "conditions": ["direct", "blend", "policy", "autonomy"]}}
"""The reference teleop trials: 2 feeding participants x every method, seed 0."""


def _sha256(log: pd.DataFrame) -> str:
    digest = hashlib.sha256()
    digest.update(",".join(map(str, log.columns)).encode())
    digest.update(pd.util.hash_pandas_object(log, index=True).to_numpy().tobytes())
    return digest.hexdigest()


def platform_key() -> str:
    """What decides the last bits of a log besides the code: the machine, the numerical libraries'
    versions, and the SIMD extensions numpy dispatches to (an AVX-512 machine rounds some of numpy's
    functions differently from an AVX2 one)."""
    import platform
    from importlib.metadata import version

    try:
        from numpy._core._multiarray_umath import __cpu_features__ as features
        simd = ",".join(sorted(name for name, on in features.items() if on and name.startswith("AVX512")))
    except ImportError:  # another numpy layout: the versions alone
        simd = "?"
    libraries = " ".join(f"{name} {version(name)}" for name in ("numpy", "scipy", "pybullet", "python-fcl"))
    return f"{platform.machine()} {libraries} avx512[{simd}]"


def fingerprint(log: pd.DataFrame) -> dict[str, Any]:
    """The sha256 of a log's columns and values, the sha256 of its columns that are not floats
    (the decisions: states, goals, flags), the sum of each float column, and the platform."""
    floats = [c for c in log.columns if pd.api.types.is_float_dtype(log[c])]
    sums = {c: float(np.nansum(log[c].to_numpy(dtype=float))) for c in floats}
    return {"sha256": _sha256(log), "discrete_sha256": _sha256(log.drop(columns=floats)), "ticks": int(len(log)),
            "sums": sums, "platform": platform_key()}


def _overrides(study: dict[str, Any], *, drop_arm_dynamics: bool) -> dict[str, Any]:
    data = json.loads(json.dumps(study))
    if drop_arm_dynamics or not _has_arm_dynamics():
        data.pop("scene", None)
    return data


def _has_arm_dynamics() -> bool:
    """Whether this version of the scene has the ``arm_dynamics`` switch (older ones always step physics)."""
    import dataclasses

    from teaming.config import section_class

    return any(f.name == "arm_dynamics" for f in dataclasses.fields(section_class("scene")))


def reference_fingerprints(*, drop_arm_dynamics: bool = False) -> dict[str, dict[str, Any]]:
    """Run every reference trial and fingerprint its log: ``{"<scenario>/<participant>-<condition>": ...}``."""
    from teaming.config import experiment_from_dict
    from teaming.scenarios import scenario

    out: dict[str, dict[str, Any]] = {}
    for data in (GIFT_WRAP, TELEOP):
        config = experiment_from_dict(_overrides(data, drop_arm_dynamics=drop_arm_dynamics))
        trial_fn = scenario(config.study.scenario).trial_function()
        for participant in range(config.study.participants):
            for condition in config.study.conditions:
                result = trial_fn(config, participant, condition)
                out[f"{config.study.scenario}/{participant}-{condition}"] = fingerprint(result.log)
    return out


def main(argv: list[str] | None = None) -> int:
    """Print the reference fingerprints, or write them with ``--write``."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help=f"write {REFERENCE}")
    parser.add_argument("--before-arm-dynamics", action="store_true",
                        help="leave out [scene] arm_dynamics (for code that has no such key)")
    args = parser.parse_args(argv)
    prints = reference_fingerprints(drop_arm_dynamics=args.before_arm_dynamics)
    text = json.dumps(prints, indent=1, sort_keys=True) + "\n"
    if args.write:
        REFERENCE.parent.mkdir(parents=True, exist_ok=True)
        REFERENCE.write_text(text)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
