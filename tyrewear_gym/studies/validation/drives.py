"""The drives of the validation: whole trips of the environment's car under a driver.

A :class:`Drive` is data (a route, a driver, the conditions); :func:`simulate` drives it in
:class:`~tyrewear_gym.envs.TyreWearEnv`, the very simulation agents are trained in, and returns a
:class:`DriveResult` with what the anchors are compared against. The drivers are the package's
hand-written ones (:mod:`tyrewear_gym.drivers`) with the settings of :data:`DRIVERS`.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import numpy as np

from tyrewear_gym.drivers import CruiseController, SpeedTracker, unscale
from tyrewear_gym.envs import Randomisation, TyreWearEnv
from tyrewear_gym.physics.constants import M_PER_KM, MM3_PER_M3, kmh
from tyrewear_gym.road import Route, Straight, get_route
from tyrewear_gym.road.segments import LEFT, bend
from tyrewear_gym.vehicle import VehicleParams

#: Milligrams in one kilogram.
MG_PER_KG: float = 1e6
#: Seconds per minute.
S_PER_MIN: float = 60.0

#: Fraction of its final rise by which the carcass (air) temperature counts as warmed up: the
#: 90 % rise time of a first-order response is 2.3 time constants.
WARM_UP_FRACTION: float = 0.9
#: Target speed that leaves a driver to the speed limits, m/s.
UNLIMITED_SPEED: float = 70.0


@dataclasses.dataclass(frozen=True)
class DriverStyle:
    """How a driver drives: the settings of :class:`~tyrewear_gym.drivers.CruiseController`.

    lateral_accel: m/s^2 planned in bends. planning_decel: m/s^2 planned into bends and lower
    limits. max_accel, max_decel: m/s^2, the speed loop's limits. gain: 1/s, its bandwidth.
    limit_fraction: share of the posted limit held at most.
    """

    name: str
    lateral_accel: float
    planning_decel: float
    max_accel: float
    max_decel: float
    gain: float
    limit_fraction: float

    def controller(self, target_speed: float = UNLIMITED_SPEED,
                   vehicle: VehicleParams | None = None) -> CruiseController:
        """The controller that drives this way, up to ``target_speed`` m/s."""
        tracker = SpeedTracker(gain=self.gain, max_accel=self.max_accel,
                               max_decel=self.max_decel, vehicle=vehicle or VehicleParams())
        return CruiseController(target_speed=target_speed, lateral_accel_limit=self.lateral_accel,
                                planning_decel=self.planning_decel,
                                limit_fraction=self.limit_fraction, speed=tracker)


#: The two drivers of the validation, from what naturalistic-driving studies find ordinary
#: drivers do (docs/MODEL.md section 9): comfortable acceleration from rest 1.5 to 2.0 m/s^2
#: (Murdoch's review of 1938-2010 studies), routine stops peaking near 2.5 m/s^2 (Roenitz et
#: al., SAE 1999-01-0098), 3.4 m/s^2 as the comfortable maximum that covers most drivers
#: (AASHTO; Wang et al., TRR), curve speeds chosen by lateral acceleration, about 0.2 to 0.25 g
#: for a relaxed driver and 0.35 to 0.4 g for a brisk one. The gentle driver accelerates at up
#: to 1.5 m/s^2, brakes at up to 2.0 m/s^2 and corners at 2.2 m/s^2, a little below the limits;
#: the brisk one at up to 2.5, 3.4 and 3.5 m/s^2, at the limits.
DRIVERS: dict[str, DriverStyle] = {
    "gentle": DriverStyle("gentle", lateral_accel=2.2, planning_decel=1.5, max_accel=1.5,
                          max_decel=2.0, gain=0.5, limit_fraction=0.95),
    "brisk": DriverStyle("brisk", lateral_accel=3.5, planning_decel=2.5, max_accel=2.5,
                         max_decel=3.4, gain=1.0, limit_fraction=1.0),
    # Holds a set speed whatever the bend (the constant-speed and steady-cornering drives).
    "steady": DriverStyle("steady", lateral_accel=9.0, planning_decel=1.0, max_accel=1.0,
                          max_decel=1.5, gain=0.5, limit_fraction=1.0),
}


@dataclasses.dataclass(frozen=True)
class Drive:
    """One trip: ``route`` (a built-in name, or a factory of a :class:`Route`), driven by
    ``driver`` up to ``target_speed`` (m/s) from ``initial_speed`` (m/s), ``laps`` times, in air
    at ``air_temperature`` (K). ``coast`` drives no pedal at all (a coast-down)."""

    name: str
    route: str | Callable[[], Route]
    driver: str = "gentle"
    target_speed: float = UNLIMITED_SPEED
    initial_speed: float = 0.0
    laps: int = 1
    air_temperature: float = 293.15
    coast_until: float | None = None

    def build_route(self) -> Route:
        return get_route(self.route) if isinstance(self.route, str) else self.route()


@dataclasses.dataclass(frozen=True)
class DriveResult:
    """What a drive gave, from the first step to the last.

    distance_m, time_s: the trip. wear_mm3: worn volume per tyre (FL, FR, RL, RR).
    friction_energy_J: the wear law's friction work per tyre. mean_speed: m/s.
    lateral_accel_rms, longitudinal_accel_rms: RMS accelerations felt by the car, m/s^2
    (the severity measures of the UN R117 convoy method). tread_peak_K, carcass_end_K: the
    hottest tread temperature and the carcass (air) temperature at the end, K (mean of the four
    tyres). pressure_rise_Pa: gauge pressure at the end minus the cold pressure (mean).
    warm_up_s: time for the carcass temperature to make :data:`WARM_UP_FRACTION` of its rise.
    air_temperature: K. rubber_density: the tyre's, kg/m^3 (worn volume to mass). trace: per
    step time (s), distance (m), speed (m/s), mean tread and carcass temperature (K), total
    wear (mm^3).
    """

    name: str
    distance_m: float
    time_s: float
    wear_mm3: np.ndarray
    friction_energy_J: np.ndarray
    mean_speed: float
    lateral_accel_rms: float
    longitudinal_accel_rms: float
    tread_peak_K: float
    carcass_end_K: float
    pressure_rise_Pa: float
    warm_up_s: float
    air_temperature: float
    rubber_density: float
    trace: dict[str, np.ndarray] = dataclasses.field(repr=False)

    @property
    def km(self) -> float:
        return self.distance_m / M_PER_KM

    @property
    def mg_per_km_per_tyre(self) -> np.ndarray:
        """Tread mass worn per km, mg, each tyre."""
        return self.wear_mm3 / MM3_PER_M3 * self.rubber_density * MG_PER_KG / self.km

    @property
    def mg_per_km(self) -> float:
        """Tread mass worn per km by the car's four tyres, mg."""
        return float(self.mg_per_km_per_tyre.sum())


