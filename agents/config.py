"""Typed configuration of training runs: YAML and command-line text become dataclasses here.

Two sources, as in rl-baselines3-zoo: the algorithm's hyperparameters
(``agents/hyperparams/<algo>.yml``, key ``TyreWear-v0``) and the run's settings
(:class:`TrainConfig`: route, budget, seed, output, environment keyword arguments). Everything
is checked here, before any environment or network is built, so a bad value fails at once.
"""

from __future__ import annotations

import ast
import dataclasses
import inspect
import keyword
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import torch.nn as nn
import yaml
from stable_baselines3 import A2C, PPO, SAC, TD3
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.noise import NormalActionNoise, OrnsteinUhlenbeckActionNoise

import tyrewear_gym
from tyrewear_gym.checks import integer, number, optional
from tyrewear_gym.envs import make_config
from tyrewear_gym.envs.versions import VERSIONS, version_kwargs
from tyrewear_gym.road import list_routes

from .errors import ConfigError
from .optimum import unplannable
from .routes import RANDOM_ROUTE, concrete_route
from .teacher import TEACHERS, TeacherError, check_teacher
from .vec_env import VEC_ENV_KINDS
from .wrappers import ResidualConfig, SteeringGain
from .yaml_io import read_yaml

#: Algorithms by their command-line name.
ALGORITHMS: dict[str, type[BaseAlgorithm]] = {"ppo": PPO, "sac": SAC, "td3": TD3, "a2c": A2C}
#: Off-policy algorithms keep a replay buffer, saved with each checkpoint.
OFF_POLICY: frozenset[str] = frozenset({"sac", "td3"})
#: Directory of the default hyperparameter files.
HYPERPARAMS_DIR = Path(__file__).parent / "hyperparams"
#: Activation functions a hyperparameter file may name (no code is evaluated from YAML): by
#: name ("tanh") or, in rl-baselines3-zoo's string syntax, as ``nn.Tanh``.
ACTIVATIONS: dict[str, type[nn.Module]] = {"tanh": nn.Tanh, "relu": nn.ReLU, "elu": nn.ELU,
                                           "leaky_relu": nn.LeakyReLU, "gelu": nn.GELU}
_ACTIVATION_NAMES = {cls.__name__: name for name, cls in ACTIVATIONS.items()}
#: Module prefixes under which a zoo string may name an activation (``nn.Tanh``, ``th.nn.Tanh``).
_NN_PREFIXES = ("nn", "th.nn", "torch.nn")
#: Keys of a hyperparameter entry that are not arguments of the algorithm.
_ZOO_KEYS = ("n_envs", "n_timesteps", "policy", "normalize", "policy_kwargs", "env_wrapper",
             "noise_type", "noise_std", "callback", "env_kwargs")
#: Keys rl-baselines3-zoo reads that train.py does not: refused by name rather than ignored, so
#: a file never means one thing to the zoo and another here.
ZOO_ONLY_KEYS = ("frame_stack", "vec_env_wrapper", "monitor_kwargs", "replay_buffer_class")
#: Callbacks a hyperparameter file's ``callback`` may name; training adds them all anyway, the
#: key is there so that rl-baselines3-zoo logs the same ``tyre/*`` metrics.
KNOWN_CALLBACKS = ("agents.training.TyreMetricsCallback",)
#: Hyperparameters that rl-baselines3-zoo turns into schedules (``lin_<x>`` or a number).
_SCHEDULED = ("learning_rate", "clip_range", "clip_range_vf")
#: rl-zoo's action-noise types (off-policy exploration): name -> SB3 class.
NOISE_TYPES = {"normal": NormalActionNoise, "ornstein-uhlenbeck": OrnsteinUhlenbeckActionNoise}
#: The residual wrapper's name in ``env_wrapper`` (rl-baselines3-zoo's dotted-path syntax).
RESIDUAL_WRAPPER = "agents.wrappers.ResidualWrapper"
#: The plain policy's steering-gain wrapper's name in ``env_wrapper``.
STEERING_WRAPPER = "agents.wrappers.SteeringGainWrapper"
_LINEAR_SCHEDULE = re.compile(r"^lin_([0-9.eE+-]+)$")


