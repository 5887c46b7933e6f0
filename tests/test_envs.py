"""The Gymnasium environment: API contract, determinism, reward bookkeeping, reference agents."""

from __future__ import annotations

import dataclasses
import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from teaming.config import ExperimentConfig
from teaming.envs import ENV_ID, GiftWrapEnv, RewardConfig, SchedulerAgent
from teaming.episode import EpisodeConfig, run_trial
from teaming.human import population_config

SHORT = EpisodeConfig(time_limit_s=4.0)


def _config(time_limit_s: float, seed: int) -> ExperimentConfig:
    base = ExperimentConfig()
    return dataclasses.replace(base, episode=EpisodeConfig(time_limit_s=time_limit_s),
                               study=dataclasses.replace(base.study, seed=seed))


def test_registered_on_import_and_check_env_passes() -> None:
    assert ENV_ID in gymnasium.registry
    env = gymnasium.make(ENV_ID, episode=SHORT, render_mode="rgb_array", width_px=64, height_px=48)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # gymnasium's checker reports problems as warnings
            check_env(env.unwrapped)
    finally:
        env.close()


def test_make_passes_config_objects_through() -> None:
    reward = RewardConfig(stamp_bonus=2.0)
    env = gymnasium.make(ENV_ID, episode=SHORT, human="hurried", reward=reward)
    try:
        assert env.unwrapped.config.episode == SHORT
        assert env.unwrapped.config.human == population_config("hurried")
        assert env.unwrapped.reward_config == reward
        assert env.unwrapped.max_episode_steps == 200
    finally:
        env.close()


def _rollout(env: GiftWrapEnv, seed: int, n_steps: int) -> tuple[list[np.ndarray], list[float]]:
    actions = np.random.default_rng(7)
    obs, _ = env.reset(seed=seed)
    observations, rewards = [obs], []
    for _ in range(n_steps):
        action = np.r_[actions.uniform(-0.3, 0.3, 3), actions.uniform(0.0, 1.0)]
        obs, reward, terminated, truncated, _ = env.step(action)
        observations.append(obs)
        rewards.append(reward)
        if terminated or truncated:
            break
    return observations, rewards


def test_same_seed_same_actions_give_identical_observations() -> None:
    a, b = GiftWrapEnv(episode=SHORT), GiftWrapEnv(episode=SHORT)
    try:
        obs_a, rewards_a = _rollout(a, seed=11, n_steps=100)
        obs_b, rewards_b = _rollout(b, seed=11, n_steps=100)
    finally:
        a.close()
        b.close()
    assert len(obs_a) == len(obs_b) == 101
    for step, (x, y) in enumerate(zip(obs_a, obs_b)):
        assert np.array_equal(x, y), f"observations differ at step {step}"
    assert rewards_a == rewards_b


def test_different_seeds_give_different_participants() -> None:
    env = GiftWrapEnv(episode=SHORT)
    try:
        first, info_1 = env.reset(seed=1)
        params_1 = env.participant_params
        _, info_2 = env.reset(seed=2)
        params_2 = env.participant_params
        _, info_given = env.reset(seed=2, options={"participant": 5})
    finally:
        env.close()
    assert info_1["study_seed"] == 1 and info_2["study_seed"] == 2
    assert params_1 != params_2
    assert info_given["participant"] == 5


def _drive_and_stamp(env: GiftWrapEnv) -> dict:
    """A scripted agent: head for the nearest unstamped approach point, pull the trigger there,
    and send a wild velocity while the stamp primitive runs (it must be ignored)."""
    layout = env.observation_layout
    obs, _ = env.reset(seed=3, options={"participant": 0})
    totals = {"time": 0.0, "collision": 0.0, "stamp": 0.0}
    total_reward, steps, stamp_ticks, stamping_ticks = 0.0, 0, [], 0
    while True:
        if obs[layout["stamping"]][0]:
            stamping_ticks += 1
            action = np.array([0.5, 0.0, 0.5, 0.0])
        else:
            offset = obs[layout["nearest_approach_offset"]]
            action = np.r_[np.clip(3.0 * offset, -0.3, 0.3), 1.0]
        obs, reward, terminated, truncated, info = env.step(action)
        steps += 1
        total_reward += reward
        for name, value in info["reward_terms"].items():
            totals[name] += value
        if info["stamped_now"]:
            stamp_ticks.append(steps)
            assert obs[layout["stamped"]][info["stamped_now"]].all()
        if terminated or truncated:
            return dict(info=info, totals=totals, total_reward=total_reward, steps=steps,
                        stamp_ticks=stamp_ticks, stamping_ticks=stamping_ticks, truncated=truncated)


