"""Brush tyre model with a parabolic pressure distribution and combined slip.

MODEL.md section 2; thesis 6.2 after Svendenius (2007, ch. 4) and Pacejka (2012, ch. 3). With
slip stiffnesses ``Cx = 2 cx a^2`` and ``Cy = 2 cy a^2`` and the normalised slip

    psi = sqrt((Cx sigma_x)^2 + (Cy sigma_y)^2) / (3 mu_s Fz),

the adhesion region carries ``F_adh = C sigma (1 - psi)^2`` and the sliding region, which holds
the normal load ``Fz_slide = Fz psi^2 (3 - 2 psi)``, carries ``mu_k Fz_slide`` against the slip
velocity (thesis 6-24). For ``psi >= 1`` the whole patch slides. The contact half-length grows
with load, ``a = a0 sqrt(Fz / Fz0)``, so ``psi`` does not depend on load and wear is proportional
to it, as the thesis finds.
"""

from __future__ import annotations

import collections
import dataclasses
import math

import numpy as np
from numpy.typing import ArrayLike

from .._jit import kernel
from ._arrays import broadcast_inputs, shaped
from .params import TyreParams


@kernel
def contact_half_length_kernel(fz: float, a0: float, fz0: float) -> float:
    """Contact half-length, m: ``a = a0 sqrt(Fz / Fz0)`` (MODEL.md section 2), 0 off the ground."""
    return a0 * math.sqrt(max(fz, 0.0) / fz0)


#: What :func:`brush_kernel` gives, the fields of :class:`BrushForces`: ``fx``, ``fy`` (totals),
#: ``fx_adh``, ``fy_adh`` (adhesion parts), ``fx_slide``, ``fy_slide`` (sliding parts), ``fz_slide``
#: (the sliding region's normal load), N, and ``psi`` (the normalised slip), -.
BrushResult = collections.namedtuple(  # noqa: PYI024 - numba types namedtuples natively
    "BrushResult", ["fx", "fy", "fx_adh", "fy_adh", "fx_slide", "fy_slide", "fz_slide", "psi"])


@kernel
def brush_kernel(sigma_x: float, sigma_y: float, fz: float, mu_s: float, mu_k: float,
                 a0: float, fz0: float, cx: float, cy: float) -> BrushResult:
    """Brush-model forces for one tyre (see :data:`BrushResult`); all zero for ``fz <= 0``.

    Every quantity is computed and the cases pick among them (selects, not branches): a loop
    over a car's four wheels then runs in SIMD lanes (docs/PERFORMANCE.md), and each value is
    the one a branch would give, bit for bit.
    """
    # Slip stiffnesses C = 2 c a^2 with a^2 = a0^2 Fz / Fz0 (the contact half-length's law).
    two_a_sq = 2.0 * a0 * a0 * (fz / fz0)
    tx = two_a_sq * cx * sigma_x
    ty = two_a_sq * cy * sigma_y
    # psi = |C sigma| / (3 mu_s Fz) with C = 2 c a0^2 Fz / Fz0: the load cancels, so psi is
    # exactly load independent and tx^2 cannot underflow to psi = 0 at a vanishing load.
    kx, ky = cx * sigma_x, cy * sigma_y
    psi = math.sqrt(kx * kx + ky * ky) * (2.0 * a0 * a0 / (3.0 * mu_s * fz0))
    stick = psi < 1.0
    adhesion = (1.0 - psi) * (1.0 - psi)
    fx_adh = tx * adhesion if stick else 0.0
    fy_adh = ty * adhesion if stick else 0.0
    fz_slide = fz * psi * psi * (3.0 - 2.0 * psi) if stick else fz
    # Along the slip velocity, beta = atan2(sigma_y, sigma_x) (thesis 6-24), written as the
    # unit vector sigma / |sigma|; with no slip there is no sliding region (fz_slide = 0).
    magnitude = math.sqrt(sigma_x * sigma_x + sigma_y * sigma_y)
    scale = mu_k * fz_slide / magnitude if magnitude > 0.0 else 0.0
    fx_slide = sigma_x * scale
    fy_slide = sigma_y * scale
    if fz <= 0.0:
        return BrushResult(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    return BrushResult(fx_adh + fx_slide, fy_adh + fy_slide, fx_adh, fy_adh, fx_slide, fy_slide,
                       fz_slide, psi)


@kernel
def _brush_loop(sx, sy, fz, mu_s, mu_k, a0, fz0, cx, cy, out):
    for i in range(sx.size):
        r = brush_kernel(sx[i], sy[i], fz[i], mu_s[i], mu_k[i], a0, fz0, cx, cy)
        # Rows in the order of BrushForces' fields.
        out[0, i], out[1, i], out[2, i], out[3, i] = r.fx, r.fy, r.fx_adh, r.fy_adh
        out[4, i], out[5, i], out[6, i], out[7, i] = r.fx_slide, r.fy_slide, r.fz_slide, r.psi


@dataclasses.dataclass(frozen=True)
class BrushForces:
    """Forces of the brush model, N, each with the broadcast shape of the inputs.

    ``fx``, ``fy`` are the totals; ``*_adh`` the adhesion parts; ``*_slide`` the sliding parts;
    ``fz_slide`` the normal load carried by the sliding region; ``psi`` the normalised slip.
    """

    fx: np.ndarray
    fy: np.ndarray
    fx_adh: np.ndarray
    fy_adh: np.ndarray
    fx_slide: np.ndarray
    fy_slide: np.ndarray
    fz_slide: np.ndarray
    psi: np.ndarray


def brush_forces(sigma_x: ArrayLike, sigma_y: ArrayLike, fz: ArrayLike, mu_s: ArrayLike,
                 mu_k: ArrayLike, params: TyreParams = TyreParams()) -> BrushForces:
    """Brush-model tyre forces (MODEL.md section 2).

    Args:
        sigma_x, sigma_y: theoretical slip (see :func:`~tyrewear_gym.physics.theoretical_slip`).
        fz: normal load, N; ``fz <= 0`` (wheel in the air) gives zero forces.
        mu_s: static friction, the adhesion limit (> 0).
        mu_k: sliding friction (> 0).
        params: the tyre, for ``a0``, ``fz0``, ``cx`` and ``cy``.
    """
    shape, flat = broadcast_inputs(sigma_x=sigma_x, sigma_y=sigma_y, fz=fz, mu_s=mu_s, mu_k=mu_k)
    for name, arr in zip(("mu_s", "mu_k"), flat[3:]):
        if arr.size and arr.min() <= 0:
            raise ValueError(f"{name} must be > 0, got {arr[arr <= 0][0]!r}")
    out = np.empty((len(BrushResult._fields), flat[0].size))
    _brush_loop(*flat, params.a0, params.fz0, params.cx, params.cy, out)
    return BrushForces(*(shaped(shape, row) for row in out))