# ---------------------------------------------------------------------------------------------
# rl-baselines3-zoo's Python-literal strings, read without eval
# ---------------------------------------------------------------------------------------------
def parse_zoo_literal(text: str, source: str = "<hyperparams>") -> Any:
    """The value of a zoo string such as ``"dict(net_arch=[64, 64], activation_fn=nn.Tanh)"``.

    rl-baselines3-zoo ``eval``s these; here they are parsed by :mod:`ast` and only literals are
    accepted: ``dict(key=...)`` and ``{...}``, lists, tuples, numbers (signed), strings,
    True/False/None, and the activations of :data:`ACTIVATIONS` as ``nn.<Class>`` (returned
    by their name, ``"tanh"``). Anything else (a call, a name, an operator) is a
    :class:`ConfigError` naming the offending text; no code ever runs.
    """
    try:
        tree = ast.parse(text.strip(), mode="eval")
        return _literal(tree.body, text, source)
    except SyntaxError as exc:
        raise ConfigError(f"{source}: {text!r} is not a Python literal ({exc.msg})") from None
    except (ValueError, RecursionError, MemoryError) as exc:  # null bytes, deep nesting
        if isinstance(exc, ConfigError):
            raise
        raise ConfigError(f"{source}: {text[:80]!r} is not a Python literal "
                          f"({type(exc).__name__})") from None


def _dotted(node: ast.expr) -> str | None:
    """``nn.Tanh`` -> "nn.Tanh"; None if the node is not a chain of names."""
    parts = []
    while isinstance(node, ast.Attribute):
        parts.append(node.attr)
        node = node.value
    if not isinstance(node, ast.Name):
        return None
    parts.append(node.id)
    return ".".join(reversed(parts))


def _literal(node: ast.expr, text: str, source: str) -> Any:
    def bad(what: str) -> ConfigError:
        return ConfigError(f"{source}: {text!r}: {what} is not allowed; expected dict(...), "
                           "lists, numbers, strings, True/False/None or nn.<activation> "
                           f"({', '.join(_ACTIVATION_NAMES)})")

    if isinstance(node, ast.Constant):
        if isinstance(node.value, (int, float, str, bool)) or node.value is None:
            return node.value
        raise bad(repr(node.value))
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
        value = _literal(node.operand, text, source)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise bad("a sign before a non-number")
        return -value if isinstance(node.op, ast.USub) else value
    if isinstance(node, (ast.List, ast.Tuple)):
        items = [_literal(e, text, source) for e in node.elts]
        return items if isinstance(node, ast.List) else tuple(items)
    if isinstance(node, ast.Dict):
        if any(k is None for k in node.keys):
            raise bad("'**' unpacking")
        keys = [_literal(k, text, source) for k in node.keys]
        if not all(isinstance(k, (str, int, float, bool)) or k is None for k in keys):
            raise bad("a key that is not a string or a number")
        return {k: _literal(v, text, source) for k, v in zip(keys, node.values)}
    if isinstance(node, ast.Call):
        if _dotted(node.func) != "dict" or node.args:
            raise bad(f"the call {ast.unparse(node.func)}(...)")
        if any(k.arg is None for k in node.keywords):
            raise bad("'**' unpacking")
        return {k.arg: _literal(k.value, text, source) for k in node.keywords}
    if isinstance(node, ast.Attribute):
        name = _dotted(node)
        prefix, _, cls = (name or "").rpartition(".")
        if prefix in _NN_PREFIXES and cls in _ACTIVATION_NAMES:
            return _ACTIVATION_NAMES[cls]
        raise bad(f"the name {ast.unparse(node)}")
    raise bad(f"{ast.unparse(node)!r}")


def zoo_literal(value: Any) -> str:
    """The zoo string of a mapping such as ``policy_kwargs`` (the inverse of
    :func:`parse_zoo_literal` for what it returns; activations as ``nn.<Class>``)."""
    if isinstance(value, dict):
        if all(isinstance(k, str) and k.isidentifier() and not keyword.iskeyword(k)
               for k in value):
            inner = ", ".join(f"{k}={_zoo_value(k, v)}" for k, v in value.items())
            return f"dict({inner})"
        return "{" + ", ".join(f"{k!r}: {zoo_literal(v)}" for k, v in value.items()) + "}"
    if isinstance(value, list):
        return "[" + ", ".join(zoo_literal(v) for v in value) + "]"
    if isinstance(value, tuple):
        trailing = "," if len(value) == 1 else ""  # (1,) is a tuple, (1) is not
        return "(" + ", ".join(zoo_literal(v) for v in value) + trailing + ")"
    return repr(value)


