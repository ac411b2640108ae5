"""A sweep's YAML file: fixed training settings, searched values, metric, resources, stopping.

The file has the layout of the hyperparameter files (one entry under ``TyreWear-v0``)::

    TyreWear-v0:
      train:              # TrainConfig fields every trial shares (as in train.py --config)
        route: country
        timesteps: 100000
      hyperparams:        # zoo-key overrides every trial of one algorithm shares
        ppo: {n_steps: 64}
      space:              # searched values, by dotted key
        algo: {grid: [ppo, a2c]}
        seed: {grid: [0, 1, 2]}
        env_kwargs.reward.wear: {loguniform: [0.3, 3.0]}
        hyperparams.learning_rate: {choice: [1.0e-4, 3.0e-4]}
      num_samples: 1      # draws of the distributions per grid point
      metric: wear_mm3_per_km
      mode: min
      resources: {cpu: 1}
      early_stopping: {asha: {grace_period: 20000, reduction_factor: 2}}

A key of ``space`` is a :class:`~agents.config.TrainConfig` field (``algo``, ``seed``,
``route``, ``timesteps``, ...), ``env_kwargs.<path>`` (``env_kwargs.reward.wear``,
``env_kwargs.initial_speed``) or ``hyperparams.<zoo key>`` (``hyperparams.policy_kwargs.net_arch``).
Its value is ``{grid: [...]}`` (every value, crossed with the other grids: a grid search),
``{choice: [...]}``, ``{uniform: [low, high]}``, ``{loguniform: [low, high]}`` or
``{randint: [low, high]}`` (high excluded), each drawn ``num_samples`` times (a random
search), or any other value, fixed; a one-key mapping whose key is close to one of these
names (``log_uniform``) is refused as a typo rather than taken as a fixed value. Every
combination of the discrete values (and both ends of each range) is checked as train.py checks
a run (:func:`agents.config.check_run`) before Ray starts, so a bad value fails in a second,
not in every trial. Relative file paths (a .json route, a hyperparameter file), under ``train``
or ``space``, are made absolute: each trial runs in a working directory of its own.
"""

from __future__ import annotations

import copy
import dataclasses
import difflib
import itertools
import math
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import tyrewear_gym
from agents.config import ALGORITHMS, ConfigError, TrainConfig, check_run
from agents.yaml_io import read_yaml

#: The metrics each trial reports to Tune, with their units: means over the latest finished
#: training episodes (:class:`agents.sweep.trial.TuneReportCallback`).
METRICS: dict[str, str] = {
    "wear_mm3_per_km": "mm^3/km, all four tyres",
    "mean_speed_mps": "m/s",
    "success_rate": "-, share of episodes that reached the finish",
    "return": "-, undiscounted episode return",
}
#: Reported beside the metrics: env steps trained so far (all cars), episodes finished, and
#: the trial process's peak resident memory, MB (what a trial costs a worker).
PROGRESS_KEYS = ("env_steps", "episodes", "max_rss_mb")
#: Distributions of a searched value: name -> number of arguments.
DISTRIBUTIONS = {"grid": None, "choice": None, "uniform": 2, "loguniform": 2, "randint": 2}
#: Discrete distributions, whose every value is checked before the sweep starts.
_DISCRETE = ("grid", "choice")
#: Prefixes of a dotted key that address into a mapping of the trial's TrainConfig.
NESTED = {"env_kwargs": "env_kwargs", "hyperparams": "hyperparams_overrides"}
#: TrainConfig fields the sweep sets itself.
_RESERVED = ("out", "progress_bar", "hyperparams_overrides")
#: The most combinations of discrete values checked before the sweep starts.
_MAX_CHECKED = 512
#: Default env steps between two reports of a trial (all cars together).
DEFAULT_REPORT_FREQ = 10_000
#: Keys whose values are file paths (a .json route, a hyperparameter file): made absolute,
#: since each trial runs in a working directory of its own.
_PATH_KEYS = ("route", "eval_route", "hyperparams_file")
#: Keys that set a trial's budget (its ``timesteps``, or its hyperparameters' n_timesteps).
_BUDGET_KEYS = ("timesteps", "algo", "residual", "hyperparams_file", "hyperparams.n_timesteps")
#: How close (difflib's ratio) a one-key mapping's key must be to a distribution's name to be
#: taken as a misspelt distribution rather than a fixed mapping: "log_uniform" and "Grid"
#: are (0.95, 1.0); the env's own keys, such as "wear" or "time", are far below.
_MISSPELT_CUTOFF = 0.75
_TRAIN_FIELDS = tuple(f.name for f in dataclasses.fields(TrainConfig))


