"""One transition from Python, its results as arrays by name (:func:`transition`)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from numpy.typing import ArrayLike

from tyrewear_gym.physics.constants import MM3_PER_M3
from tyrewear_gym.vehicle import N_WHEELS, VehicleParams

from .records import DEFAULT_FRICTION_SAFETY, N_FIELDS, Status, WheelStep
from .slip import static_friction
from .stages import transition_kernel


@dataclasses.dataclass(frozen=True)
class Transition:
    """One transition priced by :func:`transition`: its status and duration and, per wheel
    (arrays in the vehicle's wheel order), the fields of :data:`WheelStep`.

    status: :class:`Status`. time_s: duration, s. wear_mm3: per wheel, mm^3.
    temperature_K, carcass_temperature_K: the tread's and the carcass' after the step, K.
    fx, fy, fz: forces, N. f_roll: rolling resistance, N. sigma_x, sigma_y: theoretical slip.
    p_slide_W, p_friction_W, p_roll_W: sliding-region, whole-contact frictional and hysteresis
    power, W.
    """

    status: Status
    time_s: float
    wear_mm3: np.ndarray
    temperature_K: np.ndarray
    carcass_temperature_K: np.ndarray
    fx: np.ndarray
    fy: np.ndarray
    fz: np.ndarray
    f_roll: np.ndarray
    sigma_x: np.ndarray
    sigma_y: np.ndarray
    p_slide_W: np.ndarray
    p_friction_W: np.ndarray
    p_roll_W: np.ndarray

    @classmethod
    def from_rows(cls, status: int, dt: float, rows: np.ndarray) -> Transition:
        """From a kernel's ``(N_FIELDS, 4)`` output, field by field of :data:`WheelStep`."""
        named = dict(zip(WheelStep._fields, rows.copy()))
        named["wear"] = named["wear"] * MM3_PER_M3
        return cls(Status(status), float(dt),
                   *(named[field] for field in WheelStep._fields))


def transition(v1: float, v2: float, ds: float, curvature: float = 0.0, surface: float = 1.0,
               temperatures: ArrayLike | None = None, *, grade: float = 0.0,
               carcass_temperatures: ArrayLike | None = None, t_air: float = 295.0,
               vehicle: VehicleParams = VehicleParams(),
               friction_safety: float = DEFAULT_FRICTION_SAFETY) -> Transition:
    """Price one move ``v1 -> v2`` (m/s) over ``ds`` m (see :func:`transition_kernel`).

    ``temperatures``, ``carcass_temperatures``: the tyres' tread and carcass temperatures at the
    start, K (default the tyres' cold-inflation temperature; the carcass defaults to the
    tread's). ``grade``: the road's rise over run.
    """
    if not ds > 0:
        raise ValueError(f"ds={ds!r}: expected a distance > 0 m")
    if not math.isfinite(grade):
        raise ValueError(f"grade={grade!r}: expected a finite rise over run")

    def per_wheel(t: ArrayLike | None) -> np.ndarray:
        value = vehicle.tyre.t_cold if t is None else t
        return np.broadcast_to(np.asarray(value, dtype=np.float64), (N_WHEELS,)).copy()

    temps = per_wheel(temperatures)
    carcass = temps.copy() if carcass_temperatures is None else per_wheel(carcass_temperatures)
    out = np.full((N_FIELDS, N_WHEELS), np.nan)
    tc = vehicle.tyre.consts()
    status, dt = transition_kernel(float(v1), float(v2), float(ds), float(curvature),
                                   float(grade), float(surface),
                                   static_friction(float(surface), tc), temps, carcass,
                                   float(t_air), vehicle.mass, float(friction_safety), True,
                                   vehicle.consts(), tc, out)
    return Transition.from_rows(status, dt, out)
