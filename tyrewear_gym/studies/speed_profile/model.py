"""The problem's inputs, checked once: the car and conditions (:class:`Model`) and the road as
the profile's distance nodes see it (:class:`Track`)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from tyrewear_gym.physics.constants import (
    MAX_AIR_TEMPERATURE,
    MAX_TYRE_TEMPERATURE,
    MIN_AIR_TEMPERATURE,
)
from tyrewear_gym.road import Route
from tyrewear_gym.vehicle import N_WHEELS, VehicleParams

from .constants import SAMPLE_MATCH_RTOL


def positive(name: str, value: float, unit: str) -> float:
    """``value`` as a float, if it is a finite number > 0; else an error naming it."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise TypeError(f"{name}={value!r}: expected a number in {unit}")
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"{name}={value!r}: expected a finite number > 0 {unit}")
    return float(value)


def non_negative(name: str, value: float, unit: str) -> float:
    """``value`` as a float, if it is a finite number >= 0; else an error naming it."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise TypeError(f"{name}={value!r}: expected a number in {unit}")
    if not (math.isfinite(value) and value >= 0):
        raise ValueError(f"{name}={value!r}: expected a finite number >= 0 {unit}")
    return float(value)


def readonly(a: np.ndarray) -> np.ndarray:
    """``a``, made read-only (results are shared, never edited)."""
    a.flags.writeable = False
    return a


@dataclasses.dataclass(frozen=True)
class Model:
    """The car and the conditions, checked once; ``vc`` and ``tc`` are the compiled constants
    (:class:`~tyrewear_gym.vehicle.VehicleConsts`, :class:`~tyrewear_gym.physics.TyreConsts`),
    built once because ``VehicleParams.consts`` searches the tyre's peak slip."""

    vehicle: VehicleParams
    t_air: float
    tyre_temperature: float
    friction_safety: float
    vc: tuple
    tc: tuple

    @classmethod
    def build(cls, vehicle: VehicleParams, t_air: float, tyre_temperature: float | None,
              friction_safety: float) -> Model:
        if not isinstance(vehicle, VehicleParams):
            raise TypeError(f"vehicle={vehicle!r}: expected a VehicleParams")
        t_air = within("t_air", positive("t_air", t_air, "K"), MIN_AIR_TEMPERATURE,
                       MAX_AIR_TEMPERATURE, "the air temperatures measured on Earth")
        t0 = vehicle.tyre.t_cold if tyre_temperature is None else tyre_temperature
        t0 = within("tyre_temperature", positive("tyre_temperature", t0, "K"),
                    MIN_AIR_TEMPERATURE, MAX_TYRE_TEMPERATURE,
                    "from the coldest air measured on Earth to the tread's cure temperature")
        safety = positive("friction_safety", friction_safety, "(fraction of mu_s Fz)")
        if safety > 1.0:
            raise ValueError(f"friction_safety={friction_safety!r}: expected 0 < value <= 1 "
                             "(the usable fraction of the adhesion limit)")
        return cls(vehicle, t_air, t0, safety, vehicle.consts(), vehicle.tyre.consts())


def within(name: str, value: float, low: float, high: float, why: str) -> float:
    """``value`` (K) if ``low <= value <= high``; else a ValueError naming it, the bounds and
    ``why`` they hold (docs/MODEL.md section 6.1)."""
    if not low <= value <= high:
        raise ValueError(f"{name}={value!r} K: expected {low} K <= {name} <= {high} K ({why}, "
                         "docs/MODEL.md section 6.1)")
    return value


