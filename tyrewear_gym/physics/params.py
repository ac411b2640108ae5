"""Tyre parameters: one frozen, validated dataclass holding every number of MODEL.md.

Defaults reproduce the thesis (T. Wang, *Analysis on Tyre Wear*, KTH 2017, Tables 6.1-6.5) for a
205/55 R16 passenger-car tyre, with the values the thesis text lost (rolling resistance, the
convective conductance, Archard's ``K``) calibrated as MODEL.md sections 4, 5 and 7 describe; see
:mod:`tyrewear_gym.studies.calibration` for the functions that produce them.
"""

from __future__ import annotations

import collections
import dataclasses
import math
from enum import IntEnum

from .constants import P_ATM, R_GAS


class FrictionLaw(IntEnum):
    """Sliding-friction law (thesis section 4.3).

    ``SAVKOOR`` (default) depends on inflation pressure and sliding speed (thesis 4-9);
    ``COULOMB`` is a constant coefficient; ``STRIBECK`` falls from a static to a Coulomb level
    with sliding speed (Armstrong-Helouvry, Dupont and Canudas de Wit, Automatica 30, 1994).
    """

    SAVKOOR = 0
    COULOMB = 1
    STRIBECK = 2


@dataclasses.dataclass(frozen=True)
class TyreParams:
    """Every parameter of the tyre model, SI units.

    Brush model (MODEL.md section 2, thesis Table 6.1 and 6.4)
        a0: contact half-length at the reference load ``fz0``, m (thesis Table 6.4: 0.03).
        fz0: reference normal load, N (1529 kg car, four equal wheels: 3750).
        cx, cy: bristle stiffness per unit length, N/m^2 (Table 6.1: 5e7). The contact
            half-length follows ``a = a0 sqrt(fz / fz0)``, so slip stiffness ``2 c a^2`` is
            proportional to load.
    Friction (MODEL.md section 3, thesis 4-9, Table 6.2)
        friction_law: which sliding law, :class:`FrictionLaw`.
        mu0: Savkoor's friction at zero sliding speed and reference pressure, also the static
            (adhesion-limit) coefficient of every law, - (1.2).
        k: Savkoor's pressure exponent, - (0.08).
        a_mu: Savkoor's speed coefficient, s/m (0.04).
        p_ref: Savkoor's reference gauge pressure, Pa (2.2476 bar, the thesis' steady pressure
            at 60 km/h).
        stribeck_mu_c: Coulomb (high-speed) level of the Stribeck law, - (0.8, chosen so the law
            crosses Savkoor's near 10 m/s sliding).
        stribeck_speed: Stribeck velocity, m/s (5.0).
    Rolling resistance (MODEL.md section 4, thesis 2-5 and Table 2.1; Wong 2008, eq. 1.1)
        rr_coeff: coefficient at zero speed, - (0.02, Table 2.1's car tyre on asphalt).
        rr_speed_ref: speed at which the coefficient doubles, m/s (Wong's 160 km/h).
    Thermal (MODEL.md section 5, thesis 5-9 and 6-34 to 6-37, Table 6.3)
        mass: tyre mass, kg (7).
        heat_capacity: specific heat of rubber, J/(kg K) (1700).
        convection: convective heat-transfer coefficient at rest, W/(m^2 K) (288, calibrated to
            the thesis' Chapter 7 temperatures within 2.2 K RMS; see :func:`~tyrewear_gym.
            studies.calibration.calibrate_convection`).
        convection_speed_coeff: growth of the coefficient with speed, W/(m^2 K) per m/s
            (0: MODEL.md notes a speed-dependent coefficient fits the thesis worse).
        cooling_area: area exchanging heat with the air, m^2 (0.78: tread band plus both
            sidewalls of a 205/55 R16).
    Pressure (MODEL.md section 6, thesis 5.2, Tables 6.1 and 6.4)
        p_cold: cold inflation pressure, gauge, Pa (2.2 bar).
        t_cold: temperature at which ``p_cold`` was set, K (295, a 22 C garage); also the
            default initial tyre temperature.
        air_volume: inner air volume, m^3 (0.05); constant, so only ``air_moles`` uses it.
    Wear (MODEL.md section 7, thesis 4-2 and 6-33, Table 6.5)
        archard_k: Archard's dimensionless wear coefficient, - (4.68e-8, calibrated with the
            default ``convection`` so the thesis' reference case wears at the Dunlop rate; see
            :func:`~tyrewear_gym.studies.calibration.calibrate_archard_k`).
        hardness: hardness of the tread rubber, N/m^2 (the thesis' 100).
    Geometry and Dunlop reference (MODEL.md section 7, thesis 7-5)
        r_new: unloaded radius of a new tyre, m (0.316 for 205/55 R16).
        width: tread width, m (0.205).
        land_ratio: fraction of the tread band that is rubber (not groove), - (0.7).
        tread_new: tread depth of a new tyre, m (0.008).
        tread_min: tread depth at which the tyre is worn out, m (0.002).
        reference_life: distance over which Dunlop's tyre wears from ``tread_new`` to
            ``tread_min``, m (50,000 km).
    """

    a0: float = 0.03
    fz0: float = 3750.0
    cx: float = 5.0e7
    cy: float = 5.0e7

    friction_law: FrictionLaw = FrictionLaw.SAVKOOR
    mu0: float = 1.2
    k: float = 0.08
    a_mu: float = 0.04
    p_ref: float = 2.2476e5
    stribeck_mu_c: float = 0.8
    stribeck_speed: float = 5.0

    rr_coeff: float = 0.02
    rr_speed_ref: float = 160.0 / 3.6

    mass: float = 7.0
    heat_capacity: float = 1700.0
    convection: float = 288.0
    convection_speed_coeff: float = 0.0
    cooling_area: float = 0.78

    p_cold: float = 2.2e5
    t_cold: float = 295.0
    air_volume: float = 0.05

    archard_k: float = 4.68e-8
    hardness: float = 100.0

    r_new: float = 0.316
    width: float = 0.205
    land_ratio: float = 0.7
    tread_new: float = 0.008
    tread_min: float = 0.002
    reference_life: float = 5.0e7

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if f.name == "friction_law":
                try:
                    law = (FrictionLaw[value.upper()] if isinstance(value, str)
                           else FrictionLaw(value))
                    object.__setattr__(self, f.name, law)
                except (KeyError, ValueError):
                    raise ValueError(
                        f"TyreParams.friction_law={value!r}: expected one of "
                        f"{[law.name.lower() for law in FrictionLaw]}"
                    ) from None
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise TypeError(f"TyreParams.{f.name}={value!r}: expected a real number")
            if not math.isfinite(value):
                raise ValueError(f"TyreParams.{f.name}={value!r}: expected a finite number")
            if f.name == "convection_speed_coeff":
                if value < 0:
                    raise ValueError(f"TyreParams.{f.name}={value!r}: expected >= 0")
            elif value <= 0:
                raise ValueError(f"TyreParams.{f.name}={value!r}: expected > 0")
        if self.land_ratio > 1:
            raise ValueError(f"TyreParams.land_ratio={self.land_ratio!r}: expected <= 1")
        if self.tread_min >= self.tread_new:
            raise ValueError(
                f"TyreParams.tread_min={self.tread_min!r}: expected < tread_new={self.tread_new!r}"
            )
        if self.tread_new >= self.r_new:
            raise ValueError(
                f"TyreParams.tread_new={self.tread_new!r}: expected < r_new={self.r_new!r}"
            )

    def replace(self, **changes: float) -> TyreParams:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    @property
    def p_cold_abs(self) -> float:
        """Absolute cold inflation pressure, Pa."""
        return self.p_cold + P_ATM

    @property
    def air_moles(self) -> float:
        """Amount of air in the tyre, mol (ideal gas, ``n = P V / (R T)``, MODEL.md section 6)."""
        return self.p_cold_abs * self.air_volume / (R_GAS * self.t_cold)

    @property
    def thermal_mass(self) -> float:
        """Heat capacity of the tyre, J/K (``m_t c_t``)."""
        return self.mass * self.heat_capacity

    @property
    def reference_wear_volume(self) -> float:
        """Dunlop's wear volume from new to worn, m^3 (thesis 7-5).

        ``V_ref = a_c pi W (R_new^2 - R_worn^2)`` with ``R_worn = R_new - (tread_new - tread_min)``.
        """
        r_worn = self.r_new - (self.tread_new - self.tread_min)
        return self.land_ratio * math.pi * self.width * (self.r_new**2 - r_worn**2)

    @property
    def reference_wear_rate(self) -> float:
        """Dunlop's wear volume per distance, m^3/m (about 34 mm^3/km for the defaults)."""
        return self.reference_wear_volume / self.reference_life

    def consts(self) -> TyreConsts:
        """The parameters as a plain named tuple of floats, for the compiled kernels."""
        return TyreConsts(*(float(getattr(self, f.name)) for f in dataclasses.fields(self)))


#: The same fields as :class:`TyreParams`, as floats, in a form numba compiles against.
TyreConsts = collections.namedtuple(  # noqa: PYI024 - numba types namedtuples natively
    "TyreConsts", [f.name for f in dataclasses.fields(TyreParams)], module=__name__
)