@dataclasses.dataclass(frozen=True)
class Param:
    """One searched value: a distribution name of :data:`DISTRIBUTIONS` and its arguments,
    or ``kind="fixed"`` and the value in ``args[0]``."""

    kind: str
    args: tuple[Any, ...]

    def to_tune(self) -> Any:
        """The Ray Tune search-space object (imports Ray)."""
        from ray import tune

        if self.kind == "fixed":
            return self.args[0]
        if self.kind == "grid":
            return tune.grid_search(list(self.args))
        return {"choice": lambda a: tune.choice(list(a)), "uniform": lambda a: tune.uniform(*a),
                "loguniform": lambda a: tune.loguniform(*a),
                "randint": lambda a: tune.randint(*a)}[self.kind](self.args)

    def checked_values(self) -> list[Any]:
        """The values checked before the sweep: every discrete one, both ends of a range
        (randint's high is excluded)."""
        if self.kind == "fixed":
            return [self.args[0]]
        if self.kind in _DISCRETE:
            return list(self.args)
        low, high = self.args
        return [low, high - 1] if self.kind == "randint" else [low, high]


def _misspelt_distribution(value: Any) -> str | None:
    """The distribution name a one-key mapping's key is close to (``log_uniform``:
    ``loguniform``), or None. Without this, a typo is silently a fixed value: the whole sweep
    trains one setting, or fails inside Ray."""
    if not (isinstance(value, Mapping) and len(value) == 1):
        return None
    key = next(iter(value))
    if not isinstance(key, str) or key in DISTRIBUTIONS:
        return None
    close = difflib.get_close_matches(key.lower(), list(DISTRIBUTIONS), n=1,
                                      cutoff=_MISSPELT_CUTOFF)
    return close[0] if close else None


def parse_param(key: str, value: Any, source: str) -> Param:
    """A :class:`Param` from the YAML value of ``space[key]``; a one-key mapping whose key is
    close to a distribution's name is refused as a misspelling."""
    close = _misspelt_distribution(value)
    if close is not None:
        wrong = next(iter(value))
        raise ConfigError(f"{source}: space.{key}: {wrong!r} is not a distribution; expected "
                          f"{close!r} ({', '.join(DISTRIBUTIONS)}), or write a fixed mapping "
                          "under train")
    if not (isinstance(value, Mapping) and len(value) == 1
            and next(iter(value)) in DISTRIBUTIONS):
        return Param("fixed", (value,))
    kind, args = next(iter(value.items()))
    where = f"{source}: space.{key}: {kind}={args!r}"
    if not isinstance(args, list) or not args:
        raise ConfigError(f"{where}: expected a non-empty list")
    n = DISTRIBUTIONS[kind]
    if n is not None:
        if len(args) != n or not all(isinstance(a, (int, float)) and not isinstance(a, bool)
                                     for a in args):
            raise ConfigError(f"{where}: expected [low, high], two numbers")
        low, high = args
        if not low < high:
            raise ConfigError(f"{where}: expected low < high")
        if kind == "loguniform" and low <= 0:
            raise ConfigError(f"{where}: expected 0 < low for a log-uniform range")
        if kind == "randint" and not (isinstance(low, int) and isinstance(high, int)):
            raise ConfigError(f"{where}: expected integers")
    return Param(kind, tuple(args))


def _check_key(key: str, source: str) -> None:
    head, _, rest = key.partition(".")
    if head in NESTED:
        if not rest or "" in rest.split("."):
            raise ConfigError(f"{source}: space key {key!r}: expected {head}.<name>[.<name>]")
        return
    if head in _RESERVED or head not in _TRAIN_FIELDS:
        known = sorted(set(_TRAIN_FIELDS) - set(_RESERVED))
        raise ConfigError(f"{source}: space key {key!r}: expected a TrainConfig field "
                          f"({', '.join(known)}), env_kwargs.<path> or hyperparams.<key>")
    if rest:
        raise ConfigError(f"{source}: space key {key!r}: {head} takes no sub-key")


@dataclasses.dataclass(frozen=True)
class AshaConfig:
    """Early stopping by ASHA (Li et al., 2020): at each rung, trials below the best
    ``1/reduction_factor`` stop. grace_period: env steps before a trial may stop (all cars)."""

    grace_period: int = 20_000
    reduction_factor: float = 3.0

    def __post_init__(self) -> None:
        if not isinstance(self.grace_period, int) or self.grace_period < 1:
            raise ConfigError(f"asha.grace_period={self.grace_period!r}: expected an integer "
                              ">= 1 (env steps)")
        if not self.reduction_factor > 1:
            raise ConfigError(f"asha.reduction_factor={self.reduction_factor!r}: expected > 1")