def _zoo_value(key: str, value: Any) -> str:
    if key == "activation_fn" and value in ACTIVATIONS:
        return f"nn.{ACTIVATIONS[value].__name__}"
    return zoo_literal(value)


@dataclasses.dataclass(frozen=True)
class NormalizeConfig:
    """VecNormalize settings. norm_obs, norm_reward: running normalisation on/off.
    clip_obs, clip_reward: clip after normalising, in standard deviations (10)."""

    norm_obs: bool = True
    norm_reward: bool = True
    clip_obs: float = 10.0
    clip_reward: float = 10.0


@dataclasses.dataclass(frozen=True)
class Hyperparams:
    """One algorithm's hyperparameters for one env ID (an rl-baselines3-zoo entry).

    n_envs: parallel cars. n_timesteps: default training budget, env steps (all cars).
    policy: SB3 policy name ("MlpPolicy"). normalize: :class:`NormalizeConfig` or None.
    policy_kwargs: the policy's keyword arguments (``activation_fn`` by name); in the file a
        mapping or a zoo string (``"dict(net_arch=[64, 64], activation_fn=nn.Tanh)"``).
    residual: :class:`ResidualConfig` when the policy corrects a controller, else None.
    steering: :class:`SteeringGain` when a policy that drives alone steers through it, else
        None (the env's own steering action).
    noise_type, noise_std: action noise of off-policy algorithms ("normal" or
        "ornstein-uhlenbeck", std in action units), None for none.
    callbacks: names from :data:`KNOWN_CALLBACKS` (the zoo's ``callback`` key).
    env_kwargs: keyword arguments of the training and evaluation envs, as the
        zoo applies them (a run's ``--env-kwargs`` override them key by key).
    algo_kwargs: the remaining keys, passed to the algorithm's constructor.
    """

    n_envs: int
    n_timesteps: int
    policy: str = "MlpPolicy"
    normalize: NormalizeConfig | None = dataclasses.field(default_factory=NormalizeConfig)
    policy_kwargs: dict[str, Any] = dataclasses.field(default_factory=dict)
    residual: ResidualConfig | None = None
    steering: SteeringGain | None = None
    noise_type: str | None = None
    noise_std: float = 0.0
    callbacks: tuple[str, ...] = ()
    env_kwargs: dict[str, Any] = dataclasses.field(default_factory=dict)
    algo_kwargs: dict[str, Any] = dataclasses.field(default_factory=dict)

    def to_yaml_dict(self) -> dict[str, Any]:
        """The zoo-layout mapping (round-trips through :func:`parse_hyperparams`)."""
        out: dict[str, Any] = {"n_envs": self.n_envs, "n_timesteps": self.n_timesteps,
                               "policy": self.policy,
                               "normalize": (dataclasses.asdict(self.normalize)
                                             if self.normalize else False)}
        if self.policy_kwargs:
            out["policy_kwargs"] = self.policy_kwargs
        wrappers = [{name: dataclasses.asdict(cfg)} for name, cfg in
                    ((RESIDUAL_WRAPPER, self.residual), (STEERING_WRAPPER, self.steering)) if cfg]
        if wrappers:
            out["env_wrapper"] = wrappers
        if self.noise_type:
            out["noise_type"], out["noise_std"] = self.noise_type, self.noise_std
        if self.callbacks:
            out["callback"] = list(self.callbacks)
        if self.env_kwargs:
            out["env_kwargs"] = self.env_kwargs
        out.update(self.algo_kwargs)
        return out

    def to_zoo_dict(self) -> dict[str, Any]:
        """The same entry as rl-baselines3-zoo reads it (``policy_kwargs`` as its string)."""
        out = self.to_yaml_dict()
        if self.policy_kwargs:
            out["policy_kwargs"] = zoo_literal(self.policy_kwargs)
        return out


