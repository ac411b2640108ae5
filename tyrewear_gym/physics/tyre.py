"""One tyre advanced in time: slip, friction, brush forces, heat, pressure and wear together.

The order within a step is the thesis' (MODEL.md section 8, thesis Figure 6.1.1): friction from
the current pressure, brush forces, sliding work and wear, then temperature, then pressure. The
compiled :func:`tyre_step_kernel` is what the vehicle's step inlines; :func:`step_tyre` is the
same kernel over arrays of any shape.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from numpy.typing import ArrayLike

from .._jit import kernel
from ._arrays import broadcast_inputs, require_positive, shaped
from .brush import brush_kernel
from .friction import friction_kernel
from .params import TyreParams
from .pressure import gauge_pressure, gauge_pressure_kernel
from .slip import slip_speed_kernel, theoretical_slip_velocity_kernel
from .thermal import rolling_resistance_kernel, temperature_kernel
from .wear import archard_kernel, tread_depth_kernel

#: Number of values :func:`tyre_step_kernel` returns.
N_STEP_OUTPUTS = 13


@kernel
def tyre_force_kernel(vx: float, vy: float, vc: float, fz: float, pressure: float,
                      surface: float, c):
    """Tyre forces from the wheel's velocities: slip, friction, brush (MODEL.md sections 1-3).

    Returns ``(fx, fy, mu_k, psi, fz_slide, slip_speed)``: N, N, -, -, N, m/s.
    """
    sigma_x, sigma_y = theoretical_slip_velocity_kernel(vx, vy, vc)
    vs = slip_speed_kernel(vx, vy, vc)
    mu_s, mu_k = friction_kernel(pressure, vs, surface, c)
    fx, fy, _, _, _, _, fz_sl, psi = brush_kernel(
        sigma_x, sigma_y, fz, mu_s, mu_k, c.a0, c.fz0, c.cx, c.cy
    )
    return fx, fy, mu_k, psi, fz_sl, vs


@kernel
def tyre_step_kernel(temperature: float, wear_volume: float, sliding_work: float, vx: float,
                     vy: float, vc: float, fz: float, t_air: float, surface: float, dt: float, c):
    """Advance one tyre by ``dt`` seconds.

    Args:
        temperature, wear_volume, sliding_work: the state, K, m^3, J.
        vx, vy: wheel-centre velocity in the wheel frame, m/s; vc: circumferential speed, m/s.
        fz: normal load, N. t_air: air temperature, K. surface: road friction factor.
        c: :class:`~tyrewear_gym.physics.params.TyreConsts`.

    Returns ``(temperature, pressure, wear_volume, sliding_work, fx, fy, f_roll, mu_k, psi,
    p_slide, p_roll, fz_slide, slip_speed)`` after the step: K, Pa gauge, m^3, J, N, N, N, -,
    -, W, W, N, m/s. Forces and powers are those over the step, at the state it began with.
    """
    pressure = gauge_pressure_kernel(temperature, c.p_cold, c.t_cold)
    fx, fy, mu_k, psi, fz_sl, vs = tyre_force_kernel(vx, vy, vc, fz, pressure, surface, c)
    p_slide = mu_k * fz_sl * vs  # thesis 5-4: |F_slide| Vs, |F_slide| = mu_k Fz_slide
    f_roll = rolling_resistance_kernel(vx, fz, c.rr_coeff, c.rr_speed_ref)
    p_roll = f_roll * abs(vx)  # thesis 5-3
    work = p_slide * dt
    new_temperature = temperature_kernel(temperature, p_roll + p_slide, t_air, vx, dt, c)
    return (
        new_temperature,
        gauge_pressure_kernel(new_temperature, c.p_cold, c.t_cold),
        wear_volume + archard_kernel(work, c.archard_k, c.hardness),
        sliding_work + work,
        fx, fy, f_roll, mu_k, psi, p_slide, p_roll, fz_sl, vs,
    )


@kernel
def _tyre_step_loop(temp, wear, work, vx, vy, vc, fz, t_air, surface, dt, c, out):
    for i in range(temp.size):
        r = tyre_step_kernel(temp[i], wear[i], work[i], vx[i], vy[i], vc[i], fz[i], t_air[i],
                             surface[i], dt[i], c)
        for j in range(N_STEP_OUTPUTS):
            out[j, i] = r[j]
        out[N_STEP_OUTPUTS, i] = tread_depth_kernel(r[2], c)


@dataclasses.dataclass(frozen=True)
class TyreState:
    """State of one or many tyres; every field an array of the same shape (or a scalar).

    temperature: lumped tyre temperature, K. pressure: gauge inflation pressure, Pa.
    wear_volume: cumulative worn volume, m^3. sliding_work: cumulative sliding-friction work, J.
    tread_depth: tread depth left, m.
    """

    temperature: np.ndarray
    pressure: np.ndarray
    wear_volume: np.ndarray
    sliding_work: np.ndarray
    tread_depth: np.ndarray

    @classmethod
    def new(cls, shape: tuple[int, ...] = (), temperature: ArrayLike | None = None,
            params: TyreParams | None = None) -> TyreState:
        """New tyres at ``temperature`` (default: the cold-inflation temperature ``t_cold``)."""
        p = params if params is not None else TyreParams()
        t = np.broadcast_to(np.asarray(p.t_cold if temperature is None else temperature,
                                       dtype=np.float64), shape).copy()
        zeros = np.zeros(shape)
        return cls(
            temperature=t if shape else t[()],
            pressure=gauge_pressure(t, p),
            wear_volume=zeros if shape else zeros[()],
            sliding_work=zeros.copy() if shape else zeros[()],
            tread_depth=np.full(shape, p.tread_new) if shape else np.float64(p.tread_new),
        )


@dataclasses.dataclass(frozen=True)
class TyreStepOutputs:
    """What a tyre produced over one step, each with the broadcast shape of the inputs.

    fx, fy: tyre forces in the wheel frame, N. f_roll: rolling-resistance force magnitude, N.
    mu_k: sliding friction. psi: brush model's normalised slip. p_slide, p_roll: sliding and
    hysteresis power, W. fz_slide: load carried by the sliding region, N. slip_speed: m/s.
    """

    fx: np.ndarray
    fy: np.ndarray
    f_roll: np.ndarray
    mu_k: np.ndarray
    psi: np.ndarray
    p_slide: np.ndarray
    p_roll: np.ndarray
    fz_slide: np.ndarray
    slip_speed: np.ndarray


def step_tyre(state: TyreState, vx: ArrayLike, vy: ArrayLike, vc: ArrayLike, fz: ArrayLike,
              t_air: ArrayLike, dt: ArrayLike, params: TyreParams = TyreParams(),
              surface: ArrayLike = 1.0) -> tuple[TyreState, TyreStepOutputs]:
    """Advance tyres by ``dt`` seconds from their kinematics and load.

    Args:
        state: the tyres now.
        vx, vy: wheel-centre velocity in the wheel frame (forward, left), m/s.
        vc: circumferential speed ``omega * Re``, m/s. Use :func:`kinematics_from_slip` to
            drive the tyre at a given slip ratio and slip angle instead.
        fz: normal load, N (<= 0: off the ground, no force, no wear).
        t_air: air temperature, K (> 0). dt: time step, s (> 0).
        params: the tyre. surface: road friction factor (> 0; dry 1.0).
    """
    shape, flat = broadcast_inputs(
        temperature=state.temperature, wear_volume=state.wear_volume,
        sliding_work=state.sliding_work, vx=vx, vy=vy, vc=vc, fz=fz, t_air=t_air,
        surface=surface, dt=dt,
    )
    for name, arr in zip(("temperature", "t_air", "surface", "dt"), flat[0:1] + flat[7:]):
        require_positive(name, arr)
    out = np.empty((N_STEP_OUTPUTS + 1, flat[0].size))
    _tyre_step_loop(*flat, params.consts(), out)
    rows = [shaped(shape, row) for row in out]
    new_state = TyreState(rows[0], rows[1], rows[2], rows[3], rows[N_STEP_OUTPUTS])
    return new_state, TyreStepOutputs(*rows[4:N_STEP_OUTPUTS])


def kinematics_from_slip(vx: ArrayLike, kappa: ArrayLike,
                         alpha: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Wheel velocities ``(vy, vc)``, m/s, that give slip ratio ``kappa`` and slip angle ``alpha``
    (rad) at forward speed ``vx`` > 0: ``vc = vx (1 + kappa)``, ``vy = -vx tan(alpha)``."""
    shape, (x, k, a) = broadcast_inputs(vx=vx, kappa=kappa, alpha=alpha)
    require_positive("vx", x)
    return shaped(shape, -x * np.tan(a)), shaped(shape, x * (1.0 + k))
