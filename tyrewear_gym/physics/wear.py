"""Wear laws and tread geometry (docs/MODEL.md section 7; thesis 4-1, 4-2, 6-33, 7-5).

Two laws (:class:`~tyrewear_gym.physics.params.WearLaw`): Archard (1953, thesis 4-2), the worn
volume proportional to the sliding-region friction work, ``dQ = K dW / H``; and the
frictional-energy law (Schallamach and Turner 1960; Grosch and Schallamach 1965), the worn
volume proportional to the frictional energy of the whole contact, ``dQ = gamma dE``.
Tread depth follows from the worn volume by inverting the Dunlop reference's
annulus, ``Q = a_c pi W (R_new^2 - R^2)``, so a tyre worn by ``reference_wear_volume`` has exactly
``tread_min`` left.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from .._jit import kernel
from ._arrays import broadcast_inputs, require_positive, shaped
from .params import TyreParams


@kernel
def archard_kernel(sliding_work: float, archard_k: float, hardness: float) -> float:
    """Worn volume, m^3, from sliding-friction work in J: ``Q = K W / H`` (thesis 4-2)."""
    return archard_k * sliding_work / hardness


@kernel
def frictional_energy_wear_kernel(energy: float, abradability: float) -> float:
    """Worn volume, m^3, from frictional energy in J: ``Q = gamma E`` (docs/MODEL.md 7.2)."""
    return abradability * energy


@kernel
def tread_depth_kernel(wear_volume: float, c) -> float:
    """Tread depth left, m, after ``wear_volume`` m^3 is worn off (negative past the carcass
    line is allowed: the tyre is then simply far beyond ``tread_min``)."""
    r_sq = c.r_new * c.r_new - wear_volume / (c.land_ratio * math.pi * c.width)
    return c.tread_new - (c.r_new - math.sqrt(max(r_sq, 0.0)))


@kernel
def volume_to_limit_kernel(tread_depth_m: float, c) -> float:
    """Tread volume left above ``tread_min``, m^3, at a tread depth of ``tread_depth_m``: the
    annulus ``a_c pi W (R^2 - R_worn^2)`` between the current and the worn radius (the inverse
    of :func:`tread_depth_kernel`); 0 at or below the limit."""
    radius = c.r_new - (c.tread_new - tread_depth_m)
    r_worn = c.r_new - (c.tread_new - c.tread_min)
    if radius <= r_worn:
        return 0.0
    return c.land_ratio * math.pi * c.width * (radius * radius - r_worn * r_worn)


@kernel
def projected_life_kernel(tread_depth_m: float, wear_rate: float, c) -> float:
    """Distance left until ``tread_min``, m, at ``wear_rate`` m^3/m (> 0): the volume left
    above the limit (:func:`volume_to_limit_kernel`) over the rate, so a new tyre at Dunlop's
    rate lasts exactly ``reference_life``."""
    return volume_to_limit_kernel(tread_depth_m, c) / wear_rate


@kernel
def _projected_life_loop(d, r, c, out):
    for i in range(d.size):
        out[i] = projected_life_kernel(d[i], r[i], c)


@kernel
def _tread_depth_loop(q, c, out):
    for i in range(q.size):
        out[i] = tread_depth_kernel(q[i], c)


def archard_wear(sliding_work: ArrayLike, params: TyreParams = TyreParams()) -> np.ndarray:
    """Archard wear volume, m^3, of ``sliding_work`` J of sliding friction (thesis 4-2)."""
    shape, (w,) = broadcast_inputs(sliding_work=sliding_work)
    if w.size and w.min() < 0:
        raise ValueError(f"sliding_work must be >= 0, got {w[w < 0][0]!r}")
    return shaped(shape, archard_kernel(w, params.archard_k, params.hardness))


def frictional_energy_wear(energy: ArrayLike, params: TyreParams = TyreParams()) -> np.ndarray:
    """Worn volume, m^3, of ``energy`` J of frictional energy (docs/MODEL.md section 7.2)."""
    shape, (e,) = broadcast_inputs(energy=energy)
    if e.size and e.min() < 0:
        raise ValueError(f"energy must be >= 0, got {e[e < 0][0]!r}")
    return shaped(shape, frictional_energy_wear_kernel(e, params.abradability))


def tread_depth(wear_volume: ArrayLike, params: TyreParams = TyreParams()) -> np.ndarray:
    """Tread depth left, m, after ``wear_volume`` m^3 of wear (MODEL.md section 7)."""
    shape, (q,) = broadcast_inputs(wear_volume=wear_volume)
    if q.size and q.min() < 0:
        raise ValueError(f"wear_volume must be >= 0, got {q[q < 0][0]!r}")
    out = np.empty_like(q)
    _tread_depth_loop(q, params.consts(), out)
    return shaped(shape, out)


def projected_life(tread_depth_m: ArrayLike, wear_rate: ArrayLike,
                   params: TyreParams = TyreParams()) -> np.ndarray:
    """Distance left until ``tread_min``, m, at a wear rate in m^3 per m driven (> 0)."""
    shape, (d, r) = broadcast_inputs(tread_depth=tread_depth_m, wear_rate=wear_rate)
    require_positive("wear_rate", r)
    out = np.empty_like(d)
    _projected_life_loop(d, r, params.consts(), out)
    return shaped(shape, out)
