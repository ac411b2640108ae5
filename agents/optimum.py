"""The wear-optimal front as driven in the environment, which evaluation measures agents against.

The speed-profile optimiser (:mod:`tyrewear_gym.studies.speed_profile`) prices a profile with
a quasi-steady model of the car; the environment integrates the car's dynamics under a
controller. The two disagree by more than the 3 % of wear and 0.5 % of trip time issue 13 allows
(ProfileController driving the optimum wore 0.74-0.87 times the prediction on country and 1.53
times on city, and took 1-6 % longer). A gap measured against the prediction would carry that
bias, so the gap is measured against the front *as driven*:

1. for the episode's route, car (payload included), air and tyre temperature, the optimiser
   solves a few trip times spanning the agents' trip times, always including the fastest
   feasible profile (the fast end of what can be driven);
2. :class:`~tyrewear_gym.drivers.ProfileController` drives each profile in the environment from
   the episode's own reset (same seed, same options), giving a driven (trip time, wear) point;
3. the front is the non-dominated driven points (a slower point that wears no less than a
   faster one is dropped), interpolated linearly in log wear per km against trip time, which
   keeps it monotone;
4. an agent's gap is its wear per km over the front's at its own trip time, minus one, in %.
   A trip time outside the driven front's range gets no gap (NaN) and a note saying why: the
   front is never extrapolated.

Fronts are cached by everything the optimum depends on (:class:`Conditions`), so the episodes
of many agents (and repeated seeds of an unrandomised env) share one front; a cached front that
does not reach a later agent's trip time is extended by a further solve.

Cost: each point is one trip-time solve plus one episode; ``DrivenFront.solve_s`` and
``drive_s`` hold the seconds spent (``evaluate.py`` prints them).
"""

from __future__ import annotations

import collections
import dataclasses
import math
import time
from collections.abc import Mapping, Sequence
from typing import Any, NamedTuple

import gymnasium as gym
import numpy as np

from tyrewear_gym.checks import check_fields, field, integer, number
from tyrewear_gym.drivers import ProfileController, Steering, steering_for
from tyrewear_gym.envs import EPISODE_WEAR_RATE_MIN_DISTANCE, EnvConfig, RewardWeights
from tyrewear_gym.physics.constants import M_PER_KM
from tyrewear_gym.road import Route
from tyrewear_gym.studies.speed_profile import DEFAULT_DS_M, DEFAULT_DV_MPS, SpeedProfile
from tyrewear_gym.studies.speed_profile.solver import Problem
from tyrewear_gym.vehicle import VehicleParams

#: Default optima per front: the fastest feasible one and this many minus one trip times.
DEFAULT_FRONT_POINTS: int = 5
#: The solved trip times reach this fraction beyond the agents' fastest and slowest trips
#: (a driven profile takes 0-6 % longer than its prediction, most near the fastest trips).
DEFAULT_SPAN_MARGIN: float = 0.03
#: Most further solves to extend a front towards a slower trip time it does not reach.
DEFAULT_EXTENSIONS: int = 2
#: The slowest solved trip time is at least this factor above the fastest feasible one (a
#: trip time within the solver's 0.1 % of the fastest returns the fastest profile itself).
FASTEST_STEP: float = 1.01
#: A gap is a ratio minus one, in per cent.
PERCENT: float = 100.0
#: Trip times closer than this (relative) are one point of the front.
SAME_TIME_RTOL: float = 1e-9
#: A requested trip time with no driven optimum this close (relative; the issue's tolerance
#: of trip time) gets one, aimed at it: the gap then rests on a drive, not on interpolation.
AIM_RTOL: float = 0.005


#: The distance a wear rate divides by is at least this fraction of the finish distance (and
#: at most the env's floor, :data:`~tyrewear_gym.envs.EPISODE_WEAR_RATE_MIN_DISTANCE`): a car
#: that finished has driven more, so its rate is over what it drove, on any route.
RATE_FLOOR_OF_FINISH: float = 0.5


