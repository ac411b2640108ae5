"""Configuration of :class:`~tyrewear_gym.envs.TyreWearEnv`: frozen, validated dataclasses.

:func:`make_config` builds an :class:`EnvConfig` from the environments' keyword arguments; the
environments, the agents and the studies all use it. Every field is checked by
:mod:`tyrewear_gym.checks` (numpy scalars are the numbers they are, bools are not numbers).
"""

from __future__ import annotations

import collections
import dataclasses
import math
from collections.abc import Mapping
from enum import Enum
from typing import Any, NamedTuple

from ..checks import boolean, check_fields, field, integer, number, optional, value_or_range
from ..physics import TyreParams
from ..physics.constants import P_ATM
from ..road import Route, RouteFamily, resolve_roads
from ..vehicle import VehicleParams

#: Substep length the vehicle's integrator is run at when ``n_substeps`` is not given, s (the
#: default control period's 5 substeps): ``python benchmarks/vehicle_convergence.py`` puts its
#: stopping distances within 1.5 % (ABS) and 3.7 % (locked wheels) of a converged reference.
TARGET_SUBSTEP: float = 0.02
#: Longest substep accepted, s. The explicit integrator is first order: at 0.05 s the same
#: manoeuvres are off by 3.8 % and 8.7 %, at 0.1 s by 6.9 % and 17 %; at 20 s one step takes a
#: car from rest to 113 m/s. 0.05 s is also the load-transfer lag's time constant, the longest
#: step at which explicit Euler keeps that lag monotone.
MAX_SUBSTEP: float = 0.05
#: Longest control period accepted, s (docs/MODEL.md section 10.8). A control step's substeps all
#: run, so the car drives on past the finish (or off the road) for the rest of the step: one
#: 100 s step of full throttle ended 11 m/s faster than 0.1 s steps at the finish. 1 s, the
#: order of a driver's brake reaction time (0.7 to 1.5 s, Green, Transportation Human Factors
#: 2(3), 2000), keeps that within a second of driving, as a driver's own lag is; stopping the
#: substeps at the finish instead would move the default env's last step.
MAX_CONTROL_PERIOD: float = 1.0
#: Highest ``steering_full_range_speed`` accepted, m/s: above the fastest a car drives (70 m/s,
#: the highest ``initial_speed``) the gain is ~1 everywhere, the raw angle by another name.
MAX_FULL_RANGE_SPEED: float = 70.0
#: Lateral speed of the offset the lane keeping holds, m/s (``TyreWear-v3``'s
#: ``lane_change_speed``): a lane change of naturalistic driving takes 6.28 s on average (s.d.
#: 2.0 s, 7,192 single lane changes of 16 commuters: S. E. Lee, E. C. B. Olsen and W. W.
#: Wierwille, "A comprehensive examination of naturalistic lane-changes", NHTSA report DOT HS
#: 809 702, 2004); across a 3.5 m lane that is 0.56 m/s sideways.
NATURALISTIC_LANE_CHANGE_SPEED: float = 0.56
#: Highest ``lane_change_speed`` accepted, m/s: a 3.5 m lane crossed in 0.35 s, ten times
#: faster than the quickest lane change Lee et al. timed (about 3 s), is no limit at all.
MAX_LANE_CHANGE_SPEED: float = 10.0
#: Batch size from which ``threads=None`` runs the batched step on every core: below it,
#: handing parts to threads costs more than the second core saves (on 2 cores, 512 cars ran
#: 0.8x as fast on two threads as on one, 1024 cars 1.03-1.2x; ``python
#: benchmarks/env_throughput.py`` prints the threaded rows).
PARALLEL_MIN_CARS: int = 1024


def _substeps(period: float, longest: float) -> int:
    """The fewest substeps of ``period`` no longer than ``longest`` (at least 1)."""
    # 0.1 / 0.02 is 5.000000000000001 in floats: a relative tolerance keeps it 5.
    return max(math.ceil(period / longest * (1.0 - 1e-12)), 1)