def _schedule(value: Any) -> Any:
    """rl-zoo's ``lin_<x>`` linear schedule (x at the start, 0 at the end), else the value."""
    if isinstance(value, str):
        m = _LINEAR_SCHEDULE.match(value)
        if not m:
            raise ConfigError(f"schedule {value!r}: expected a number or 'lin_<number>'")
        start = float(m.group(1))
        return _LinearSchedule(start)
    return value


@dataclasses.dataclass(frozen=True)
class _LinearSchedule:
    """``start * progress_remaining`` (picklable, unlike a lambda)."""

    start: float

    def __call__(self, progress_remaining: float) -> float:
        return self.start * progress_remaining


def parse_hyperparams(algo: str, entry: Mapping[str, Any], source: str = "<hyperparams>"
                      ) -> Hyperparams:
    """A :class:`Hyperparams` from one zoo entry; unknown keys name the file and the key."""
    if algo not in ALGORITHMS:
        raise ConfigError(f"unknown algorithm {algo!r}; known: {', '.join(ALGORITHMS)}")
    entry = dict(entry)
    refused = [k for k in ZOO_ONLY_KEYS if k in entry]
    if refused:
        raise ConfigError(f"{source}: {refused}: rl-baselines3-zoo reads these but train.py "
                          "does not; remove them (or train with the zoo)")
    if isinstance(entry.get("n_timesteps"), float) and entry["n_timesteps"].is_integer():
        entry["n_timesteps"] = int(entry["n_timesteps"])  # the zoo's 1.0e6
    for key in ("n_envs", "n_timesteps"):
        value = entry.get(key)
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ConfigError(f"{source}: {key}={value!r}: expected an integer >= 1")
    normalize = entry.get("normalize", True)
    if isinstance(normalize, str):  # the zoo's "dict(norm_obs=True, norm_reward=False)"
        normalize = parse_zoo_literal(normalize, f"{source}: normalize")
    if normalize is True:
        norm: NormalizeConfig | None = NormalizeConfig()
    elif normalize is False or normalize is None:
        norm = None
    elif isinstance(normalize, Mapping):
        try:
            norm = NormalizeConfig(**normalize)
        except TypeError as exc:
            raise ConfigError(f"{source}: normalize: {exc}") from None
    else:
        raise ConfigError(f"{source}: normalize={normalize!r}: expected true, false or a mapping")
    residual, steering = _action_wrappers(entry.get("env_wrapper"), source)
    callbacks = entry.get("callback") or []
    callbacks = [callbacks] if isinstance(callbacks, str) else callbacks
    for name in callbacks:
        if name not in KNOWN_CALLBACKS:
            raise ConfigError(f"{source}: callback {name!r}: expected one of "
                              f"{list(KNOWN_CALLBACKS)}")
    algo_kwargs = {k: v for k, v in entry.items() if k not in _ZOO_KEYS}
    accepted = set(inspect.signature(ALGORITHMS[algo].__init__).parameters) - {
        "self", "policy", "env", "policy_kwargs"}
    unknown = set(algo_kwargs) - accepted
    if unknown:
        raise ConfigError(f"{source}: unknown {algo.upper()} argument(s) {sorted(unknown)}")
    if isinstance(algo_kwargs.get("replay_buffer_kwargs"), str):
        algo_kwargs["replay_buffer_kwargs"] = parse_zoo_literal(
            algo_kwargs["replay_buffer_kwargs"], f"{source}: replay_buffer_kwargs")
    policy_kwargs = entry.get("policy_kwargs") or {}
    if isinstance(policy_kwargs, str):
        policy_kwargs = parse_zoo_literal(policy_kwargs, f"{source}: policy_kwargs")
    if not isinstance(policy_kwargs, Mapping):
        raise ConfigError(f"{source}: policy_kwargs={policy_kwargs!r}: expected a mapping or "
                          'a string such as "dict(net_arch=[64, 64], activation_fn=nn.Tanh)"')
    policy_kwargs = dict(policy_kwargs)
    if "activation_fn" in policy_kwargs and policy_kwargs["activation_fn"] not in ACTIVATIONS:
        raise ConfigError(f"{source}: activation_fn={policy_kwargs['activation_fn']!r}: "
                          f"expected one of {list(ACTIVATIONS)}")
    noise_type = entry.get("noise_type")
    if noise_type is not None and noise_type not in NOISE_TYPES:
        raise ConfigError(f"{source}: noise_type={noise_type!r}: expected one of "
                          f"{list(NOISE_TYPES)}")
    noise_std = entry.get("noise_std", 0.0)
    if not isinstance(noise_std, (int, float)) or noise_std < 0:
        raise ConfigError(f"{source}: noise_std={noise_std!r}: expected a number >= 0")
    env_kwargs = entry.get("env_kwargs") or {}
    if isinstance(env_kwargs, str):
        env_kwargs = parse_zoo_literal(env_kwargs, f"{source}: env_kwargs")
    if not isinstance(env_kwargs, Mapping) or "route" in env_kwargs:
        raise ConfigError(f"{source}: env_kwargs={env_kwargs!r}: expected a mapping of "
                          "TyreWear-v0 arguments (the route is the run's, --route)")
    try:  # the environment's own validation, before any training
        make_config(**env_kwargs)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{source}: env_kwargs: {exc}") from None
    return Hyperparams(n_envs=entry["n_envs"], n_timesteps=entry["n_timesteps"],
                       policy=str(entry.get("policy", "MlpPolicy")), normalize=norm,
                       policy_kwargs=policy_kwargs, residual=residual, steering=steering,
                       noise_type=noise_type,
                       noise_std=float(noise_std), callbacks=tuple(callbacks),
                       env_kwargs=dict(env_kwargs), algo_kwargs=algo_kwargs)


