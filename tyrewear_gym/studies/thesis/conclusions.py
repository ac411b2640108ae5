"""The thesis' conclusions as computed checks, and its figures beside this model's
(MODEL.md section 8).

:func:`check_conclusions` turns each conclusion of MODEL.md section 8 into a computed check, and
:func:`compare_with_thesis` sets every figure the thesis reports beside this model's (the
calibrations of :mod:`.calibration` among them).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from tyrewear_gym.physics import P_ATM, TyreParams, projected_life
from tyrewear_gym.physics.constants import M_PER_KM, MM3_PER_M3

from .calibration import calibrate_archard_k, convection_fit
from .experiments import (
    _REFERENCE_LABEL,
    REFERENCE,
    THESIS_ARCHARD_K_RANGE,
    THESIS_SETTLING_DISTANCE_M,
    THESIS_STEADY_PRESSURE_PA,
    THESIS_STILL_AIR_CONVECTION,
    Chapter7Results,
    Experiment,
    rms_deviation,
    temperature_comparison,
)
from .simulation import (
    DISTANCE_STEP_M,
    PA_PER_BAR,
    RATE_WINDOW_M,
    RUN_DISTANCE_M,
    S_PER_H,
    SETTLING_FRACTION,
    STEADY_REFERENCE_DISTANCE_M,
    STEADY_WINDOW_M,
    THESIS_TYRE,
    simulate_constant_speed,
)

# Tolerances of the computed conclusions (see :func:`check_conclusions`).
#: "Then become steady": the rate of change over the last ``RATE_WINDOW_M`` of a run must be at
#: most this fraction of the rate over the first ``RATE_WINDOW_M`` -- the change comes first.
SETTLED_RATE_RATIO: float = 0.5
#: Relative tolerance of ``P_abs / T_abs = const`` (floating-point round-off only).
IDEAL_GAS_RTOL: float = 1e-9
#: "Wear per km hardly depends on speed": largest relative spread allowed across the speeds.
SPEED_INDEPENDENCE_RTOL: float = 0.05
#: "Linear in load": largest allowed distance of the fitted power-law exponent from 1.
LINEARITY_TOL: float = 0.05
#: "Close to a power law": least coefficient of determination of the log-log fit.
POWER_LAW_MIN_R2: float = 0.99


@dataclasses.dataclass(frozen=True)
class PowerLawFit:
    """Least-squares fit of ``y = prefactor * x^exponent`` in log-log space.

    r_squared: coefficient of determination of that fit (in log space);
    r_squared_exponential: that of the exponential ``y = c e^(b x)`` (log-linear space), the
    thesis' word for the same curves, for comparison.
    """

    exponent: float
    prefactor: float
    r_squared: float
    r_squared_exponential: float


def _r_squared(y: np.ndarray, fitted: np.ndarray) -> float:
    return 1.0 - float(np.sum((y - fitted) ** 2) / np.sum((y - y.mean()) ** 2))


def power_law_fit(x: Sequence[float], y: Sequence[float]) -> PowerLawFit:
    """Fit ``y = c x^n`` to the points with ``x > 0`` and ``y > 0`` (at least three)."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    keep = (x > 0) & (y > 0)
    if keep.sum() < 3:
        raise ValueError("power_law_fit needs at least three points with x > 0 and y > 0")
    lx, ly = np.log(x[keep]), np.log(y[keep])
    n, log_c = np.polyfit(lx, ly, 1)
    b, log_c_exp = np.polyfit(x[keep], ly, 1)
    return PowerLawFit(float(n), float(np.exp(log_c)), _r_squared(ly, n * lx + log_c),
                       _r_squared(ly, b * x[keep] + log_c_exp))


def rate_ratio(values: np.ndarray, window_m: float = RATE_WINDOW_M) -> float:
    """Mean rate of change over the last ``window_m`` metres over that of the first.

    ``values`` holds one value per metre; the first window runs from ``values[0]``, the last
    ends at ``values[-1]``. A ratio well below 1 says the quantity changed at first and then
    levelled off.
    """
    steps = int(round(window_m / DISTANCE_STEP_M))
    early = abs(values[steps] - values[0])
    late = abs(values[-1] - values[-1 - steps])
    return late / early if early > 0 else (0.0 if late == 0 else math.inf)