class ActionMode(str, Enum):
    """How the two actions are read.

    ``TORQUE``: ``a[0] > 0`` drive torque, ``a[0] < 0`` brake torque, as fractions of their
    maxima; ``a[1]`` the steering angle as a fraction of its limit.
    ``SLIP``: ``a[0]`` a target slip ratio of the driven wheels (negative: all wheels braking at
    that slip) and ``a[1]`` a target slip angle of the front axle, each scaled by its range;
    ideal low-level controllers realise them within the actuators' limits.
    """

    TORQUE = "torque"
    SLIP = "slip"


@dataclasses.dataclass(frozen=True)
class RewardWeights:
    """Weights of the reward's terms; each step's reward is their sum.

    progress: per metre travelled along the route (> 0 forwards, < 0 backwards). 0.4: the
        progress of 2.5 m/s pays for the time cost, so moving off from rest pays at once;
        at 0.1 (10 m/s to break even) every start cost more than standing still, and a
        policy learnt to stall rather than drive (docs/MODEL.md section 13). Over a finished
        trip the term sums to the same 0.4 x the route's length however it is driven, so it
        does not change which finished trip is best.
    time: per second of driving (a cost: with progress alone, crawling would pay best).
    wear: per mm^3 of tread worn, all four tyres (0.03: with ``time`` it prices a second of
        trip time at 33 mm^3 of tread; ``python benchmarks/reward_balance.py`` prints the
        terms of the default cruise).
    temperature: per kelvin-second of each tyre above ``temperature_threshold``.
    temperature_threshold: K (343 K = 70 C: road tyres are designed for 30-60 C).
    speeding: per metre driven above the speed limit (metres over = seconds x m/s over);
        above ``progress``, so that a metre per second over the limit loses more than it
        earns.
    verge: per second and metre of the car's distance beyond the road's edge, while it drives
        on the verge (:attr:`EnvConfig.verge_width`): the penalty grows with the excursion, so
        its gradient points back onto the road (a car that leaves the road learns the way
        back, rather than only that the episode ended).
    off_road: once, when the car goes beyond the verge (the episode ends): 400, the
        progress of a kilometre.
    stall: once, when the car stalls (slower than :attr:`EnvConfig.stall_speed` after
        :attr:`EnvConfig.stall_grace`; the episode ends): standing still must never pay, and
        a discounted -1/s would (at gamma 0.99 and 0.1 s steps it is worth -10 in all, less
        than the wear an exploring policy causes on its way). 400, as ``off_road``: neither
        way out of an episode may be cheaper than the other.
    success: once, when the car finishes the route.
    lane: the lane-keeping shaping's scale (0: off; ``TyreWear-v1``: 100). Each step earns
        ``Phi(after) - Phi(before)`` of the potential ``Phi = -lane (offset / half_width)^2``
        (Ng, Harada and Russell, ICML 1999): drifting off the centreline costs at once, where
        otherwise only the verge and the end of the episode tell, and moving back pays the same
        back. The potential of the state an episode terminates in (finished, off the road,
        stalled) is 0, so over a terminated episode the term sums to 0: it changes neither
        which trip is best nor what leaving the road or stalling costs (over a truncated one
        it sums to ``Phi`` where the car is). At 100, ``Phi`` is -100 at the road's edge
        (docs/MODEL.md section 13.4).
    braking: the braking shaping's scale, per m/s (0: off). Each step earns
        ``Phi(after) - Phi(before)`` of ``Phi = -braking *`` the forward speed outside the band
        from ``braking_floor`` times the braking envelope of the speed limits of the next 300 m
        up to the envelope (:func:`~tyrewear_gym.envs.shaping.speed_outside_band`), with
        ``Phi = 0`` in a terminal state as for ``lane``: heading into a bend too fast costs as
        soon as the bend's limit is within reach of the envelope, before the ``speeding`` term
        can, and braking down to the envelope pays it back (docs/MODEL.md section 13.5).
    braking_deceleration: the envelope's deceleration, m/s^2. 2.0: gentler than the 3.4 m/s^2
        that AASHTO's stopping-sight distances take as comfortable for most drivers (*A Policy
        on Geometric Design of Highways and Streets*, 7th ed., 2018, section 3.2.2), so the
        envelope asks for no braking a driver would find hard.
    braking_floor: the band's floor, a share of the envelope (0: none; ``TyreWear-v2``: 0.5,
        so that braking to a crawl before a bend costs at once, docs/MODEL.md section 13.5).
    """

    progress: float = field(0.4, check=number, ge=0.0)
    time: float = field(1.0, check=number, ge=0.0)
    wear: float = field(0.03, check=number, ge=0.0)
    temperature: float = field(0.05, check=number, ge=0.0)
    temperature_threshold: float = field(343.0, check=number, ge=0.0)
    speeding: float = field(2.0, check=number, ge=0.0)
    verge: float = field(2.0, check=number, ge=0.0)
    off_road: float = field(400.0, check=number, ge=0.0)
    stall: float = field(400.0, check=number, ge=0.0)
    success: float = field(50.0, check=number, ge=0.0)
    lane: float = field(0.0, check=number, ge=0.0)
    braking: float = field(0.0, check=number, ge=0.0)
    braking_deceleration: float = field(2.0, check=number, gt=0.0)
    braking_floor: float = field(0.0, check=number, ge=0.0, le=1.0)

    def __post_init__(self) -> None:
        check_fields(self)

    def consts(self) -> RewardConsts:
        """The weights as a named tuple of floats, for the compiled step (which reads them by
        field name, as it does :class:`~tyrewear_gym.physics.TyreConsts`)."""
        return RewardConsts(*(float(getattr(self, f.name)) for f in dataclasses.fields(self)))


