"""Physical constants shared by the models (SI units), and the units they are reported in."""

#: Standard atmospheric pressure, Pa. Gauge pressure = absolute pressure - ``P_ATM``.
P_ATM: float = 101_325.0

#: Molar gas constant, J/(mol K).
R_GAS: float = 8.314_462_618

#: Standard gravity, m/s^2.
G: float = 9.806_65

#: Speed below which slip quantities are regularised, m/s. Keeps slip finite at standstill
#: (MODEL.md section 1, ``v_eps``); small enough not to change any force above walking pace.
V_EPS: float = 0.1

#: Smallest denominator in slip-form conversions (MODEL.md section 1, ``eps``).
SLIP_EPS: float = 1e-6

#: Coldest air measured on Earth, K (-89.2 C, Vostok station, 21 July 1983; WMO Weather and
#: Climate Extremes Archive): no tyre is inflated, nor starts a drive, colder (docs/MODEL.md
#: section 6.1).
MIN_AIR_TEMPERATURE: float = 183.95
#: Hottest air measured on Earth, K (56.7 C, Furnace Creek, Death Valley, 10 July 1913; WMO
#: Weather and Climate Extremes Archive): the warmest garage a tyre is inflated in (docs/MODEL.md
#: section 6.1).
MAX_AIR_TEMPERATURE: float = 329.85
#: Hottest tyre a drive may start with, K (150 C: tyre compounds are vulcanised at 140-180 C,
#: Mark, Erman and Roland, *The Science and Technology of Rubber*, 4th ed. 2013, ch. 7; a tread
#: hotter than its cure temperature reverts rather than wears; docs/MODEL.md section 6.1).
MAX_TYRE_TEMPERATURE: float = 423.15

#: Cubic millimetres in one cubic metre: wear is computed in m^3 and reported in mm^3.
MM3_PER_M3: float = 1e9

# Units: the models compute in SI; these convert for inputs and reports, each in one place.

#: Metres in one kilometre: distances are computed in m and reported in km (wear per km, life).
M_PER_KM: float = 1e3

#: km/h in one m/s: speeds are computed in m/s and given or reported in km/h.
KMH_PER_MS: float = 3.6


def kmh(speed_kmh: float) -> float:
    """``speed_kmh`` km/h in m/s (divided by :data:`KMH_PER_MS`, so ``kmh(60.0)`` is the double
    nearest 60 / 3.6)."""
    return speed_kmh / KMH_PER_MS
