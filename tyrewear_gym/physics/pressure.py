"""Inflation pressure from temperature (MODEL.md section 6; thesis 5.2 and 6-38).

Ideal gas at constant volume and amount: the *absolute* pressure is proportional to the absolute
temperature, ``P_abs = P_abs_cold T / T_cold``. Gauge pressure (what a tyre gauge shows, and
what Savkoor's law takes) is ``P_abs - P_atm``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .._jit import kernel
from ._arrays import broadcast_inputs, require_positive, shaped
from .constants import P_ATM
from .params import TyreParams


@kernel
def gauge_pressure_kernel(temperature: float, p_cold: float, t_cold: float) -> float:
    """Gauge pressure, Pa, at ``temperature`` (K) of a tyre set to ``p_cold`` gauge (Pa) at
    ``t_cold`` (K)."""
    return (p_cold + P_ATM) * temperature / t_cold - P_ATM


def gauge_pressure(temperature: ArrayLike, params: TyreParams = TyreParams()) -> np.ndarray:
    """Gauge inflation pressure, Pa, at a tyre temperature in K (MODEL.md section 6)."""
    shape, (t,) = broadcast_inputs(temperature=temperature)
    require_positive("temperature", t)
    # The kernel is plain arithmetic, so numba compiles it for the whole array at once.
    return shaped(shape, gauge_pressure_kernel(t, params.p_cold, params.t_cold))
