"""Wall time of the paper's study (26 x 3 = 78 trials) on 2 workers, and of K replicated studies.

Run from the repository root: ``python benchmarks/study.py`` (options: ``--help``).
Goals (../shared/DESIGN.md, Budgets): the study under a minute on 2 cores; 100
replicated studies in about an hour. In the same run it measures the reference
(``[scene] arm_dynamics = "dynamic"``, the physics-stepped arms every trial had
before) and prints the ratio, so the figures compare on one machine and load.
Prints figures only; nothing here is asserted.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bench_timing import machine  # noqa: E402
from teaming.sim.quiet_import import import_pybullet_quietly  # noqa: E402

import_pybullet_quietly()

import pybullet  # noqa: E402

from teaming.config import load_experiment  # noqa: E402
from teaming.study import default_jobs, run_study  # noqa: E402
from teaming.study.replicates import run_replicates  # noqa: E402

MODES = ("kinematic", "dynamic")
"""``[scene] arm_dynamics`` values measured: the default first, the reference second."""


def _config(path: Path | None, participants: int | None, mode: str):
    overrides: dict = {"scene": {"arm_dynamics": mode}}
    if participants:
        overrides["study"] = {"participants": participants}
    return load_experiment(path, overrides)


def _study_wall_s(config, jobs: int, repeats: int) -> tuple[float, int]:
    times, failed = [], 0
    for _ in range(repeats):
        with tempfile.TemporaryDirectory() as tmp:
            start = time.perf_counter()
            outcome = run_study(config, out_dir=Path(tmp) / "results", jobs=jobs)
            times.append(time.perf_counter() - start)
            failed = len(outcome.errors)
    return statistics.median(times), failed


def _replicates_wall_s(config, count: int, jobs: int, executor: str) -> tuple[float, int]:
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        outcomes = run_replicates(config, count, parent=Path(tmp) / "reps", jobs=jobs, executor=executor)
        wall = time.perf_counter() - start
    return wall, sum(len(o.episodes) for o in outcomes)


def main() -> None:
    """Measure and print."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("config", nargs="?", type=Path, default=None,
                        help="experiment TOML (default: the bundled gift_wrap.toml)")
    parser.add_argument("--participants", type=int, default=None, help="fewer participants, a quicker figure")
    parser.add_argument("--jobs", type=int, default=min(2, default_jobs()), help="workers (default 2)")
    parser.add_argument("--repeats", type=int, default=1, help="runs per mode; the median is printed")
    parser.add_argument("--replicates", type=int, default=0, metavar="K",
                        help="also run K replicated studies (default mode) through --replicates")
    parser.add_argument("--executors", nargs="+", default=["local", "ray"], choices=("local", "ray"),
                        help="executors for the replicated studies (default: local ray)")
    args = parser.parse_args()
    print(machine(pybullet=str(pybullet.getAPIVersion())))
    walls: dict[str, float] = {}
    for mode in MODES:
        config = _config(args.config, args.participants, mode)
        n_trials = config.study.participants * len(config.study.conditions)
        walls[mode], failed = _study_wall_s(config, args.jobs, args.repeats)
        print(f"study {config.study.name}, arm_dynamics={mode}: {n_trials} trials on {args.jobs} workers: "
              f"wall {walls[mode]:.1f} s (median of {args.repeats}), {n_trials / walls[mode]:.2f} trials/s"
              + (f", {failed} failed" if failed else ""))
    print(f"ratio kinematic / dynamic: {walls['kinematic'] / walls['dynamic']:.2f}")
    if args.replicates:
        config = _config(args.config, args.participants, MODES[0])
        for executor in args.executors:
            try:
                wall, trials = _replicates_wall_s(config, args.replicates, args.jobs, executor)
            except Exception as exc:  # e.g. Ray not installed: say so and go on
                print(f"{args.replicates} replicated studies on {executor}: not run ({exc})")
                continue
            print(f"{args.replicates} replicated studies, {trials} trials, {executor} executor, {args.jobs} "
                  f"workers: wall {wall:.1f} s, {trials / wall:.2f} trials/s, {wall / args.replicates:.1f} s "
                  f"per study; 100 studies would take {100 * wall / args.replicates / 60:.0f} min")


if __name__ == "__main__":
    main()
