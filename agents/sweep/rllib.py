"""RLlib's PPO on TyreWear-v0: the env registered with Ray's env registry, sampled by env
runners on the cluster's workers.

    python -m agents.sweep.rllib --iterations 20 --num-env-runners 4 [--address auto]

RLlib is an extra of its own (``pip install 'tyrewear-gym[rllib]'``): ``ray[rllib]`` pins one
gymnasium release (1.2.2 for Ray 2.61), inside this project's range (``gymnasium>=1.0``) but
older than the newest one the other extras install, so the dev extra leaves it out.

Each episode's tyre metrics (the same :class:`agents.vec_env.EpisodeMetrics` the SB3 runs log)
are reported by :class:`TyreMetricsRLlibCallback` under ``env_runners/``: wear per km, mean
speed and success rate beside RLlib's own episode return. By default the policy corrects
CruiseController, as SB3's TD3 and A2C runs do (:class:`agents.wrappers.ResidualWrapper`).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
from collections.abc import Sequence
from typing import Any

import tyrewear_gym

#: What to run when RLlib is missing.
INSTALL_RLLIB = "pip install 'tyrewear-gym[rllib]'"
#: The name the env is registered under in Ray's registry (RLlib looks it up there first).
RLLIB_ENV = tyrewear_gym.ENV_ID
#: Episodes a reported tyre metric averages over (RLlib's sliding window).
METRICS_WINDOW = 32


def make_env(env_config: dict[str, Any]) -> Any:
    """The env an env runner builds: ``TyreWear-v0`` with ``env_config``'s keyword arguments
    (``residual``: a :class:`~agents.wrappers.ResidualConfig` mapping, or None for none;
    ``steering``: a :class:`~agents.wrappers.SteeringGain` mapping for a policy that drives
    alone, or None), its episodes' tyre metrics in ``info["tyre_metrics"]``."""
    import gymnasium as gym

    from agents.vec_env import EpisodeMetricsWrapper
    from agents.wrappers import ResidualWrapper, SteeringGainWrapper

    kwargs = dict(env_config)
    residual = kwargs.pop("residual", None)
    steering = kwargs.pop("steering", None)
    env = EpisodeMetricsWrapper(gym.make(tyrewear_gym.ENV_ID, **kwargs))
    if residual is not None:
        env = ResidualWrapper(env, **residual)
    return SteeringGainWrapper(env, **steering) if steering is not None else env


def _callback_class() -> type:
    from ray.rllib.callbacks.callbacks import RLlibCallback

    class TyreMetricsRLlibCallback(RLlibCallback):
        """Logs the finished episode's wear per km, mean speed and success."""

        def on_episode_end(self, *, episode: Any, metrics_logger: Any = None,
                           **kwargs: Any) -> None:
            m = episode.get_infos(-1).get("tyre_metrics")
            if m is None or metrics_logger is None:
                return
            values = {"wear_mm3_per_km": m.wear_mm3_per_km, "mean_speed_mps": m.mean_speed,
                      "success_rate": float(m.success)}
            for name, value in values.items():
                if math.isfinite(value):
                    metrics_logger.log_value(name, value, reduce="mean", window=METRICS_WINDOW)

    return TyreMetricsRLlibCallback


def ppo_config(env_config: dict[str, Any], num_env_runners: int = 1,
               train_batch_size: int = 4000, minibatch_size: int = 256, num_epochs: int = 5,
               lr: float = 3e-4, seed: int = 0) -> Any:
    """RLlib's PPOConfig for TyreWear-v0 (registers the env). num_env_runners: remote
    sampling actors, one CPU each (0: sample in the driver)."""
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.tune.registry import register_env

    register_env(RLLIB_ENV, make_env)
    return (PPOConfig()
            .environment(RLLIB_ENV, env_config=env_config)
            .framework("torch")
            .env_runners(num_env_runners=num_env_runners, num_envs_per_env_runner=1)
            .training(train_batch_size=train_batch_size, minibatch_size=minibatch_size,
                      num_epochs=num_epochs, lr=lr)
            .callbacks(_callback_class())
            .debugging(seed=seed))