@dataclasses.dataclass(frozen=True)
class SweepSpec:
    """A parsed sweep file (see the module docstring for its layout).

    train: TrainConfig fields every trial shares. hyperparams: algorithm -> zoo-key overrides.
    space: dotted key -> :class:`Param`. num_samples: draws per grid point (>= 1).
    metric: one of :data:`METRICS`; mode: "min" or "max". resources: Ray resources per
    trial ({"cpu": 1}). asha: early stopping, or None. report_freq: env steps between a
    trial's reports. max_concurrent: trials at once (None: as many as the resources allow).
    """

    train: dict[str, Any] = dataclasses.field(default_factory=dict)
    hyperparams: dict[str, dict[str, Any]] = dataclasses.field(default_factory=dict)
    space: dict[str, Param] = dataclasses.field(default_factory=dict)
    num_samples: int = 1
    metric: str = "return"
    mode: str = "max"
    resources: dict[str, float] = dataclasses.field(default_factory=lambda: {"cpu": 1.0})
    asha: AshaConfig | None = None
    report_freq: int = DEFAULT_REPORT_FREQ
    max_concurrent: int | None = None

    def param_space(self) -> dict[str, Any]:
        """Tune's ``param_space``: the searched keys as they are named here (imports Ray)."""
        return {key: p.to_tune() for key, p in self.space.items()}

    def trial_config(self, values: Mapping[str, Any], out: str | Path) -> TrainConfig:
        """The :class:`TrainConfig` of one trial: the shared fields, the algorithm's
        hyperparameter overrides, then the trial's ``values`` (dotted keys)."""
        data = copy.deepcopy(self.train)
        env_kwargs = data.pop("env_kwargs", {})
        if not isinstance(env_kwargs, Mapping):
            raise ConfigError(f"train.env_kwargs={env_kwargs!r}: expected a mapping of "
                              "TyreWear-v0 arguments")
        nested: dict[str, dict[str, Any]] = {"env_kwargs": dict(env_kwargs), "hyperparams": {}}
        for key, value in plain(dict(values)).items():
            head, _, rest = key.partition(".")
            if head in NESTED:
                _set_path(nested[head], rest.split("."), copy.deepcopy(value), key)
            else:
                data[key] = value
        algo = data.get("algo", TrainConfig.algo)
        overrides = _merge(copy.deepcopy(self.hyperparams.get(algo, {})), nested["hyperparams"])
        return TrainConfig.from_dict({**data, "env_kwargs": nested["env_kwargs"],
                                      "hyperparams_overrides": overrides, "out": str(out),
                                      "progress_bar": False}, source="sweep trial")

    def trial_budget(self, values: Mapping[str, Any]) -> int:
        """The env steps the trial of ``values`` trains: its ``timesteps``, else its
        hyperparameters' ``n_timesteps`` (searched ``timesteps`` or ``algo`` change it)."""
        cfg = self.trial_config(values, out="unused")
        return cfg.timesteps or cfg.hyperparams().n_timesteps

    def max_budget(self) -> int:
        """The largest budget any trial can have (ASHA's ``max_t``): every checked value of
        the keys that set a budget, the other keys at their first checked value."""
        base = next(self.checked_combinations(), {})
        keys = [k for k in self.space if k in _BUDGET_KEYS]
        values = [self.space[k].checked_values() for k in keys]
        budgets = []
        for combo in itertools.product(*values):
            try:
                budgets.append(self.trial_budget({**base, **dict(zip(keys, combo))}))
            except ConfigError:  # a crossing no trial has (base's other values refuse it)
                continue
        return max(budgets or [self.trial_budget(v) for v in self.checked_combinations()])

    def checked_combinations(self) -> Iterator[dict[str, Any]]:
        """Up to :data:`_MAX_CHECKED` combinations of the values to check."""
        keys = list(self.space)
        values = [self.space[k].checked_values() for k in keys]
        for combo in itertools.islice(itertools.product(*values), _MAX_CHECKED):
            yield dict(zip(keys, combo))

    def check(self) -> None:
        """Validates every checked combination as train.py validates a run
        (:func:`agents.config.check_run`: the configuration, the hyperparameters and the values
        SB3 would refuse, the residual's base, the teacher) and the early stopping against the
        budgets; raises :class:`ConfigError` naming the first bad one. Without this, a bad
        value fails only inside Ray, in every trial, seconds into the sweep."""
        for values in self.checked_combinations():
            try:
                check_run(self.trial_config(values, out="unused"))
            except ConfigError as exc:
                raise ConfigError(f"trial {values}: {exc}") from None
        self.check_asha()

    def check_asha(self) -> None:
        """ConfigError if ASHA's grace period is past every trial's budget (Ray would refuse
        it with an AssertionError; no trial could ever be stopped)."""
        if self.asha is None:
            return
        top = self.max_budget()
        if self.asha.grace_period > top:
            raise ConfigError(f"early_stopping.asha.grace_period={self.asha.grace_period}: "
                              f"expected at most the largest trial budget, {top} env steps "
                              f"(--asha alone uses {AshaConfig.grace_period}; set "
                              "early_stopping: {asha: {grace_period: N}} in the sweep file)")

    def n_trials(self) -> int:
        """Trials Tune will run: the grid's size times ``num_samples``."""
        grid = math.prod(len(p.args) for p in self.space.values() if p.kind == "grid")
        return grid * self.num_samples


