"""Training env-steps per second of stable-baselines3's PPO and SAC on the newest ID
(``TyreWear-v2``) on random roads, a road per car, beside the batched env's own rate, in one
process.

    python benchmarks/training_speed.py [--seconds S] [--torch-threads K] [--rows NAME ...]

Each row trains a fresh model through :class:`agents.vec_env.BatchedVecEnv` (the batched env
with the newest ID's arguments on the training roads, :data:`agents.routes.TRAINING_ROADS`,
as ``train.py --no-residual`` trains; SB3's conventions) for whole rollouts (PPO) or a fixed
number of steps (SAC), after one warm-up ``learn`` of the same size that compiles the step and
builds the buffers, and prints its env-steps per second. Beside it stand the env's own rate in
that training (its steps over the seconds spent inside the batched env's ``step_wait``,
resets included: the episodes the policy drives) and the env's share of the training's time;
the rest is the policy's forward passes, SB3's rollout bookkeeping and the gradient steps,
which the shares of ``collect_rollouts`` and ``train`` split. The env is timed in the training
because its rate depends on how the cars are driven: under random actions most of v3's cars
stall within seconds, and the reset that draws each one a new random road, not the step, sets
the rate. The rows:

- ``ppo_default``: PPO at SB3's defaults on one car (2,048-step rollouts, minibatches of 64,
  10 epochs): what CleanRL's and SB3's examples run.
- ``ppo_64``, ``ppo_256``, ``ppo_1024``: PPO on many cars with large minibatches and fewer
  epochs, the way batched simulators are trained (rollouts of 64, 32 and 16 steps).
- ``sac_64``: SAC on 64 cars, one gradient step of 256 per batched step.

A shared machine's speed drifts by tens of percent: compare rows of one run, not across runs.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any, NamedTuple

# numpy's BLAS must not spread out; torch's threads are set below.
os.environ.setdefault("OMP_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import torch  # noqa: E402
from _timing import seconds  # noqa: E402
from stable_baselines3 import PPO, SAC  # noqa: E402

import tyrewear_gym  # noqa: E402
from agents.routes import TRAINING_ROADS  # noqa: E402
from agents.vec_env import BatchedVecEnv  # noqa: E402
from tyrewear_gym.envs.versions import version_kwargs  # noqa: E402

#: The batched env's arguments: the newest ID on a road per car.
ENV_KWARGS = version_kwargs(tyrewear_gym.LATEST_ENV_ID, {"route": TRAINING_ROADS})


class Row(NamedTuple):
    """One training setting: ``algo`` on ``cars`` cars with SB3 keyword arguments ``kwargs``;
    ``chunk`` env-steps per timed ``learn`` (whole rollouts for PPO)."""

    algo: str
    cars: int
    kwargs: dict
    chunk: int


ROWS: dict[str, Row] = {
    "ppo_default": Row("ppo", 1, {}, 2048),
    "ppo_64": Row("ppo", 64, {"n_steps": 64, "batch_size": 4096, "n_epochs": 10}, 64 * 64),
    "ppo_256": Row("ppo", 256, {"n_steps": 32, "batch_size": 8192, "n_epochs": 5}, 256 * 32),
    "ppo_1024": Row("ppo", 1024, {"n_steps": 16, "batch_size": 16384, "n_epochs": 4},
                    1024 * 16),
    "sac_64": Row("sac", 64, {"batch_size": 256, "learning_starts": 0, "train_freq": 1,
                              "gradient_steps": 1}, 64 * 64),
}
class Training(NamedTuple):
    """A row's training: env-steps per second, the seconds it spent inside the env's step,
    collecting experience (the env, the policy's forward passes, SB3's bookkeeping) and in the
    gradient updates, and the training's seconds in all."""

    rate: float
    env_s: float
    collect_s: float
    update_s: float
    seconds: float

    @property
    def env_rate(self) -> float:
        """The env's env-steps per second in this training."""
        return self.rate * self.seconds / self.env_s


def _timed(method: Callable[..., Any], into: list[float]) -> Callable[..., Any]:
    def timed(*args: Any, **kwargs: Any) -> Any:
        start = time.perf_counter()
        try:
            return method(*args, **kwargs)
        finally:
            into.append(time.perf_counter() - start)
    return timed


def training_rate(row: Row, budget_s: float, seed: int = 0) -> Training:
    """``row``'s training over about ``budget_s`` seconds after its warm-up."""
    venv = BatchedVecEnv(row.cars, **ENV_KWARGS)
    kind = PPO if row.algo == "ppo" else SAC
    model = kind("MlpPolicy", venv, seed=seed, device="cpu", verbose=0, **row.kwargs)
    first = seconds(model.learn, row.chunk)  # compiles the step, builds the buffers
    collect: list[float] = []
    update: list[float] = []
    stepping: list[float] = []
    # Both algorithms' learn() alternate these two methods; timing them splits the loop.
    model.collect_rollouts = _timed(model.collect_rollouts, collect)
    model.train = _timed(model.train, update)
    venv.step_wait = _timed(venv.step_wait, stepping)
    chunks = max(int(budget_s / max(first, 1e-3)), 1)
    total = chunks * row.chunk
    taken = seconds(lambda: model.learn(total, reset_num_timesteps=False))
    return Training(total / taken, sum(stepping), sum(collect), sum(update), taken)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seconds", type=float, default=20.0,
                        help="about how long each row trains after its warm-up")
    parser.add_argument("--torch-threads", type=int, default=1)
    parser.add_argument("--rows", nargs="+", choices=sorted(ROWS), default=list(ROWS))
    args = parser.parse_args(argv)
    torch.set_num_threads(args.torch_threads)
    print(f"{tyrewear_gym.LATEST_ENV_ID} on random roads through BatchedVecEnv, "
          f"{args.torch_threads} torch thread(s), "
          f"~{args.seconds:g} s a row")
    print(f"{'row':<12} {'cars':>5} {'train steps/s':>14} {'env steps/s':>12} "
          f"{'env':>6} {'collect':>8} {'update':>7}")
    for name in args.rows:
        row = ROWS[name]
        train = training_rate(row, args.seconds)
        busy = train.collect_s + train.update_s
        print(f"{name:<12} {row.cars:>5} {train.rate:>14,.0f} {train.env_rate:>12,.0f} "
              f"{train.env_s / train.seconds:>6.0%} {train.collect_s / busy:>8.0%} "
              f"{train.update_s / busy:>7.0%}")
    print("env steps/s, env: the env's own rate in the training (its steps over the seconds "
          "inside its step_wait)\nand its share of the training's time; collect, update: the "
          "shares of collect_rollouts (env, policy,\nbookkeeping) and of the gradient updates.")


if __name__ == "__main__":
    main()
