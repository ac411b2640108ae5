"""The 5 default episodes of a registered ID (default the newest, ``TyreWear-v3``) that
docs/MODEL.md sections 13.4 to 13.6 drive each client's policy on, driven by CruiseController
or by an rl-baselines3-zoo model.

    python benchmarks/version_episodes.py                   # CruiseController
    python benchmarks/version_episodes.py --env-id TyreWear-v1
    python benchmarks/version_episodes.py --zoo logs/ppo/TyreWear-v3_1

CruiseController steers as each version asks: its own law in v0, through the gain in v1
(``PathFollower(full_range_speed=6)``), and in v2 and v3 the centreline to the env's lane
keeping (``LaneTarget()``): :func:`tyrewear_gym.drivers.steering_for`.

Seeds 10000-10004 from rest on the default route, as the CleanRL client's own evaluation
(``benchmarks/clients/cleanrl_ppo_continuous_action.py``) drives them. A zoo model acts on its
mean (``deterministic=True``) with the run's ``vecnormalize.pkl`` statistics, as
``rl_zoo3.enjoy --deterministic`` does. Prints each episode: finished or not, distance, trip
time, return and the four tyres' wear per km.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path

import gymnasium as gym
import numpy as np

import tyrewear_gym
from tyrewear_gym.drivers import CruiseController, Steering, steering_for
from tyrewear_gym.envs import make_config
from tyrewear_gym.envs.versions import VERSIONS, version_kwargs
from tyrewear_gym.physics.constants import M_PER_KM

#: The episodes' seeds.
SEEDS = tuple(range(10_000, 10_005))

Policy = Callable[[np.ndarray], np.ndarray]


def version_steering(env_id: str) -> Steering:
    """The steering a hand-written driver needs in ``env_id``'s default env."""
    return steering_for(make_config(**version_kwargs(env_id, {})))


def cruise_policy(env_id: str) -> Policy:
    """CruiseController steering as ``env_id`` asks (:func:`version_steering`)."""
    driver = CruiseController(steering=version_steering(env_id))
    return lambda obs: driver.predict(obs)[0]


def zoo_policy(run: Path, env_id: str) -> Policy:
    """The zoo's model of ``env_id`` in ``run`` on its mean action, with its observation
    statistics."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    model = PPO.load(run / f"{env_id}.zip", device="cpu")
    stats = run / env_id / "vecnormalize.pkl"
    norm = None
    if stats.is_file():
        norm = VecNormalize.load(str(stats), DummyVecEnv([lambda: gym.make(env_id)]))
        norm.training = False

    def act(obs: np.ndarray) -> np.ndarray:
        x = norm.normalize_obs(obs[None]) if norm is not None else obs[None]
        return model.predict(x, deterministic=True)[0][0]

    return act


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--env-id", choices=list(VERSIONS), default=tyrewear_gym.LATEST_ENV_ID,
                        help="the registered ID (default %(default)s)")
    parser.add_argument("--zoo", type=Path, help="an rl_zoo3 run folder (logs/ppo/<env>_<k>)")
    args = parser.parse_args(argv)
    policy = zoo_policy(args.zoo, args.env_id) if args.zoo else cruise_policy(args.env_id)
    env = gym.make(args.env_id)
    print(f"{'seed':>6} {'finished':>9} {'distance m':>11} {'time s':>7} {'return':>8} "
          f"{'wear mm3/km':>12}")
    finished = 0
    for seed in SEEDS:
        obs, _ = env.reset(seed=seed)
        total, done = 0.0, False
        while not done:
            obs, reward, terminated, truncated, info = env.step(policy(obs))
            total += float(reward)
            done = terminated or truncated
        finished += bool(info["is_success"])
        wear = float(np.sum(info["wear_mm3"])) / (info["distance"] / M_PER_KM)
        print(f"{seed:>6} {str(bool(info['is_success'])):>9} {info['distance']:>11,.0f} "
              f"{info['time']:>7.1f} {total:>8.1f} {wear:>12,.0f}")
    print(f"finished {finished} of {len(SEEDS)}")


if __name__ == "__main__":
    main()