def plain(value: Any) -> Any:
    """YAML-safe: tuples as lists, numpy scalars as Python numbers (Tune samples numpy)."""
    if isinstance(value, Mapping):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if hasattr(value, "item") and callable(value.item):
        return value.item()
    return value


def _set_path(node: dict[str, Any], path: list[str], value: Any, key: str) -> None:
    """Set ``value`` at ``path`` inside ``node``; ConfigError if a value on the way (set by
    ``train`` or by a shorter searched key) is not a mapping to set it in."""
    head = key.split(".")[0]
    for i, part in enumerate(path[:-1]):
        child = node.setdefault(part, {})
        if not isinstance(child, dict):
            where = ".".join([head, *path[:i + 1]])
            raise ConfigError(f"space.{key}: {where} is {child!r}, not a mapping; expected "
                              f"a mapping to set {path[i + 1]!r} in")
        node = child
    node[path[-1]] = value


def _merge(base: dict[str, Any], changes: Mapping[str, Any]) -> dict[str, Any]:
    for key, value in changes.items():
        if isinstance(value, Mapping) and isinstance(base.get(key), Mapping):
            base[key] = _merge(dict(base[key]), value)
        else:
            base[key] = value
    return base


def _absolute_path(key: str, value: Any, base: Path) -> Any:
    """``value`` of ``key`` made absolute if it is a relative file path (a .json route, a
    hyperparameter file): trials run in their own working directories."""
    if key in _PATH_KEYS and isinstance(value, str) and value and (
            key == "hyperparams_file" or value.endswith(".json")):
        path = Path(value)
        return str(path if path.is_absolute() else (base / path).resolve())
    return value


def _absolute_paths(train: dict[str, Any], base: Path) -> dict[str, Any]:
    """The ``train`` section with its relative file paths made absolute."""
    return {key: _absolute_path(key, value, base) for key, value in train.items()}


def _absolute_param(key: str, param: Param, base: Path) -> Param:
    """A searched route or hyperparameter file with its relative paths made absolute (the
    ranges of continuous distributions hold no paths)."""
    if key not in _PATH_KEYS or param.kind not in ("fixed", *_DISCRETE):
        return param
    return Param(param.kind, tuple(_absolute_path(key, v, base) for v in param.args))


