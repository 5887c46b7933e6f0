"""Gymnasium environments of the gift-wrap study; importing this registers ``teaming/GiftWrap-v0``."""

from __future__ import annotations

import math

import gymnasium

from teaming.envs.agents import SchedulerAgent
from teaming.envs.gift_wrap import GiftWrapEnv, RewardConfig, observation_layout
from teaming.episode import EpisodeConfig

ENV_ID = "teaming/GiftWrap-v0"

_DEFAULT_EPISODE = EpisodeConfig()

if ENV_ID not in gymnasium.registry:
    # The env truncates itself at its own time limit; this TimeLimit agrees with the default one
    # (180 s at 50 Hz). With a longer EpisodeConfig, pass max_episode_steps to gymnasium.make.
    gymnasium.register(
        id=ENV_ID,
        entry_point="teaming.envs.gift_wrap:GiftWrapEnv",
        max_episode_steps=int(math.ceil(_DEFAULT_EPISODE.time_limit_s * _DEFAULT_EPISODE.control_hz - 1e-9)),
    )

__all__ = ["ENV_ID", "GiftWrapEnv", "RewardConfig", "SchedulerAgent", "observation_layout"]
