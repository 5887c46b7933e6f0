"""Per-tick cost of a teleoperation trial, per method and task, beside the arm's floor, in one run.

Two figures, each a median over repeats, in microseconds per control tick:

- **trial**: participant 1 of ``experiments/teleop_<task>.toml`` under each method, its
  whole ``run_teleop_trial`` (every episode of the participant's session) over its ticks;
- **floor**: what a tick of the twist-driven arm cannot do without: the DH frames of the
  joints (``wam_frames``), the tool pose and Jacobian from them, one damped least-squares
  inverse, and the PyBullet mirror of the joint states.

Prints figures only. Run from the repository root: ``python benchmarks/teleop.py``
(``--quick``: one repeat; ``--tasks feeding``: one task). To measure an older checkout in the
same run, run this file with ``PYTHONPATH=<that checkout>``: the package is imported from
there, this script's own folder only gives ``bench_timing``.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from teaming.sim.quiet_import import import_pybullet_quietly  # noqa: E402

import_pybullet_quietly()

import numpy as np  # noqa: E402
import pybullet  # noqa: E402

import teaming  # noqa: E402
from bench_timing import machine, per_call_us  # noqa: E402
from teaming.config import load_experiment  # noqa: E402
from teaming.sim.kinematics import tool_frame, tool_jacobian  # noqa: E402
from teaming.sim.velocity_control import damped_inverse_and_null_space  # noqa: E402
from teaming.teleop.scene import TeleopScene  # noqa: E402
from teaming.teleop.tasks import teleop_task  # noqa: E402
from teaming.teleop.trial import run_teleop_trial  # noqa: E402

METHODS = ("direct", "blend", "policy", "autonomy")
EXPERIMENTS = Path(__file__).resolve().parents[1] / "experiments"


def trial_us_per_tick(config, method: str) -> tuple[float, int]:
    """``(us per logged tick, ticks)`` of participant 1's whole session under ``method``."""
    start = time.perf_counter()
    result = run_teleop_trial(config, 1, method)
    return (time.perf_counter() - start) / len(result.log) * 1e6, len(result.log)


def floor_us_per_tick(config, repeats: int) -> float:
    """Median us of the frames, pose, Jacobian, one DLS inverse and the PyBullet mirror of one tick."""
    scene = TeleopScene(config.teleop, teleop_task(config.study.scenario))
    try:
        arm, herb, client = scene.arm, scene.herb, scene.client
        indices = list(herb.right.joint_indices)
        q = np.asarray(arm.q, dtype=float)

        def tick() -> None:
            tool_frame("right", q, arm.point)
            jacobian = tool_jacobian("right", q, arm.point)
            damped_inverse_and_null_space(jacobian, config.teleop.dls_damping)
            pybullet.resetJointStatesMultiDof(herb.body_id, indices, [[float(v)] for v in q],
                                              targetVelocities=[[0.0]] * len(indices), physicsClientId=client)

        return per_call_us(tick, 500, repeats)[0]
    finally:
        scene.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="runs per figure; medians are printed")
    parser.add_argument("--quick", action="store_true", help="one repeat")
    parser.add_argument("--tasks", default="feeding,grasping", help="comma-separated: feeding, grasping")
    args = parser.parse_args()
    repeats = 1 if args.quick else max(1, args.repeats)
    tasks = [t.strip() for t in args.tasks.split(",") if t.strip()]
    print(f"package: {Path(teaming.__file__).resolve().parent}; median of {repeats}")
    for task in tasks:
        config = load_experiment(str(EXPERIMENTS / f"teleop_{task}.toml"), {})
        run_teleop_trial(config, 0, "direct")   # warm-up: imports, caches
        runs: dict[str, list[float]] = {m: [] for m in METHODS}
        ticks: dict[str, int] = {}
        floor = []
        for _ in range(repeats):   # interleaved, so a busy spell hits every figure alike
            for method in METHODS:
                us, ticks[method] = trial_us_per_tick(config, method)
                runs[method].append(us)
            floor.append(floor_us_per_tick(config, 5))
        floor_us = statistics.median(floor)
        print(f"teleop_{task}: floor {floor_us:.1f} us/tick (frames, pose, Jacobian, one DLS, the PyBullet mirror)")
        print(f"{'method':<10} {'ticks':>6} {'us/tick':>8} {'trial/floor':>11} {'s/session':>9}")
        for method in METHODS:
            us = statistics.median(runs[method])
            print(f"{method:<10} {ticks[method]:>6} {us:>8.1f} {us / floor_us:>10.2f}x {us * ticks[method] / 1e6:>9.2f}")
    print(machine(numpy=np.__version__, **{"pybullet API": str(pybullet.getAPIVersion())}))


if __name__ == "__main__":
    main()
