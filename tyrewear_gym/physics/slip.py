"""Wheel slip (MODEL.md section 1; ISO 8855 and Pacejka signs).

Inputs are the wheel-centre velocity in the wheel frame (``vx`` along the wheel heading, ``vy``
to the left) and the circumferential speed ``vc = omega * Re``. Every quantity stays finite for
every sign of ``vx`` and ``vc``: a locked wheel (``vc = 0``) gives a large theoretical slip, so
the brush model sees full sliding against the slip velocity, and slip speed is always taken from
velocities, never from a clipped ``vc``.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from .._jit import kernel
from ._arrays import broadcast_inputs, shaped
from .constants import SLIP_EPS, V_EPS


@kernel
def slip_ratio_kernel(vx: float, vc: float) -> float:
    """Practical slip ratio ``kappa = (vc - vx) / max(|vx|, v_eps)``: > 0 driving, -1 locked."""
    return (vc - vx) / max(abs(vx), V_EPS)


@kernel
def slip_angle_kernel(vx: float, vy: float) -> float:
    """Slip angle ``alpha = atan(-vy / max(|vx|, v_eps))``, rad; > 0 gives a leftward force."""
    return math.atan(-vy / max(abs(vx), V_EPS))


@kernel
def theoretical_slip_velocity_kernel(vx: float, vy: float, vc: float) -> tuple[float, float]:
    """Theoretical slip ``sigma = (vc - vx, -vy) / max(|vc|, v_eps)`` (Pacejka 2012, sec. 3.2)."""
    inv_d = 1.0 / max(abs(vc), V_EPS)
    return (vc - vx) * inv_d, -vy * inv_d


@kernel
def theoretical_slip_kernel(kappa: float, alpha: float) -> tuple[float, float]:
    """Theoretical slip from slip ratio and slip angle: ``(kappa, tan alpha) / |1 + kappa|``."""
    d = max(abs(1.0 + kappa), SLIP_EPS)
    return kappa / d, math.tan(alpha) / d


@kernel
def slip_speed_kernel(vx: float, vy: float, vc: float) -> float:
    """Speed of the tread relative to the road, m/s: ``Vs = sqrt((vx - vc)^2 + vy^2)``."""
    dx = vx - vc
    return math.sqrt(dx * dx + vy * vy)


@kernel
def _theoretical_slip_loop(kappa, alpha, sx, sy):
    for i in range(kappa.size):
        sx[i], sy[i] = theoretical_slip_kernel(kappa[i], alpha[i])


@kernel
def _wheel_slip_loop(vx, vy, vc, kappa, alpha, sx, sy, vs):
    for i in range(vx.size):
        kappa[i] = slip_ratio_kernel(vx[i], vc[i])
        alpha[i] = slip_angle_kernel(vx[i], vy[i])
        sx[i], sy[i] = theoretical_slip_velocity_kernel(vx[i], vy[i], vc[i])
        vs[i] = slip_speed_kernel(vx[i], vy[i], vc[i])


def theoretical_slip(kappa: ArrayLike, alpha: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Theoretical slip ``(sigma_x, sigma_y)`` from slip ratio and slip angle (rad).

    ``sigma_x = kappa / |1 + kappa|`` and ``sigma_y = tan(alpha) / |1 + kappa|`` (MODEL.md
    section 1); inputs broadcast, the outputs have their shape. ``|alpha|`` must be below pi/2.
    """
    shape, (k, a) = broadcast_inputs(kappa=kappa, alpha=alpha)
    if a.size and np.abs(a).max() >= np.pi / 2:
        raise ValueError(f"alpha must lie in (-pi/2, pi/2), got {a[np.abs(a) >= np.pi / 2][0]!r}")
    sx, sy = np.empty_like(k), np.empty_like(k)
    _theoretical_slip_loop(k, a, sx, sy)
    return shaped(shape, sx), shaped(shape, sy)


def wheel_slip(vx: ArrayLike, vy: ArrayLike, vc: ArrayLike) -> dict[str, np.ndarray]:
    """All slip quantities of a wheel from its velocities, m/s.

    Returns ``kappa`` (slip ratio), ``alpha`` (slip angle, rad), ``sigma_x``, ``sigma_y``
    (theoretical slip) and ``slip_speed`` (m/s), each with the broadcast shape of the inputs.
    """
    shape, (x, y, c) = broadcast_inputs(vx=vx, vy=vy, vc=vc)
    outs = [np.empty_like(x) for _ in range(5)]
    _wheel_slip_loop(x, y, c, *outs)
    names = ("kappa", "alpha", "sigma_x", "sigma_y", "slip_speed")
    return {n: shaped(shape, o) for n, o in zip(names, outs)}
