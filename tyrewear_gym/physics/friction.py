"""Tyre-road friction (MODEL.md section 3; thesis 4.3, 4-9 and 6-39, Table 6.2).

Savkoor's law ``mu(P, v) = (P_ref / P)^k mu0 / (1 + a_mu |v|)`` gives the *sliding* friction
from the gauge inflation pressure ``P`` and the sliding speed ``v``. The static (adhesion-limit)
friction is the same law at the reference state, ``mu_s = mu0``, independent of pressure. A road
surface factor (dry 1.0) scales both. Coulomb and Stribeck laws are the thesis' alternatives.

Below :data:`SAVKOOR_MIN_PRESSURE_RATIO` of ``P_ref`` (a flat tyre; at zero or negative gauge
pressure the law's logarithm has no value) the compiled law holds the friction it has there,
``10^k mu0 / (1 + a_mu |v|)``, so a simulated tyre that cools that far stays finite. The
environments refuse configurations that could get there (``EnvConfig``); the public functions
here refuse pressures <= 0.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from .._jit import kernel
from ._arrays import broadcast_inputs, require_positive, shaped
from .params import FrictionLaw, TyreParams

_SAVKOOR = int(FrictionLaw.SAVKOOR)
_COULOMB = int(FrictionLaw.COULOMB)

#: Lowest gauge pressure Savkoor's law is evaluated at, as a fraction of ``P_ref``, -: a tyre
#: at a tenth of its reference pressure is flat, far outside the thesis' measured range, and
#: the law is held there (friction ``10^k = 1.20`` times the reference's at k = 0.08).
SAVKOOR_MIN_PRESSURE_RATIO: float = 0.1


@kernel
def savkoor_pressure_factor_kernel(pressure: float, k: float, p_ref: float) -> float:
    """The pressure's factor in Savkoor's law (thesis 4-9), ``(P_ref / P)^k``, with ``P`` no
    lower than :data:`SAVKOOR_MIN_PRESSURE_RATIO` ``P_ref`` (finite for every P)."""
    p = max(pressure, SAVKOOR_MIN_PRESSURE_RATIO * p_ref)
    # exp(k log x) is x**k at a third of the cost of a general power.
    return math.exp(k * math.log(p_ref / p))


@kernel
def savkoor_speed_law_kernel(pressure_factor: float, slip_speed: float, mu0: float,
                             a_mu: float) -> float:
    """Savkoor's sliding friction from its pressure factor (thesis 4-9):
    ``factor mu0 / (1 + a_mu |v|)``."""
    return pressure_factor * mu0 / (1.0 + a_mu * abs(slip_speed))


@kernel
def savkoor_kernel(pressure: float, slip_speed: float, mu0: float, k: float, a_mu: float,
                   p_ref: float) -> float:
    """Savkoor's sliding friction (thesis 4-9): ``(P_ref / P)^k mu0 / (1 + a_mu |v|)``, with
    ``P`` no lower than :data:`SAVKOOR_MIN_PRESSURE_RATIO` ``P_ref`` (finite for every P)."""
    return savkoor_speed_law_kernel(savkoor_pressure_factor_kernel(pressure, k, p_ref),
                                    slip_speed, mu0, a_mu)


@kernel
def stribeck_kernel(slip_speed: float, mu_s: float, mu_c: float, v_s: float) -> float:
    """Stribeck friction (thesis 4.3.2): ``mu_c + (mu_s - mu_c) exp(-(v / v_s)^2)``."""
    return mu_c + (mu_s - mu_c) * math.exp(-((slip_speed / v_s) ** 2))


@kernel
def pressure_factor_kernel(pressure: float, c) -> float:
    """The factor the gauge pressure ``pressure`` (Pa) gives the sliding friction under the law
    ``c.friction_law``: Savkoor's ``(P_ref / P)^k``; 1 under the laws that do not see it."""
    if int(c.friction_law) == _SAVKOOR:
        return savkoor_pressure_factor_kernel(pressure, c.k, c.p_ref)
    return 1.0


