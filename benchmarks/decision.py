"""Time one control decision: a goal-predictor update plus one teaming action.

Prints a table over (goals x targets) = 4x1, 4x16, 64x16, 256x4, 1024x1, the
median over repeats of the time per call in microseconds, and the machine it
ran on. User goals and robot goals are the same set (as in the gift-wrap
task), restricted "not the same goal". Run from the repository root:
``python benchmarks/decision.py`` (with teaming installed) or
``PYTHONPATH=. python benchmarks/decision.py``.
"""

from __future__ import annotations

import argparse

import numpy as np
import scipy

from bench_timing import machine, per_call_us
from teaming.inference import GoalPredictor, GoalTargets, gift_wrap_restriction, teaming_action

SIZES = ((4, 1), (4, 16), (64, 16), (256, 4), (1024, 1))


def scenario(n_goals: int, n_targets: int, seed: int):
    """Goal targets (n_goals, n_targets, 3) on a table-sized area and a hand path of 200 ticks."""
    rng = np.random.default_rng(seed)
    centres = np.column_stack((np.full(n_goals, 1.0), np.linspace(-0.9, 0.9, n_goals), np.full(n_goals, 0.815)))
    targets = centres[:, None, :] + rng.uniform(-0.06, 0.06, size=(n_goals, n_targets, 3))
    start, end = np.array([1.4, 0.5, 1.0]), centres[n_goals // 3]
    path = start + np.linspace(0.0, 1.0, 201)[:, None] * (end - start) + rng.normal(0.0, 0.002, size=(201, 3))
    return GoalTargets.from_sequence(targets), path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=31, help="timed batches per size (median reported)")
    parser.add_argument("--budget-s", type=float, default=0.02, help="rough wall time of one batch")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    print(machine(numpy=np.__version__, scipy=scipy.__version__))
    print(f"median of {args.repeats} batches (and the least batch); microseconds per call")
    print(f"{'goals x targets':>16} {'update':>9} {'teaming':>9} {'decision':>9} {'least':>9} {'per slot':>10}")
    robot_position = np.array([0.6, -0.44, 1.31])
    standoff = np.array([0.5, -0.6, 1.3])
    for n_goals, n_targets in SIZES:
        goal_targets, path = scenario(n_goals, n_targets, args.seed)
        restricted = gift_wrap_restriction(n_goals)
        predictor = GoalPredictor(goal_targets, cap=0.99)
        steps = np.diff(path, axis=0)
        tick = [0]

        def update():
            i = tick[0] % steps.shape[0]
            tick[0] += 1
            if i == 0:
                predictor.reset()
            return predictor.update(path[i], steps[i])

        def act():
            return teaming_action(predictor.belief, robot_position, goal_targets, restricted, None, standoff, max_speed_mps=0.3)

        def decide():
            update()
            return act()

        probe, _ = per_call_us(decide, 20, 3)
        n_calls = max(10, int(args.budget_s * 1e6 / max(probe, 1.0)))
        update_us, _ = per_call_us(update, n_calls, args.repeats)
        act_us, _ = per_call_us(act, n_calls, args.repeats)
        decision_us, least_us = per_call_us(decide, n_calls, args.repeats)
        slots = n_goals * n_targets
        print(
            f"{f'{n_goals} x {n_targets}':>16} {update_us:9.1f} {act_us:9.1f} {decision_us:9.1f} {least_us:9.1f}"
            f" {decision_us / slots * 1e3:7.0f} ns"
        )


if __name__ == "__main__":
    main()
