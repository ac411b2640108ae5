"""Building an :class:`EnvConfig` from the environments' keyword arguments (shared by both)."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

from ..physics import TyreParams
from ..vehicle import VehicleParams
from .config import EnvConfig, Randomisation, RewardWeights


def _dataclass(kind: type, value: Any, name: str) -> Any:
    """Accept an instance of ``kind`` or a mapping of its fields (e.g. from a YAML file)."""
    if value is None or isinstance(value, kind):
        return value
    if isinstance(value, Mapping):
        known = {f.name for f in dataclasses.fields(kind)}
        unknown = set(value) - known
        if unknown:
            raise ValueError(f"{name}: unknown field(s) {sorted(unknown)}; known: {sorted(known)}")
        return kind(**value)
    raise TypeError(f"{name}={value!r}: expected a {kind.__name__} or a mapping of its fields")


def make_config(route: Any = "country", vehicle: Any = None, tyre: Any = None,
                reward: Any = None, randomisation: Any = None, **options: Any) -> EnvConfig:
    """An :class:`EnvConfig` from keyword arguments; ``tyre`` overrides ``vehicle.tyre``."""
    vehicle_p = _dataclass(VehicleParams, vehicle, "vehicle") or VehicleParams()
    tyre_p = _dataclass(TyreParams, tyre, "tyre")
    if tyre_p is not None:
        vehicle_p = vehicle_p.replace(tyre=tyre_p)
    named = {"route", "vehicle", "tyre", "reward", "randomisation"}
    known = {f.name for f in dataclasses.fields(EnvConfig)} - named
    unknown = set(options) - known
    if unknown:
        raise TypeError(f"unknown keyword argument(s) {sorted(unknown)}; known: "
                        f"{sorted(known | named)}")
    return EnvConfig(
        route=route, vehicle=vehicle_p,
        reward=_dataclass(RewardWeights, reward, "reward") or RewardWeights(),
        randomisation=_dataclass(Randomisation, randomisation, "randomisation") or Randomisation(),
        **options,
    )