def _action_wrappers(wrappers: Any, source: str
                     ) -> tuple[ResidualConfig | None, SteeringGain | None]:
    """The residual controller and the steering gain of an ``env_wrapper`` entry (a name, a
    one-key mapping of name to keyword arguments, or a list of them), as rl-baselines3-zoo
    reads it."""
    kinds = {RESIDUAL_WRAPPER: ResidualConfig, STEERING_WRAPPER: SteeringGain}
    found: dict[str, Any] = {}
    for wrapper in [] if wrappers is None else (
            wrappers if isinstance(wrappers, list) else [wrappers]):
        if isinstance(wrapper, Mapping) and len(wrapper) == 1:
            name, kwargs = next(iter(wrapper.items()))
        elif isinstance(wrapper, str):
            name, kwargs = wrapper, {}
        else:
            raise ConfigError(f"{source}: env_wrapper entry {wrapper!r}: expected a wrapper "
                              "name or a one-key mapping of name to keyword arguments")
        if name not in kinds:
            raise ConfigError(f"{source}: env_wrapper {name!r}: expected one of {list(kinds)}")
        if name in found:
            raise ConfigError(f"{source}: env_wrapper {name!r} named twice")
        try:
            found[name] = kinds[name](**(kwargs or {}))
        except (TypeError, ValueError) as exc:
            raise ConfigError(f"{source}: {name}: {exc}") from None
    if len(found) > 1:
        raise ConfigError(f"{source}: env_wrapper names both {RESIDUAL_WRAPPER} and "
                          f"{STEERING_WRAPPER}: a residual policy steers through its controller; "
                          "expected one of them")
    return found.get(RESIDUAL_WRAPPER), found.get(STEERING_WRAPPER)


#: Suffix of the hyperparameter files of policies that drive alone (``train.py --no-residual``).
PLAIN_SUFFIX = "_plain"


def load_hyperparams(algo: str, path: str | Path | None = None,
                     env_id: str = tyrewear_gym.ENV_ID) -> Hyperparams:
    """The ``env_id`` entry of ``path`` (default ``agents/hyperparams/<algo>.yml``)."""
    if algo not in ALGORITHMS:
        raise ConfigError(f"unknown algorithm {algo!r}; known: {', '.join(ALGORITHMS)}")
    file = Path(path) if path is not None else HYPERPARAMS_DIR / f"{algo}.yml"
    if not file.is_file():
        raise ConfigError(f"hyperparameter file {file} does not exist")
    data = read_yaml(file, f"hyperparameter file {file}") or {}
    if not isinstance(data, Mapping) or env_id not in data:
        raise ConfigError(f"{file}: no entry {env_id!r}")
    return parse_hyperparams(algo, data[env_id], source=str(file))


