"""Batched vehicle state: arrays with a leading ``n`` (cars) axis; per-wheel arrays are (n, 4)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from ..physics import gauge_pressure
from .params import N_WHEELS, VehicleParams


class VehicleState(NamedTuple):
    """State of ``n`` cars. Body quantities in the car's frame (x forward, y left).

    x, y: position of the centre of gravity in the world, m. yaw: heading, rad (0 along world x,
    counter-clockwise positive). vx, vy: body velocity, m/s. yaw_rate: rad/s. steer: road-wheel
    angle of the front wheels, rad. ax, ay: body acceleration as felt by the suspension (the
    lagged value that sets load transfer), m/s^2. omega: wheel spin, rad/s, (n, 4).
    temperature: tyre temperature, K. pressure: gauge tyre pressure, Pa. wear: cumulative worn
    volume, m^3. sliding_work: cumulative sliding-friction work, J (all (n, 4)). drive_energy:
    cumulative positive work of the drive torque at the wheels, J, (n,).
    """

    x: np.ndarray
    y: np.ndarray
    yaw: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    yaw_rate: np.ndarray
    steer: np.ndarray
    ax: np.ndarray
    ay: np.ndarray
    omega: np.ndarray
    temperature: np.ndarray
    pressure: np.ndarray
    wear: np.ndarray
    sliding_work: np.ndarray
    drive_energy: np.ndarray

    @property
    def n(self) -> int:
        """Number of cars."""
        return self.x.shape[0]

    def copy(self) -> VehicleState:
        """A deep copy (the compiled step updates states in place)."""
        return VehicleState(*(a.copy() for a in self))

    def select(self, index: ArrayLike) -> VehicleState:
        """The cars at ``index`` (a copy)."""
        return VehicleState(*(a[index].copy() for a in self))


class VehicleOutputs(NamedTuple):
    """What the tyres did in the last substep of a step, (n, 4) each, wheel frame.

    fx, fy: tyre forces, N. fz: normal loads, N. kappa: slip ratio. alpha: slip angle, rad.
    p_slide: sliding-friction power, W. drive_torque, brake_torque: applied torques, N m.
    """

    fx: np.ndarray
    fy: np.ndarray
    fz: np.ndarray
    kappa: np.ndarray
    alpha: np.ndarray
    p_slide: np.ndarray
    drive_torque: np.ndarray
    brake_torque: np.ndarray

    @classmethod
    def empty(cls, n: int) -> VehicleOutputs:
        return cls(*(np.zeros((n, N_WHEELS)) for _ in cls._fields))


def initial_state(n: int, params: VehicleParams, speed: ArrayLike = 0.0, x: ArrayLike = 0.0,
                  y: ArrayLike = 0.0, yaw: ArrayLike = 0.0,
                  tyre_temperature: ArrayLike | None = None) -> VehicleState:
    """``n`` cars at rest or rolling straight at ``speed`` (m/s), wheels rolling freely.

    ``tyre_temperature`` (K, per car or per car and wheel) defaults to the tyres' cold-inflation
    temperature ``t_cold``; the pressure follows from it.
    """
    if n < 1:
        raise ValueError(f"n={n!r}: expected at least one car")

    def per_car(value: ArrayLike) -> np.ndarray:
        return np.broadcast_to(np.asarray(value, dtype=np.float64), (n,)).copy()

    v = per_car(speed)
    t_tyre = params.tyre.t_cold if tyre_temperature is None else tyre_temperature
    temperature = np.broadcast_to(np.asarray(t_tyre, dtype=np.float64).reshape(
        (-1, 1) if np.ndim(t_tyre) == 1 else np.shape(t_tyre)), (n, N_WHEELS)).copy()
    zeros4 = np.zeros((n, N_WHEELS))
    return VehicleState(
        x=per_car(x), y=per_car(y), yaw=per_car(yaw), vx=v, vy=np.zeros(n),
        yaw_rate=np.zeros(n), steer=np.zeros(n), ax=np.zeros(n), ay=np.zeros(n),
        omega=np.repeat((v / params.rolling_radius)[:, None], N_WHEELS, axis=1),
        temperature=temperature, pressure=np.asarray(gauge_pressure(temperature, params.tyre)),
        wear=zeros4, sliding_work=zeros4.copy(), drive_energy=np.zeros(n),
    )
