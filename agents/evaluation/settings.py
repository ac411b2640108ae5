"""The env settings an evaluation runs under: each trained model's own
(:func:`evaluation_env_kwargs`).

A model is driven in the environment it was trained in: its run's ``env_kwargs`` (the
hyperparameter file's under the run's own ``--env-kwargs``), which the model file carries in
its ``config.yaml`` (:mod:`agents.artefact`). A model trained with ``action_mode=slip
control_period=0.2`` and driven in torque mode at 0.1 s steps is not that model.

The agents of one evaluation run on the same seeded episodes of one environment, so that their
rows compare. Hence, chosen for issue 29 item 3:

- the evaluation's env settings are the models' own, with ``--env-kwargs`` over them;
- an ``--env-kwargs`` value that differs from what a model was trained with is refused,
  naming the setting, the model's value and the given one (the model's own value given again
  is no conflict);
- models trained under different env settings are refused side by side, naming the first
  setting they differ in (evaluate them apart: one table would compare different episodes);
- a controller that drives torque actions only (cruise, eco, planner, a profile) is refused in
  an env of another action mode, whose actions it would misread;
- except :data:`EVALUATION_SETTINGS`: how the episodes are drawn (``randomisation``,
  ``air_temperature``, ``initial_speed``), when a stalled car's episode ends
  (``stall_grace``, ``stall_speed``, ``stall_time``) and the threads that step it. Training
  sets these to learn (the plain policy's hyperparameters start half its episodes rolling at
  0-25 m/s and end a stall after 3 s, where evaluation starts from rest:
  ``agents/hyperparams/ppo_plain.yml``); an evaluation sets them for all its agents alike,
  the env's defaults unless ``--env-kwargs`` gives them, so that models trained under
  different curricula meet the same episodes.
  ``summary.md`` records the settings every row was driven in.

Values are compared as the environment resolves them (:func:`tyrewear_gym.envs.make_config`),
so a setting left at its default and the same value given explicitly are the same setting.
"""

from __future__ import annotations

import dataclasses
import enum
from collections.abc import Mapping
from typing import Any

from tyrewear_gym.drivers import CruiseController, EcoController, LaneTarget, ProfileController
from tyrewear_gym.envs import EnvConfig, make_config
from tyrewear_gym.road import Route

from ..config import merged
from ..optimum import Planner
from ..routes import RANDOM_ROUTE
from .models import Agent, TrainedAgent

#: Env arguments an evaluation sets for all its agents alike, never taken from a model (the
#: module's docstring): the episodes' draw, the stall rule, the threads.
EVALUATION_SETTINGS: frozenset[str] = frozenset({
    "randomisation", "air_temperature", "initial_speed", "stall_grace", "stall_speed",
    "stall_time", "threads"})
#: Agents that drive torque actions only.
TORQUE_DRIVERS: tuple[type, ...] = (CruiseController, EcoController, ProfileController, Planner)
#: An ``env_kwargs`` key whose fields live elsewhere in :class:`EnvConfig` (``tyre``:
#: ``vehicle.tyre``).
_ALIASES: dict[str, tuple[str, ...]] = {"tyre": ("vehicle", "tyre")}
_UNRESOLVED = object()

#: A setting's place in nested ``env_kwargs``: ``("reward", "wear")``.
SettingPath = tuple[str, ...]


class EnvSettingsConflict(ValueError):
    """Env settings that cannot be the one environment of an evaluation (the message says which
    and whose)."""


@dataclasses.dataclass(frozen=True)
class _Source:
    """Where a set of env settings comes from: ``who`` in messages, and its ``env_kwargs``."""

    who: str
    env_kwargs: Mapping[str, Any]


def leaves(kwargs: Mapping[str, Any], prefix: SettingPath = ()) -> list[tuple[SettingPath, Any]]:
    """Every setting of nested ``kwargs`` as (path, value); an empty mapping is a value of its
    own (``randomisation: {}`` means none, where leaving it out means the default)."""
    out: list[tuple[SettingPath, Any]] = []
    for key, value in kwargs.items():
        path = (*prefix, str(key))
        if isinstance(value, Mapping) and value:
            out += leaves(value, path)
        else:
            out.append((path, value))
    return out


def _nested(path: SettingPath, value: Any) -> dict[str, Any]:
    for key in reversed(path[1:]):
        value = {key: value}
    return {path[0]: value}


def _resolved(config: EnvConfig, path: SettingPath) -> Any:
    """The value at ``path`` of a resolved config (``_UNRESOLVED`` if it has none there)."""
    node: Any = config
    for key in (*_ALIASES.get(path[0], (path[0],)), *path[1:]):
        if not hasattr(node, key):
            return _UNRESOLVED
        node = getattr(node, key)
    return node


def _shown(value: Any) -> str:
    """A setting's value as a message shows it (an enum by its value)."""
    if isinstance(value, enum.Enum):
        value = value.value
    return repr(value)


