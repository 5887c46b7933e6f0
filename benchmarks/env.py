"""Time ``teaming/GiftWrap-v0`` headless: env steps per second next to the bare scene's control period.

Rows: the bare scene's ``World.step_control_period`` alone (physics substeps of the
full scene, nothing else), ``GiftWrapEnv.step`` with a fixed action (participant,
tracker, task, proximity, log, observation on top), the same with the belief in
the observation, with ``SchedulerAgent("policy")`` choosing the action, and one
``reset`` (a new world and trial). Each row is the median over repeats. Run
from the repository root: ``PYTHONPATH=. python benchmarks/env.py``.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable

import numpy as np

from teaming.envs import GiftWrapEnv, SchedulerAgent
from teaming.episode import EpisodeConfig
from teaming.sim.world import SceneConfig, World

ACTION = np.array([0.0, 0.05, 0.0, 0.0])
"""A slow sideways tool velocity (m/s) and no stamp trigger."""

CONTROL_DT_S = 1.0 / EpisodeConfig().control_hz


def median_per_call_s(batch: Callable[[], int], repeats: int) -> float:
    """Median over ``repeats`` of (time of one ``batch()`` / the calls it reports), in seconds."""
    timings = []
    for _ in range(repeats):
        start = time.perf_counter()
        n = batch()
        timings.append((time.perf_counter() - start) / n)
    return statistics.median(timings)


def env_steps(observe_belief: bool, agent: str | None, n_steps: int, repeats: int) -> float:
    """Median seconds per env step over ``repeats`` fresh episodes (seeds 0, 1, ...) of ``n_steps``
    steps each; the reset before each episode is not timed."""
    env = GiftWrapEnv(episode=EpisodeConfig(time_limit_s=(n_steps + 1) / 50.0), observe_belief=observe_belief)
    scheduler = SchedulerAgent(agent) if agent else None
    timings = []
    for seed in range(repeats):
        obs, _ = env.reset(seed=seed)
        if scheduler is not None:
            scheduler.reset(env)
        start = time.perf_counter()
        for _ in range(n_steps):
            obs, *_ = env.step(scheduler.act(obs) if scheduler is not None else ACTION)
        timings.append((time.perf_counter() - start) / n_steps)
    env.close()
    return statistics.median(timings)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=300, help="steps per timed episode")
    parser.add_argument("--repeats", type=int, default=5, help="timed episodes per row (median reported)")
    args = parser.parse_args()

    rows: list[tuple[str, float]] = []
    with World(SceneConfig(), control_hz=50.0) as world:
        def bare() -> int:
            for _ in range(args.steps):
                world.step_control_period()
            return args.steps
        rows.append((f"bare scene: World.step_control_period ({world.substeps} physics steps)",
                     median_per_call_s(bare, args.repeats)))
    rows.append(("GiftWrapEnv.step, fixed action", env_steps(False, None, args.steps, args.repeats)))
    rows.append(("GiftWrapEnv.step, fixed action, observe_belief", env_steps(True, None, args.steps, args.repeats)))
    rows.append(('GiftWrapEnv.step + SchedulerAgent("policy").act', env_steps(False, "policy", args.steps,
                                                                              args.repeats)))
    env = GiftWrapEnv()
    seeds = iter(range(10**6))

    def reset() -> int:
        env.reset(seed=next(seeds))
        return 1
    rows.append(("GiftWrapEnv.reset (new world and trial)", median_per_call_s(reset, args.repeats)))
    env.close()

    width = max(len(name) for name, _ in rows)
    print(f"{'measurement':<{width}}  {'median ms/call':>14}  {'calls/s':>8}  {'x real time':>11}")
    for name, seconds in rows:
        realtime = f"{CONTROL_DT_S / seconds:>11.1f}" if "reset" not in name else f"{'':>11}"
        print(f"{name:<{width}}  {seconds * 1e3:>14.3f}  {1.0 / seconds:>8.0f}  {realtime}")


if __name__ == "__main__":
    main()
