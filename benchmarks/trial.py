"""Wall time of one default trial per registered scheduler, next to the bare scene stepped
for the same simulated time: how much the project adds to PyBullet's physics.

For each scheduler (``teaming.schedulers.registry.available()``): participant 0 of the
default ``ExperimentConfig``, timed as a whole (``run_trial``: build, ticks, log and
metrics, close) and its tick loop alone (``run_episode``); then a bare ``World`` of the
same scene stepped with ``step_control_period()`` as many times as the trial had ticks,
in the same process and the same repeat. The ratio is tick loop / bare stepping; the
per-tick overhead is their difference over the ticks. The goal (issue 5): a ratio
within 1.15. Medians of the repeats; then the machine. Prints figures only.

Run from the repository root: ``python benchmarks/trial.py`` (``--quick``: one repeat).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from teaming.study import import_pybullet_quietly  # noqa: E402

import_pybullet_quietly()

import pybullet  # noqa: E402

from bench_timing import machine  # noqa: E402
from teaming.config import ExperimentConfig  # noqa: E402
from teaming.episode import build_trial, make_condition_scheduler, run_episode  # noqa: E402
from teaming.schedulers.registry import available  # noqa: E402
from teaming.sim.world import World  # noqa: E402

GOAL_RATIO = 1.15


def time_trial(config: ExperimentConfig, condition: str) -> tuple[float, float, int]:
    """``(whole trial s, tick loop s, ticks)`` of participant 0 under ``condition``."""
    start = time.perf_counter()
    scheduler = make_condition_scheduler(config, condition)
    parts = build_trial(config, 0, condition)
    try:
        loop_start = time.perf_counter()
        result = run_episode(parts.trial, scheduler, parts.scheduler_rng)
        loop_s = time.perf_counter() - loop_start
    finally:
        parts.world.close()
    return time.perf_counter() - start, loop_s, len(result.log)


def time_bare_scene(config: ExperimentConfig, ticks: int) -> float:
    """Seconds to step a freshly built bare scene ``ticks`` control periods (building excluded)."""
    with World(config.scene, config.robot, control_hz=config.episode.control_hz) as world:  # as build_trial builds it
        start = time.perf_counter()
        for _ in range(ticks):
            world.step_control_period()
        return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="runs per scheduler; medians are printed")
    parser.add_argument("--quick", action="store_true", help="one repeat")
    args = parser.parse_args()
    repeats = 1 if args.quick else max(1, args.repeats)
    config = ExperimentConfig()
    conditions = available()
    runs: dict[str, list[tuple[float, float, float]]] = {c: [] for c in conditions}
    ticks: dict[str, int] = {}
    for _ in range(repeats):
        for condition in conditions:  # interleaved, so a busy spell hits every scheduler alike
            trial_s, loop_s, ticks[condition] = time_trial(config, condition)
            runs[condition].append((trial_s, loop_s, time_bare_scene(config, ticks[condition])))
    print(f"default trial, participant 0, median of {repeats}; bare = the same scene stepped "
          f"({config.scene.physics_hz:g} Hz physics, {config.episode.control_hz:g} Hz ticks), nothing else")
    print(f"{'scheduler':<12} {'ticks':>6} {'trial s':>8} {'loop s':>7} {'bare s':>7} {'loop/bare':>9} "
          f"{'overhead ms/tick':>16}")
    for condition in conditions:
        trial_s, loop_s, bare_s = (statistics.median(column) for column in zip(*runs[condition]))
        n = ticks[condition]
        print(f"{condition:<12} {n:>6} {trial_s:>8.2f} {loop_s:>7.2f} {bare_s:>7.2f} "
              f"{loop_s / bare_s:>8.2f}x {(loop_s - bare_s) / n * 1e3:>16.3f}")
    print(f"goal: loop/bare within {GOAL_RATIO}x")
    print(machine(**{"pybullet API": str(pybullet.getAPIVersion())}))


if __name__ == "__main__":
    main()