def distance_to_steady_state(run_inputs: dict[str, float], params: TyreParams = THESIS_TYRE,
                             fraction: float = SETTLING_FRACTION) -> tuple[float, float]:
    """Distance to steady state, m, and the steady temperature, K, of one case.

    The distance after which the temperature stays within ``fraction`` of its total change
    ``|T_steady - T_initial|`` from ``T_steady``, the temperature after
    :data:`STEADY_REFERENCE_DISTANCE_M` of the same run. ``run_inputs`` are keyword arguments
    of :func:`simulate_constant_speed` (``distance`` is overridden).
    """
    long_run = simulate_constant_speed(**(run_inputs | {"distance": STEADY_REFERENCE_DISTANCE_M}),
                                       params=params)
    temperature = long_run.temperature_K
    t_steady = float(temperature[-1])
    band = fraction * abs(t_steady - long_run.t_initial)
    outside = np.nonzero(np.abs(temperature - t_steady) > band)[0]
    # Index i holds the temperature after metre i + 1; the next metre is the first inside.
    settled = long_run.distance_m[outside[-1] + 1] if outside.size else long_run.distance_m[0]
    return float(settled), t_steady



@dataclasses.dataclass(frozen=True)
class Conclusion:
    """One conclusion of the thesis, the measured number that tests it, and whether it holds."""

    name: str
    value_text: str
    holds: bool


def _strictly_increasing(values: np.ndarray) -> bool:
    return bool(np.all(np.diff(values) > 0))


def _fmt_list(values: Sequence[float], fmt: str = ".4g") -> str:
    return " / ".join(f"{v:{fmt}}" for v in values)


class _RunValue(NamedTuple):
    """A quantity of one run of Chapter 7, with the run's experiment and setting."""

    value: float
    experiment: Experiment
    setting: float


