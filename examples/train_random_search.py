"""Random search over a linear policy on ``teaming/GiftWrap-v0``, compared with the paper's ``policy``.

No deep-learning dependency: the agent is a linear map from a few slices of the
env's observation (the offset to the nearest unstamped box's approach point, the
offset to home, whether a stamp is under way, whether every box is stamped, the
tracked hand relative to the tool, a bias) to the action (tool velocity, stamp
trigger). It is trained by antithetic random search (perturb the weights both
ways, keep the better side if it beats the current mean return on the training
seeds) for ``--minutes``, then it and ``SchedulerAgent("policy")`` are run on the
same held-out seeds and their returns and the paper's metrics are printed side
by side, whatever they are.

    PYTHONPATH=. python examples/train_random_search.py --minutes 3 --episodes 2
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable, Sequence

import gymnasium
import numpy as np
from numpy.typing import NDArray

import teaming.envs  # noqa: F401  (registers teaming/GiftWrap-v0)
from teaming.envs import ENV_ID, GiftWrapEnv, SchedulerAgent
from teaming.episode import EpisodeConfig
from teaming.metrics import PAPER_METRICS

N_FEATURES = 3 + 3 + 1 + 1 + 3 + 1


def features(env: GiftWrapEnv, obs: NDArray[np.float64]) -> NDArray[np.float64]:
    """The linear policy's inputs, ``(N_FEATURES,)``, all slices of the flat observation."""
    layout = env.observation_layout
    hand_from_tool = obs[layout["tracked_hand_position"]] - obs[layout["tool_position"]]
    all_stamped = float(obs[layout["stamped"]].all())
    return np.concatenate([obs[layout["nearest_approach_offset"]], obs[layout["home_offset"]],
                           obs[layout["stamping"]], [all_stamped], hand_from_tool, [1.0]])


class LinearAgent:
    """``action = clip(weights @ features)``; ``weights`` is ``(4, N_FEATURES)``."""

    def __init__(self, weights: NDArray[np.float64]):
        self.weights = weights

    def __call__(self, env: GiftWrapEnv, obs: NDArray[np.float64]) -> NDArray[np.float64]:
        """The action ``(vx, vy, vz, trigger)`` for the flat observation ``obs``."""
        raw = self.weights @ features(env, obs)
        return np.clip(raw, env.action_space.low, env.action_space.high)


def run_episode(env: gymnasium.Env, seed: int,
                act: Callable[[GiftWrapEnv, NDArray[np.float64]], NDArray[np.float64]] | None = None,
                scheduler: SchedulerAgent | None = None) -> tuple[float, dict]:
    """One episode on ``seed``: its return and the paper's metrics (``info["metrics"]``)."""
    obs, _ = env.reset(seed=seed)
    if scheduler is not None:
        scheduler.reset(env)
    total = 0.0
    while True:
        action = scheduler.act(obs) if scheduler is not None else act(env.unwrapped, obs)
        obs, reward, terminated, truncated, info = env.step(action)
        total += reward
        if terminated or truncated:
            return total, info["metrics"]


def mean_return(env: gymnasium.Env, agent: LinearAgent, seeds: Sequence[int]) -> float:
    """Mean return of ``agent`` over ``seeds``."""
    return float(np.mean([run_episode(env, s, act=agent)[0] for s in seeds]))


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float, default=3.0, help="wall-clock budget of the search")
    parser.add_argument("--episodes", type=int, default=2, help="episodes (seeds) per evaluation")
    parser.add_argument("--time-limit-s", type=float, default=60.0, help="episode time limit (s)")
    parser.add_argument("--step-size", type=float, default=0.5, help="std of a weight perturbation")
    parser.add_argument("--seed", type=int, default=0, help="seed of the search's own generator")
    args = parser.parse_args(argv)
    if args.episodes < 1:
        parser.error("--episodes must be >= 1")

    episode = EpisodeConfig(time_limit_s=args.time_limit_s)
    env = gymnasium.make(ENV_ID, episode=episode, observe_belief=True,
                         max_episode_steps=GiftWrapEnv(episode=episode).max_episode_steps)
    rng = np.random.default_rng(args.seed)
    train_seeds = list(range(args.episodes))
    eval_seeds = [1000 + i for i in range(args.episodes)]

    weights = np.zeros((4, N_FEATURES))
    best = mean_return(env, LinearAgent(weights), train_seeds)
    print(f"iteration 0: mean return {best:.2f} (zero weights: the robot stays home)")
    deadline = time.monotonic() + 60.0 * args.minutes
    iteration = 0
    while True:
        iteration += 1
        direction = rng.normal(size=weights.shape) * args.step_size
        candidates = [weights + direction, weights - direction]
        returns = [mean_return(env, LinearAgent(w), train_seeds) for w in candidates]
        i = int(np.argmax(returns))
        if returns[i] > best:
            weights, best = candidates[i], returns[i]
        print(f"iteration {iteration}: +/- {returns[0]:.2f} / {returns[1]:.2f}, best {best:.2f}")
        if time.monotonic() >= deadline:
            break

    rows = {"random search": [run_episode(env, s, act=LinearAgent(weights)) for s in eval_seeds],
            "policy": [run_episode(env, s, scheduler=SchedulerAgent("policy")) for s in eval_seeds]}
    env.close()
    columns = ["return", *PAPER_METRICS, "completed"]
    print(f"\nheld-out seeds {eval_seeds}, time limit {args.time_limit_s:g} s; means over episodes:")
    widths = [max(len(c), 7) + 2 for c in columns]
    print(f"{'agent':<14}" + "".join(f"{c:>{w}}" for c, w in zip(columns, widths)))
    for name, results in rows.items():
        values = [np.mean([r for r, _ in results])]
        values += [np.mean([float(m[c]) for _, m in results]) for c in columns[1:]]
        print(f"{name:<14}" + "".join(f"{v:>{w}.3f}" for v, w in zip(values, widths)))


if __name__ == "__main__":
    main()
