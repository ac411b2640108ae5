"""Command lines of ``train.py`` and ``evaluate.py`` (thin: parsing, then agents' functions).

Every flag is checked, and the configuration built and validated, before training or
evaluation starts: a typo fails in a second, not after an hour. A bad flag or value ends the
program with status 2 and one line, ``train.py: error: ...``, as argparse's own errors do,
never a traceback.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import NamedTuple

import tyrewear_gym
from tyrewear_gym.envs.versions import VERSIONS
from tyrewear_gym.road import list_routes

from .config import ALGORITHMS, ConfigError, TrainConfig, check_run, merged, parse_key_values
from .routes import RANDOM_ROUTE
from .teacher import TEACHERS
from .yaml_io import read_yaml

#: train.py's flags that --resume may repeat only with the run's own value: (flag, field).
_RUN_FLAGS = (("--algo", "algo"), ("--route", "route"), ("--env-id", "env_id"),
              ("--n-envs", "n_envs"),
              ("--seed", "seed"), ("--out", "out"), ("--vec-env", "vec_env"),
              ("--hyperparams-file", "hyperparams_file"),
              ("--checkpoint-freq", "checkpoint_freq"), ("--eval-freq", "eval_freq"),
              ("--eval-episodes", "eval_episodes"), ("--teacher", "teacher"))


class FromScratchDefaults(NamedTuple):
    """What train.py's ``--no-residual`` runs default to where the flags and ``--config`` leave
    them: ``route`` and ``env_id``, and the env steps between checkpoints and between
    evaluations (``checkpoint_freq``, ``eval_freq``): such a run steps 64 cars at some 18k
    env-steps/s, where evaluating 4 episodes of one car takes seconds, so it evaluates every
    500k steps, not every 50k."""

    route: str
    env_id: str
    checkpoint_freq: int
    eval_freq: int


#: The defaults of runs that drive alone.
FROM_SCRATCH = FromScratchDefaults(route=RANDOM_ROUTE, env_id=tyrewear_gym.LATEST_ENV_ID,
                                   checkpoint_freq=500_000, eval_freq=500_000)


def _fail(parser: argparse.ArgumentParser, message: object) -> None:
    """Exit with status 2 and one line in argparse's style (no usage, no traceback)."""
    parser.exit(2, f"{parser.prog}: error: {' '.join(str(message).split())}\n")


def resume_conflicts(args: argparse.Namespace) -> list[str]:
    """The flags given with ``--resume`` that differ from the run's configuration (a resumed
    run continues as it was configured; it cannot change it)."""
    from .training import read_run_config

    cfg, data = read_run_config(args.resume)
    hp_entry = data.get("hyperparams", {})
    conflicts = []
    if args.timesteps is not None and args.timesteps < 1:
        conflicts.append(f"--timesteps {args.timesteps}: expected an integer >= 1")
    for flag, name in (("--config", "config"), ("--force", "force")):
        if getattr(args, name):
            conflicts.append(f"{flag} cannot go with --resume")
    if args.no_residual and cfg.residual:
        conflicts.append("--no-residual differs from the run's residual=True")
    for flag, name in _RUN_FLAGS:
        given = getattr(args, name)
        run_value = hp_entry.get("n_envs") if name == "n_envs" else getattr(cfg, name)
        if given is not None and str(given) != str(run_value):
            conflicts.append(f"{flag} {given} differs from the run's {name}={run_value!r}")
    if args.env_kwargs:
        given = parse_key_values(args.env_kwargs)
        if merged(cfg.env_kwargs, given) != cfg.env_kwargs:
            conflicts.append(f"--env-kwargs {' '.join(args.env_kwargs)} differs from the "
                             f"run's env_kwargs={cfg.env_kwargs!r}")
    if args.hyperparams:
        given = parse_key_values(args.hyperparams, "--hyperparams")
        if merged(hp_entry, given) != hp_entry:
            conflicts.append(f"--hyperparams {' '.join(args.hyperparams)} differs from the "
                             "run's hyperparameters")
    return conflicts


