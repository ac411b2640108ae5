"""Tyre parameters: one frozen, validated dataclass holding every number of docs/MODEL.md.

Two calibrations of the same 205/55 R16 passenger-car tyre:

* :meth:`TyreParams.thesis` reproduces the thesis (T. Wang, *Analysis on Tyre Wear*, KTH 2017,
  Tables 6.1-6.5): Archard wear on the brush model's sliding-region work, one lumped
  temperature, with the values the thesis text lost (the convective conductance, Archard's
  ``K``) calibrated as docs/MODEL.md sections 5 and 7 describe
  (:mod:`tyrewear_gym.studies.calibration`).
* ``TyreParams()``, the default, follows real tyres on real roads: wear proportional to the
  frictional energy of the contact (Schallamach; Grosch), a tread and a carcass temperature, the
  rolling resistance of a modern tyre; calibrated on whole drives and validated against road
  measurements by :mod:`tyrewear_gym.studies.validation` (docs/MODEL.md section 9 lists every
  source).
"""

from __future__ import annotations

import collections
import dataclasses
import math
from enum import IntEnum

from ..checks import number
from .constants import MAX_AIR_TEMPERATURE, MIN_AIR_TEMPERATURE, P_ATM, R_GAS, kmh


class _Choice(IntEnum):
    """An enumerated model choice, accepted by value or by (case-insensitive) name."""

    @classmethod
    def parse(cls, value: object, where: str) -> _Choice:
        try:
            return cls[value.upper()] if isinstance(value, str) else cls(value)
        except (KeyError, ValueError):
            raise ValueError(f"{where}={value!r}: expected one of "
                             f"{[c.name.lower() for c in cls]}") from None


class FrictionLaw(_Choice):
    """Sliding-friction law (thesis section 4.3).

    ``SAVKOOR`` (default) depends on inflation pressure and sliding speed (thesis 4-9);
    ``COULOMB`` is a constant coefficient; ``STRIBECK`` falls from a static to a Coulomb level
    with sliding speed (Armstrong-Helouvry, Dupont and Canudas de Wit, Automatica 30, 1994).
    """

    SAVKOOR = 0
    COULOMB = 1
    STRIBECK = 2


class WearLaw(_Choice):
    """What the worn volume is proportional to (docs/MODEL.md section 7).

    ``ARCHARD``: the thesis' law (thesis 4-2), Archard's ``dQ = K dW / H`` on the friction work
    of the brush model's *sliding region* alone, ``dW = mu_k Fz_slide Vs dt``.
    ``FRICTIONAL_ENERGY``: the worn volume is proportional to the frictional energy dissipated
    in the whole contact, ``dQ = gamma |F . V_slip| dt`` (Schallamach and Turner, Wear 3, 1960;
    Grosch and Schallamach, Rubber Chem. Technol. 38, 1965), which grows with the square of the
    force in the linear range, as road wear does with lateral acceleration.
    """

    ARCHARD = 0
    FRICTIONAL_ENERGY = 1


class ThermalModel(_Choice):
    """How the tyre's temperature is resolved (docs/MODEL.md section 5).

    ``LUMPED``: the thesis' one temperature (thesis 5-9), heated by rolling-resistance and
    sliding-region power, cooled by convection; it sets the pressure and is what is reported.
    ``TWO_NODE``: a tread node, heated by the contact's frictional power, and a carcass node
    holding the inflation air, heated by the hysteresis of rolling; each convects to the air and
    they exchange heat by conduction through the tread. The tread temperature is the one
    reported; the pressure follows the carcass (air) temperature.
    """

    LUMPED = 0
    TWO_NODE = 1


