"""Configuration of :class:`~tyrewear_gym.envs.TyreWearEnv`: frozen, validated dataclasses."""

from __future__ import annotations

import dataclasses
import math
from enum import Enum

from ..physics import TyreParams
from ..road import Route, resolve_route
from ..vehicle import VehicleParams
from ..vehicle.dynamics import DEFAULT_SUBSTEPS


class ActionMode(str, Enum):
    """How the two actions are read.

    ``TORQUE``: ``a[0] > 0`` drive torque, ``a[0] < 0`` brake torque, as fractions of their
    maxima; ``a[1]`` the steering angle as a fraction of its limit.
    ``SLIP``: ``a[0]`` a target slip ratio of the driven wheels (negative: all wheels braking at
    that slip) and ``a[1]`` a target slip angle of the front axle, each scaled by its range;
    ideal low-level controllers realise them within the actuators' limits.
    """

    TORQUE = "torque"
    SLIP = "slip"


@dataclasses.dataclass(frozen=True)
class RewardWeights:
    """Weights of the reward's terms; each step's reward is their sum.

    progress: per metre travelled along the route (> 0 forwards, < 0 backwards).
    time: per second of driving (a cost: with progress alone, crawling would pay best).
    wear: per mm^3 of tread worn, all four tyres.
    temperature: per kelvin-second of each tyre above ``temperature_threshold``.
    temperature_threshold: K (343 K = 70 C: road tyres are designed for 30-60 C).
    speeding: per metre driven above the speed limit (metres over = seconds x m/s over).
    off_road: once, when the car leaves the road.
    success: once, when the car finishes the route.
    """

    progress: float = 0.1
    time: float = 1.0
    wear: float = 0.005
    temperature: float = 0.05
    temperature_threshold: float = 343.0
    speeding: float = 0.5
    off_road: float = 100.0
    success: float = 50.0

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise ValueError(f"RewardWeights.{f.name}={value!r}: expected a finite number >= 0")

    def as_tuple(self) -> tuple[float, ...]:
        return tuple(float(getattr(self, f.name)) for f in dataclasses.fields(self))


#: A fixed value or a ``(low, high)`` range sampled uniformly at each reset.
ValueOrRange = float | tuple[float, float]


def _check_range(owner: str, value: ValueOrRange | None, low: float, high: float,
                 allow_none: bool = True) -> tuple[float, float] | None:
    """Normalise a value or range to ``(low, high)``, checking it lies within bounds."""
    if value is None:
        if allow_none:
            return None
        raise ValueError(f"{owner}=None: expected a number or a (low, high) pair")
    pair = (value, value) if isinstance(value, (int, float)) else tuple(value)
    if len(pair) != 2 or not all(isinstance(v, (int, float)) and math.isfinite(v) for v in pair):
        raise ValueError(f"{owner}={value!r}: expected a number or a (low, high) pair of numbers")
    lo, hi = float(pair[0]), float(pair[1])
    if not (low <= lo <= hi <= high):
        raise ValueError(f"{owner}={value!r}: expected {low} <= low <= high <= {high}")
    return lo, hi


@dataclasses.dataclass(frozen=True)
class Randomisation:
    """Domain randomisation, sampled per car at each reset; ``None`` leaves a quantity fixed.

    payload: extra mass, kg, ``(low, high)`` (passengers and luggage: 0 to 400).
    initial_tyre_temperature: K, ``(low, high)`` (default: equal to the cold-inflation
        temperature, the tyres having stood in a 22 C garage).
    road_friction: factor on every segment's friction, ``(low, high)`` (wet roads ~0.6).
    The air temperature is randomised through ``EnvConfig.air_temperature``.
    """

    payload: tuple[float, float] | None = None
    initial_tyre_temperature: tuple[float, float] | None = None
    road_friction: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "payload",
                           _check_range("Randomisation.payload", self.payload, 0.0, 2000.0))
        object.__setattr__(self, "initial_tyre_temperature", _check_range(
            "Randomisation.initial_tyre_temperature", self.initial_tyre_temperature, 200.0, 400.0))
        object.__setattr__(self, "road_friction", _check_range(
            "Randomisation.road_friction", self.road_friction, 0.05, 1.5))