def _train_parser() -> argparse.ArgumentParser:
    d = TrainConfig()
    p = argparse.ArgumentParser(
        prog="train.py", description="Train a stable-baselines3 agent on a TyreWear env.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--algo", choices=sorted(ALGORITHMS), default=None,
                   help=f"algorithm (default {d.algo})")
    p.add_argument("--route", choices=[*list_routes(), RANDOM_ROUTE], default=None,
                   help=f"training route (default {d.route}, with --no-residual "
                   f"{FROM_SCRATCH.route}; {RANDOM_ROUTE}: every episode a road of its own, "
                   "every car its own)")
    p.add_argument("--env-id", choices=list(VERSIONS), default=None,
                   help=f"the env's registered interface (default {d.env_id}, with "
                   f"--no-residual {FROM_SCRATCH.env_id}: the newest, which a policy that "
                   "drives alone learns as it comes)")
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
                   help="the env's arguments, values as YAML, e.g. 'reward={wear: 0.01}' "
                   "or reward.time=2 or initial_speed=10")
    p.add_argument("--hyperparams", nargs="+", default=[], metavar="KEY=VALUE",
                   help="override hyperparameters, e.g. learning_rate=1e-4 n_steps=512")
    p.add_argument("--hyperparams-file", default=None, help="zoo-layout YAML "
                   "(default agents/hyperparams/<algo>.yml)")
    p.add_argument("--checkpoint-freq", type=int, default=None,
                   help=f"env steps between checkpoints (default {d.checkpoint_freq}, with "
                   f"--no-residual {FROM_SCRATCH.checkpoint_freq})")
    p.add_argument("--eval-freq", type=int, default=None,
                   help=f"env steps between evaluations (default {d.eval_freq}, with "
                   f"--no-residual {FROM_SCRATCH.eval_freq})")
    p.add_argument("--eval-episodes", type=int, default=None,
                   help=f"episodes per evaluation (default {d.eval_episodes})")
    p.add_argument("--no-residual", action="store_true",
                   help="train a policy that drives alone, with no controller inside it "
                   "(hyperparameters: agents/hyperparams/<algo>_plain.yml; without --teacher it "
                   f"trains on --route {FROM_SCRATCH.route} and --env-id "
                   f"{FROM_SCRATCH.env_id} unless they are given)")
    p.add_argument("--teacher", choices=TEACHERS, default=None,
                   help="with --no-residual: clone the policy from this driver before RL "
                   "(optimum: ProfileController on the route's wear-optimal profile at the "
                   "reward's price of time; see agents/teacher.py)")
    p.add_argument("--no-progress-bar", action="store_true", help="hide the progress bar")
    p.add_argument("--resume", type=Path, default=None, metavar="RUN_DIR",
                   help="continue an interrupted run from its last checkpoint")
    p.add_argument("--force", action="store_true", help="replace an existing run folder "
                   "(one that train.py wrote: it holds config.yaml and nothing else)")
    return p


def build_train_config(args: argparse.Namespace) -> TrainConfig:
    """The :class:`TrainConfig` of parsed flags over ``--config`` over the defaults."""
    data: dict = {}
    if args.config is not None:
        loaded = read_yaml(args.config, f"--config {args.config}")
        if loaded is None:
            loaded = {}
        if not isinstance(loaded, dict):
            raise ConfigError(f"--config {args.config}: expected a mapping of TrainConfig "
                              f"fields, not {type(loaded).__name__}")
        data.update(loaded)
    flags = {"algo": args.algo, "route": args.route, "timesteps": args.timesteps,
             "env_id": args.env_id, "n_envs": args.n_envs, "seed": args.seed, "out": args.out,
             "vec_env": args.vec_env,
             "hyperparams_file": args.hyperparams_file, "checkpoint_freq": args.checkpoint_freq,
             "eval_freq": args.eval_freq, "eval_episodes": args.eval_episodes,
             "teacher": args.teacher}
    data.update({k: v for k, v in flags.items() if v is not None})
    for flag, key, pairs in (("--env-kwargs", "env_kwargs", args.env_kwargs),
                             ("--hyperparams", "hyperparams_overrides", args.hyperparams)):
        if not pairs:
            continue
        given = data.get(key, {})
        if not isinstance(given, dict):
            raise ConfigError(f"--config {args.config}: {key}={given!r}: expected a mapping "
                              "of names to values")
        data[key] = {**given, **parse_key_values(pairs, flag)}
    if args.no_progress_bar:
        data["progress_bar"] = False
    if args.no_residual:
        data["residual"] = False
    if data.get("residual") is False and data.get("teacher") is None:
        # A policy that drives alone trains where it generalises best: a road per car and
        # episode, on the newest interface (README, "Versions"). A teacher's demonstrations
        # are driven on one road by an angle-steering driver: its runs keep the defaults.
        for name, value in FROM_SCRATCH._asdict().items():
            data.setdefault(name, value)
    if "out" not in data:
        data["out"] = f"runs/{data.get('algo', 'ppo')}_{data.get('route', 'country')}"
    cfg = TrainConfig.from_dict(data, source=str(args.config or "flags"))
    check_run(cfg)  # the hyperparameters, the residual's base and the teacher, now
    return cfg


