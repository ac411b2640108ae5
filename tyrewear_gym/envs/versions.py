"""The environments' registered interfaces, and what each sets beyond the classes' defaults.

| ID | steering action | stall from, after | shaping |
|---|---|---|---|
| ``TyreWear-v0`` | road-wheel angle / ``max_steer`` | 10 s, 0 s | off |
| ``TyreWear-v1`` | share of the usable angle at its speed, relative to the road | 3 s, 0 s | lane |
| ``TyreWear-v2`` | the offset to keep, which lane keeping steers to | 3 s, 3 s | lane, braking |
| ``TyreWear-v3`` | as v2, the kept offset moving at 0.56 m/s at most | 3 s, 3 s | lane, braking |

Each newer ID is :class:`~tyrewear_gym.envs.TyreWearEnv` with its entry of :data:`VERSIONS`
under the caller's own arguments; docs/MODEL.md sections 13.4 to 13.6 have the experiments
that chose them. A ``reward`` mapping given to it is merged field by field over the version's
(``reward={"wear": 0.1}`` keeps its shaping); a :class:`~tyrewear_gym.envs.RewardWeights`
instance is taken as it is, complete. Every setting is one keyword from v0's: pass the
classes' default (``steering_keeps_lane=False``, ``reward={"braking": 0.0}``, ...) and the
version is v0 in that respect, bit for bit.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

from .config import NATURALISTIC_LANE_CHANGE_SPEED
from .tyre_wear_env import TyreWearEnv
from .vector_env import TyreWearVectorEnv

#: What ``TyreWear-v1`` sets beyond the classes' defaults (``TyreWear-v0``).
V1_DEFAULTS: Mapping[str, Any] = MappingProxyType({
    "steering_full_range_speed": 6.0,
    "steering_follows_road": True,
    "stall_grace": 3.0,
    "reward": MappingProxyType({"lane": 100.0}),
})

#: What ``TyreWear-v2`` sets beyond the classes' defaults (docs/MODEL.md section 13.5).
V2_DEFAULTS: Mapping[str, Any] = MappingProxyType({
    "steering_keeps_lane": True,
    "stall_grace": 3.0,
    "stall_time": 3.0,
    "reward": MappingProxyType({"lane": 100.0, "braking": 20.0, "braking_floor": 0.5}),
})

#: What ``TyreWear-v3`` sets beyond the classes' defaults: v2's, and the offset the lane keeping
#: holds moving toward the action's no faster than a driver changes lanes (docs/MODEL.md
#: section 13.6).
V3_DEFAULTS: Mapping[str, Any] = MappingProxyType({
    **V2_DEFAULTS, "lane_change_speed": NATURALISTIC_LANE_CHANGE_SPEED})
#: Each registered ID's settings beyond the classes' defaults, oldest first.
VERSIONS: Mapping[str, Mapping[str, Any]] = MappingProxyType({
    "TyreWear-v0": MappingProxyType({}),
    "TyreWear-v1": V1_DEFAULTS,
    "TyreWear-v2": V2_DEFAULTS,
    "TyreWear-v3": V3_DEFAULTS,
})


def version_kwargs(env_id: str, kwargs: Mapping[str, Any]) -> dict[str, Any]:
    """The arguments of ``env_id`` (a key of :data:`VERSIONS`) made with ``kwargs``: the
    version's settings under them, a ``reward`` mapping merged field by field."""
    try:
        defaults = VERSIONS[env_id]
    except KeyError:
        raise KeyError(f"env_id={env_id!r}: expected one of {list(VERSIONS)}") from None
    out = {k: (dict(v) if isinstance(v, Mapping) else v) for k, v in defaults.items()}
    for key, value in kwargs.items():
        if key == "reward" and isinstance(value, Mapping) and "reward" in out:
            out["reward"] = {**out["reward"], **value}
        else:
            out[key] = value
    return out


def v1_kwargs(kwargs: Mapping[str, Any]) -> dict[str, Any]:
    """``TyreWear-v1``'s arguments made with ``kwargs`` (:func:`version_kwargs`)."""
    return version_kwargs("TyreWear-v1", kwargs)


def v2_kwargs(kwargs: Mapping[str, Any]) -> dict[str, Any]:
    """``TyreWear-v2``'s arguments made with ``kwargs`` (:func:`version_kwargs`)."""
    return version_kwargs("TyreWear-v2", kwargs)


def make_v1(**kwargs: Any) -> TyreWearEnv:
    """``gym.make("TyreWear-v1", **kwargs)``'s environment."""
    return TyreWearEnv(**v1_kwargs(kwargs))


def make_v1_vector(**kwargs: Any) -> TyreWearVectorEnv:
    """``gym.make_vec("TyreWear-v1", vectorization_mode="vector_entry_point", **kwargs)``'s."""
    return TyreWearVectorEnv(**v1_kwargs(kwargs))


def make_v2(**kwargs: Any) -> TyreWearEnv:
    """``gym.make("TyreWear-v2", **kwargs)``'s environment."""
    return TyreWearEnv(**v2_kwargs(kwargs))


def make_v2_vector(**kwargs: Any) -> TyreWearVectorEnv:
    """``gym.make_vec("TyreWear-v2", vectorization_mode="vector_entry_point", **kwargs)``'s."""
    return TyreWearVectorEnv(**v2_kwargs(kwargs))


def make_v3(**kwargs: Any) -> TyreWearEnv:
    """``gym.make("TyreWear-v3", **kwargs)``'s environment."""
    return TyreWearEnv(**version_kwargs("TyreWear-v3", kwargs))


def make_v3_vector(**kwargs: Any) -> TyreWearVectorEnv:
    """``gym.make_vec("TyreWear-v3", vectorization_mode="vector_entry_point", **kwargs)``'s."""
    return TyreWearVectorEnv(**version_kwargs("TyreWear-v3", kwargs))


__all__ = ["V1_DEFAULTS", "V2_DEFAULTS", "V3_DEFAULTS", "VERSIONS", "make_v1", "make_v1_vector",
           "make_v2", "make_v2_vector", "make_v3", "make_v3_vector", "v1_kwargs", "v2_kwargs",
           "version_kwargs"]