@dataclasses.dataclass(frozen=True)
class EnvConfig:
    """Everything that defines an environment.

    route: a built-in route name, a :class:`~tyrewear_gym.road.Route` or a JSON file path.
    vehicle: the car (its ``tyre`` field holds the tyre parameters).
    reward: :class:`RewardWeights`.
    action_mode: :class:`ActionMode` or its value (``"torque"``, ``"slip"``).
    control_period: seconds per environment step (0.1).
    n_substeps: vehicle substeps per step (5: 20 ms, see :mod:`tyrewear_gym.vehicle.dynamics`).
    time_limit: seconds before truncation; ``None``: the route at an average of
        ``min_average_speed`` plus ``time_margin``.
    min_average_speed: m/s, for the default time limit (5). time_margin: s (30).
    laps: laps of a closed route to finish (1).
    air_temperature: K, a value or a ``(low, high)`` range sampled at each reset (295).
    initial_speed: m/s at the start (0: from rest).
    randomisation: :class:`Randomisation`.
    slip_ratio_range, slip_angle_range: scale of the ``slip`` mode's actions (0.2, 0.15 rad).
    """

    route: Route | str = "country"
    vehicle: VehicleParams = dataclasses.field(default_factory=VehicleParams)
    reward: RewardWeights = dataclasses.field(default_factory=RewardWeights)
    action_mode: ActionMode | str = ActionMode.TORQUE
    control_period: float = 0.1
    n_substeps: int = DEFAULT_SUBSTEPS
    time_limit: float | None = None
    min_average_speed: float = 5.0
    time_margin: float = 30.0
    laps: int = 1
    air_temperature: ValueOrRange = 295.0
    initial_speed: float = 0.0
    randomisation: Randomisation = dataclasses.field(default_factory=Randomisation)
    slip_ratio_range: float = 0.2
    slip_angle_range: float = 0.15

    def __post_init__(self) -> None:
        object.__setattr__(self, "route", resolve_route(self.route))
        try:
            object.__setattr__(self, "action_mode", ActionMode(self.action_mode))
        except ValueError:
            raise ValueError(f"action_mode={self.action_mode!r}: expected one of "
                             f"{[m.value for m in ActionMode]}") from None
        for name, kind in (("vehicle", VehicleParams), ("reward", RewardWeights),
                           ("randomisation", Randomisation)):
            if not isinstance(getattr(self, name), kind):
                raise TypeError(f"{name}={getattr(self, name)!r}: expected a {kind.__name__}")
        for name in ("control_period", "min_average_speed", "slip_ratio_range",
                     "slip_angle_range"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"{name}={value!r}: expected a finite number > 0")
        for name in ("n_substeps", "laps"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"{name}={value!r}: expected an integer >= 1")
        if self.time_limit is not None and not (math.isfinite(self.time_limit)
                                                and self.time_limit > 0):
            raise ValueError(f"time_limit={self.time_limit!r}: expected a number > 0 or None")
        if not (math.isfinite(self.time_margin) and self.time_margin >= 0):
            raise ValueError(f"time_margin={self.time_margin!r}: expected a number >= 0")
        if not (math.isfinite(self.initial_speed) and 0 <= self.initial_speed <= 70):
            raise ValueError(f"initial_speed={self.initial_speed!r}: expected 0 <= m/s <= 70")
        if self.laps > 1 and not self.route.closed:
            raise ValueError(f"laps={self.laps}: route {self.route.name!r} is open; "
                             "only closed routes have laps")
        object.__setattr__(self, "air_temperature", _check_range(
            "air_temperature", self.air_temperature, 200.0, 350.0, allow_none=False))

    @property
    def tyre(self) -> TyreParams:
        return self.vehicle.tyre

    @property
    def finish_distance(self) -> float:
        """Distance along the route to finish, m."""
        return self.route.length * self.laps

    @property
    def episode_time_limit(self) -> float:
        """Seconds before truncation."""
        if self.time_limit is not None:
            return float(self.time_limit)
        return self.finish_distance / self.min_average_speed + self.time_margin

    def replace(self, **changes: object) -> EnvConfig:
        return dataclasses.replace(self, **changes)