@dataclasses.dataclass(frozen=True)
class TyreParams:
    """Every parameter of the tyre model, SI units. The defaults are the real-world calibration;
    :meth:`thesis` gives the thesis' (the values in parentheses below, where they differ).

    Brush model (docs/MODEL.md section 2, thesis Table 6.1 and 6.4)
        a0: contact half-length at the reference load ``fz0``, m (thesis Table 6.4: 0.03).
        fz0: reference normal load, N (1529 kg car, four equal wheels: 3750).
        cx, cy: bristle stiffness per unit length, N/m^2. The contact half-length follows
            ``a = a0 sqrt(fz / fz0)``, so slip stiffness ``2 c a^2`` is proportional to load.
            Default 4.45e7 and 2.86e7: a longitudinal slip stiffness of 80 kN per unit slip and
            a cornering stiffness of 51.5 kN/rad at ``fz0``, those of the measured Magic Formula
            fit of a 205/60 R15 passenger tyre at 3750 N (Pacejka, *Tire and Vehicle Dynamics*,
            3rd ed. 2012, Appendix 3: 49.6 and 53.4 kN/rad, 73.6 and 86.7 kN at 3500 and
            4000 N), the closest published measurement. (Thesis Table 6.1: 5e7 both.)
    Friction (docs/MODEL.md section 3, thesis 4-9, Table 6.2)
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
    Rolling resistance (docs/MODEL.md section 4; Wong 2008, eq. 1.1)
        rr_coeff: coefficient at zero speed, -: ``f_r = rr_coeff (1 + |V| / rr_speed_ref)``.
            Default 0.0073, so that ``f_r`` at ISO 28580's 80 km/h is 8.5 N/kN, the middle of
            class C of the EU tyre label (Regulation (EU) 2020/740, Annex I: C1 tyres, class C
            7.8-9.0 N/kN), a typical 205/55 R16 touring tyre. (Thesis Table 2.1: 0.02.)
        rr_speed_ref: speed at which the coefficient would double, m/s. Default 500 km/h: a
            gentle rise, 7 % from 60 to 100 km/h; the one measured passenger tyre found (the
            205/60 R15 Magic Formula fit of Pacejka 2012, Appendix 3) rises 18 % over that
            range (docs/MODEL.md section 9 sets the sources side by side); the coast-downs of
            the validation land within their band with it. (Wong's 160 km/h.)
    Thermal (docs/MODEL.md section 5, thesis 5-9 and 6-34 to 6-37, Table 6.3)
        thermal_model: :class:`ThermalModel` (default ``TWO_NODE``; thesis ``LUMPED``).
        mass: tyre mass, kg (default 8.6, a 205/55 R16 touring tyre; thesis 7).
        heat_capacity: specific heat of the tyre, J/(kg K) (1700, rubber).
        convection: convective heat-transfer coefficient at rest, W/(m^2 K). Default 10, free
            convection from a warm tyre in still air. (Thesis: 288, calibrated to its Chapter 7
            temperatures within 2.2 K RMS; see :func:`~tyrewear_gym.studies.calibration.
            calibrate_convection`.)
        convection_speed_coeff: growth of the coefficient with speed, W/(m^2 K) per m/s.
            Default 3: 93 W/(m^2 K) at 100 km/h, inside the 50 to 120 W/(m^2 K) that the
            laminar and turbulent flat-plate correlations give for a 0.2 m tread band at that
            speed (Incropera and DeWitt, *Fundamentals of Heat and Mass Transfer*, ch. 7); with
            it the hot-pressure rise and the warm-up time land within their anchors
            (:mod:`tyrewear_gym.studies.validation`). (Thesis: 0, which fits its figures best.)
        cooling_area: area exchanging heat with the air, m^2 (0.78: tread band plus both
            sidewalls of a 205/55 R16). In the two-node model the tread band,
            ``2 pi r_new width``, belongs to the tread node and the rest to the carcass.
        tread_conductance: conductance between the tread and the carcass node, W/K (two-node
            model only; 20): a filled tread compound's conductivity, about 0.2 W/(m K), over
            the tread band's 0.41 m^2 and half the 8 mm tread.
    Pressure (docs/MODEL.md section 6, thesis 5.2, Tables 6.1 and 6.4)
        p_cold: cold inflation pressure, gauge, Pa (2.2 bar).
        t_cold: temperature at which ``p_cold`` was set, K (295, a 22 C garage); also the
            default initial tyre temperature. Within the air temperatures measured on Earth,
            :data:`~tyrewear_gym.physics.constants.MIN_AIR_TEMPERATURE` to
            :data:`~tyrewear_gym.physics.constants.MAX_AIR_TEMPERATURE` (docs/MODEL.md
            section 6.1).
        air_volume: inner air volume, m^3 (0.05); constant, so only ``air_moles`` uses it.
    Wear (docs/MODEL.md section 7)
        wear_law: :class:`WearLaw` (default ``FRICTIONAL_ENERGY``; thesis ``ARCHARD``).
        abradability: worn volume per joule of frictional energy, m^3/J (frictional-energy
            law only), calibrated on whole drives against road measurements
            (:func:`~tyrewear_gym.studies.validation.calibrate_abradability`).
        archard_k: Archard's dimensionless wear coefficient, - (Archard law only; 4.68e-8,
            calibrated with the thesis' ``convection`` so the thesis' reference case wears at
            the Dunlop rate; see :func:`~tyrewear_gym.studies.calibration.calibrate_archard_k`).
        hardness: hardness of the tread rubber, N/m^2 (the thesis' 100).
        rubber_density: density of the tread compound, kg/m^3 (1150): worn volume to mass.
    Geometry and Dunlop reference (docs/MODEL.md section 7, thesis 7-5)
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
    cx: float = 4.45e7
    cy: float = 2.86e7

    friction_law: FrictionLaw = FrictionLaw.SAVKOOR
    mu0: float = 1.2
    k: float = 0.08
    a_mu: float = 0.04
    p_ref: float = 2.2476e5
    stribeck_mu_c: float = 0.8
    stribeck_speed: float = 5.0

    rr_coeff: float = 0.0073
    rr_speed_ref: float = kmh(500.0)

    thermal_model: ThermalModel = ThermalModel.TWO_NODE
    mass: float = 8.6
    heat_capacity: float = 1700.0
    convection: float = 10.0
    convection_speed_coeff: float = 3.0
    cooling_area: float = 0.78
    tread_conductance: float = 20.0

    p_cold: float = 2.2e5
    t_cold: float = 295.0
    air_volume: float = 0.05

    wear_law: WearLaw = WearLaw.FRICTIONAL_ENERGY
    abradability: float = 6.05e-12
    archard_k: float = 4.68e-8
    hardness: float = 100.0
    rubber_density: float = 1150.0

    r_new: float = 0.316
    width: float = 0.205
    land_ratio: float = 0.7
    tread_new: float = 0.008
    tread_min: float = 0.002
    reference_life: float = 5.0e7

    #: Fields that may be zero; every other number must be > 0.
    _NON_NEGATIVE = frozenset({"convection_speed_coeff"})

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            where = f"TyreParams.{f.name}"
            if f.name in _CHOICES:
                object.__setattr__(self, f.name, _CHOICES[f.name].parse(value, where))
                continue
            bound = {"ge": 0.0} if f.name in self._NON_NEGATIVE else {"gt": 0.0}
            object.__setattr__(self, f.name, number(where, value, **bound))
        if not MIN_AIR_TEMPERATURE <= self.t_cold <= MAX_AIR_TEMPERATURE:
            # Inflated in air: the air temperatures measured on Earth (docs/MODEL.md 6.1).
            raise ValueError(
                f"TyreParams.t_cold={self.t_cold!r} K: expected {MIN_AIR_TEMPERATURE} K <= "
                f"t_cold <= {MAX_AIR_TEMPERATURE} K (the coldest and hottest air measured on "
                "Earth, docs/MODEL.md section 6.1)")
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
        if self.thermal_model is ThermalModel.TWO_NODE:
            if self.tread_area >= self.cooling_area:
                raise ValueError(
                    f"TyreParams.cooling_area={self.cooling_area!r}: expected more than the "
                    f"tread band's {self.tread_area:.4g} m^2 (the two-node model gives the rest "
                    "to the carcass)")
            if self.tread_mass >= self.mass:
                raise ValueError(
                    f"TyreParams.mass={self.mass!r}: expected more than the tread's "
                    f"{self.tread_mass:.4g} kg (rubber_density x the tread's volume)")

    @classmethod
    def thesis(cls, **changes: object) -> TyreParams:
        """The thesis' tyre (T. Wang 2017, Tables 6.1-6.5, with its lost values calibrated as
        :mod:`tyrewear_gym.studies.calibration` does): Archard wear on sliding-region work, one
        lumped temperature, Wong's rolling resistance of 0.02 doubling at 160 km/h. The
        Chapter 7 study (:mod:`tyrewear_gym.studies.thesis`) runs on it."""
        return cls(**{**THESIS_PRESET, **changes})

    @classmethod
    def preset(cls, name: str, **changes: object) -> TyreParams:
        """A named calibration: ``"real_world"`` (the default) or ``"thesis"``."""
        presets = {"real_world": {}, "thesis": THESIS_PRESET}
        if name not in presets:
            raise ValueError(f"tyre preset {name!r}: expected one of {sorted(presets)}")
        return cls(**{**presets[name], **changes})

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
    def tread_area(self) -> float:
        """Area of the tread band, m^2: ``2 pi r_new width``."""
        return 2.0 * math.pi * self.r_new * self.width

    @property
    def tread_mass(self) -> float:
        """Mass of a new tyre's tread rubber, kg: its volume ``land_ratio x tread band x
        tread_new`` times ``rubber_density`` (the two-node model's tread node)."""
        return self.rubber_density * self.land_ratio * self.tread_area * self.tread_new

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
        """The parameters as a plain named tuple of floats, for the compiled kernels: every
        field, then the derived quantities of :data:`DERIVED_CONSTS`, which the kernels would
        otherwise recompute in every substep."""
        fields = (float(getattr(self, f.name)) for f in dataclasses.fields(self))
        derived = (float(getattr(self, name)) for name in DERIVED_CONSTS)
        return TyreConsts(*fields, *derived)

    @property
    def tread_capacity(self) -> float:
        """Heat capacity of the two-node model's tread node, J/K."""
        return self.tread_mass * self.heat_capacity

    @property
    def carcass_capacity(self) -> float:
        """Heat capacity of the two-node model's carcass node (the rest of the tyre), J/K."""
        return self.thermal_mass - self.tread_capacity

    @property
    def carcass_area(self) -> float:
        """Area through which the carcass node convects, m^2: the tyre's less the tread's."""
        return self.cooling_area - self.tread_area


#: The model choices among the fields, and their enumerations.
_CHOICES: dict[str, type[_Choice]] = {
    "friction_law": FrictionLaw, "wear_law": WearLaw, "thermal_model": ThermalModel,
}

#: The fields in which the thesis' calibration differs from the real-world default.
THESIS_PRESET: dict[str, object] = {
    "cx": 5.0e7,
    "cy": 5.0e7,
    "rr_coeff": 0.02,
    "rr_speed_ref": kmh(160.0),
    "thermal_model": ThermalModel.LUMPED,
    "mass": 7.0,
    "convection": 288.0,
    "convection_speed_coeff": 0.0,
    "wear_law": WearLaw.ARCHARD,
}


#: The same fields as :class:`TyreParams`, as floats, in a form numba compiles against.
#: Derived quantities :meth:`TyreParams.consts` appends to the fields.
DERIVED_CONSTS: tuple[str, ...] = ("tread_area", "carcass_area", "tread_capacity",
                                   "carcass_capacity")

TyreConsts = collections.namedtuple(  # noqa: PYI024 - numba types namedtuples natively
    "TyreConsts", [f.name for f in dataclasses.fields(TyreParams)] + list(DERIVED_CONSTS),
    module=__name__,
)