def rate_distance_m(distance_m: float, finish_distance_m: float = math.inf) -> float:
    """The distance (m) a wear rate divides by: the distance driven, but at least
    ``min(EPISODE_WEAR_RATE_MIN_DISTANCE, RATE_FLOOR_OF_FINISH * finish_distance_m)``.

    The floor keeps the rate of a car that stalled at the start finite (it wore a little over
    no distance), as the observation's ``episode_wear_rate`` does. It is capped by the finish
    distance so that it never bites on a finished trip: a floor of 100 m on a 10 m route made
    every episode's wear per km a tenth of the real one while the front's points divided by
    the real distance (the optimum's own row got a gap of -90 %). Both sides use this."""
    floor = min(EPISODE_WEAR_RATE_MIN_DISTANCE, RATE_FLOOR_OF_FINISH * finish_distance_m)
    return max(float(distance_m), floor)


def wear_per_km(wear_mm3: float | np.ndarray, distance_m: float,
                finish_distance_m: float = math.inf) -> float | np.ndarray:
    """Wear per km (mm^3/km) of ``wear_mm3`` worn over ``distance_m`` on a trip to
    ``finish_distance_m`` (m; inf: unknown, the env's floor of 100 m): over
    :func:`rate_distance_m`. The one definition of wear per km that episodes and the front's
    driven points share, so that a gap compares like with like."""
    return wear_mm3 / (rate_distance_m(distance_m, finish_distance_m) / M_PER_KM)


class FrontUnavailable(ValueError):
    """An episode whose optimum cannot be computed or driven (its reason is the message)."""


@dataclasses.dataclass(frozen=True)
class FrontSettings:
    """How fronts are built.

    points: optima per front (>= 2): the fastest feasible one and ``points - 1`` trip times
        spaced geometrically over the agents' trip times widened by ``margin``.
    ds: the optimiser's distance step, m. dv: its speed step, m/s (coarser is faster).
    margin: fraction (>= 0, < 1) by which the solved trip times reach beyond the agents'.
    extensions: most further solves (>= 0) to reach a slower trip time the front misses.
    aim: add an optimum aimed at each requested trip time with no drive within
        :data:`AIM_RTOL` of it (one solve each; False relies on the interpolation alone).
    """

    points: int = field(DEFAULT_FRONT_POINTS, check=integer, ge=2)
    ds: float = field(DEFAULT_DS_M, check=number, gt=0.0)
    dv: float = field(DEFAULT_DV_MPS, check=number, gt=0.0)
    margin: float = field(DEFAULT_SPAN_MARGIN, check=number, ge=0.0, lt=1.0)
    extensions: int = field(DEFAULT_EXTENSIONS, check=integer, ge=0)
    aim: bool = True

    def __post_init__(self) -> None:
        check_fields(self)
        if not isinstance(self.aim, (bool, np.bool_)):
            raise TypeError(f"FrontSettings.aim={self.aim!r}: expected a bool")


def unplannable(action_mode: str, laps: int) -> str | None:
    """Why episodes of this action mode and number of laps have no optimum to drive, or None:
    ProfileController drives torque actions, and the optimiser plans one lap."""
    if action_mode != "torque":
        return f"action_mode={action_mode!r}: ProfileController drives torque actions only"
    if laps != 1:
        return f"laps={laps}: the optimiser plans one lap"
    return None