def algo_arguments(hp: Hyperparams) -> dict[str, Any]:
    """Constructor arguments of the algorithm (schedules, tuples and activations resolved)."""
    kwargs: dict[str, Any] = {}
    for key, value in hp.algo_kwargs.items():
        if key in _SCHEDULED:
            value = _schedule(value)
        elif key == "train_freq" and isinstance(value, list):
            value = tuple(value)
        kwargs[key] = value
    policy_kwargs = dict(hp.policy_kwargs)
    if "activation_fn" in policy_kwargs:
        policy_kwargs["activation_fn"] = ACTIVATIONS[policy_kwargs["activation_fn"]]
    if policy_kwargs:
        kwargs["policy_kwargs"] = policy_kwargs
    if hp.noise_type:
        n_actions = 2
        kwargs["action_noise"] = NOISE_TYPES[hp.noise_type](
            mean=np.zeros(n_actions), sigma=hp.noise_std * np.ones(n_actions))
    return kwargs


# ---------------------------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class TrainConfig:
    """One training run.

    algo: "ppo", "sac", "td3" or "a2c". route: built-in route of the training env ("country").
    timesteps: budget in env steps, all cars together (None: the hyperparameters').
    n_envs: parallel cars (None: the hyperparameters'). seed: of the envs and the networks.
    out: run directory. vec_env: "batched", "dummy" or "subproc". env_id: the registered
    interface the run trains on (a key of :data:`~tyrewear_gym.envs.versions.VERSIONS`; its
    settings lie under the hyperparameter file's and the run's ``env_kwargs``, and its entry
    of the hyperparameter file is the one read). env_kwargs: further keyword arguments of that
    env (reward weights, initial_speed, ...).
    checkpoint_freq: env steps between checkpoints (a killed run loses at most this many).
    eval_freq: env steps between evaluations. eval_episodes: episodes per evaluation.
    eval_route: route of the evaluation env (None: ``route``). hyperparams_file: YAML file
    (None: ``agents/hyperparams/<algo>.yml``). hyperparams_overrides: zoo keys replacing the
    file's. progress_bar: show tqdm's bar. torch_threads: 1 (no faster with 2 on small
    networks, and it leaves a core to the simulation). residual: False (``--no-residual``)
    trains a policy that drives alone, with no controller inside it, on the hyperparameters of
    ``agents/hyperparams/<algo>_plain.yml`` (stable-baselines3's defaults) unless
    ``hyperparams_file`` names others; a file that wraps a controller is then refused.
    teacher: None, or the teacher a policy that drives alone is cloned from before RL
    (``--teacher``, :mod:`agents.teacher`: "optimum", "cruise" or "eco").
    """

    algo: str = "ppo"
    route: str = "country"
    timesteps: int | None = None
    n_envs: int | None = None
    seed: int = 0
    out: str = "runs/ppo_country"
    vec_env: str = "batched"
    env_id: str = tyrewear_gym.ENV_ID
    env_kwargs: dict[str, Any] = dataclasses.field(default_factory=dict)
    checkpoint_freq: int = 50_000
    eval_freq: int = 50_000
    eval_episodes: int = 4
    eval_route: str | None = None
    hyperparams_file: str | None = None
    hyperparams_overrides: dict[str, Any] = dataclasses.field(default_factory=dict)
    progress_bar: bool = True
    torch_threads: int = 1
    residual: bool = True
    teacher: str | None = None

    def __post_init__(self) -> None:
        if self.algo not in ALGORITHMS:
            raise ConfigError(f"unknown algorithm {self.algo!r}; known: {', '.join(ALGORITHMS)}")
        for name in ("route", "eval_route"):
            value = getattr(self, name)
            if value is not None and value not in (*list_routes(), RANDOM_ROUTE) and not (
                    str(value).endswith(".json") and Path(value).is_file()):
                raise ConfigError(f"unknown {name} {value!r}; known: {', '.join(list_routes())},"
                                  f" {RANDOM_ROUTE!r} (every episode a road of its own) or a "
                                  ".json route file")
        if not isinstance(self.out, str) or not self.out.strip():
            raise ConfigError(f"out={self.out!r}: expected the path of a run folder (a "
                              "non-empty string)")
        for name in ("env_kwargs", "hyperparams_overrides"):
            if not isinstance(getattr(self, name), Mapping):
                raise ConfigError(f"{name}={getattr(self, name)!r}: expected a mapping of "
                                  "names to values")
        if self.env_id not in VERSIONS:
            raise ConfigError(f"env_id={self.env_id!r}: expected one of {list(VERSIONS)}")
        if self.vec_env not in VEC_ENV_KINDS:
            raise ConfigError(f"vec_env={self.vec_env!r}: expected one of {list(VEC_ENV_KINDS)}")
        try:
            for name in ("timesteps", "n_envs"):
                optional(integer)(name, getattr(self, name), ge=1)
            for name in ("checkpoint_freq", "eval_freq", "eval_episodes", "torch_threads"):
                integer(name, getattr(self, name), ge=1)
            integer("seed", self.seed, ge=0)
        except (TypeError, ValueError) as exc:
            raise ConfigError(str(exc)) from None
        for name in ("residual", "progress_bar"):
            if not isinstance(getattr(self, name), bool):
                raise ConfigError(f"{name}={getattr(self, name)!r}: expected true or false")
        if self.teacher is not None:
            if self.teacher not in TEACHERS:
                raise ConfigError(f"teacher={self.teacher!r}: expected one of "
                                  f"{list(TEACHERS)} or none")
            if self.residual:
                raise ConfigError(f"teacher={self.teacher!r}: a teacher starts a policy that "
                                  "drives alone; pass --no-residual (the residual policy "
                                  "already has CruiseController inside it)")
            if self.route == RANDOM_ROUTE:
                raise ConfigError(f"teacher={self.teacher!r} with route={RANDOM_ROUTE!r}: the "
                                  "teacher's demonstrations are driven on one road, the run's; "
                                  "expected a named route or a .json route file")
        if "route" in self.env_kwargs:
            raise ConfigError("env_kwargs: set the route with --route, not route=")
        try:  # the environment's own validation, now rather than after the networks are built
            make_config(route=concrete_route(self.route),
                        **version_kwargs(self.env_id, self.env_kwargs))
        except (TypeError, ValueError) as exc:
            raise ConfigError(f"env_kwargs: {exc}") from None

    def hyperparams(self) -> Hyperparams:
        """The algorithm's hyperparameters with this run's overrides and n_envs applied."""
        path = self.hyperparams_file
        if path is None and not self.residual:
            path = HYPERPARAMS_DIR / f"{self.algo}{PLAIN_SUFFIX}.yml"
            if not path.is_file():
                plain = sorted(p.stem.removesuffix(PLAIN_SUFFIX)
                               for p in HYPERPARAMS_DIR.glob(f"*{PLAIN_SUFFIX}.yml"))
                raise ConfigError(f"--no-residual with algo={self.algo!r}: no {path.name}; "
                                  f"plain hyperparameters exist for {', '.join(plain)}")
        base = load_hyperparams(self.algo, path, env_id=self.env_id)
        if not self.residual and base.residual is not None:
            raise ConfigError(f"--no-residual: {path} wraps the policy around a controller "
                              "(env_wrapper); expected a file without one")
        if not self.hyperparams_overrides and self.n_envs is None:
            return base
        entry = base.to_yaml_dict()
        for key, value in self.hyperparams_overrides.items():
            # Mappings (policy_kwargs, normalize) merge key by key; anything else replaces.
            old = entry.get(key)
            entry[key] = ({**old, **value} if isinstance(old, Mapping)
                          and isinstance(value, Mapping) else value)
        if self.n_envs is not None:
            entry["n_envs"] = self.n_envs
        return parse_hyperparams(self.algo, entry, source="hyperparams_overrides")

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], source: str = "<config>") -> TrainConfig:
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = set(data) - known
        if unknown:
            raise ConfigError(f"{source}: unknown key(s) {sorted(unknown)}; known: {sorted(known)}")
        return cls(**data)


