"""The project's schedulers as agents of ``GiftWrapEnv``: the paper's methods as reference agents.

A ``SchedulerAgent`` reads the env's current scheduler ``Observation`` (the same
one ``run_episode`` hands a scheduler) and turns the scheduler's
``RobotCommand`` into an env action, so a learned agent and the paper's methods
run on the same episodes through the same ``GiftWrapEnv.step``.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from teaming.config import ExperimentConfig
from teaming.episode import make_condition_scheduler
from teaming.envs.gift_wrap import GiftWrapEnv
from teaming.schedulers.base import RobotCommand, Scheduler


class SchedulerAgent:
    """A registered scheduler ("fixed", "plan", "policy", "policy_fast", or a user's) driving the env.

    The scheduler is built with the env's experiment config (or ``config``) and
    reset at every ``reset(env)`` with the trial's ``TaskView`` and the trial's
    scheduler generator (so with ``GiftWrapEnv(condition=name)`` an episode is the
    one ``run_trial(config, participant, name)`` runs). Its action never pulls the
    stamp trigger: the scheduler's own primitives move the tool.
    """

    def __init__(self, name: str, config: ExperimentConfig | None = None):
        self.name = name
        self.config = config
        self.scheduler: Scheduler | None = None
        self.last_command: RobotCommand | None = None
        self._env: GiftWrapEnv | None = None

    def reset(self, env: gym.Env) -> None:
        """Build and reset the scheduler for the episode ``env`` has just been reset to."""
        unwrapped = env.unwrapped
        if not isinstance(unwrapped, GiftWrapEnv) or unwrapped.trial is None:
            raise ValueError("SchedulerAgent.reset: expected a GiftWrapEnv that has been reset")
        self._env = unwrapped
        self.scheduler = make_condition_scheduler(self.config or unwrapped.config, self.name)
        self.scheduler.reset(unwrapped.trial.view, unwrapped.scheduler_rng)

    def act(self, observation: Any = None) -> NDArray[np.float64]:
        """The action ``(vx, vy, vz, 0.0)`` (m/s, trigger) for the env's current tick.

        ``observation`` (the flat vector) is ignored: the scheduler reads the env's
        structured ``scheduler_observation`` of the same tick. The velocity is
        clipped by norm to the robot's speed limit, as the arm would clip it.
        """
        if self._env is None or self.scheduler is None or self._env.scheduler_observation is None:
            raise RuntimeError("SchedulerAgent.act: call reset(env) after env.reset()")
        self.last_command = self.scheduler.act(self._env.scheduler_observation)
        velocity = np.asarray(self.last_command.tool_velocity_mps, dtype=float)
        limit = self._env.max_tool_speed_mps
        speed = float(np.linalg.norm(velocity))
        if speed > limit:
            velocity = velocity * (limit / speed)
        return np.array([velocity[0], velocity[1], velocity[2], 0.0])