#: :class:`RewardWeights` as numba types it: a named tuple with the same fields, in order.
RewardConsts = collections.namedtuple(  # noqa: PYI024 - numba types namedtuples natively
    "RewardConsts", [f.name for f in dataclasses.fields(RewardWeights)])


class RulesConsts(NamedTuple):
    """The episode's rules of :class:`EnvConfig`, as the compiled step reads them."""

    verge_width: float
    stall_speed: float
    stall_grace: float
    stall_time: float


#: The default episode's air temperature, K, sampled at each reset: 5 to 30 C, around WLTP's
#: 23 C test temperature and its 14 C regional (European) correction temperature (UN GTR 15,
#: amendment 6).
DEFAULT_AIR_TEMPERATURE: tuple[float, float] = (278.15, 303.15)
#: The default episode's payload, kg, sampled at each reset: the driver is in the car's mass;
#: 0 to 4 more occupants of 75 kg, the mass per occupant of Regulation (EU) 1230/2012.
DEFAULT_PAYLOAD: tuple[float, float] = (0.0, 300.0)


#: A fixed value or a ``(low, high)`` range sampled uniformly at each reset.
ValueOrRange = float | tuple[float, float]


@dataclasses.dataclass(frozen=True)
class Randomisation:
    """Domain randomisation, sampled per car at each reset; ``None`` leaves a quantity fixed.

    payload: extra mass, kg, ``(low, high)`` (passengers and luggage: 0 to 400).
    initial_tyre_temperature: K, ``(low, high)`` (default: equal to the cold-inflation
        temperature, the tyres having stood in a 22 C garage).
    road_friction: factor on every segment's friction, ``(low, high)`` (wet roads ~0.6).
    initial_speed: m/s, ``(low, high)``, in place of :attr:`EnvConfig.initial_speed`: a spread
        of start states for training (a car that starts rolling meets the road's bends and
        limits before it has learnt to move off, where every first try stalls alike).
    standing_starts: share (0-1) of the randomised starts that are from
        :attr:`EnvConfig.initial_speed` all the same (a policy trained only rolling never
        learns to move off: at rest it brakes and stalls).
    The air temperature is randomised through ``EnvConfig.air_temperature``.
    """

    payload: tuple[float, float] | None = field(None, check=value_or_range, low=0.0,
                                                high=2000.0)
    initial_tyre_temperature: tuple[float, float] | None = field(
        None, check=value_or_range, low=200.0, high=400.0)
    road_friction: tuple[float, float] | None = field(None, check=value_or_range, low=0.05,
                                                      high=1.5)
    initial_speed: tuple[float, float] | None = field(None, check=value_or_range, low=0.0,
                                                      high=70.0)
    standing_starts: float = field(0.0, check=number, ge=0.0, le=1.0)

    def __post_init__(self) -> None:
        check_fields(self)
        if self.standing_starts > 0.0 and self.initial_speed is None:
            raise ValueError(f"Randomisation.standing_starts={self.standing_starts!r}: a share "
                             "of randomised starts needs initial_speed=(low, high) as well")