def merged(base: Mapping[str, Any], changes: Mapping[str, Any]) -> dict[str, Any]:
    """``base`` with ``changes`` applied key by key (nested mappings merge)."""
    out = dict(base)
    for key, value in changes.items():
        out[key] = (merged(out[key], value) if isinstance(value, Mapping)
                    and isinstance(out.get(key), Mapping) else value)
    return out


#: SB3 arguments that count something and must be integers >= 1 (>= 0 for learning_starts).
_COUNTS = {"n_steps": 1, "batch_size": 1, "n_epochs": 1, "buffer_size": 1, "gradient_steps": 1,
           "learning_starts": 0, "target_update_interval": 1, "policy_delay": 1}
#: SB3 arguments that are fractions in (0, 1].
_FRACTIONS = ("gamma", "gae_lambda", "tau")


def check_algo_kwargs(hp: Hyperparams, source: str = "hyperparams") -> None:
    """Refuse hyperparameter values SB3 would refuse late or with a bare AssertionError
    (TypeError or ValueError naming the key and the value)."""
    for key, value in hp.algo_kwargs.items():
        name = f"{source}: {key}"
        if key in _COUNTS and not (key == "gradient_steps" and value == -1):
            integer(name, value, ge=_COUNTS[key])
        elif key in _FRACTIONS:
            number(name, value, gt=0.0, le=1.0)
        elif key == "learning_rate" and not isinstance(value, str):
            number(name, value, gt=0.0)


