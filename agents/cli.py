"""Command lines of ``train.py`` and ``evaluate.py`` (thin: parsing, then agents' functions).

Every flag is checked, and the configuration built and validated, before training or
evaluation starts: a typo fails in a second, not after an hour.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

import yaml

from tyrewear_gym.road import list_routes

from .config import ALGORITHMS, ConfigError, TrainConfig, parse_key_values


def _train_parser() -> argparse.ArgumentParser:
    d = TrainConfig()
    p = argparse.ArgumentParser(
        prog="train.py", description="Train a stable-baselines3 agent on TyreWear-v0.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--algo", choices=sorted(ALGORITHMS), default=None,
                   help=f"algorithm (default {d.algo})")
    p.add_argument("--route", choices=list_routes(), default=None,
                   help=f"training route (default {d.route})")
    p.add_argument("--timesteps", type=int, default=None,
                   help="env steps, all cars together (default: the hyperparameter file's)")
    p.add_argument("--n-envs", type=int, default=None, help="parallel cars (default: the "
                   "hyperparameter file's)")
    p.add_argument("--seed", type=int, default=None, help=f"seed (default {d.seed})")
    p.add_argument("--out", default=None, help="run folder (default runs/<algo>_<route>)")
    p.add_argument("--vec-env", choices=["batched", "dummy", "subproc"], default=None,
                   help=f"vector env (default {d.vec_env})")
    p.add_argument("--config", type=Path, default=None,
                   help="YAML file of TrainConfig fields; flags given here override it")
    p.add_argument("--env-kwargs", nargs="+", default=[], metavar="KEY=VALUE",
                   help="TyreWear-v0 arguments, values as YAML, e.g. 'reward={wear: 0.01}' "
                   "or reward.time=2 or initial_speed=10")
    p.add_argument("--hyperparams", nargs="+", default=[], metavar="KEY=VALUE",
                   help="override hyperparameters, e.g. learning_rate=1e-4 n_steps=512")
    p.add_argument("--hyperparams-file", default=None, help="zoo-layout YAML "
                   "(default agents/hyperparams/<algo>.yml)")
    p.add_argument("--checkpoint-freq", type=int, default=None,
                   help=f"env steps between checkpoints (default {d.checkpoint_freq})")
    p.add_argument("--eval-freq", type=int, default=None,
                   help=f"env steps between evaluations (default {d.eval_freq})")
    p.add_argument("--eval-episodes", type=int, default=None,
                   help=f"episodes per evaluation (default {d.eval_episodes})")
    p.add_argument("--no-progress-bar", action="store_true", help="hide the progress bar")
    p.add_argument("--resume", type=Path, default=None, metavar="RUN_DIR",
                   help="continue an interrupted run from its last checkpoint")
    p.add_argument("--force", action="store_true", help="overwrite an existing --out folder")
    return p


def build_train_config(args: argparse.Namespace) -> TrainConfig:
    """The :class:`TrainConfig` of parsed flags over ``--config`` over the defaults."""
    data: dict = {}
    if args.config is not None:
        if not args.config.is_file():
            raise ConfigError(f"--config {args.config}: no such file")
        loaded = yaml.safe_load(args.config.read_text()) or {}
        if not isinstance(loaded, dict):
            raise ConfigError(f"--config {args.config}: expected a mapping of TrainConfig fields")
        data.update(loaded)
    flags = {"algo": args.algo, "route": args.route, "timesteps": args.timesteps,
             "n_envs": args.n_envs, "seed": args.seed, "out": args.out, "vec_env": args.vec_env,
             "hyperparams_file": args.hyperparams_file, "checkpoint_freq": args.checkpoint_freq,
             "eval_freq": args.eval_freq, "eval_episodes": args.eval_episodes}
    data.update({k: v for k, v in flags.items() if v is not None})
    if args.env_kwargs:
        data["env_kwargs"] = {**data.get("env_kwargs", {}), **parse_key_values(args.env_kwargs)}
    if args.hyperparams:
        data["hyperparams_overrides"] = {**data.get("hyperparams_overrides", {}),
                                         **parse_key_values(args.hyperparams, "--hyperparams")}
    if args.no_progress_bar:
        data["progress_bar"] = False
    if "out" not in data:
        data["out"] = f"runs/{data.get('algo', 'ppo')}_{data.get('route', 'country')}"
    cfg = TrainConfig.from_dict(data, source=str(args.config or "flags"))
    cfg.hyperparams()  # reads and checks the hyperparameter file and overrides now
    return cfg


def train_main(argv: Sequence[str] | None = None) -> int:
    """``train.py``: returns the exit status (2 on a configuration error)."""
    from .training import prepare_run_dir, resume, train  # torch import after --help

    parser = _train_parser()
    args = parser.parse_args(argv)
    command = ["train.py", *(sys.argv[1:] if argv is None else argv)]
    try:
        if args.resume is not None:
            result = resume(args.resume, timesteps=args.timesteps)
        else:
            cfg = build_train_config(args)
            if Path(cfg.out).exists() and any(Path(cfg.out).iterdir()) and not args.force:
                prepare_run_dir(cfg.out, force=False)  # raises the explanatory error
            result = train(cfg, force=args.force, argv=command)
    except ConfigError as exc:
        parser.error(str(exc))  # exits with status 2
    print(f"model: {result.model_path} ({result.timesteps} steps)")
    return 0



# ---------------------------------------------------------------------------------------------
def _evaluate_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="evaluate.py", description="Evaluate controllers and trained models on the same "
        "seeded TyreWear-v0 episodes.", formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--agents", nargs="+", default=["cruise", "eco"],
                   help="cruise, eco, random or paths to model.zip files")
    p.add_argument("--route", choices=list_routes(), default="country")
    p.add_argument("--episodes", type=int, default=10)
    p.add_argument("--seed", type=int, default=123, help="episode k is reset(seed=seed+k)")
    p.add_argument("--out", type=Path, default=Path("results"))
    p.add_argument("--env-kwargs", nargs="+", default=[], metavar="KEY=VALUE",
                   help="TyreWear-v0 arguments, values as YAML")
    p.add_argument("--profile", type=Path, default=None,
                   help="CSV (distance_m,speed_mps) driven by a ProfileController")
    p.add_argument("--video", action="store_true", help="record the first episode per agent")
    p.add_argument("--no-figures", action="store_true")
    return p


def evaluate_main(argv: Sequence[str] | None = None) -> int:
    """``evaluate.py``: returns the exit status (2 on a bad flag or model file)."""
    from .evaluation import (
        ModelLoadError,
        agent_label,
        evaluate_agents,
        make_agent,
        markdown_table,
        print_table,
        profile_agent,
        write_outputs,
    )

    parser = _evaluate_parser()
    args = parser.parse_args(argv)
    if args.episodes < 1:
        parser.error(f"--episodes {args.episodes}: expected >= 1")
    try:
        env_kwargs = parse_key_values(args.env_kwargs)
        agents = {}
        for name in args.agents:
            label = agent_label(name)
            while label in agents:
                label += "'"
            agents[label] = make_agent(name, seed=args.seed)
        if args.profile is not None:
            agents["profile"] = profile_agent(args.profile, args.route, env_kwargs)
    except (ConfigError, ModelLoadError, ValueError, TypeError) as exc:
        parser.error(str(exc))
    results = evaluate_agents(agents, route=args.route, episodes=args.episodes, seed=args.seed,
                              env_kwargs=env_kwargs, video=args.video)
    rows, files = write_outputs(results, args.out, figures=not args.no_figures)
    print_table(rows, title=f"TyreWear-v0, {args.route}, {args.episodes} episodes from seed "
                f"{args.seed}")
    print(markdown_table(rows))
    for kind, path in files.items():
        print(f"{kind}: {path}")
    return 0


__all__ = ["build_train_config", "evaluate_main", "train_main"]