@dataclasses.dataclass(frozen=True)
class EnvConfig:
    """Everything that defines an environment.

    route: a built-in route name, a :class:`~tyrewear_gym.road.Route` or a JSON file path
        (every episode on that road), or a route family (:mod:`tyrewear_gym.road.family`):
        ``"random"``, a :class:`~tyrewear_gym.road.RouteFamily` or a list or tuple of routes,
        every car drawing its episode's road at each reset from its own generator.
    vehicle: the car (its ``tyre`` field holds the tyre parameters).
    reward: :class:`RewardWeights`.
    action_mode: :class:`ActionMode` or its value (``"torque"``, ``"slip"``).
    control_period: seconds per environment step (0.1; at most :data:`MAX_CONTROL_PERIOD`).
    n_substeps: vehicle substeps per step; ``None`` (default): substeps of at most
        :data:`TARGET_SUBSTEP` (0.02 s: 5 at the default period). ``control_period /
        n_substeps`` must not exceed :data:`MAX_SUBSTEP` (0.05 s), the integrator's limit.
    time_limit: seconds before truncation; ``None``: the route at an average of
        ``min_average_speed`` plus ``time_margin``.
    min_average_speed: m/s, for the default time limit (5). time_margin: s (30).
    laps: laps of a closed route to finish (1).
    air_temperature: K, a value or a ``(low, high)`` range sampled at each reset
        (:data:`DEFAULT_AIR_TEMPERATURE`, 278-303 K).
    initial_speed: m/s at the start (0: from rest).
    randomisation: :class:`Randomisation` (default: the payload drawn from
        :data:`DEFAULT_PAYLOAD`, 0-300 kg; ``Randomisation()`` fixes everything). The default
        episode thus varies with the seed in its air temperature and payload; the route is
        the same.
    slip_ratio_range, slip_angle_range: scale of the ``slip`` mode's actions (0.2, 0.15 rad).
    verge_width: m beyond the road's edge the car may drive before the episode ends (3: a
        lane's width of verge, shoulder or grass; the tyres keep the road's friction there).
    stall_speed: m/s; a car slower than this after ``stall_grace`` s has stalled (1: walking
        pace; no built-in route asks a car to stop). 0 turns the rule off.
    stall_grace: s from the start before the stall rule applies (10: a car from rest is
        moving well before that; ``TyreWear-v1``: 3, docs/MODEL.md section 13.2).
    stall_time: s a car must have been slower than ``stall_speed`` without a break for it to
        have stalled (0, default: at once; ``TyreWear-v2``: 3). Above 0, a car that brakes to a
        stop may move off again, and a learner finds out what moving off is worth rather than
        only that the episode ended (docs/MODEL.md section 13.5).
    steering_full_range_speed: m/s, or ``None`` (default, ``TyreWear-v0``): the torque mode's
        steering action is then the road-wheel angle as a share of ``max_steer``. Given, the
        angle is further scaled by :func:`~tyrewear_gym.envs.steering.steering_gain` at the
        car's forward speed, so that a full action asks about the same lateral acceleration
        at any speed (``TyreWear-v1``: 6, a full action asks 8.2 m/s^2 at speed on the
        default car; docs/MODEL.md section 13.3). The slip mode's steering, a slip angle, is
        already a share of the tyres' grip and is never scaled.
    steering_follows_road: the torque mode's steering angle is offset by the angle whose
        kinematic path has the road's curvature under the car (``atan(L kappa)``,
        :func:`~tyrewear_gym.envs.steering.road_angle`), so that a zero action follows the road
        (``TyreWear-v1``: True; False, default, ``TyreWear-v0``: a zero action drives straight).
    steering_keeps_lane: the torque mode's steering action is the lateral offset to keep, as
        a share of the road's half width (+1: the left edge), and the steering angle is what
        the Stanley lane-keeping law asks for it
        (:func:`~tyrewear_gym.envs.steering.lane_keeping_angle`, docs/MODEL.md section 13.5):
        a zero action keeps to the centreline, and the car leaves the road only where the
        tyres cannot give what the law asks (``TyreWear-v2``: True; False, default). It
        replaces the two settings above, which must then be left at their defaults, and has
        no meaning in the slip mode, whose steering is a slip angle.
    lane_change_speed: m/s, with ``steering_keeps_lane``: the offset the lane keeping holds
        moves toward the action's at most this fast sideways, as a driver changes lanes
        (``TyreWear-v3``: :data:`NATURALISTIC_LANE_CHANGE_SPEED`, 0.56; 0, default: it is the
        action's at once, as in ``TyreWear-v2``). A policy whose steering action jumps from
        step to step then moves the car by centimetres, not across the road: in v2 such
        jumps were most of a learnt policy's wear (docs/MODEL.md section 13.6).
    threads: threads the batched step runs its cars on; ``None`` (default): one below
        :data:`PARALLEL_MIN_CARS` cars, one per core from there (threads cost more than they
        save on small batches). The single env always steps on the calling thread. Any count
        gives bit-identical results: the cars are independent and nothing is summed across
        them.
    """

    route: Route | RouteFamily | str = "country"
    vehicle: VehicleParams = dataclasses.field(default_factory=VehicleParams)
    reward: RewardWeights = dataclasses.field(default_factory=RewardWeights)
    action_mode: ActionMode | str = ActionMode.TORQUE
    control_period: float = field(0.1, check=number, gt=0.0, le=MAX_CONTROL_PERIOD)
    n_substeps: int | None = field(None, check=optional(integer), ge=1)
    time_limit: float | None = field(None, check=optional(number), gt=0.0)
    min_average_speed: float = field(5.0, check=number, gt=0.0)
    time_margin: float = field(30.0, check=number, ge=0.0)
    laps: int = field(1, check=integer, ge=1)
    air_temperature: ValueOrRange = field(DEFAULT_AIR_TEMPERATURE, check=value_or_range,
                                          low=200.0, high=350.0, allow_none=False)
    initial_speed: float = field(0.0, check=number, ge=0.0, le=70.0)
    randomisation: Randomisation = dataclasses.field(
        default_factory=lambda: Randomisation(payload=DEFAULT_PAYLOAD))
    slip_ratio_range: float = field(0.2, check=number, gt=0.0)
    slip_angle_range: float = field(0.15, check=number, gt=0.0)
    threads: int | None = field(None, check=optional(integer), ge=1)
    verge_width: float = field(3.0, check=number, ge=0.0)
    stall_speed: float = field(1.0, check=number, ge=0.0)
    stall_grace: float = field(10.0, check=number, ge=0.0)
    stall_time: float = field(0.0, check=number, ge=0.0, le=60.0)
    steering_full_range_speed: float | None = field(None, check=optional(number), gt=0.0,
                                                    le=MAX_FULL_RANGE_SPEED)
    steering_follows_road: bool = field(False, check=boolean)
    steering_keeps_lane: bool = field(False, check=boolean)
    lane_change_speed: float = field(0.0, check=number, ge=0.0, le=MAX_LANE_CHANGE_SPEED)

    def __post_init__(self) -> None:
        object.__setattr__(self, "route", resolve_roads(self.route))
        try:
            object.__setattr__(self, "action_mode", ActionMode(self.action_mode))
        except ValueError:
            raise ValueError(f"action_mode={self.action_mode!r}: expected one of "
                             f"{[m.value for m in ActionMode]}") from None
        for name, kind in (("vehicle", VehicleParams), ("reward", RewardWeights),
                           ("randomisation", Randomisation)):
            if not isinstance(getattr(self, name), kind):
                raise TypeError(f"{name}={getattr(self, name)!r}: expected a {kind.__name__}")
        check_fields(self)
        self._check_substeps()
        if self.laps > 1 and not self.route.closed:
            open_ = "is open" if isinstance(self.route, Route) else "has open routes"
            raise ValueError(f"laps={self.laps}: route {self.route.name!r} {open_}; "
                             "only closed routes have laps")
        self._check_cold_pressure()
        self._check_lane_keeping()

    def _check_lane_keeping(self) -> None:
        """``steering_keeps_lane`` gives the steering action its own meaning: refuse the
        settings it would override, and the slip mode."""
        if not self.steering_keeps_lane:
            if self.lane_change_speed > 0.0:
                raise ValueError(f"lane_change_speed={self.lane_change_speed!r} with "
                                 "steering_keeps_lane=False: it is how fast the offset the "
                                 "lane keeping holds may move; pass steering_keeps_lane=True, "
                                 "or leave it at 0")
            return
        overridden = [f"{name}={getattr(self, name)!r}" for name, default in
                      (("steering_full_range_speed", None), ("steering_follows_road", False))
                      if getattr(self, name) != default]
        if overridden:
            raise ValueError(f"steering_keeps_lane=True with {', '.join(overridden)}: the "
                             "lane-keeping law sets the angle itself; leave those at "
                             "None and False")
        if self.action_mode is not ActionMode.TORQUE:
            raise ValueError(f"steering_keeps_lane=True with action_mode="
                             f"{self.action_mode.value!r}: lane keeping steers the torque "
                             "mode; the slip mode's steering is a slip angle (pass "
                             "steering_keeps_lane=False with it)")

    def _check_substeps(self) -> None:
        """Resolve ``n_substeps=None`` to substeps of :data:`TARGET_SUBSTEP` at most, and
        refuse substeps longer than :data:`MAX_SUBSTEP`."""
        if self.n_substeps is None:
            object.__setattr__(self, "n_substeps",
                               _substeps(self.control_period, TARGET_SUBSTEP))
        substep = self.control_period / self.n_substeps
        if substep > MAX_SUBSTEP:
            raise ValueError(
                f"control_period={self.control_period!r} with n_substeps={self.n_substeps!r} "
                f"gives substeps of {substep:.4g} s: expected control_period / n_substeps <= "
                f"{MAX_SUBSTEP} s (pass n_substeps >= "
                f"{_substeps(self.control_period, MAX_SUBSTEP)}, or leave it out)")

    def _check_cold_pressure(self) -> None:
        """The tyre's gauge pressure must stay > 0 at the coldest tyre the config allows.

        A tyre never gets colder than the colder of its start and the air around it (heat
        flows from the air to a colder tyre); below ``t_cold P_atm / (p_cold + P_atm)`` its
        ideal-gas gauge pressure is negative, where Savkoor's friction law has no meaning.
        """
        tyre = self.tyre
        start = (self.randomisation.initial_tyre_temperature or (tyre.t_cold,))[0]
        coldest = min(start, self.air_temperature[0])
        gauge = tyre.p_cold_abs * coldest / tyre.t_cold - P_ATM
        if gauge <= 0:
            limit = tyre.t_cold * P_ATM / tyre.p_cold_abs
            raise ValueError(
                f"tyre p_cold={tyre.p_cold!r} Pa (set at t_cold={tyre.t_cold!r} K) gives a gauge "
                f"pressure of {gauge:.0f} Pa at {coldest!r} K, the coldest air_temperature or "
                f"initial_tyre_temperature this config allows: expected > 0 Pa, i.e. every "
                f"temperature > {limit:.1f} K or a higher p_cold")

    @property
    def tyre(self) -> TyreParams:
        return self.vehicle.tyre

    @property
    def family(self) -> RouteFamily | None:
        """The route family every episode draws its road from, or None for a fixed route."""
        return self.route if isinstance(self.route, RouteFamily) else None

    def _fixed_route(self, what: str, instead: str) -> Route:
        """The fixed route, or ValueError naming ``what`` and the method ``instead`` for a
        family."""
        if isinstance(self.route, RouteFamily):
            raise ValueError(f"EnvConfig.{what}: route {self.route.name!r} is a family, every "
                             f"episode on a road of its own; expected a fixed route, or ask "
                             f"{instead}(route) of the episode's road (CarBatch.route(i))")
        return self.route

    def finish_on(self, route: Route) -> float:
        """Distance along ``route`` to finish, m (its length times the laps)."""
        return route.length * self.laps

    def time_limit_on(self, route: Route) -> float:
        """Seconds before truncation on ``route``: ``time_limit``, or ``route`` at
        ``min_average_speed`` plus ``time_margin``."""
        if self.time_limit is not None:
            return float(self.time_limit)
        return self.finish_on(route) / self.min_average_speed + self.time_margin

    @property
    def finish_distance(self) -> float:
        """Distance along the route to finish, m (a fixed route's: :meth:`finish_on`)."""
        return self.finish_on(self._fixed_route("finish_distance", "finish_on"))

    @property
    def episode_time_limit(self) -> float:
        """Seconds before truncation (a fixed route's, or a given ``time_limit``)."""
        if self.time_limit is not None:
            return float(self.time_limit)
        return self.time_limit_on(self._fixed_route("episode_time_limit", "time_limit_on"))

    def rules(self) -> RulesConsts:
        """The episode's rules as a named tuple of floats, for the compiled step."""
        return RulesConsts(float(self.verge_width), float(self.stall_speed),
                           float(self.stall_grace), float(self.stall_time))

    def replace(self, **changes: object) -> EnvConfig:
        return dataclasses.replace(self, **changes)