def check_conclusions(results: Chapter7Results) -> list[Conclusion]:
    """Each conclusion of MODEL.md section 8 as a computed check on ``results``."""
    params = results.params
    runs = results.all_runs()
    out: list[Conclusion] = []

    # Temperature and pressure change at first, then become steady (thesis 7.1).
    ratios = [_RunValue(max(rate_ratio(r.temperature_K), rate_ratio(r.pressure_Pa)), e, s)
              for e, s, r in runs]
    monotone = all(np.all(np.diff(r.temperature_K) >= 0) or np.all(np.diff(r.temperature_K) <= 0)
                   for _, _, r in runs)
    worst, worst_e, worst_s = max(ratios, key=lambda run: run.value)
    out.append(Conclusion(
        "Temperature and pressure change at first, then become steady",
        f"monotone in all {len(runs)} runs: {monotone}; rate of change over the last "
        f"{RATE_WINDOW_M:g} m / over the first {RATE_WINDOW_M:g} m <= {worst:.3f} "
        f"(worst: {worst_e.name} {worst_s:g} {worst_e.unit}; limit {SETTLED_RATE_RATIO:g})",
        monotone and worst <= SETTLED_RATE_RATIO))

    # Steady temperature above the air's (thesis 7-4).
    margins = [_RunValue(r.temperature_K[-1] - r.t_amb, e, s) for e, s, r in runs]
    low, low_e, low_s = min(margins, key=lambda run: run.value)
    out.append(Conclusion(
        "Steady temperature above the air temperature",
        f"T({RUN_DISTANCE_M:g} m) - T_air >= {low:.2f} K in all {len(runs)} runs "
        f"(least: {low_e.name} {low_s:g} {low_e.unit})", low > 0))

    # Absolute pressure proportional to absolute temperature (thesis 5.2, 6-38).
    ratio0 = params.p_cold_abs / params.t_cold
    dev = max(float(np.max(np.abs((r.pressure_Pa + P_ATM) / r.temperature_K / ratio0 - 1.0)))
              for _, _, r in runs)
    out.append(Conclusion(
        "Absolute pressure proportional to absolute temperature",
        f"max |(P_abs/T_abs) / (P_abs,cold/T_cold) - 1| = {dev:.1e} over every metre",
        dev <= IDEAL_GAS_RTOL))

    # Higher air temperature, lower wear (thesis 7.2.1).
    air = results["air_temperature"]
    wear_air = air.final("wear_mm3")
    out.append(Conclusion(
        "Higher air temperature gives lower wear",
        f"wear after {RUN_DISTANCE_M:g} m at {_fmt_list(air.settings, 'g')} K: "
        f"{_fmt_list(wear_air)} mm^3", _strictly_increasing(-wear_air)))

    # Higher speed, higher temperature (thesis 7.2.3).
    spd = results["speed"]
    t_speed = spd.final("temperature_K")
    out.append(Conclusion(
        "Higher speed gives a higher temperature",
        f"T({RUN_DISTANCE_M:g} m) at {_fmt_list(spd.settings, 'g')} km/h: "
        f"{_fmt_list(t_speed, '.2f')} K",
        _strictly_increasing(t_speed)))

    # Higher speed, higher wear rate per hour (thesis 7.2.3).
    per_km = np.array([r.steady_wear_rate() for r in spd.runs]) * MM3_PER_M3 * M_PER_KM
    per_hour = np.array([r.steady_wear_rate() * r.speed for r in spd.runs]) * MM3_PER_M3 * S_PER_H
    out.append(Conclusion(
        "Higher speed gives a higher wear rate per hour",
        f"steady wear at {_fmt_list(spd.settings, 'g')} km/h: {_fmt_list(per_hour)} mm^3/h",
        _strictly_increasing(per_hour)))

    # At fixed slip, wear per km hardly depends on speed (MODEL.md section 8).
    spread = float(per_km.max() / per_km.min() - 1.0)
    out.append(Conclusion(
        "At fixed slip, wear per km hardly depends on speed (the speed figure's wear-distance "
        "panel shows this per-km view; its wear-time panel the per-hour rise)",
        f"steady wear per km at {_fmt_list(spd.settings, 'g')} km/h: {_fmt_list(per_km)} "
        f"mm^3/km, spread {100 * spread:.2f} % (limit {100 * SPEED_INDEPENDENCE_RTOL:g} %)",
        spread <= SPEED_INDEPENDENCE_RTOL))

    # Wear linear in load (thesis 7.2.2).
    load = results["load"]
    fit = power_law_fit(load.settings, load.final("wear_mm3"))
    out.append(Conclusion(
        "Wear grows linearly with normal load",
        f"wear after {RUN_DISTANCE_M:g} m ~ Fz^n, n = {fit.exponent:.3f} "
        f"(R^2 = {fit.r_squared:.5f}; "
        f"linear if |n - 1| <= {LINEARITY_TOL:g})",
        abs(fit.exponent - 1.0) <= LINEARITY_TOL))

    # Wear faster than linear in slip ratio and slip angle (thesis 7.2.4, 7.2.5).
    for name, label in (("slip_ratio", "slip ratio"), ("slip_angle", "slip angle")):
        res = results[name]
        fit = power_law_fit(res.settings, res.final("wear_mm3"))
        out.append(Conclusion(
            f"Wear grows faster than linearly (close to a power law) with {label}",
            f"wear after {RUN_DISTANCE_M:g} m ~ x^n over x > 0, n = {fit.exponent:.3f}, "
            f"log-log R^2 = "
            f"{fit.r_squared:.4f} (exponential fit R^2 = {fit.r_squared_exponential:.4f})",
            fit.exponent > 1.0 and fit.r_squared >= POWER_LAW_MIN_R2))
    return out


@dataclasses.dataclass(frozen=True)
class FigureComparison:
    """A figure the thesis reports beside this model's."""

    quantity: str
    thesis: str
    model: str
    deviation: str