@dataclasses.dataclass(frozen=True)
class Conditions:
    """What an episode's optimum depends on, read from the environment after its reset.

    route: the route driven. vehicle: the car with this episode's mass (payload included).
    payload_kg: that mass over the configured car's, kg.
    air_temperature_K, tyre_temperature_K: K. road_factor: the episode's factor on the road's
    friction (the optimiser plans on the route's own friction; the driven front feels the
    factor). initial_speed_mps: m/s. finish_distance_m: m. stepping: the env's control period
    (s), substeps, time limit (s), action mode and laps, which change what a driven episode is.
    """

    route: Route
    vehicle: VehicleParams
    payload_kg: float
    air_temperature_K: float
    tyre_temperature_K: float
    road_factor: float
    initial_speed_mps: float
    finish_distance_m: float
    stepping: tuple

    @classmethod
    def from_env(cls, env: gym.Env) -> Conditions:
        """The conditions of the episode ``env`` was just reset to."""
        base = env.unwrapped
        cfg, batch = base.config, base.batch
        mass = float(batch.cars.mass[0])
        return cls(route=cfg.route, vehicle=cfg.vehicle.replace(mass=mass),
                   payload_kg=mass - cfg.vehicle.mass,
                   air_temperature_K=float(batch.cars.t_air[0]),
                   tyre_temperature_K=float(batch.state.temperature[0, 0]),
                   road_factor=float(batch.cars.road_factor[0]),
                   initial_speed_mps=float(batch.state.vx[0]),
                   finish_distance_m=float(cfg.finish_distance),
                   stepping=(cfg.control_period, cfg.n_substeps, cfg.episode_time_limit,
                             str(cfg.action_mode.value), cfg.laps))

    @classmethod
    def typical(cls, config: EnvConfig) -> Conditions:
        """The conditions of ``config``'s typical episode: the middle of each randomised range
        (payload, air, tyre temperature, road friction), from the configured start speed. One
        plan for every car of a batch, whose cars each draw their own."""
        rnd = config.randomisation

        def middle(value: float | tuple[float, float] | None, default: float) -> float:
            if value is None:
                return default
            return float(np.mean(value))

        payload = middle(rnd.payload, 0.0)
        return cls(route=config.route,
                   vehicle=config.vehicle.replace(mass=config.vehicle.mass + payload),
                   payload_kg=payload, air_temperature_K=middle(config.air_temperature, 0.0),
                   tyre_temperature_K=middle(rnd.initial_tyre_temperature,
                                             config.vehicle.tyre.t_cold),
                   road_factor=middle(rnd.road_friction, 1.0),
                   initial_speed_mps=float(config.initial_speed),
                   finish_distance_m=float(config.finish_distance),
                   stepping=(config.control_period, config.n_substeps,
                             config.episode_time_limit, str(config.action_mode.value),
                             config.laps))

    def problem(self, settings: FrontSettings) -> Problem:
        """The optimiser's problem for these conditions; FrontUnavailable if there is none."""
        refusal = unplannable(self.stepping[3], self.stepping[4])
        if refusal is not None:
            raise FrontUnavailable(refusal)
        try:
            return Problem(self.route, ds=settings.ds, dv=settings.dv,
                           v_start=self.initial_speed_mps, vehicle=self.vehicle,
                           t_air=self.air_temperature_K,
                           tyre_temperature=self.tyre_temperature_K)
        except ValueError as exc:
            raise FrontUnavailable(f"route {self.route.name!r}: {exc}") from None


@dataclasses.dataclass(frozen=True)
class DrivenPoint:
    """One optimum and its drive in the environment.

    target_trip_time_s: the trip time asked of the optimiser, s. predicted_trip_time_s,
    predicted_wear_mm3: the optimiser's (s, mm^3, four tyres). trip_time_s, wear_mm3,
    distance_m: the driven episode's (s, mm^3, m). success: whether it finished. profile: the
    optimum.
    """

    target_trip_time_s: float
    predicted_trip_time_s: float
    predicted_wear_mm3: float
    trip_time_s: float
    wear_mm3: float
    distance_m: float
    success: bool
    profile: SpeedProfile = dataclasses.field(repr=False, compare=False)
    finish_distance_m: float = math.inf

    @property
    def wear_per_km(self) -> float:
        """Driven wear of the four tyres per km, mm^3/km (:func:`wear_per_km`, as an
        episode's)."""
        return float(wear_per_km(self.wear_mm3, self.distance_m, self.finish_distance_m))

    @property
    def predicted_wear_per_km(self) -> float:
        """Predicted wear of the four tyres per km of the route, mm^3/km."""
        return self.predicted_wear_mm3 / (float(self.profile.distance_m[-1]) / M_PER_KM)