def test_reward_bookkeeping_on_a_scripted_stamp() -> None:
    reward = RewardConfig(time_cost_per_s=2.0, collision_penalty=0.25, stamp_bonus=7.0,
                          collision_threshold_m=0.5)
    env = GiftWrapEnv(episode=EpisodeConfig(time_limit_s=9.0), reward=reward)
    try:
        run = _drive_and_stamp(env)
        log = env.trial.result().log
        n_stamped = int(env.trial.task.stamped.sum())
    finally:
        env.close()
    assert run["truncated"] and run["steps"] == 450
    assert run["stamping_ticks"] > 0 and n_stamped >= 1, "the scripted agent never stamped a box"
    assert len(run["stamp_ticks"]) == n_stamped
    assert run["totals"]["time"] == pytest.approx(-2.0 * 9.0)
    assert run["totals"]["stamp"] == pytest.approx(7.0 * n_stamped)
    n_close = int((log["distance_m"] < 0.5).sum())
    assert 0 < n_close < len(log), "pick a threshold that penalises some ticks, not all"
    assert run["totals"]["collision"] == pytest.approx(-0.25 * n_close)
    assert run["total_reward"] == pytest.approx(sum(run["totals"].values()))
    metrics = run["info"]["metrics"]
    assert metrics["completed"] is False and metrics["total_duration_s"] == pytest.approx(9.0)


@pytest.mark.parametrize(("name", "observe_belief"), [("fixed", False), ("policy", True)])
def test_scheduler_agent_reproduces_run_trial(name: str, observe_belief: bool) -> None:
    config = _config(time_limit_s=5.0, seed=5)
    expected = run_trial(config, 2, name).metrics
    env = GiftWrapEnv(config, condition=name, observe_belief=observe_belief)
    agent = SchedulerAgent(name)
    try:
        obs, _ = env.reset(seed=5, options={"participant": 2})
        agent.reset(env)
        while True:
            obs, _, terminated, truncated, info = env.step(agent.act(obs))
            if terminated or truncated:
                break
    finally:
        env.close()
    got = info["metrics"]
    assert got.keys() == expected.keys()
    for key in expected:
        if isinstance(expected[key], float) and np.isnan(expected[key]):
            assert np.isnan(got[key]), key
        elif isinstance(expected[key], float):
            # The tool and hand positions agree to the last bit along both paths; the FCL
            # distances have been seen to differ in their last bit (1e-16 m).
            assert got[key] == pytest.approx(expected[key], rel=1e-12, abs=1e-12), key
        else:
            assert got[key] == expected[key], key
    if observe_belief:
        assert np.isfinite(got["prediction_accuracy"])


def test_render_gives_a_frame_of_the_scene() -> None:
    env = GiftWrapEnv(episode=SHORT, render_mode="rgb_array", width_px=80, height_px=60)
    try:
        env.reset(seed=0)
        frame = env.render()
    finally:
        env.close()
    assert frame.shape == (60, 80, 3) and frame.dtype == np.uint8
    assert frame.reshape(-1, 3).std(axis=0).max() > 5.0, "a blank frame"


def test_step_before_reset_and_after_the_end_is_refused() -> None:
    env = GiftWrapEnv(episode=EpisodeConfig(time_limit_s=0.1))
    try:
        with pytest.raises(gymnasium.error.ResetNeeded):
            env.step(np.zeros(4))
        env.reset(seed=0)
        for _ in range(5):
            *_, truncated, _ = env.step(np.zeros(4))
        assert truncated
        with pytest.raises(gymnasium.error.ResetNeeded):
            env.step(np.zeros(4))
    finally:
        env.close()


def test_reward_config_names_the_bad_field() -> None:
    with pytest.raises(ValueError, match=r"RewardConfig.stamp_bonus = -1.0: expected a reward >= 0"):
        RewardConfig(stamp_bonus=-1.0)
    with pytest.raises(ValueError, match=r"RewardConfig.collision_threshold_m = 0.0"):
        RewardConfig(collision_threshold_m=0.0)


def test_random_search_example_smoke(capsys: pytest.CaptureFixture[str]) -> None:
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "examples" / "train_random_search.py"
    spec = importlib.util.spec_from_file_location("train_random_search", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    module.main(["--episodes", "1", "--minutes", "0", "--time-limit-s", "0.5"])
    out = capsys.readouterr().out
    rows = [line.split() for line in out.splitlines() if line.startswith(("random search", "policy"))]
    assert [r[0] for r in rows] == ["random", "policy"]
    # no stamp and no close call within 0.5 s: the return is the time cost alone
    assert float(rows[0][2]) == pytest.approx(-0.5) and float(rows[1][1]) == pytest.approx(-0.5)