@dataclasses.dataclass(frozen=True)
class IterationReport:
    """One training iteration: env steps sampled so far, and the means over the latest
    episodes (NaN before the first): return, wear per km (mm^3/km), mean speed (m/s),
    success rate."""

    env_steps: int
    episode_return: float
    wear_mm3_per_km: float
    mean_speed_mps: float
    success_rate: float


def _report(result: dict[str, Any]) -> IterationReport:
    runners = result.get("env_runners", {})

    def get(key: str) -> float:
        value = runners.get(key, math.nan)
        return float(value) if value is not None else math.nan

    steps = result.get("num_env_steps_sampled_lifetime",
                       runners.get("num_env_steps_sampled_lifetime", 0))
    return IterationReport(int(steps), get("episode_return_mean"), get("wear_mm3_per_km"),
                           get("mean_speed_mps"), get("success_rate"))


def train_rllib_ppo(iterations: int, env_config: dict[str, Any], **config: Any
                    ) -> list[IterationReport]:
    """Builds PPO (on the Ray this process is connected to) and trains ``iterations``
    iterations; returns each iteration's report."""
    algo = ppo_config(env_config, **config).build_algo()
    try:
        return [_report(algo.train()) for _ in range(iterations)]
    finally:
        algo.stop()


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m agents.sweep.rllib",
                                description="RLlib PPO on TyreWear-v0.")
    p.add_argument("--iterations", type=int, default=10)
    p.add_argument("--route", default="country")
    p.add_argument("--time-limit", type=float, default=None, help="episode limit, s")
    p.add_argument("--num-env-runners", type=int, default=1)
    p.add_argument("--train-batch-size", type=int, default=4000)
    p.add_argument("--minibatch-size", type=int, default=256)
    p.add_argument("--num-epochs", type=int, default=5)
    p.add_argument("--no-residual", action="store_true", help="learn without CruiseController "
                   "(steering through ppo_plain.yml's gain)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--address", default=None, help="join a Ray cluster (default: start one)")
    p.add_argument("--num-cpus", type=int, default=None)
    args = p.parse_args(argv)
    try:
        import ray
        import ray.rllib  # noqa: F401
    except ImportError:
        print(f"RLlib is not installed: {INSTALL_RLLIB}", file=sys.stderr)
        return 1
    from agents.config import TrainConfig
    from agents.wrappers import ResidualConfig

    env_config: dict[str, Any] = {"route": args.route}
    if args.time_limit is not None:
        env_config["time_limit"] = args.time_limit
    if not args.no_residual:
        env_config["residual"] = dataclasses.asdict(ResidualConfig())
    else:  # steering as train.py --no-residual does (agents/hyperparams/ppo_plain.yml)
        steering = TrainConfig(residual=False).hyperparams().steering
        env_config["steering"] = dataclasses.asdict(steering) if steering else None
    if args.address is not None:
        ray.init(address=args.address)
    else:  # a Ray of its own, as sweep.py starts one
        ray.init(address="local", num_cpus=args.num_cpus, include_dashboard=False)
    reports = train_rllib_ppo(args.iterations, env_config,
                              num_env_runners=args.num_env_runners,
                              train_batch_size=args.train_batch_size,
                              minibatch_size=args.minibatch_size, num_epochs=args.num_epochs,
                              seed=args.seed)
    print("| iteration | env_steps | return | wear_mm3_per_km | mean_speed_mps | success_rate |")
    print("|---|---|---|---|---|---|")
    for i, r in enumerate(reports, 1):
        print(f"| {i} | {r.env_steps} | {r.episode_return:.4g} | {r.wear_mm3_per_km:.4g} | "
              f"{r.mean_speed_mps:.4g} | {r.success_rate:.3g} |")
    ray.shutdown()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