@dataclasses.dataclass(frozen=True)
class Gap:
    """An agent's wear over the front's at its trip time: ``percent`` (NaN where not measured)
    and ``note`` (why not, else empty)."""

    percent: float
    note: str = ""


def nondominated(points: Sequence[DrivenPoint]) -> tuple[DrivenPoint, ...]:
    """The finished points of which no faster (or equally fast) point wears as little, sorted
    by trip time: trip time strictly rising, wear per km strictly falling."""
    front: list[DrivenPoint] = []
    for p in sorted((p for p in points if p.success),
                    key=lambda p: (p.trip_time_s, p.wear_per_km)):
        if front and p.wear_per_km >= front[-1].wear_per_km:
            continue  # slower, and wears no less: dominated
        if front and p.trip_time_s <= front[-1].trip_time_s * (1.0 + SAME_TIME_RTOL):
            continue  # as fast as the previous, which wears less (sorted by wear second)
        front.append(p)
    return tuple(front)


@dataclasses.dataclass(frozen=True)
class DrivenFront:
    """The optima driven under one :class:`Conditions`: every driven point, the front
    (:func:`nondominated`), and the seconds spent solving and driving."""

    conditions: Conditions
    points: tuple[DrivenPoint, ...]
    solve_s: float = 0.0
    drive_s: float = 0.0
    notes: tuple[str, ...] = ()

    @property
    def front(self) -> tuple[DrivenPoint, ...]:
        return nondominated(self.points)

    @property
    def cost_s(self) -> float:
        """Seconds this front has cost so far (solves and drives)."""
        return self.solve_s + self.drive_s

    @property
    def trip_time_range_s(self) -> tuple[float, float]:
        """The front's fastest and slowest driven trip times, s (NaN if it has no point)."""
        f = self.front
        return (f[0].trip_time_s, f[-1].trip_time_s) if f else (math.nan, math.nan)

    def wear_per_km_at(self, trip_time: float) -> float:
        """The front's wear per km at ``trip_time`` (s), mm^3/km: linear in log wear between
        its points; NaN outside its range."""
        f = self.front
        lo, hi = self.trip_time_range_s
        if not f or not lo <= trip_time <= hi:
            return math.nan
        if len(f) == 1:
            return f[0].wear_per_km
        times = np.array([p.trip_time_s for p in f])
        log_wear = np.log([p.wear_per_km for p in f])
        return float(np.exp(np.interp(trip_time, times, log_wear)))

    def gap(self, trip_time: float, wear_per_km: float) -> Gap:
        """An episode's gap to this front (see the module's docstring)."""
        lo, hi = self.trip_time_range_s
        if not math.isfinite(lo):
            return Gap(math.nan, "no optimum could be driven: " + "; ".join(self.notes))
        f = self.front
        if trip_time < lo:
            # The front wears no less at a faster trip: the gap is at most this (a bound, not
            # an extrapolation).
            bound = (wear_per_km / f[0].wear_per_km - 1.0) * PERCENT
            return Gap(math.nan, f"faster ({trip_time:.1f} s) than the fastest optimum as "
                                 f"driven ({lo:.1f} s, {f[0].wear_per_km:.4g} mm^3/km): the "
                                 f"gap is at most {bound:+.1f} %")
        if trip_time > hi:
            bound = (wear_per_km / f[-1].wear_per_km - 1.0) * PERCENT
            return Gap(math.nan, f"slower ({trip_time:.1f} s) than the slowest optimum "
                                 f"driven ({hi:.1f} s, {f[-1].wear_per_km:.4g} mm^3/km): the "
                                 f"gap is at least {bound:+.1f} %")
        return Gap((wear_per_km / self.wear_per_km_at(trip_time) - 1.0) * PERCENT)

    def predicted_time_for(self, trip_time: float) -> float:
        """The trip time to ask of the optimiser for a drive of ``trip_time`` (s), by
        interpolating the front's (driven, predicted) trip times; NaN outside its range."""
        f = self.front
        lo, hi = self.trip_time_range_s
        if not f or not lo <= trip_time <= hi:
            return math.nan
        return float(np.interp(trip_time, [p.trip_time_s for p in f],
                               [p.predicted_trip_time_s for p in f]))