def parse_sweep(entry: Mapping[str, Any], source: str = "<sweep>",
                base: str | Path = ".") -> SweepSpec:
    """A checked :class:`SweepSpec` from the mapping under ``TyreWear-v0``; relative paths in
    ``train`` are taken from ``base``."""
    known = {f.name for f in dataclasses.fields(SweepSpec)} - {"asha"} | {"early_stopping"}
    if not isinstance(entry, Mapping):
        raise ConfigError(f"{source}: {tyrewear_gym.ENV_ID}: {_short(entry)}: expected a "
                          f"mapping of {sorted(known)}")
    unknown = set(entry) - known
    if unknown:
        raise ConfigError(f"{source}: unknown key(s) {sorted(unknown)}; known: {sorted(known)}")
    for name in ("train", "hyperparams", "space"):
        if not isinstance(entry.get(name) or {}, Mapping):
            raise ConfigError(f"{source}: {name}: {_short(entry[name])}: expected a mapping")
    train = dict(entry.get("train") or {})
    bad = [k for k in train if k in _RESERVED or k not in _TRAIN_FIELDS]
    if bad:
        raise ConfigError(f"{source}: train: {sorted(bad)} cannot be set here; expected "
                          f"TrainConfig fields other than {list(_RESERVED)}")
    base_dir = Path(base)
    hyperparams = dict(entry.get("hyperparams") or {})
    for algo, overrides in hyperparams.items():
        if algo not in ALGORITHMS or not isinstance(overrides, Mapping):
            raise ConfigError(f"{source}: hyperparams.{algo}: expected a mapping under an "
                              f"algorithm name ({', '.join(ALGORITHMS)})")
    space_in = entry.get("space") or {}
    space = {}
    for key, value in space_in.items():
        _check_key(str(key), source)
        space[str(key)] = _absolute_param(str(key), parse_param(str(key), value, source),
                                          base_dir)
    spec = SweepSpec(
        train=_absolute_paths(train, base_dir), hyperparams=hyperparams, space=space,
        num_samples=_positive_int(entry.get("num_samples", 1), "num_samples", source),
        metric=_choice(entry.get("metric", "return"), list(METRICS), "metric", source),
        mode=_choice(entry.get("mode", "max"), ["min", "max"], "mode", source),
        resources=_resources(entry.get("resources", {"cpu": 1}), source),
        asha=_asha(entry.get("early_stopping"), source),
        report_freq=_positive_int(entry.get("report_freq", DEFAULT_REPORT_FREQ), "report_freq",
                                  source),
        max_concurrent=(None if entry.get("max_concurrent") is None else _positive_int(
            entry["max_concurrent"], "max_concurrent", source)))
    try:
        spec.check()
    except ConfigError as exc:
        raise ConfigError(f"{source}: {exc}") from None
    return spec


def _short(value: Any, limit: int = 80) -> str:
    """``repr(value)``, cut to ``limit`` characters (an error stays one readable line)."""
    text = repr(value)
    return text if len(text) <= limit else text[:limit - 3] + "..."


def _positive_int(value: Any, name: str, source: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ConfigError(f"{source}: {name}={value!r}: expected an integer >= 1")
    return value


def _choice(value: Any, allowed: list[str], name: str, source: str) -> str:
    if value not in allowed:
        raise ConfigError(f"{source}: {name}={value!r}: expected one of {allowed}")
    return value


def _resources(value: Any, source: str) -> dict[str, float]:
    if not isinstance(value, Mapping) or not value:
        raise ConfigError(f"{source}: resources={value!r}: expected a mapping such as {{cpu: 1}}")
    out = {}
    for name, amount in value.items():
        if isinstance(amount, bool) or not isinstance(amount, (int, float)) or amount < 0:
            raise ConfigError(f"{source}: resources.{name}={amount!r}: expected a number >= 0")
        out[str(name)] = float(amount)
    return out


def _asha(value: Any, source: str) -> AshaConfig | None:
    if value is None or value is False:
        return None
    if not (isinstance(value, Mapping) and set(value) == {"asha"}):
        raise ConfigError(f"{source}: early_stopping={value!r}: expected {{asha: {{...}}}}")
    try:
        return AshaConfig(**(value["asha"] or {}))
    except TypeError as exc:
        raise ConfigError(f"{source}: early_stopping.asha: {exc}") from None


def load_sweep(path: str | Path, env_id: str = tyrewear_gym.ENV_ID) -> SweepSpec:
    """The sweep of the YAML file ``path`` (its ``env_id`` entry); relative paths inside it
    are taken from the current directory, as train.py takes them."""
    file = Path(path)
    data = read_yaml(file, f"sweep file {file}") or {}
    if not isinstance(data, Mapping) or env_id not in data:
        raise ConfigError(f"{file}: no entry {env_id!r}; expected the sweep under {env_id}:")
    return parse_sweep(data[env_id] or {}, source=str(file))


def dump_sweep(spec: SweepSpec) -> dict[str, Any]:
    """The YAML mapping of ``spec`` (round-trips through :func:`parse_sweep`)."""
    space = {k: (p.args[0] if p.kind == "fixed" else {p.kind: list(p.args)})
             for k, p in spec.space.items()}
    out: dict[str, Any] = {"train": spec.train, "hyperparams": spec.hyperparams, "space": space,
                           "num_samples": spec.num_samples, "metric": spec.metric,
                           "mode": spec.mode, "resources": spec.resources,
                           "report_freq": spec.report_freq}
    if spec.asha is not None:
        out["early_stopping"] = {"asha": dataclasses.asdict(spec.asha)}
    if spec.max_concurrent is not None:
        out["max_concurrent"] = spec.max_concurrent
    return {tyrewear_gym.ENV_ID: out}
