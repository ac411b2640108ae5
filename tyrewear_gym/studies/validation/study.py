"""The validation study: the default tyre driven on whole trips, against the world's figures.

1. Every drive of :data:`DRIVES` is driven in the environment once per wear law, the
   law's coefficient at its default value.
2. Calibration (:func:`calibrate`): wear is linear in the law's coefficient and does not feed
   back into forces or temperatures, so one factor scales a law to the anchor it is calibrated
   on, the ADAC mix (60 % country road, 40 % motorway) averaged over the gentle and the brisk
   driver, at the ADAC test's median for a 205/55 R16 on a Golf.
3. Validation (:func:`validation_rows`): every other figure (the drives one at a time, road
   types, constant speeds, cornering, tread loss, tyre life, pressures, warm-up, coast-down,
   rolling resistance) beside its anchor, with the ratio. Nothing else was fitted to them.
4. The law whose wear figures sit closer to their anchors (the RMS of the log ratios) is the
   one the default should use; :func:`preferred_law` names it.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence

import numpy as np

from tyrewear_gym.physics import TyreParams, WearLaw, projected_life, tread_depth
from tyrewear_gym.physics.constants import KMH_PER_MS, M_PER_KM, MM3_PER_M3, kmh
from tyrewear_gym.vehicle import VehicleParams

from . import anchors as an
from .drives import (
    MG_PER_KG,
    S_PER_MIN,
    Drive,
    DriveResult,
    circle,
    long_straight,
    simulate,
)

#: The law-specific coefficient that calibration scales.
COEFFICIENT: dict[WearLaw, str] = {WearLaw.FRICTIONAL_ENERGY: "abradability",
                                   WearLaw.ARCHARD: "archard_k"}

ROUTES: tuple[str, ...] = ("country", "motorway", "city", "mountain")
#: Which anchor each route's drives are held against, and the road type it stands for.
ROAD_TYPE: dict[str, str] = {"country": "rural", "motorway": "motorway", "city": "urban",
                             "mountain": "mountain"}
ROUTE_DRIVERS: tuple[str, ...] = ("gentle", "brisk")
CONSTANT_SPEEDS_KMH: tuple[float, ...] = (50.0, 80.0, 100.0, 120.0)
#: Minutes of each constant-speed drive: long enough to warm the carcass fully.
CONSTANT_MINUTES: float = 40.0
#: Steady cornering: one speed, circles of radius v^2 / a_y for these lateral accelerations.
CORNERING_SPEED_KMH: float = 72.0
CORNERING_ACCELS: tuple[float, ...] = (1.0, 2.0, 3.0, 4.0)
CORNERING_LAPS: int = 2
#: The straight at the cornering speed whose wear is subtracted before the exponent is fitted.
CORNERING_BASELINE_MINUTES: float = 5.0
#: Coast-downs: (from km/h, to km/h).
COASTS_KMH: tuple[tuple[float, float], ...] = ((100.0, 50.0), (120.0, 80.0))
#: The constant-speed drive whose warm-up and pressures are compared (normal motorway driving).
THERMAL_SPEED_KMH: float = 100.0
#: Pascal per kilopascal, metres per millimetre, distance of the tread-loss figure (m).
PA_PER_KPA: float = 1e3
MM_PER_M: float = 1e3
TREAD_LOSS_DISTANCE_M: float = 1e7
J_PER_KJ: float = 1e3


def _route_drive(route: str, driver: str) -> Drive:
    return Drive(f"{route}_{driver}", route, driver)


def _constant_drive(speed_kmh: float, minutes: float = CONSTANT_MINUTES) -> Drive:
    v = kmh(speed_kmh)
    return Drive(f"constant_{speed_kmh:g}", long_straight(speed_kmh, minutes), "steady",
                 target_speed=v, initial_speed=v)


def _cornering_drive(accel: float) -> Drive:
    v = kmh(CORNERING_SPEED_KMH)
    return Drive(f"cornering_{accel:g}", circle(v * v / accel, CORNERING_SPEED_KMH), "steady",
                 target_speed=v, initial_speed=v, laps=CORNERING_LAPS)


def _coast_drive(start_kmh: float, end_kmh: float) -> Drive:
    return Drive(f"coast_{start_kmh:g}_{end_kmh:g}", long_straight(start_kmh, 5.0), "steady",
                 initial_speed=kmh(start_kmh), coast_until=kmh(end_kmh))


WEAR_DRIVES: tuple[Drive, ...] = (
    *(_route_drive(r, d) for r in ROUTES for d in ROUTE_DRIVERS),
    *(_constant_drive(v) for v in CONSTANT_SPEEDS_KMH),
    *(_cornering_drive(a) for a in CORNERING_ACCELS),
    _constant_drive(CORNERING_SPEED_KMH, CORNERING_BASELINE_MINUTES),
)
COAST_DRIVES: tuple[Drive, ...] = tuple(_coast_drive(*c) for c in COASTS_KMH)


@dataclasses.dataclass(frozen=True)
class LawResults:
    """The drives under one wear law, scaled to its calibrated coefficient.

    law, coefficient: the law and its calibrated coefficient (m^3/J or -). factor: calibrated
    over the default coefficient. drives: by name, wear scaled to the calibration.
    """

    law: WearLaw
    coefficient: float
    factor: float
    drives: Mapping[str, DriveResult]

    def mg_per_km(self, name: str) -> float:
        return self.drives[name].mg_per_km

    def adac_mix(self, driver: str) -> float:
        """mg/km per car of the ADAC mix driven by ``driver``."""
        share = an.ADAC_COUNTRY_SHARE
        return (share * self.mg_per_km(f"country_{driver}")
                + (1.0 - share) * self.mg_per_km(f"motorway_{driver}"))

    def adac_mix_per_tyre(self, driver: str) -> np.ndarray:
        """Worn volume per metre of each tyre on the ADAC mix, m^3/m."""
        share = an.ADAC_COUNTRY_SHARE

        def per_metre(road: str) -> np.ndarray:
            drive = self.drives[f"{road}_{driver}"]
            return drive.wear_mm3 / MM3_PER_M3 / drive.distance_m

        return share * per_metre("country") + (1.0 - share) * per_metre("motorway")


def _tyre(law: WearLaw, base: TyreParams) -> TyreParams:
    return base.replace(wear_law=law)


def run_drives(tyre: TyreParams | None = None, laws: Sequence[WearLaw] = tuple(COEFFICIENT)
               ) -> dict[WearLaw, dict[str, DriveResult]]:
    """Every wear drive under each law, the coefficients as in ``tyre`` (default: the
    default tyre), and the coast-downs (under the first law: wear plays no part in them)."""
    base = tyre or TyreParams()
    out: dict[WearLaw, dict[str, DriveResult]] = {}
    for j, law in enumerate(laws):
        vehicle = VehicleParams().replace(tyre=_tyre(law, base))
        drives = WEAR_DRIVES + (COAST_DRIVES if j == 0 else ())
        out[law] = {d.name: simulate(d, vehicle) for d in drives}
    return out


def _scaled(result: DriveResult, factor: float) -> DriveResult:
    return dataclasses.replace(result, wear_mm3=result.wear_mm3 * factor)


def calibrate(law: WearLaw, drives: Mapping[str, DriveResult],
              tyre: TyreParams | None = None) -> LawResults:
    """The law's coefficient at which the ADAC mix, averaged over the gentle and the brisk
    driver, wears at the ADAC median (the one figure the study fits)."""
    base = _tyre(law, tyre or TyreParams())
    raw = LawResults(law, getattr(base, COEFFICIENT[law]), 1.0, drives)
    model = float(np.mean([raw.adac_mix(d) for d in ROUTE_DRIVERS]))
    factor = an.ADAC_MEDIAN_MG_PER_KM / model
    return LawResults(law, raw.coefficient * factor, factor,
                      {k: _scaled(v, factor) for k, v in drives.items()})


def calibrate_abradability(tyre: TyreParams | None = None) -> float:
    """The frictional-energy law's calibrated abradability, m^3/J (the default's source)."""
    law = WearLaw.FRICTIONAL_ENERGY
    return calibrate(law, run_drives(tyre, (law,))[law], tyre).coefficient


# ---------------------------------------------------------------------------------------------
# The figures
# ---------------------------------------------------------------------------------------------

@dataclasses.dataclass(frozen=True)
class Figure:
    """One row of the validation: a model figure beside its anchor."""

    key: str
    description: str
    model: float
    anchor: an.Anchor
    law: str = ""

    @property
    def ratio(self) -> float:
        return self.anchor.ratio(self.model)

    @property
    def in_band(self) -> bool:
        return self.anchor.contains(self.model)

    def row(self) -> dict[str, object]:
        a = self.anchor
        return {
            "figure": self.key, "description": self.description, "law": self.law,
            "model": self.model, "anchor": a.value, "low": a.low, "high": a.high,
            "unit": a.unit, "ratio": self.ratio, "in_band": self.in_band, "gate": a.gate,
            "within_target": an.within_factor(self.ratio, an.TARGET_FACTOR),
            "derived": a.derived, "sources": ", ".join(a.sources),
        }


def cornering_exponent(results: LawResults) -> float:
    """Slope of log(wear per km above the straight's) against log(lateral acceleration)."""
    base = results.mg_per_km(f"constant_{CORNERING_SPEED_KMH:g}")
    excess = [results.mg_per_km(f"cornering_{a:g}") - base for a in CORNERING_ACCELS]
    if min(excess) <= 0.0:
        return math.nan
    slope, _ = np.polyfit(np.log(CORNERING_ACCELS), np.log(excess), 1)
    return float(slope)


def wear_figures(results: LawResults, tyre: TyreParams) -> list[Figure]:
    """The wear figures of one law (drives, road types, constant speeds, cornering, tread)."""
    law = results.law.name.lower()
    speed = {name: r.mean_speed * KMH_PER_MS for name, r in results.drives.items()}
    mean_mix = float(np.mean([results.adac_mix(d) for d in ROUTE_DRIVERS]))
    figures = [Figure("adac_mix", "ADAC mix, mean of the drivers (calibrated)", mean_mix,
                      an.FIXED["adac_mix"], law)]
    for driver in ROUTE_DRIVERS:
        figures.append(Figure(f"adac_mix_{driver}", f"ADAC mix, {driver} driver",
                              results.adac_mix(driver), an.FIXED["adac_mix_driver"], law))
    for route in ROUTES:
        for driver in ROUTE_DRIVERS:
            name = f"{route}_{driver}"
            mix = an.adac_mix_speed_factor(speed[f"country_{driver}"],
                                           speed[f"motorway_{driver}"])
            anchor = an.road_type_anchor(ROAD_TYPE[route], speed[name], mix)
            figures.append(Figure(name, f"{route} route, {driver} driver "
                                        f"({speed[name]:.0f} km/h mean)",
                                  results.mg_per_km(name), anchor, law))
    mix = float(np.mean([an.adac_mix_speed_factor(speed[f"country_{d}"],
                                                  speed[f"motorway_{d}"])
                         for d in ROUTE_DRIVERS]))
    for v in CONSTANT_SPEEDS_KMH:
        name = f"constant_{v:g}"
        figures.append(Figure(name, f"constant {v:g} km/h on a straight",
                              results.mg_per_km(name),
                              an.constant_speed_anchor("constant_speed", v, mix), law))
    figures.append(Figure("cornering_exponent", "exponent of wear on lateral acceleration "
                          f"(steady circles at {CORNERING_SPEED_KMH:g} km/h, 1-4 m/s^2)",
                          cornering_exponent(results), an.FIXED["cornering_exponent"], law))
    rate = np.mean([results.adac_mix_per_tyre(d) for d in ROUTE_DRIVERS], axis=0)
    loss = tyre.tread_new - tread_depth(rate * TREAD_LOSS_DISTANCE_M, tyre)
    figures.append(Figure("tread_loss", "tread lost per 10,000 km, ADAC mix, mean tyre",
                          float(np.mean(loss)) * MM_PER_M, an.FIXED["tread_loss"], law))
    life = projected_life(tyre.tread_new, rate.max(), tyre) / M_PER_KM
    figures.append(Figure("tyre_life", "tyre life, ADAC mix, worst tyre", float(life),
                          an.FIXED["tyre_life"], law))
    return figures


def other_figures(results: LawResults, tyre: TyreParams) -> list[Figure]:
    """Figures that do not depend on the wear law: heat, pressure, rolling, coast-down, and the
    calibrated abradability beside the one measured on roads."""
    hot = results.drives[f"constant_{THERMAL_SPEED_KMH:g}"]
    figures = [
        Figure("pressure_rise", f"hot minus cold pressure after {CONSTANT_MINUTES:g} min at "
               f"{THERMAL_SPEED_KMH:g} km/h", hot.pressure_rise_Pa / PA_PER_KPA,
               an.FIXED["pressure_rise"]),
        Figure("warm_up", f"carcass warm-up (90 %) at {THERMAL_SPEED_KMH:g} km/h",
               hot.warm_up_s / S_PER_MIN, an.FIXED["warm_up"]),
    ]
    for start, end in COASTS_KMH:
        key = f"coast_{start:g}_{end:g}"
        figures.append(Figure(key, f"coast-down {start:g} to {end:g} km/h",
                              results.drives[key].time_s, an.FIXED[key]))
    v80 = kmh(80.0)
    figures.append(Figure("rolling_resistance_80", "rolling-resistance coefficient at 80 km/h",
                          tyre.rr_coeff * (1.0 + v80 / tyre.rr_speed_ref) * 1e3,
                          an.FIXED["rolling_resistance_80"]))
    if results.law is WearLaw.FRICTIONAL_ENERGY:
        mg_per_kj = results.coefficient * tyre.rubber_density * MG_PER_KG * J_PER_KJ
        figures.append(Figure("abradability", "calibrated abradability", mg_per_kj,
                              an.FIXED["abradability"], "frictional_energy"))
    return figures


def log_ratio_rms(figures: Sequence[Figure]) -> float:
    """RMS of ``log(ratio)`` over the gated figures with a two-sided band."""
    logs = [math.log(f.ratio) for f in figures
            if f.anchor.gate and f.anchor.low > 0.0 and f.ratio > 0.0 and math.isfinite(f.ratio)]
    return math.sqrt(float(np.mean(np.square(logs)))) if logs else math.nan


def preferred_law(by_law: Mapping[WearLaw, Sequence[Figure]]) -> WearLaw:
    """The law whose wear figures sit closest to their anchors."""
    return min(by_law, key=lambda law: log_ratio_rms(by_law[law]))


@dataclasses.dataclass(frozen=True)
class Validation:
    """Everything the study found: per law its calibrated results and wear figures, the
    figures shared by both laws, and the law the figures prefer."""

    laws: Mapping[WearLaw, LawResults]
    wear: Mapping[WearLaw, list[Figure]]
    other: list[Figure]
    preferred: WearLaw
    default: WearLaw

    def failures(self) -> list[Figure]:
        """Gated figures of the default law (and the shared ones) outside their bands."""
        return [f for f in (*self.wear[self.default], *self.other)
                if f.anchor.gate and not f.in_band]


def validate(tyre: TyreParams | None = None) -> Validation:
    """Run, calibrate and compare (the whole study, without writing anything)."""
    tyre = tyre or TyreParams()
    # The default law first: the coast-downs are driven under it.
    order = sorted(COEFFICIENT, key=lambda law: law is not tyre.wear_law)
    runs = run_drives(tyre, order)
    laws = {law: calibrate(law, drives, tyre) for law, drives in runs.items()}
    wear = {law: wear_figures(res, tyre) for law, res in laws.items()}
    default = laws[tyre.wear_law]
    return Validation(laws, wear, other_figures(default, tyre), preferred_law(wear),
                      tyre.wear_law)