def simulate(drive: Drive, vehicle: VehicleParams | None = None) -> DriveResult:
    """Drive ``drive`` in the environment with ``vehicle`` (default: the default car and tyre).

    Raises RuntimeError if the car leaves the road or runs out of time: a validation drive must
    be driven as its driver would.
    """
    vehicle = vehicle or VehicleParams()
    route = drive.build_route()
    env = TyreWearEnv(route=route, vehicle=vehicle, initial_speed=drive.initial_speed,
                      air_temperature=drive.air_temperature, laps=drive.laps,
                      randomisation=Randomisation(),
                      time_limit=_time_limit(route, drive))
    obs, _ = env.reset(seed=0)
    driver = DRIVERS[drive.driver].controller(drive.target_speed, vehicle)
    b = env.batch
    st = b.state
    rows: list[tuple[float, ...]] = []
    lateral: list[float] = []
    speeds: list[float] = []
    while True:
        if drive.coast_until is not None:
            # No pedal: the car rolls on, only kept on the road.
            action = np.array([0.0, driver.steering.steer(unscale(np.atleast_2d(obs)))[0]])
        else:
            action, _ = driver.predict(obs)
        obs, _, terminated, truncated, _ = env.step(action)
        rows.append((float(b.time[0]), float(b.progress[0]), float(st.vx[0]),
                     float(st.temperature[0].mean()), float(st.carcass_temperature[0].mean()),
                     float(st.wear[0].sum() * MM3_PER_M3)))
        lateral.append(float(st.ay[0]))
        speeds.append(float(st.vx[0]))
        if drive.coast_until is not None and st.vx[0] <= drive.coast_until:
            break
        if terminated or truncated:
            if not b.success[0]:
                raise RuntimeError(f"drive {drive.name!r}: the car did not finish (at "
                                   f"{b.progress[0]:.0f} m, offset {b.offset[0]:.2f} m)")
            break
    trace = {k: np.array(v) for k, v in zip(
        ("time_s", "distance_m", "speed", "tread_K", "carcass_K", "wear_mm3"), zip(*rows))}
    tyre = vehicle.tyre
    return DriveResult(
        name=drive.name, distance_m=float(b.progress[0]), time_s=float(b.time[0]),
        wear_mm3=st.wear[0] * MM3_PER_M3, friction_energy_J=st.friction_work[0].copy(),
        mean_speed=float(b.progress[0] / b.time[0]),
        lateral_accel_rms=float(np.sqrt(np.mean(np.square(lateral)))),
        longitudinal_accel_rms=float(np.sqrt(np.mean(np.square(
            np.diff(speeds, prepend=drive.initial_speed) / env.config.control_period)))),
        tread_peak_K=float(trace["tread_K"].max()),
        carcass_end_K=float(trace["carcass_K"][-1]),
        pressure_rise_Pa=float(st.pressure[0].mean() - tyre.p_cold),
        warm_up_s=_warm_up(trace["time_s"], trace["carcass_K"], drive.air_temperature),
        air_temperature=drive.air_temperature, rubber_density=tyre.rubber_density, trace=trace,
    )