class Trip(NamedTuple):
    """What a drive of a profile in the env gave (:func:`drive`)."""

    time_s: float  #: the trip time, s
    wear_mm3: float  #: the four tyres' wear, mm^3
    distance_m: float  #: m
    finished: bool  #: whether it reached the finish (the env's ``is_success``)


def drive(env: gym.Env, seed: int, options: Mapping[str, Any] | None, profile: SpeedProfile,
          finish_distance_m: float) -> Trip:
    """``profile`` driven by ProfileController from ``env.reset(seed=seed, options=options)``,
    steering as the env asks (:func:`~tyrewear_gym.drivers.steering_for`)."""
    controller = profile_controller(profile, finish_distance_m,
                                    steering_for(env.unwrapped.config))
    obs, info = env.reset(seed=seed, options=dict(options) if options else None)
    done = False
    while not done:
        action, _ = controller.predict(obs)
        obs, _, terminated, truncated, info = env.step(action)
        done = terminated or truncated
    return Trip(float(info["time"]), float(np.sum(info["wear_mm3"])), float(info["distance"]),
                bool(info["is_success"]))


def profile_controller(profile: SpeedProfile, finish_distance_m: float,
                       steering: Steering | None = None) -> ProfileController:
    """The ProfileController that drives ``profile`` (its defaults: capped by the limits and
    the bends, as the other controllers), steering with ``steering`` (None: its own path
    follower, for the road-wheel angle of ``TyreWear-v0``)."""
    return ProfileController(distance_m=profile.distance_m.tolist(),
                             speed_mps=profile.speed_mps.tolist(),
                             finish_distance=finish_distance_m,
                             **({} if steering is None else {"steering": steering}))


def reward_time_weight(reward: RewardWeights) -> float:
    """The reward's price of a second of trip time in tread, mm^3/s (``time / wear``): the
    time weight whose optimum maximises the reward's progress, time and wear terms."""
    if not reward.wear > 0:
        raise FrontUnavailable(f"reward.wear={reward.wear!r}: wear must be priced (> 0) to "
                               "know what a second is worth")
    return reward.time / reward.wear


#: Most optima :data:`_SOLVED` keeps (a few kB each).
PLANNER_CACHE_SIZE: int = 256
#: Optima solved in this process, shared by every :class:`Planner` (each env of a vector env
#: has its own, and all plan the same road), by conditions, price of a second and grid; the
#: least recently used goes first.
_SOLVED: collections.OrderedDict[tuple, SpeedProfile] = collections.OrderedDict()


def _solved(conditions: Conditions, weight: float, settings: FrontSettings) -> SpeedProfile:
    """The optimum of ``conditions`` at ``weight`` on ``settings``' grid, solved at most once
    while it stays among the :data:`PLANNER_CACHE_SIZE` last used."""
    key = (conditions, weight, settings)
    profile = _SOLVED.get(key)
    if profile is not None:
        _SOLVED.move_to_end(key)
        return profile
    try:
        profile = conditions.problem(settings).optimise(None, weight)
    except FrontUnavailable:
        raise
    except ValueError as exc:
        raise FrontUnavailable(f"route {conditions.route.name!r}: {exc}") from None
    _SOLVED[key] = profile
    while len(_SOLVED) > PLANNER_CACHE_SIZE:
        _SOLVED.popitem(last=False)
    return profile