def check_residual_base(cfg: TrainConfig, hp: Hyperparams) -> None:
    """ConfigError where the run's residual base cannot drive its env: the planner plans
    torque actions on one lap, and one road for all of a vector env's cars."""
    if hp.residual is None or hp.residual.controller != "planner":
        return
    hint = ("name controller: cruise in the hyperparameter file's ResidualWrapper entry "
            "(--hyperparams-file)")
    if cfg.route == RANDOM_ROUTE:
        raise ConfigError(f"residual controller 'planner' with route={RANDOM_ROUTE!r}: it plans "
                          f"one road for all the cars; train on one route, or {hint}")
    env = make_config(route=cfg.route, **run_env_kwargs(cfg, hp))
    if unplannable(env.action_mode.value, env.laps) is not None:
        raise ConfigError(f"residual controller 'planner': it plans torque actions on one lap, "
                          f"and the run has action_mode={env.action_mode.value!r}, "
                          f"laps={env.laps}; {hint}")


def check_run(cfg: TrainConfig) -> Hyperparams:
    """Everything about a run that can be checked without building it, as ConfigErrors: the
    hyperparameters (file, overrides and the values SB3 would refuse), the residual's base
    and the teacher, each against the env the run trains on. Returns the hyperparameters.
    ``train.py``, :func:`agents.training.train` and the sweeps' pre-check all call it."""
    hp = cfg.hyperparams()
    try:
        check_algo_kwargs(hp)
    except (TypeError, ValueError) as exc:
        raise ConfigError(str(exc)) from None
    check_residual_base(cfg, hp)
    if cfg.teacher is not None:
        env = make_config(route=concrete_route(cfg.route), **run_env_kwargs(cfg, hp))
        try:
            check_teacher(cfg.teacher, env)
        except TeacherError as exc:
            raise ConfigError(str(exc)) from None
    return hp


def run_env_kwargs(cfg: TrainConfig, hp: Hyperparams) -> dict[str, Any]:
    """The env arguments a run trains with: its ``env_id``'s settings under the hyperparameter
    file's ``env_kwargs`` under the run's own (``--env-kwargs``), merged key by key."""
    return version_kwargs(cfg.env_id, merged(hp.env_kwargs, cfg.env_kwargs))


def parse_key_values(pairs: Sequence[str], what: str = "--env-kwargs") -> dict[str, Any]:
    """``["reward={wear: 1.0}", "reward.time=0.3", "initial_speed=10"]`` to a nested dict;
    each value is read by ``yaml.safe_load`` (numbers, lists, mappings; never code)."""
    out: dict[str, Any] = {}
    for pair in pairs:
        key, sep, text = pair.partition("=")
        if not sep or not key:
            raise ConfigError(f"{what} {pair!r}: expected key=value")
        try:
            value = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            raise ConfigError(f"{what} {pair!r}: value is not valid YAML ({exc})") from None
        node = out
        *parents, leaf = key.split(".")
        for p in parents:
            node = node.setdefault(p, {})
            if not isinstance(node, dict):
                raise ConfigError(f"{what} {pair!r}: {p} is already set to a value")
        if isinstance(value, dict) and isinstance(node.get(leaf), dict):
            node[leaf].update(value)
        else:
            node[leaf] = value
    return out
