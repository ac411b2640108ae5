"""The smallest sweep the sweep tests start from (two seeds of a few hundred PPO steps)."""

from __future__ import annotations

STEPS = 256
TINY = {
    "train": {"route": "straight", "timesteps": STEPS, "n_envs": 2,
              "env_kwargs": {"time_limit": 10.0}, "checkpoint_freq": 128, "eval_freq": STEPS,
              "eval_episodes": 1},
    "hyperparams": {"ppo": {"n_steps": 64, "batch_size": 64, "n_epochs": 1,
                            "policy_kwargs": {"net_arch": [8]}}},
    "space": {"seed": {"grid": [0, 1]}},
    "metric": "return", "mode": "max", "report_freq": 128,
}