def _dataclass(kind: type, value: Any, name: str) -> Any:
    """Accept an instance of ``kind`` or a mapping of its fields (e.g. from a YAML file)."""
    if value is None or isinstance(value, kind):
        return value
    if isinstance(value, Mapping):
        known = {f.name for f in dataclasses.fields(kind)}
        unknown = set(value) - known
        if unknown:
            raise ValueError(f"{name}: unknown field(s) {sorted(unknown)}; known: {sorted(known)}")
        return kind(**value)
    raise TypeError(f"{name}={value!r}: expected a {kind.__name__} or a mapping of its fields")


def make_config(route: Any = "country", vehicle: Any = None, tyre: Any = None,
                reward: Any = None, randomisation: Any = None, **options: Any) -> EnvConfig:
    """An :class:`EnvConfig` from the environments' keyword arguments (dataclasses or
    mappings of their fields); ``tyre`` overrides ``vehicle.tyre``. Unknown arguments raise
    TypeError listing the known ones."""
    vehicle_p = _dataclass(VehicleParams, vehicle, "vehicle") or VehicleParams()
    tyre_p = _dataclass(TyreParams, tyre, "tyre")
    if tyre_p is not None:
        vehicle_p = vehicle_p.replace(tyre=tyre_p)
    named = {"route", "vehicle", "tyre", "reward", "randomisation"}
    known = {f.name for f in dataclasses.fields(EnvConfig)} - named
    unknown = set(options) - known
    if unknown:
        raise TypeError(f"unknown keyword argument(s) {sorted(unknown)}; known: "
                        f"{sorted(known | named)}")
    given = {"reward": _dataclass(RewardWeights, reward, "reward"),
             "randomisation": _dataclass(Randomisation, randomisation, "randomisation")}
    # Left out, they take EnvConfig's own defaults (the default episode's randomisation).
    return EnvConfig(route=route, vehicle=vehicle_p,
                     **{k: v for k, v in given.items() if v is not None}, **options)