def _config(route: str | Route, kwargs: Mapping[str, Any], who: str) -> EnvConfig:
    try:
        return make_config(route=route, **dict(kwargs))
    except (TypeError, ValueError) as exc:
        raise EnvSettingsConflict(f"{who}: env settings {dict(kwargs)!r}: {exc}") from None


def _key(path: SettingPath) -> str:
    return ".".join(path)


def _differences(route: str | Route, a: _Source, b: _Source) -> list[tuple[SettingPath, Any, Any]]:
    """The settings (path, a's value, b's value) in which ``a`` and ``b`` differ, as the env
    resolves them; one pseudo-setting ``env_kwargs`` if they differ in none it can name."""
    config_a, config_b = _config(route, a.env_kwargs, a.who), _config(route, b.env_kwargs, b.who)
    if config_a == config_b:
        return []
    paths = dict.fromkeys(p for p, _ in [*leaves(a.env_kwargs), *leaves(b.env_kwargs)])
    out = []
    for path in paths:
        if path[0] in EVALUATION_SETTINGS:
            continue
        va, vb = _resolved(config_a, path), _resolved(config_b, path)
        if va is _UNRESOLVED or vb is _UNRESOLVED or va != vb:
            out.append((path, va, vb))
    if not out and any(p[0] not in EVALUATION_SETTINGS for p in paths):
        out.append((("env_kwargs",), dict(a.env_kwargs), dict(b.env_kwargs)))
    return out


def model_settings(env_kwargs: Mapping[str, Any]) -> dict[str, Any]:
    """The settings of a model's ``env_kwargs`` that an evaluation drives it in: all but
    :data:`EVALUATION_SETTINGS`."""
    return {k: v for k, v in env_kwargs.items() if k not in EVALUATION_SETTINGS}


def _model_sources(agents: Mapping[str, Agent]) -> list[_Source]:
    return [_Source(f"model {agent.path}" if agent.path is not None else f"model {label!r}",
                    model_settings(agent.env_kwargs))
            for label, agent in agents.items() if isinstance(agent, TrainedAgent)]


def evaluation_env_kwargs(agents: Mapping[str, Agent], env_kwargs: Mapping[str, Any] | None,
                          route: str | Route = "country") -> dict[str, Any]:
    """The env arguments the ``agents`` are evaluated under on ``route``: the trained models'
    own with ``env_kwargs`` (``--env-kwargs``) over them; :class:`EnvSettingsConflict` (one
    line) where they cannot be one environment (the module's docstring)."""
    given = dict(env_kwargs or {})
    plan_route: str | Route = "straight" if route == RANDOM_ROUTE else route
    models = _model_sources(agents)
    base = dict(models[0].env_kwargs) if models else {}
    for other in models[1:]:
        diff = _differences(plan_route, models[0], other)
        if diff:
            path, va, vb = diff[0]
            raise EnvSettingsConflict(
                f"{models[0].who} and {other.who} were trained with different env settings "
                f"({_key(path)}={_shown(va)} against {_key(path)}={_shown(vb)}); agents side "
                "by side drive the same episodes of one env, so evaluate them apart")
    if models:
        config = _config(plan_route, base, models[0].who)
        for path, value in leaves(given):
            if path[0] in EVALUATION_SETTINGS:
                continue
            changed = _config(plan_route, merged(base, _nested(path, value)), "--env-kwargs")
            own, new = _resolved(config, path), _resolved(changed, path)
            if (own != new) if own is not _UNRESOLVED else (changed != config):
                shown = _shown(own) if own is not _UNRESOLVED else "another value"
                raise EnvSettingsConflict(
                    f"--env-kwargs {_key(path)}={_shown(value)} conflicts with "
                    f"{models[0].who}, trained with {_key(path)}={shown}: a model is "
                    f"evaluated in the env settings it was trained with (leave {_key(path)} "
                    "out, or give the model's value)")
    settings = merged(base, given)
    resolved = _config(plan_route, settings, "the evaluation")
    mode = resolved.action_mode
    if resolved.steering_keeps_lane:
        source = models[0].who if models and "steering_keeps_lane" not in given \
            else "--env-kwargs"
        for label, agent in agents.items():
            if isinstance(agent, TORQUE_DRIVERS) and not isinstance(
                    getattr(agent, "steering", None), LaneTarget):
                raise EnvSettingsConflict(
                    f"agent {label!r} steers by road-wheel angle, but the evaluation's env has "
                    f"steering_keeps_lane=True (from {source}), whose steering action is the "
                    "offset to keep; evaluate it apart")
    if mode.value != "torque":
        source = models[0].who if models and "action_mode" not in given else "--env-kwargs"
        for label, agent in agents.items():
            if isinstance(agent, TORQUE_DRIVERS):
                raise EnvSettingsConflict(
                    f"agent {label!r} drives torque actions, but the evaluation's env has "
                    f"action_mode={_shown(mode)} (from {source}); expected "
                    "action_mode='torque', or evaluate it apart")
    return settings


__all__ = ["EVALUATION_SETTINGS", "TORQUE_DRIVERS", "EnvSettingsConflict",
           "evaluation_env_kwargs", "leaves", "model_settings"]