def _time_limit(route: Route, drive: Drive) -> float:
    """Generous: the trip at a quarter of the lower of the limit and the target speed."""
    speed = min(route.speed_limit, drive.target_speed) / 4.0
    return route.length * drive.laps / speed + 600.0


def _warm_up(time_s: np.ndarray, carcass_K: np.ndarray, start_K: float) -> float:
    """Time for the carcass temperature to make :data:`WARM_UP_FRACTION` of its final rise."""
    rise = carcass_K[-1] - start_K
    if rise <= 0.0:
        return math.nan
    reached = np.nonzero(carcass_K - start_K >= WARM_UP_FRACTION * rise)[0]
    return float(time_s[reached[0]])


# ---------------------------------------------------------------------------------------------
# Routes made for the validation
# ---------------------------------------------------------------------------------------------

def long_straight(speed_kmh: float, minutes: float) -> Callable[[], Route]:
    """A flat straight long enough for ``minutes`` at ``speed_kmh``, posted 10 km/h above it."""

    def make() -> Route:
        length = kmh(speed_kmh) * minutes * S_PER_MIN
        return Route([Straight(length)], f"straight_{speed_kmh:g}kmh",
                     speed_limit=kmh(speed_kmh + 10.0))

    return make


def circle(radius: float, speed_kmh: float) -> Callable[[], Route]:
    """A flat closed circle of ``radius`` m, posted 10 km/h above ``speed_kmh``."""

    def make() -> Route:
        return Route(bend(radius, 2.0 * math.pi, LEFT), f"circle_{radius:g}m", closed=True,
                     speed_limit=kmh(speed_kmh + 10.0))

    return make