@dataclasses.dataclass(frozen=True)
class Temperatures:
    """Tyre temperatures per step or per node, K, ``(m, 4)`` each: ``tread`` (the tyre's
    reported temperature) and ``carcass`` (the inflation air's, which sets the pressure; equal
    to ``tread`` under the lumped thermal model)."""

    tread: np.ndarray
    carcass: np.ndarray

    @classmethod
    def uniform(cls, m: int, temperature: float) -> Temperatures:
        """Tread and carcass at ``temperature`` K for ``m`` steps or nodes."""
        return cls(np.full((m, N_WHEELS), temperature), np.full((m, N_WHEELS), temperature))

    def at_steps(self) -> Temperatures:
        """Per-node temperatures taken at the start of each step (all nodes but the last)."""
        return Temperatures(np.ascontiguousarray(self.tread[:-1]),
                            np.ascontiguousarray(self.carcass[:-1]))


@dataclasses.dataclass(frozen=True)
class Track:
    """The route between consecutive profile nodes.

    distance_m: the nodes, m (n + 1,). ds: step lengths, m (n,). curvature: each step's mean
    curvature, 1/m (n,): the heading change over the step divided by its length, so the lateral
    impulse of a bend is exact. grade: each step's mean grade, rise over run (n,): the height
    gained over the step divided by its length, so the work against gravity is exact.
    surface: each step's lowest road friction factor (n,): the grip one can count on.
    node_limit: the speed limit at each node (n + 1,), m/s: the lowest limit on the steps on
    either side. Within a step the speed lies between its end speeds, so a profile that keeps
    every node within its limit keeps every point of the road within the local limit.
    """

    distance_m: np.ndarray
    ds: np.ndarray
    curvature: np.ndarray
    grade: np.ndarray
    surface: np.ndarray
    node_limit: np.ndarray

    @property
    def n_steps(self) -> int:
        return int(self.ds.shape[0])

    def trip_time(self, v: np.ndarray) -> float:
        """Trip time of a profile, s: ``sum 2 ds / (v_j + v_j+1)``, constant acceleration."""
        return float(np.sum(2.0 * self.ds / (v[:-1] + v[1:])))


def _interval_min(values: np.ndarray, spacing: float, lo: np.ndarray,
                  hi: np.ndarray) -> np.ndarray:
    """Lowest sample of ``values`` (sampled every ``spacing`` m from 0) over each [lo, hi],
    counting the samples on either side of the interval (linear interpolation in between)."""
    n = values.shape[0]
    i_lo = np.clip(np.floor(lo / spacing + SAMPLE_MATCH_RTOL).astype(np.int64), 0, n - 1)
    i_hi = np.clip(np.ceil(hi / spacing - SAMPLE_MATCH_RTOL).astype(np.int64), 0, n - 1)
    i_hi = np.maximum(i_hi, i_lo)
    # minimum.reduceat over interleaved [start, stop) pairs; the sentinel makes stop = n valid.
    padded = np.append(values, np.inf)
    bounds = np.empty(2 * lo.shape[0], dtype=np.int64)
    bounds[0::2], bounds[1::2] = i_lo, i_hi + 1
    return np.minimum.reduceat(padded, bounds)[0::2]


def track(route: Route, distance_m: np.ndarray) -> Track:
    """The :class:`Track` of ``route`` between the nodes ``distance_m``."""
    ra = route.arrays
    ds = np.diff(distance_m)
    curvature = np.diff(np.interp(distance_m, ra.s, ra.heading)) / ds
    grade = np.diff(np.interp(distance_m, ra.s, ra.z)) / ds
    lo, hi = distance_m[:-1], distance_m[1:]
    surface = _interval_min(ra.friction, ra.ds, lo, hi)
    step_limit = _interval_min(ra.speed_limit, ra.ds, lo, hi)
    node_limit = np.minimum(np.append(step_limit[:1], step_limit),
                            np.append(step_limit, step_limit[-1:]))
    return Track(distance_m, ds, curvature, grade, surface, node_limit)


def nodes(route: Route, ds: float) -> np.ndarray:
    """``n + 1`` equally spaced nodes from 0 to the route's length, spacing at most ``ds``."""
    n = max(1, math.ceil(route.length / ds - SAMPLE_MATCH_RTOL))
    return np.linspace(0.0, route.length, n + 1)