def train_main(argv: Sequence[str] | None = None) -> int:
    """``train.py``: returns the exit status (2 on a configuration error)."""
    from .training import check_run_dir, resume, train  # torch import after --help

    parser = _train_parser()
    args = parser.parse_args(argv)
    command = ["train.py", *(sys.argv[1:] if argv is None else argv)]
    try:
        if args.resume is not None:
            conflicts = resume_conflicts(args)
            if conflicts:
                raise ConfigError(f"--resume {args.resume}: " + "; ".join(conflicts))
            result = resume(args.resume, timesteps=args.timesteps)
        else:
            cfg = build_train_config(args)
            check_run_dir(cfg.out, force=args.force)  # raises the explanatory error
            result = train(cfg, force=args.force, argv=command)
    except ConfigError as exc:
        _fail(parser, exc)  # exits with status 2
    print(f"model: {result.model_path} ({result.timesteps} steps)")
    return 0



# ---------------------------------------------------------------------------------------------
def _evaluate_parser() -> argparse.ArgumentParser:
    from .optimum import FrontSettings

    d = FrontSettings()
    p = argparse.ArgumentParser(
        prog="evaluate.py", description="Evaluate controllers and trained models on the same "
        "seeded TyreWear-v0 episodes, each against the wear-optimal front of its route, car "
        "and air as driven in the env.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--agents", nargs="+", default=["cruise", "eco"],
                   help="cruise, eco, random, planner (each episode's optimum at the reward's "
                   "price of a second, on the --front-ds/--front-dv grid) or paths to "
                   "model.zip files")
    p.add_argument("--route", choices=[*list_routes(), RANDOM_ROUTE], default="country",
                   help=f"{RANDOM_ROUTE}: episode k on random_route(seed + k)")
    p.add_argument("--episodes", type=int, default=10)
    p.add_argument("--seed", type=int, default=123, help="episode k is reset(seed=seed+k)")
    p.add_argument("--out", type=Path, default=Path("results"))
    p.add_argument("--env-kwargs", nargs="+", default=[], metavar="KEY=VALUE",
                   help="TyreWear-v0 arguments, values as YAML. Trained models are driven in "
                   "the env settings they were trained with: a value that differs from a "
                   "model's is refused, and so are models trained under different settings "
                   "side by side; the episodes' draw (randomisation, air_temperature, "
                   "initial_speed) and the stall rule are the evaluation's own "
                   "(agents/evaluation/settings.py)")
    p.add_argument("--profile", type=Path, default=None,
                   help="CSV (distance_m,speed_mps) driven by a ProfileController")
    p.add_argument("--video", action="store_true", help="record the first episode per agent")
    p.add_argument("--no-figures", action="store_true")
    p.add_argument("--no-gap", action="store_true",
                   help="skip the optimum: no wear_gap_to_optimum (saves the fronts' solves)")
    p.add_argument("--optimum", action="store_true",
                   help="add the optimum, driven by ProfileController, as a row")
    p.add_argument("--optimum-at", default=None, metavar="AGENT|SECONDS",
                   help="trip time of the optimum's row: an agent's label or a number of "
                   "seconds; unset: the first agent's")
    p.add_argument("--front-points", type=int, default=d.points,
                   help="optima per front (>= 2), the fastest feasible one included")
    p.add_argument("--front-ds", type=float, default=d.ds, help="optimiser's distance step, m")
    p.add_argument("--front-dv", type=float, default=d.dv, help="optimiser's speed step, m/s")
    return p


def _front_settings(parser: argparse.ArgumentParser, args: argparse.Namespace):
    """The fronts' settings from the flags, each bad value failing with its flag's name."""
    from .optimum import FrontSettings

    for flag, name in (("--front-points", "points"), ("--front-ds", "ds"),
                       ("--front-dv", "dv")):
        value = getattr(args, f"front_{name}")
        try:
            FrontSettings(**{name: value})
        except (ValueError, TypeError) as exc:
            _fail(parser, f"{flag} {value}: {exc}")
    return FrontSettings(points=args.front_points, ds=args.front_ds, dv=args.front_dv)


def _optimum_at(parser: argparse.ArgumentParser, args: argparse.Namespace,
                labels: Sequence[str]) -> str | float | None:
    """The optimum row's trip time: None (no row), an agent's label or seconds."""
    if not args.optimum:
        if args.optimum_at is not None:
            _fail(parser, f"--optimum-at {args.optimum_at}: goes with --optimum")
        return None
    if args.no_gap:
        _fail(parser, "--optimum cannot go with --no-gap (the row is measured on the front)")
    if args.optimum_at is None:
        return labels[0]
    if args.optimum_at in labels:
        return args.optimum_at
    try:
        seconds = float(args.optimum_at)
    except ValueError:
        _fail(parser, f"--optimum-at {args.optimum_at}: expected one of the agents "
              f"{list(labels)} or a trip time in s")
    if not (seconds > 0 and seconds < float("inf")):
        _fail(parser, f"--optimum-at {args.optimum_at}: expected a trip time > 0 s")
    return seconds