class Planner:
    """ProfileController on each episode's wear-optimal profile at the reward's own price of a
    second (:func:`reward_time_weight`), solved for the episode's route, car, air and tyres.

    It is the reference a learnt driver's return is measured against: the optimiser's answer to
    the reward's own trade of time against wear (its speeding, temperature and road-edge terms
    aside, which the optimum keeps at zero by driving within the limits). Its quasi-steady
    model is not the environment (:mod:`agents.optimum`), so it is a strong driver, not a bound.
    Each episode costs one solve, at ``settings``' grid.
    """

    def __init__(self, settings: FrontSettings | None = None) -> None:
        self.settings = settings if settings is not None else FrontSettings()
        self._controller: ProfileController | None = None
        # What this planner has planned (the solves themselves are shared: _SOLVED).
        self._profiles: dict[tuple[Conditions, float], SpeedProfile] = {}

    def start_episode(self, env: gym.Env) -> None:
        """Plan the episode ``env`` was just reset to: its own car, air and tyres, steering as
        the env asks."""
        config = env.unwrapped.config
        self.plan(Conditions.from_env(env), config.reward, steering_for(config))

    def plan_batch(self, config: EnvConfig) -> None:
        """Plan ``config``'s typical episode (:meth:`Conditions.typical`), for every car of a
        batch at once (they share the road; each has its own payload and air)."""
        self.plan(Conditions.typical(config), config.reward, steering_for(config))

    def plan(self, conditions: Conditions, reward: RewardWeights,
             steering: Steering | None = None) -> None:
        """Drive the optimum of ``conditions`` at ``reward``'s price of a second from now on
        (the same conditions and price are solved once), steering with ``steering`` (None:
        :func:`profile_controller`'s)."""
        weight = reward_time_weight(reward)
        profile = self._profiles[(conditions, weight)] = _solved(conditions, weight,
                                                                 self.settings)
        self._controller = profile_controller(profile, conditions.finish_distance_m, steering)

    def predict(self, obs: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        if self._controller is None:
            raise RuntimeError("Planner.predict before start_episode: it plans each episode "
                               "from the environment's reset")
        return self._controller.predict(obs, state, episode_start, deterministic)


#: Trip times (s) asked of the optimiser are the same solve when equal to this many decimals.
SOLVE_DECIMALS: int = 6


def solve_key(trip_time: float) -> float:
    """The key of a trip-time solve: everything else it depends on (the conditions, the grid)
    is its builder's, so equal trip times are one solve and one drive."""
    return round(float(trip_time), SOLVE_DECIMALS)


class _Builder:
    """The growing front of one :class:`Conditions`. Every solve is cached by its trip time
    (:func:`solve_key`) and every profile driven once: a target asked again (the extensions
    towards a trip time the optimiser cannot reach, each new request for the same optimum's
    row) costs nothing."""

    def __init__(self, conditions: Conditions, settings: FrontSettings) -> None:
        self.conditions = conditions
        self.settings = settings
        self.points: list[DrivenPoint] = []
        self.notes: list[str] = []
        self.solve_s = 0.0
        self.drive_s = 0.0
        self.solves = 0
        self._problem: Problem | None = None
        self._solved: dict[float, SpeedProfile | None] = {}
        self._driven: dict[float, DrivenPoint] = {}
        self.unavailable: str | None = None

    def problem(self) -> Problem:
        if self._problem is None:
            self._problem = self.conditions.problem(self.settings)
        return self._problem

    def snapshot(self) -> DrivenFront:
        return DrivenFront(self.conditions, tuple(self.points), self.solve_s, self.drive_s,
                           tuple(self.notes))

    def solve(self, trip_time: float) -> SpeedProfile | None:
        """The optimum of ``trip_time`` (s), or None (noted) if the optimiser has none; each
        trip time solved once."""
        key = solve_key(trip_time)
        if key in self._solved:
            return self._solved[key]
        start = time.perf_counter()
        try:
            profile = self.problem().optimise(trip_time, None)
        except FrontUnavailable:
            raise
        except ValueError as exc:
            self.notes.append(f"trip_time={trip_time:.6g} s: {exc}")
            profile = None
        finally:
            self.solve_s += time.perf_counter() - start
        self.solves += 1
        self._solved[key] = profile
        return profile

    def add(self, env: gym.Env, seed: int, options: Mapping[str, Any] | None,
            trip_time: float) -> DrivenPoint | None:
        """The driven point of ``trip_time``'s optimum (solved and driven once), or None."""
        key = solve_key(trip_time)
        if key in self._driven:
            return self._driven[key]
        profile = self.solve(trip_time)
        if profile is None:
            return None
        start = time.perf_counter()
        trip = drive(env, seed, options, profile, self.conditions.finish_distance_m)
        self.drive_s += time.perf_counter() - start
        point = DrivenPoint(trip_time, profile.trip_time_s, profile.total_wear_mm3, trip.time_s,
                            trip.wear_mm3, trip.distance_m, trip.finished, profile,
                            finish_distance_m=self.conditions.finish_distance_m)
        self.points.append(point)
        self._driven[key] = point
        if not trip.finished:
            self.notes.append(f"the optimum of {trip_time:.6g} s did not finish in the env")
        return point

    def fastest_s(self) -> float:
        return self.problem().fastest().evaluation.time_s

    def aim(self, env: gym.Env, seed: int, options: Mapping[str, Any] | None,
            times: Sequence[float]) -> None:
        """An optimum aimed at each of ``times`` (s) inside the front with no drive within
        :data:`AIM_RTOL` of it."""
        for t in sorted(set(times)):
            front = self.snapshot()
            near = any(abs(p.trip_time_s - t) <= AIM_RTOL * t for p in self.points if p.success)
            target = front.predicted_time_for(t)
            if not near and math.isfinite(target):
                self.add(env, seed, options, target)

    def cover(self, env: gym.Env, seed: int, options: Mapping[str, Any] | None,
              lo: float, hi: float) -> None:
        """Solve and drive until the front reaches from ``lo`` to ``hi`` (s) or can go no
        further: the fastest profile first, then trip times spread over the span."""
        s = self.settings
        if not self.points:
            fastest = self.fastest_s()
            self.add(env, seed, options, fastest)
            low = max(fastest * FASTEST_STEP, lo * (1.0 - s.margin))
            high = max(hi * (1.0 + s.margin), low)
            for target in np.unique(np.geomspace(low, high, s.points - 1)):
                self.add(env, seed, options, float(target))
        for _ in range(s.extensions):
            done = [p for p in self.points if p.success]
            if not done or max(p.trip_time_s for p in done) >= hi:
                break
            slowest = max(done, key=lambda p: p.trip_time_s)
            # The drive takes a little longer than its prediction: scale the prediction.
            target = slowest.predicted_trip_time_s * hi / slowest.trip_time_s * (1.0 + s.margin)
            point = self.add(env, seed, options, target)
            if point is None or not point.trip_time_s > slowest.trip_time_s:
                break  # no slower drive to be had: the same target would come again


class OptimumFronts:
    """Driven fronts, cached by :class:`Conditions` (see the module's docstring).

    ``solves`` counts the optimiser's solves, ``seconds`` the time all fronts cost.
    """

    def __init__(self, settings: FrontSettings | None = None) -> None:
        self.settings = settings or FrontSettings()
        if not isinstance(self.settings, FrontSettings):
            raise TypeError(f"settings={settings!r}: expected a FrontSettings")
        self._builders: dict[Conditions, _Builder] = {}
        self._optima: dict[tuple[Conditions, float], DrivenPoint] = {}

    @property
    def fronts(self) -> list[DrivenFront]:
        """Every front built so far."""
        return [b.snapshot() for b in self._builders.values()]

    @property
    def seconds(self) -> float:
        return sum(b.solve_s + b.drive_s for b in self._builders.values())

    @property
    def solves(self) -> int:
        """The optimiser's solves so far (each distinct trip time of a front once)."""
        return sum(b.solves for b in self._builders.values())

    @property
    def drives(self) -> int:
        """The optima driven in the env so far (each once)."""
        return sum(len(b.points) for b in self._builders.values())

    def _builder(self, env: gym.Env, seed: int,
                 options: Mapping[str, Any] | None) -> _Builder:
        env.reset(seed=seed, options=dict(options) if options else None)
        conditions = Conditions.from_env(env)
        if conditions not in self._builders:
            self._builders[conditions] = _Builder(conditions, self.settings)
        return self._builders[conditions]

    def front(self, env: gym.Env, seed: int, options: Mapping[str, Any] | None,
              trip_times: Sequence[float]) -> DrivenFront:
        """The front of the episode ``env.reset(seed=seed, options=options)``, reaching the
        ``trip_times`` (s) where it can. FrontUnavailable if the episode has no optimum."""
        b = self._builder(env, seed, options)
        if b.unavailable is not None:
            raise FrontUnavailable(b.unavailable)
        times = [float(t) for t in trip_times if math.isfinite(t)]
        try:
            if times:  # none: the front as built so far (nothing to measure needs more)
                b.cover(env, seed, options, min(times), max(times))
                if self.settings.aim:
                    b.aim(env, seed, options, times)
        except FrontUnavailable as exc:
            b.unavailable = str(exc)
            raise
        return b.snapshot()

    def optimum(self, env: gym.Env, seed: int, options: Mapping[str, Any] | None,
                trip_time: float) -> tuple[SpeedProfile, str]:
        """The optimum to drive for a trip of ``trip_time`` (s) as driven, and a note: the
        trip time asked of the optimiser follows from the front's (driven, predicted) pairs;
        below the fastest drive it is the fastest profile (noted)."""
        front = self.front(env, seed, options, [trip_time])
        key = (front.conditions, solve_key(trip_time))
        b = self._builders[front.conditions]
        if key in self._optima:
            return self._optima[key].profile, ""
        lo, hi = front.trip_time_range_s
        if not front.front:
            raise FrontUnavailable("no optimum could be driven: " + "; ".join(front.notes))
        if trip_time <= lo:
            fastest = front.front[0]
            return fastest.profile, (f"the fastest optimum as driven ({lo:.1f} s) is slower "
                                     f"than the {trip_time:.1f} s asked")
        if trip_time > hi:
            slowest = front.front[-1]
            return slowest.profile, (f"the slowest optimum driven ({hi:.1f} s) is faster than "
                                     f"the {trip_time:.1f} s asked")
        profile = b.solve(front.predicted_time_for(trip_time))
        if profile is None:
            raise FrontUnavailable(b.notes[-1])
        self._optima[key] = DrivenPoint(
            target_trip_time_s=trip_time, predicted_trip_time_s=profile.trip_time_s,
            predicted_wear_mm3=profile.total_wear_mm3, trip_time_s=math.nan,
            wear_mm3=math.nan, distance_m=math.nan, success=False, profile=profile,
            finish_distance_m=front.conditions.finish_distance_m)
        return profile, ""


__all__ = ["Conditions", "DrivenFront", "DrivenPoint", "FrontSettings", "FrontUnavailable",
           "Gap", "OptimumFronts", "Planner", "drive", "nondominated", "profile_controller",
           "rate_distance_m", "reward_time_weight", "unplannable", "wear_per_km"]
