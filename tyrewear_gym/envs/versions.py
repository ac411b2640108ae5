"""The environments' registered interfaces, and what each sets beyond the classes' defaults.

| ID | steering action | stall from | lane shaping |
|---|---|---|---|
| ``TyreWear-v0`` | road-wheel angle / ``max_steer`` | 10 s | off |
| ``TyreWear-v1`` | share of what the car can use at its speed, relative to the road | 3 s | 100 |

``TyreWear-v1`` is :class:`~tyrewear_gym.envs.TyreWearEnv` with :data:`V1_DEFAULTS` under the
caller's own arguments; docs/MODEL.md section 13 has the experiments that chose them. A
``reward`` mapping given to it is merged field by field over v1's (``reward={"wear": 0.1}``
keeps the lane shaping); a :class:`~tyrewear_gym.envs.RewardWeights` instance is taken as it
is, complete. Every v1 setting is one keyword from v0's: ``steering_full_range_speed=None,
steering_follows_road=False, stall_grace=10.0, reward={"lane": 0.0}``.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

from .tyre_wear_env import TyreWearEnv
from .vector_env import TyreWearVectorEnv

#: What ``TyreWear-v1`` sets beyond the classes' defaults (``TyreWear-v0``).
V1_DEFAULTS: Mapping[str, Any] = MappingProxyType({
    "steering_full_range_speed": 6.0,
    "steering_follows_road": True,
    "stall_grace": 3.0,
    "reward": MappingProxyType({"lane": 100.0}),
})


def v1_kwargs(kwargs: Mapping[str, Any]) -> dict[str, Any]:
    """The arguments of ``TyreWear-v1`` made with ``kwargs``: :data:`V1_DEFAULTS` under them,
    a ``reward`` mapping merged field by field."""
    out = {k: (dict(v) if isinstance(v, Mapping) else v) for k, v in V1_DEFAULTS.items()}
    for key, value in kwargs.items():
        if key == "reward" and isinstance(value, Mapping):
            out["reward"] = {**out["reward"], **value}
        else:
            out[key] = value
    return out


def make_v1(**kwargs: Any) -> TyreWearEnv:
    """``gym.make("TyreWear-v1", **kwargs)``'s environment."""
    return TyreWearEnv(**v1_kwargs(kwargs))


def make_v1_vector(**kwargs: Any) -> TyreWearVectorEnv:
    """``gym.make_vec("TyreWear-v1", vectorization_mode="vector_entry_point", **kwargs)``'s."""
    return TyreWearVectorEnv(**v1_kwargs(kwargs))


__all__ = ["V1_DEFAULTS", "make_v1", "make_v1_vector", "v1_kwargs"]