def evaluate_main(argv: Sequence[str] | None = None) -> int:
    """``evaluate.py``: returns the exit status (2 on a bad flag or model file)."""
    from tyrewear_gym.drivers import steering_for
    from tyrewear_gym.envs import make_config
    from tyrewear_gym.studies.report import out_dir_problem

    from .evaluation import (
        BUILTIN_AGENTS,
        RANDOM_ROUTE,
        ModelLoadError,
        agent_label,
        env_settings_markdown,
        evaluate_agents,
        evaluation_env_kwargs,
        gap_notes_markdown,
        make_agent,
        markdown_table,
        print_table,
        profile_agent,
        write_outputs,
    )
    from .optimum import OptimumFronts

    parser = _evaluate_parser()
    args = parser.parse_args(argv)
    if args.episodes < 1:
        _fail(parser, f"--episodes {args.episodes}: expected >= 1")
    if args.seed < 0:
        _fail(parser, f"--seed {args.seed}: expected >= 0")
    if out_dir_problem(args.out):
        _fail(parser, out_dir_problem(args.out))
    settings = _front_settings(parser, args)
    try:
        env_kwargs = parse_key_values(args.env_kwargs)
        if "route" in env_kwargs:
            raise ConfigError("--env-kwargs: set the route with --route, not route=")
        # The env's own checks, before any episode (a random route: the first episode's).
        plan_route = "straight" if args.route == RANDOM_ROUTE else args.route
        make_config(route=plan_route, **env_kwargs)
        labels = []
        for name in args.agents:
            label = agent_label(name)
            while label in labels:
                label += "'"
            labels.append(label)
        # The models first: the env is theirs (a conflicting --env-kwargs, or models trained
        # under different settings side by side, fail here, before any episode), and the
        # built-in drivers steer as it asks.
        models = {label: make_agent(name) for label, name in zip(labels, args.agents)
                  if name not in BUILTIN_AGENTS}
        config = make_config(route=plan_route,
                             **evaluation_env_kwargs(models, env_kwargs, args.route))
        agents = {label: models[label] if label in models else
                  make_agent(name, seed=args.seed, settings=settings,
                             steering=steering_for(config))
                  for label, name in zip(labels, args.agents)}
        given, env_kwargs = env_kwargs, evaluation_env_kwargs(agents, env_kwargs, args.route)
        if args.profile is not None:
            if args.route == RANDOM_ROUTE:
                raise ConfigError(f"--profile {args.profile}: a profile is of one route, not "
                                  f"of --route {RANDOM_ROUTE}'s")
            agents["profile"] = profile_agent(args.profile, args.route, env_kwargs)
            env_kwargs = evaluation_env_kwargs(agents, given, args.route)
        optimum_at = _optimum_at(parser, args, list(agents))
        args.out.mkdir(parents=True, exist_ok=True)
    except (ConfigError, ModelLoadError, ValueError, TypeError) as exc:
        _fail(parser, exc)
    except OSError as exc:
        _fail(parser, f"--out {args.out}: {exc.strerror or exc}")
    fronts = None if args.no_gap else OptimumFronts(settings)
    results = evaluate_agents(agents, route=args.route, episodes=args.episodes, seed=args.seed,
                              env_kwargs=env_kwargs, video=args.video, fronts=fronts,
                              optimum_at=optimum_at)
    rows, files = write_outputs(results, args.out, figures=not args.no_figures, fronts=fronts,
                                env_kwargs=env_kwargs)
    print_table(rows, title=f"TyreWear, {args.route}, {args.episodes} episodes from seed "
                f"{args.seed}")
    print(markdown_table(rows))
    print("\n" + env_settings_markdown(env_kwargs))
    notes = gap_notes_markdown(rows)
    if notes:
        print("\n" + notes)
    if fronts is not None:
        built = fronts.fronts
        print(f"\noptimum fronts: {len(built)} front(s), {fronts.solves} optima solved and "
              f"{fronts.drives} driven in {fronts.seconds:.1f} s (solves "
              f"{sum(f.solve_s for f in built):.1f} s, drives "
              f"{sum(f.drive_s for f in built):.1f} s)")
    for kind, path in files.items():
        print(f"{kind}: {path}")
    return 0


__all__ = ["build_train_config", "evaluate_main", "train_main"]
