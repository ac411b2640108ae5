"""A plain gymnasium loop with the standard wrappers CleanRL's PPO puts on an env."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import tyrewear_gym


def _cleanrl_wrapped(env: gym.Env) -> gym.Env:
    # ppo_continuous_action.py's make_env, in its order.
    env = gym.wrappers.FlattenObservation(env)
    env = gym.wrappers.RecordEpisodeStatistics(env)
    env = gym.wrappers.ClipAction(env)
    env = gym.wrappers.NormalizeObservation(env)
    env = gym.wrappers.TransformObservation(env, lambda o: np.clip(o, -10, 10),
                                            env.observation_space)
    env = gym.wrappers.NormalizeReward(env, gamma=0.99)
    return gym.wrappers.TransformReward(env, lambda r: float(np.clip(r, -10, 10)))


@pytest.mark.parametrize("env_id", [tyrewear_gym.LATEST_ENV_ID, tyrewear_gym.ENV_ID])
def test_an_episode_under_the_standard_wrappers_is_recorded_and_finite(env_id):
    env = _cleanrl_wrapped(gym.make(env_id, route="straight", time_limit=20.0))
    obs, _ = env.reset(seed=0)
    rng = np.random.default_rng(0)
    episodes = []
    for _ in range(600):
        # Out-of-bounds actions, as an unsquashed Gaussian policy samples them: ClipAction
        # brings them into the Box.
        obs, reward, terminated, truncated, info = env.step(rng.normal(0.3, 1.5, 2))
        assert np.all(np.isfinite(obs)) and np.isfinite(reward)
        assert np.all(np.abs(obs) <= 10.0)
        if terminated or truncated:
            episodes.append(info["episode"])
            obs, _ = env.reset()
    assert episodes, "no episode ended in 600 steps of a 20 s limit"
    assert all(e["l"] >= 1 and np.isfinite(e["r"]) for e in episodes)
    env.close()


def test_the_vector_env_under_the_standard_vector_wrappers():
    envs = gym.vector.SyncVectorEnv(
        [lambda: gym.make(tyrewear_gym.LATEST_ENV_ID, route="straight", time_limit=10.0)] * 2)
    envs = gym.wrappers.vector.RecordEpisodeStatistics(envs)
    envs = gym.wrappers.vector.NormalizeObservation(envs)
    envs = gym.wrappers.vector.NormalizeReward(envs)
    obs, _ = envs.reset(seed=1)
    ended = 0
    for _ in range(250):
        obs, reward, terminated, truncated, info = envs.step(
            np.tile([0.4, 0.0], (2, 1)).astype(np.float32))
        assert np.all(np.isfinite(obs)) and np.all(np.isfinite(reward))
        if "episode" in info:
            ended += int(info["_episode"].sum())
    assert ended >= 2
    envs.close()
