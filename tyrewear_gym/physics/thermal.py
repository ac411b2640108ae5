"""Rolling resistance and the lumped thermal model (MODEL.md sections 4 and 5).

One temperature per tyre (thesis 5.1): ``m c dT/dt = P_roll + P_slide - h A (T - T_air)``
(thesis 5-9, 6-34 to 6-37), with the hysteresis loss taken from rolling-resistance work
``P_roll = F_rr |vx|`` (thesis 5-3) and the sliding-friction power ``P_slide = |F_slide| Vs``
(thesis 5-4). Conduction and radiation are neglected (thesis 5.1.3).
"""

from __future__ import annotations

import math

from .._jit import kernel


@kernel
def rolling_resistance_kernel(vx: float, fz: float, rr_coeff: float, rr_speed_ref: float) -> float:
    """Rolling-resistance force magnitude, N: ``f_r(V) Fz`` with Wong's (2008, eq. 1.1)
    ``f_r = f_r0 (1 + |V| / V_ref)``; thesis 2-5 and Table 2.1. Zero off the ground."""
    return rr_coeff * (1.0 + abs(vx) / rr_speed_ref) * max(fz, 0.0)


@kernel
def temperature_kernel(temperature: float, heat_power: float, t_air: float, speed: float,
                       dt: float, c) -> float:
    """Tyre temperature after ``dt`` seconds, K.

    The balance ``m c dT/dt = P - h A (T - T_air)`` is linear in ``T``; for inputs held over the
    step its exact solution ``T_inf + (T - T_inf) exp(-dt / tau)``, ``T_inf = T_air + P / (h A)``,
    ``tau = m c / (h A)``, is stable for any ``dt``, where an explicit step is not.
    """
    h_area = (c.convection + c.convection_speed_coeff * abs(speed)) * c.cooling_area
    t_inf = t_air + heat_power / h_area
    return t_inf + (temperature - t_inf) * math.exp(-dt * h_area / (c.mass * c.heat_capacity))