@kernel
def friction_law_kernel(law: int, pressure_factor: float, slip_speed: float, surface: float,
                        c) -> tuple[float, float]:
    """Static and sliding friction ``(mu_s, mu_k)`` under the law ``law``
    (:class:`~tyrewear_gym.physics.params.FrictionLaw`'s value), with the pressure's factor
    given: a caller that passes the law as a constant compiles a loop free of its branch (the
    vehicle's wheel loop; docs/PERFORMANCE.md)."""
    if law == _SAVKOOR:
        mu_k = savkoor_speed_law_kernel(pressure_factor, slip_speed, c.mu0, c.a_mu)
    elif law == _COULOMB:
        mu_k = c.mu0
    else:
        mu_k = stribeck_kernel(slip_speed, c.mu0, c.stribeck_mu_c, c.stribeck_speed)
    return surface * c.mu0, surface * mu_k


@kernel
def friction_held_kernel(pressure_factor: float, slip_speed: float, surface: float,
                         c) -> tuple[float, float]:
    """Static and sliding friction ``(mu_s, mu_k)`` under the law ``c.friction_law``, with the
    pressure's factor given (:func:`pressure_factor_kernel`): the vehicle's step holds it over
    a control step (docs/MODEL.md section 10.1)."""
    return friction_law_kernel(int(c.friction_law), pressure_factor, slip_speed, surface, c)


@kernel
def friction_kernel(pressure: float, slip_speed: float, surface: float, c) -> tuple[float, float]:
    """Static and sliding friction ``(mu_s, mu_k)`` under the law ``c.friction_law``, at the
    gauge pressure ``pressure``, Pa."""
    return friction_held_kernel(pressure_factor_kernel(pressure, c), slip_speed, surface, c)


@kernel
def _savkoor_loop(p, v, mu0, k, a_mu, p_ref, out):
    for i in range(p.size):
        out[i] = savkoor_kernel(p[i], v[i], mu0, k, a_mu, p_ref)


@kernel
def _friction_loop(p, v, surface, c, mu_s, mu_k):
    for i in range(p.size):
        mu_s[i], mu_k[i] = friction_kernel(p[i], v[i], surface[i], c)


def savkoor_mu(pressure: ArrayLike, slip_speed: ArrayLike,
               params: TyreParams = TyreParams()) -> np.ndarray:
    """Savkoor's sliding friction coefficient (thesis 4-9, Table 6.2).

    Args:
        pressure: gauge inflation pressure, Pa (> 0).
        slip_speed: sliding speed of the tread on the road, m/s.
        params: the tyre, for ``mu0``, ``k``, ``a_mu`` and ``p_ref``.
    """
    shape, (p, v) = broadcast_inputs(pressure=pressure, slip_speed=slip_speed)
    require_positive("pressure", p)
    out = np.empty_like(p)
    _savkoor_loop(p, v, params.mu0, params.k, params.a_mu, params.p_ref, out)
    return shaped(shape, out)


def friction_coefficients(pressure: ArrayLike, slip_speed: ArrayLike, surface: ArrayLike = 1.0,
                          params: TyreParams = TyreParams()) -> tuple[np.ndarray, np.ndarray]:
    """Static and sliding friction ``(mu_s, mu_k)`` under ``params.friction_law``.

    ``surface`` is the road's friction factor (dry 1.0; wet, snow, ice lower), > 0.
    """
    shape, (p, v, s) = broadcast_inputs(pressure=pressure, slip_speed=slip_speed, surface=surface)
    require_positive("pressure", p)
    require_positive("surface", s)
    mu_s, mu_k = np.empty_like(p), np.empty_like(p)
    _friction_loop(p, v, s, params.consts(), mu_s, mu_k)
    return shaped(shape, mu_s), shaped(shape, mu_k)
