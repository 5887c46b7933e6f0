"""Wall time of the default study (the paper's 26 x 3 = 78 trials) on 1 and 2 workers, and the parallel efficiency.

Run from the repository root: ``python benchmarks/study.py`` (options: ``--help``).
The goal (../shared/DESIGN.md, Budgets): the whole study in about a minute on 2 cores.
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

from teaming.sim.quiet_import import import_pybullet_quietly  # noqa: E402
from teaming.study import default_jobs, run_study  # noqa: E402
from teaming.config import load_experiment  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("config", nargs="?", type=Path, default=None,
                        help="experiment TOML (default: the bundled gift_wrap.toml)")
    parser.add_argument("--participants", type=int, default=None,
                        help="fewer participants for a quicker measurement")
    parser.add_argument("--jobs", type=int, nargs="+", default=sorted({1, min(2, default_jobs())}),
                        help="worker counts to measure (default: 1 2)")
    parser.add_argument("--repeats", type=int, default=1,
                        help="runs per worker count; the median is printed (default 1: a study is long)")
    args = parser.parse_args()
    import_pybullet_quietly()

    overrides = {"study": {"participants": args.participants}} if args.participants else {}
    config = load_experiment(args.config, overrides)
    n_trials = config.study.participants * len(config.study.conditions)
    print(f"study {config.study.name}: {config.study.participants} participants x "
          f"{len(config.study.conditions)} conditions = {n_trials} trials, {default_jobs()} cores here")
    medians: dict[int, float] = {}
    for jobs in args.jobs:
        times = []
        for _ in range(args.repeats):
            with tempfile.TemporaryDirectory() as tmp:
                start = time.perf_counter()
                outcome = run_study(config, out_dir=Path(tmp) / "results", jobs=jobs)
                times.append(time.perf_counter() - start)
            trial_s = outcome.episodes["wall_time_s"]
            sim_s = outcome.episodes["sim_steps"].sum() / config.scene.physics_hz
        medians[jobs] = statistics.median(times)
        failed = (f", {len(outcome.errors)} failed (first: {outcome.errors[0]['error']})"
                  if outcome.errors else "")
        print(f"jobs {jobs}: wall {medians[jobs]:.1f} s (median of {len(times)}), "
              f"{n_trials / medians[jobs]:.2f} trials/s; per trial {trial_s.median():.2f} s median, "
              f"{trial_s.max():.2f} s max; simulated {sim_s:.0f} s "
              f"({sim_s / medians[jobs]:.1f}x real time){failed}")
    if 1 in medians:
        for jobs, wall_s in medians.items():
            if jobs > 1:
                print(f"parallel efficiency on {jobs} workers: {medians[1] / (jobs * wall_s):.0%} "
                      f"(speed-up {medians[1] / wall_s:.2f}x)")


if __name__ == "__main__":
    main()
