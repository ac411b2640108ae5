"""What ordinary RL learns on the plain env: SB3's PPO at its defaults, no controller inside.

    python benchmarks/learnability.py [--steps 300000] [--n-envs 1] [--norm-obs 0]
        [--env '{"randomisation": {"payload": [0, 300], "initial_speed": [0, 25]}}']
        [--steer-lateral-acceleration 0] [--seed 0] [--episodes 5] [--tag NAME]

Trains ``stable_baselines3.PPO("MlpPolicy", ...)`` with every algorithm setting at SB3's
default on ``--n-envs`` batched cars of ``TyreWear-v0`` built from ``--env`` (JSON env
arguments), under VecNormalize (the reward always; the observation with ``--norm-obs 1``).
After every rollout it prints the finished training episodes' mean return, share finished,
mean speed, wear per km, distance and the policy's action std; at the end, the held-out
episodes (the default env from rest, seeds 1000 on, the deterministic policy). The
experiments of docs/MODEL.md section 13, which chose the env's stall rule, verge, traction
control and the rolling starts of ``agents/hyperparams/ppo_plain.yml``, were run with it.

``--steer-lateral-acceleration A`` (m/s^2, 0: off) tries a steering action scaled with speed,
``a[1] * min(max_steer, wheelbase * A / v^2)``, through a VecEnv wrapper; it was not kept.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # run from a checkout

import gymnasium as gym  # noqa: E402
import torch  # noqa: E402
from stable_baselines3 import PPO  # noqa: E402
from stable_baselines3.common.callbacks import BaseCallback  # noqa: E402
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper, VecNormalize  # noqa: E402

import tyrewear_gym  # noqa: E402
from agents.vec_env import BatchedVecEnv  # noqa: E402
from tyrewear_gym.vehicle import VehicleParams  # noqa: E402

_CAR = VehicleParams()


def steering_scale(speed: np.ndarray, lateral_acceleration: float) -> np.ndarray:
    """The fraction of ``max_steer`` a full steering action gets at ``speed`` (m/s): the
    kinematic angle for ``lateral_acceleration``, capped at the steering's limit."""
    v2 = np.maximum(np.asarray(speed, dtype=np.float64) ** 2, 1e-9)
    return np.minimum(_CAR.max_steer, _CAR.wheelbase * lateral_acceleration / v2) / _CAR.max_steer


class SpeedScaledSteering(VecEnvWrapper):
    """Scales the steering action with the speed of each car (see :func:`steering_scale`)."""

    def __init__(self, venv: VecEnv, lateral_acceleration: float) -> None:
        super().__init__(venv)
        self.lateral_acceleration = lateral_acceleration

    def reset(self) -> np.ndarray:
        return self.venv.reset()

    def step_async(self, actions: np.ndarray) -> None:
        a = np.clip(np.array(actions, dtype=np.float64), -1.0, 1.0)
        a[:, 1] *= steering_scale(self.venv.batch.state.vx, self.lateral_acceleration)
        self.venv.step_async(a)

    def step_wait(self):  # noqa: ANN201 - SB3's VecEnvStepReturn
        return self.venv.step_wait()


class Progress(BaseCallback):
    """Prints the finished training episodes after each rollout."""

    def __init__(self, tag: str) -> None:
        super().__init__()
        self.tag, self.rows, self.start = tag, [], time.time()

    def _on_step(self) -> bool:
        for info in self.locals["infos"]:
            m = info.get("tyre_metrics")
            if m is not None:
                self.rows.append((info["episode"]["r"], m.success, m.mean_speed,
                                  m.wear_mm3_per_km, m.distance))
        return True

    def _on_rollout_end(self) -> None:
        if not self.rows:
            return
        b = np.array(self.rows, dtype=float)
        std = self.model.policy.log_std.exp().detach().numpy().round(3)
        print(f"[{self.tag}] {self.num_timesteps:>8d} t={time.time() - self.start:5.0f}s "
              f"eps={len(b):4d} R={b[:, 0].mean():8.1f} finished={b[:, 1].mean():.2f} "
              f"v={b[:, 2].mean():5.2f} wear={np.nanmean(b[:, 3]):7.1f} "
              f"dist={b[:, 4].mean():6.0f} std={std}", flush=True)
        self.rows = []


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=300_000)
    p.add_argument("--n-envs", type=int, default=1)
    p.add_argument("--env", default="{}", help="TyreWear-v0 arguments, JSON")
    p.add_argument("--norm-obs", type=int, choices=[0, 1], default=0)
    p.add_argument("--steer-lateral-acceleration", type=float, default=0.0)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--episodes", type=int, default=5)
    p.add_argument("--tag", default="run")
    a = p.parse_args()
    torch.set_num_threads(1)
    venv: VecEnv = BatchedVecEnv(a.n_envs, **json.loads(a.env))
    venv.seed(a.seed)
    lat = a.steer_lateral_acceleration
    if lat > 0:
        venv = SpeedScaledSteering(venv, lat)
    venv = VecNormalize(venv, norm_obs=bool(a.norm_obs), norm_reward=True)
    model = PPO("MlpPolicy", venv, seed=a.seed, verbose=0)
    start = time.time()
    model.learn(a.steps, callback=Progress(a.tag))
    train_s = time.time() - start
    venv.training = False
    rows = []
    for k in range(a.episodes):
        env = gym.make(tyrewear_gym.ENV_ID)
        obs, info = env.reset(seed=1000 + k)
        ret, done = 0.0, False
        while not done:
            o = venv.normalize_obs(obs[None]) if a.norm_obs else obs[None]
            act, _ = model.predict(o, deterministic=True)
            if lat > 0:
                act = np.clip(np.array(act, dtype=np.float64), -1.0, 1.0)
                act[0, 1] *= steering_scale(env.unwrapped.batch.state.vx[0], lat)
            obs, r, term, trunc, info = env.step(act[0])
            ret += r
            done = term or trunc
        rows.append((ret, info["is_success"], info["distance"], info["time"]))
    r = np.array(rows, dtype=float)
    print(f"[{a.tag}] held-out: trained {train_s / 60:.1f} min, finished {r[:, 1].mean():.2f}, "
          f"return {r[:, 0].mean():.1f}, distance {r[:, 2].round(0)} m, time {r[:, 3].round(0)} s")


if __name__ == "__main__":
    main()