def compare_with_thesis(results: Chapter7Results) -> list[FigureComparison]:
    """Every number the thesis reports in Chapter 7 beside this model's (all computed)."""
    params = results.params
    rows: list[FigureComparison] = []
    temps = temperature_comparison(params)
    for c in temps:
        rows.append(FigureComparison(
            f"Temperature after {RUN_DISTANCE_M:g} m, {c.case.speed_kmh:g} km/h, "
            f"{c.case.t_amb:g} K air "
            f"({c.case.source})", f"~{c.case.thesis_K:g} K", f"{c.model_K:.2f} K",
            f"{c.deviation:+.2f} K"))
    rows.append(FigureComparison("RMS of the five temperature deviations", "-", "-",
                                 f"{rms_deviation(temps):.2f} K"))

    settle, t_steady = distance_to_steady_state(dataclasses.asdict(REFERENCE), params)
    rows.append(FigureComparison(
        f"Distance to steady state, {_REFERENCE_LABEL} (temperature within "
        f"{100 * SETTLING_FRACTION:g} % of its total change of its steady {t_steady:.2f} K)",
        f"~{THESIS_SETTLING_DISTANCE_M:g} m", f"{settle:.0f} m",
        f"{100 * (settle / THESIS_SETTLING_DISTANCE_M - 1):+.0f} %"))

    ref = simulate_constant_speed(**dataclasses.asdict(REFERENCE), params=params)
    p_model = float(ref.pressure_Pa[-1])
    rows.append(FigureComparison(
        f"Gauge pressure after {RUN_DISTANCE_M:g} m, {_REFERENCE_LABEL} (Fig. 7.1.4)",
        f"{THESIS_STEADY_PRESSURE_PA / PA_PER_BAR:.4f} bar", f"{p_model / PA_PER_BAR:.4f} bar",
        f"{100 * (p_model / THESIS_STEADY_PRESSURE_PA - 1):+.2f} %"))

    h, rms, _ = convection_fit(params)
    rows.append(FigureComparison(
        "Convective coefficient h, W/(m^2 K) (A = "
        f"{params.cooling_area:g} m^2, fitted to the five temperatures)",
        f"{THESIS_STILL_AIR_CONVECTION:g} (still air, Table 6.3)",
        f"{params.convection:.4g} in use; calibration gives {h:.4g} (RMS {rms:.2f} K)", "-"))
    k_cal = calibrate_archard_k(params)
    lo, hi = THESIS_ARCHARD_K_RANGE
    rows.append(FigureComparison(
        "Archard wear coefficient K, - (calibrated to Dunlop's rate)",
        f"lost from the text; range {lo:g} to {hi:g}",
        f"{params.archard_k:.4g} in use; calibration gives {k_cal:.4g}",
        "within range" if lo <= k_cal <= hi else "outside range"))

    dunlop = params.reference_wear_rate * MM3_PER_M3 * M_PER_KM
    steady = ref.steady_wear_rate() * MM3_PER_M3 * M_PER_KM
    mean = ref.wear_mm3[-1] / (ref.distance_m[-1] / M_PER_KM)
    rows.append(FigureComparison(
        f"Reference wear per km (steady, last {STEADY_WINDOW_M:g} m), mm^3/km",
        f"{dunlop:.2f} (Dunlop, thesis 7-5)",
        f"{steady:.2f} (mean over {RUN_DISTANCE_M:g} m: {mean:.2f})",
        f"{100 * (steady / dunlop - 1):+.2f} %"))
    life = float(projected_life(params.tread_new, ref.steady_wear_rate(), params)) / M_PER_KM
    reference_km = params.reference_life / M_PER_KM
    rows.append(FigureComparison(
        "Projected life of a new tyre at the reference wear rate, km",
        f"{reference_km:,.0f} (Dunlop)", f"{life:,.0f}",
        f"{100 * (life / reference_km - 1):+.2f} %"))
    return rows

