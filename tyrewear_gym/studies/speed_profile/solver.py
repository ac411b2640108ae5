"""The optimiser: lattice DP, Newton refinement, the trip time and the temperature iteration
around them (:func:`optimal_speed_profile`)."""

from __future__ import annotations

import dataclasses
import math
import time
from typing import NamedTuple

import numpy as np

from tyrewear_gym.road import Route, Straight, resolve_route
from tyrewear_gym.vehicle import VehicleParams

from ..quasi_steady import DEFAULT_FRICTION_SAFETY
from . import dp
from .constants import (
    DEFAULT_DS_M,
    DEFAULT_DV_MPS,
    DEFAULT_MAX_ITERATIONS,
    DEFAULT_T_AIR_K,
    DEFAULT_TIME_RTOL,
    DEFAULT_WEAR_RTOL,
    EXACT_RESIDUAL,
    FASTEST_TIME_RTOL,
    INITIAL_TIME_WEIGHT,
    SPEED_LIMIT_RTOL,
    TINY_WEAR_MM3,
    WARM_UP_LENGTH_M,
)
from .evaluate import ProfileEvaluation, evaluate
from .fastest import causal_repair, fastest_profile, repair
from .model import Model, Temperatures, nodes, non_negative, positive, readonly, track
from .refine import Refiner

#: A lattice optimum whose trip time is within this factor of the lattice's fastest trip is
#: near its grid's limits: the refinement also starts from the fastest profile there.
LATTICE_FASTEST_MARGIN: float = 1.25
#: Factor on the fastest profile's speeds that moves it off its walls (forces of acceleration
#: and cornering times its square, 0.96) for a time-weight refinement's start.
INTERIOR_SPEED_FACTOR: float = 0.98
#: Most re-evaluations of the fastest profile with the temperatures simulated along it, and
#: of the optimum's final repair: the tyres' pressure moves each tyre's force peak a little.
MAX_FEASIBILITY_PASSES: int = 4


class FastestProfile(NamedTuple):
    """The fastest feasible profile of a problem (:meth:`Problem.fastest`)."""

    speeds: np.ndarray  #: node speeds, m/s
    evaluation: ProfileEvaluation  #: its simulation along the route


class Start(NamedTuple):
    """A profile the refinement starts from (:meth:`Problem._starts`)."""

    speeds: np.ndarray  #: node speeds, m/s (feasible)
    weight: float  #: its time weight, mm^3/s (inf: the fastest profile, left as it is)
    lattice_wear: float  #: the lattice's wear along it, mm^3 (nan where it is not the DP's)


class _Candidate(NamedTuple):
    """A start refined in the temperature iteration's first pass."""

    score: float  #: wear, plus weighted time without a trip time; inf off the trip time
    speeds: np.ndarray  #: m/s
    weight: float  #: mm^3/s
    lattice_wear: float  #: mm^3
    wear_sum: float  #: the refiner's wear along it, mm^3


@dataclasses.dataclass(frozen=True)
class SpeedProfile:
    """A wear-optimal speed profile (arrays per distance node, read-only).

    distance_m: node positions from the start, m. speed_mps: speed at each node, m/s.
    time_s: cumulative time, s (0 at the start). wear_mm3: cumulative wear of all four tyres,
    mm^3 (0 at the start). temperature_K, carcass_temperature_K: the tyres' tread and carcass
    temperatures at each node, K, (n + 1, 4). tyre_wear_mm3: wear of each tyre, mm^3, (4,) in
    the vehicle's wheel order. total_wear_mm3, trip_time_s: the totals. time_weight: the weight
    of trip time at the optimum, mm^3/s (inf for the fastest profile). iterations: temperature
    iterations used (each a refinement with the temperatures simulated along the previous
    optimum; the first also the lattice DP). converged: whether the temperature iteration met
    its tolerance. temperature_residual: the last iteration's relative difference between the
    wear the optimiser priced along its optimum (at the temperatures it assumed) and the wear
    with the temperatures simulated along it.
    fastest_trip_time_s: the fastest feasible trip with the same boundary speeds (the
    forward-backward profile of :mod:`~tyrewear_gym.studies.speed_profile.fastest`); computed
    when a trip time was asked for, else NaN. lattice_wear_mm3: the wear of the lattice optimum
    the refinement started from, priced at the initial tyre temperatures (NaN where it started
    from the fastest profile). route_name: the route's name.

    Totals and cumulative wear come from :func:`evaluate_profile`'s model along this profile,
    with the temperatures simulated along it.
    """

    distance_m: np.ndarray
    speed_mps: np.ndarray
    time_s: np.ndarray
    wear_mm3: np.ndarray
    temperature_K: np.ndarray
    carcass_temperature_K: np.ndarray
    tyre_wear_mm3: np.ndarray
    total_wear_mm3: float
    trip_time_s: float
    time_weight: float
    iterations: int
    converged: bool
    temperature_residual: float
    fastest_trip_time_s: float
    lattice_wear_mm3: float
    route_name: str


def objective(trip_time: float | None, time_weight: float | None) -> tuple:
    """``(trip_time, time_weight)`` checked: exactly one given."""
    if (trip_time is None) == (time_weight is None):
        raise ValueError("give exactly one of trip_time (s) and time_weight (mm^3/s), got "
                         f"trip_time={trip_time!r}, time_weight={time_weight!r}")
    if trip_time is not None:
        return positive("trip_time", trip_time, "s"), None
    return None, non_negative("time_weight", time_weight, "mm^3/s")


class Problem:
    """One route, grid, car and conditions, checked once; shared by the optimisations of a
    Pareto sweep, which all start from the same stage costs (tyres at their initial
    temperature along the whole route)."""

    def __init__(self, route: Route | str, *, ds: float = DEFAULT_DS_M,
                 dv: float = DEFAULT_DV_MPS, v_start: float = 0.0, v_end: float | None = None,
                 vehicle: VehicleParams = VehicleParams(), t_air: float = DEFAULT_T_AIR_K,
                 tyre_temperature: float | None = None,
                 friction_safety: float = DEFAULT_FRICTION_SAFETY,
                 wear_rtol: float = DEFAULT_WEAR_RTOL,
                 max_iterations: int = DEFAULT_MAX_ITERATIONS,
                 time_rtol: float = DEFAULT_TIME_RTOL, refine: bool = True) -> None:
        self.route = route = resolve_route(route)
        if not isinstance(refine, (bool, np.bool_)):
            raise TypeError(f"refine={refine!r}: expected a bool")
        self.refine = bool(refine)
        self.model = Model.build(vehicle, t_air, tyre_temperature, friction_safety)
        ds = positive("ds", ds, "m")
        dv = positive("dv", dv, "m/s")
        self.v_start = non_negative("v_start", v_start, "m/s")
        if v_end is not None:
            v_end = non_negative("v_end", v_end, "m/s")
        self.wear_rtol = positive("wear_rtol", wear_rtol, "(fraction)")
        self.time_rtol = positive("time_rtol", time_rtol, "(fraction)")
        if isinstance(max_iterations, bool) or not isinstance(max_iterations, int) \
                or max_iterations < 1:
            raise ValueError(f"max_iterations={max_iterations!r}: expected an integer >= 1")
        self.max_iterations = max_iterations
        if ds > route.length:
            raise ValueError(f"ds={ds!r} m: expected at most the length of route "
                             f"{route.name!r}, {route.length:.6g} m")
        self.track = tr = track(route, nodes(route, ds))
        if dv > tr.node_limit.max():
            raise ValueError(f"dv={dv!r} m/s: expected at most the route's highest speed "
                             f"limit, {tr.node_limit.max():.4g} m/s")
        for name, value, limit, where in (("v_start", v_start, tr.node_limit[0], "start"),
                                          ("v_end", v_end, tr.node_limit[-1], "end")):
            if value is not None and value > limit * (1.0 + SPEED_LIMIT_RTOL):
                raise ValueError(f"{name}={value!r} m/s: expected at most the speed limit at "
                                 f"the {where} of route {route.name!r}, {limit:.4g} m/s")
        self.v_end = v_end
        self.grid = dp.grid(tr, dv, self.v_start, v_end)
        self.free = np.ones(tr.distance_m.shape[0], dtype=bool)
        self.free[0] = False
        if v_end is not None:
            self.free[-1] = False
        self._initial_wear: np.ndarray | None = None
        self._fastest: FastestProfile | None = None

    def initial_temperatures(self) -> Temperatures:
        """Per-step temperatures: the tyres at their initial temperature all along."""
        return Temperatures.uniform(self.track.n_steps, self.model.tyre_temperature)

    def initial_wear(self) -> np.ndarray:
        """Stage costs with the tyres at their initial temperature all along (computed once)."""
        if self._initial_wear is None:
            self._initial_wear = dp.wear_tensor(self.track, self.grid,
                                                self.initial_temperatures(), self.model)
        return self._initial_wear

    def fastest(self) -> FastestProfile:
        """The fastest feasible profile and its evaluation (computed once): forward-backward
        at the initial temperatures, then again at those simulated along it until it is
        feasible with them."""
        if self._fastest is None:
            temperatures = self.initial_temperatures()
            for _ in range(MAX_FEASIBILITY_PASSES):
                speeds = fastest_profile(self.track, self.model, temperatures, self.v_start,
                                         self.v_end, self.free)
                ev = evaluate(self.track, speeds, self.model)
                if ev.feasible:
                    break
                temperatures = ev.temperatures.at_steps()
            if not ev.feasible:
                # At a friction wall the passes chase the temperatures a node at a time: lower
                # the profile where its own simulation needs it (issue 29, item 10).
                fixed = causal_repair(self.track, self.model, speeds, self.free)
                if fixed is not None:
                    speeds, ev = fixed, evaluate(self.track, fixed, self.model)
            self._fastest = FastestProfile(speeds, ev)
        return self._fastest

    def _feasible_at(self, speeds: np.ndarray, temperatures: Temperatures) -> np.ndarray:
        """``speeds``, repaired if a step is infeasible at ``temperatures`` (a profile at the
        friction limit with one set of pressures may pass it with the next)."""
        fixed = repair(self.track, self.model, temperatures, speeds, self.free)
        if fixed is None:
            # Feasible at the temperatures simulated along it (issue 29, item 10), then at
            # the given ones if it can be.
            causal = causal_repair(self.track, self.model, speeds, self.free)
            if causal is not None:
                fixed = repair(self.track, self.model, temperatures, causal, self.free)
        if fixed is None:
            raise ValueError("the profile cannot be made feasible at the simulated tyre "
                             "temperatures")
        return fixed

    def _slowed_fastest(self, factor: float) -> np.ndarray:
        """The fastest profile with its free nodes' speeds times ``factor`` (< 1: in ``v^2``
        that scales every force of acceleration and cornering down alike, off every wall)."""
        speeds = self.fastest().speeds
        return np.where(self.free, speeds * factor, speeds)

    def _starts(self, trip_time: float | None, time_weight: float | None) -> list[Start]:
        """The refinement's starts.

        The lattice optimum, where the lattice can drive the trip; and, near the fastest
        trips, the fastest profile slowed off its walls. Near the fastest trip the lattice
        optimum is a staircase of steps of ``dv`` against the friction, torque and power walls,
        from which a node-by-node projected Newton cannot climb (a node can rise only if its
        neighbours do); the slowed fastest profile lies inside every wall.
        """
        wear, lattice = self.initial_wear(), self.grid
        quickest = dp.fastest(wear, lattice)
        near = quickest.time * LATTICE_FASTEST_MARGIN
        starts = []
        if trip_time is None:
            sol = dp.solve(wear, lattice, time_weight)
            starts.append(Start(lattice.profile(sol.path), sol.weight, sol.wear))
            if sol.time < near and self.refine:
                starts.append(Start(self._slowed_fastest(INTERIOR_SPEED_FACTOR), sol.weight,
                                    math.nan))
            return starts
        if trip_time > quickest.time * (1.0 + self.time_rtol):
            sol = dp.meet_trip_time(wear, lattice, trip_time, self.time_rtol,
                                    INITIAL_TIME_WEIGHT)
            starts.append(Start(lattice.profile(sol.path), sol.weight, sol.wear))
        elif not self.refine:
            raise ValueError(
                f"trip_time={trip_time!r} s: expected at least the fastest trip of route "
                f"{self.route.name!r} on this grid, {quickest.time:.6g} s (refine=False)")
        if trip_time < near and self.refine:
            # Slowed to the trip time (the trip time scales as 1 / factor but for the fixed
            # boundary nodes, hence the few passes), at the weight of the lattice's fastest end.
            factor = 1.0
            for _ in range(MAX_FEASIBILITY_PASSES):
                factor *= self.track.trip_time(self._slowed_fastest(factor)) / trip_time
            top = dp.meet_trip_time(wear, lattice, quickest.time * (1.0 + self.time_rtol),
                                    self.time_rtol, INITIAL_TIME_WEIGHT)
            starts.append(Start(self._slowed_fastest(min(factor, 1.0)), top.weight, math.nan))
        return starts

    def optimise(self, trip_time: float | None, time_weight: float | None) -> SpeedProfile:
        """Starts, Newton refinement, and the temperature iteration around them."""
        fastest_s = math.nan
        fast = None
        if trip_time is not None:
            fast, fast_ev = self.fastest()
            fastest_s = fast_ev.time_s
            if trip_time < fastest_s * (1.0 - self.time_rtol):
                raise ValueError(
                    f"trip_time={trip_time!r} s: expected at least the fastest feasible trip "
                    f"of route {self.route.name!r}, {fastest_s:.6g} s")
        if fast is not None and trip_time <= fastest_s * (1.0 + FASTEST_TIME_RTOL):
            starts = [Start(fast, math.inf, math.nan)]  # nothing slower is left to choose
        else:
            starts = self._starts(trip_time, time_weight)
        return self._iterate(starts, trip_time, fast, fastest_s)

    def _refine(self, refiner: Refiner, speeds: np.ndarray, weight: float,
                trip_time: float | None, fast: np.ndarray | None) -> tuple[np.ndarray, float]:
        """One refinement at the refiner's temperatures, from a feasible profile."""
        if not (self.refine and math.isfinite(weight)):
            refiner.objective(speeds, 0.0)
            return speeds, weight
        speeds = self._feasible_at(speeds, refiner.temperatures)
        if trip_time is None:
            return refiner.newton(speeds, weight), weight
        return refiner.meet_trip_time(speeds, weight, trip_time, self.time_rtol,
                                      self._feasible_at(fast, refiner.temperatures))

    def _iterate(self, starts, trip_time, fast, fastest_s):
        """The temperature iteration: each re-solve refines the previous optimum by Newton
        with the per-step pressures simulated along it (the lattice DP runs once, at the
        initial temperatures: a temperature change moves stage costs by about a per cent, too
        little to change the optimum's structure). It stops when the wear changes by less
        than ``wear_rtol`` from one iteration to the next. The first iteration refines every
        start and keeps the best: the least wear at the trip time, or the least wear plus
        weighted time."""
        track, model = self.track, self.model
        temperatures = self.initial_temperatures()
        previous, converged, residual = math.nan, False, math.inf
        evaluation = None
        iterations = 0
        first = starts[0]
        speeds, weight, lattice_wear = first.speeds, first.weight, first.lattice_wear
        for iterations in range(1, self.max_iterations + 1):  # noqa: B007 - reported below
            refiner = Refiner(track, model, temperatures, self.free)
            if iterations == 1:
                best = None
                for start in starts:
                    v, w = self._refine(refiner, start.speeds, start.weight, trip_time, fast)
                    score = refiner.wear_sum + (0.0 if trip_time is not None
                                                else w * track.trip_time(v))
                    if trip_time is not None and track.trip_time(v) \
                            > (1.0 + self.time_rtol) * trip_time:
                        # Late: only if nothing else is in time. Sooner is in time: the trip
                        # time is a bound, so a quicker start that wears less must win, or the
                        # wear would rise with the time allowed (issue 29, item 10).
                        score = math.inf
                    if best is None or score < best.score:
                        best = _Candidate(score, v, w, start.lattice_wear, refiner.wear_sum)
                speeds, weight, lattice_wear = best.speeds, best.weight, best.lattice_wear
                refiner.wear_sum = best.wear_sum
            else:
                speeds, weight = self._refine(refiner, speeds, weight, trip_time, fast)
            evaluation = evaluate(track, speeds, model)
            residual = abs(evaluation.wear_mm3 - refiner.wear_sum) / max(evaluation.wear_mm3,
                                                                         TINY_WEAR_MM3)
            change = abs(evaluation.wear_mm3 - previous)
            if change <= self.wear_rtol * evaluation.wear_mm3 or residual <= EXACT_RESIDUAL:
                converged = True
                break
            previous = evaluation.wear_mm3
            temperatures = evaluation.temperatures.at_steps()
        assert evaluation is not None
        for _ in range(MAX_FEASIBILITY_PASSES):
            if evaluation.feasible or not self.refine:
                break
            # At the friction limit, the pressures simulated along the result may move a
            # tyre's peak below its force: ease those steps with those pressures.
            speeds = self._feasible_at(speeds, evaluation.temperatures.at_steps())
            evaluation = evaluate(track, speeds, model)
        return self._profile(speeds, evaluation, weight, iterations, converged, residual,
                             fastest_s, lattice_wear)

    def _profile(self, speeds, evaluation, weight, iterations, converged, residual,
                 fastest_s, lattice_wear) -> SpeedProfile:
        return SpeedProfile(
            distance_m=readonly(self.track.distance_m.copy()),
            speed_mps=readonly(np.array(speeds, dtype=np.float64)),
            time_s=readonly(np.concatenate(([0.0], np.cumsum(evaluation.segment_time_s)))),
            wear_mm3=readonly(np.concatenate(([0.0], np.cumsum(evaluation.segment_wear_mm3)))),
            temperature_K=evaluation.temperature_K,
            carcass_temperature_K=evaluation.carcass_temperature_K,
            tyre_wear_mm3=evaluation.tyre_wear_mm3,
            total_wear_mm3=evaluation.wear_mm3,
            trip_time_s=evaluation.time_s,
            time_weight=float(weight),
            iterations=iterations,
            converged=converged,
            temperature_residual=residual,
            fastest_trip_time_s=fastest_s,
            lattice_wear_mm3=float(lattice_wear),
            route_name=self.route.name,
        )


def optimal_speed_profile(
    route: Route | str,
    trip_time: float | None = None,
    time_weight: float | None = None,
    *,
    ds: float = DEFAULT_DS_M,
    dv: float = DEFAULT_DV_MPS,
    v_start: float = 0.0,
    v_end: float | None = None,
    vehicle: VehicleParams = VehicleParams(),
    t_air: float = DEFAULT_T_AIR_K,
    tyre_temperature: float | None = None,
    friction_safety: float = DEFAULT_FRICTION_SAFETY,
    wear_rtol: float = DEFAULT_WEAR_RTOL,
    max_iterations: int = DEFAULT_MAX_ITERATIONS,
    time_rtol: float = DEFAULT_TIME_RTOL,
    refine: bool = True,
) -> SpeedProfile:
    """The speed profile that minimises the tyre wear of all four tyres along ``route``.

    Give exactly one of ``trip_time`` (minimise wear subject to the trip time, met within
    ``time_rtol``, or sooner if wear alone already arrives sooner) and ``time_weight``
    (minimise wear + ``time_weight`` x trip time).

    Args:
        route: a :class:`~tyrewear_gym.road.Route` or a name :func:`resolve_route` accepts;
            a closed route is driven as one lap from ``s = 0``.
        trip_time: s (> 0, at least the fastest feasible trip, which the error names).
        time_weight: mm^3 of wear that one second of trip time is worth (>= 0).
        ds: distance step, m (> 0); the route is cut into equal steps of at most ``ds``.
        dv: speed step of the lattice, m/s (> 0).
        v_start: speed at the start, m/s (need not lie on the grid).
        v_end: speed at the end, m/s, or None (free).
        vehicle: the car (its mass, aerodynamics, powertrain, brakes, load transfer, tyres).
        t_air: air temperature, K. tyre_temperature: the tyres' temperature at the start, K,
            tread and carcass alike (default their cold-inflation temperature).
        friction_safety: the usable fraction of each tyre's adhesion limit ``mu_s Fz``.
        wear_rtol: tolerance of the temperature iteration (see :class:`SpeedProfile`'s
            ``temperature_residual``); max_iterations: at most this many iterations.
        time_rtol: tolerance of the trip time, fraction.
        refine: refine the lattice optimum by projected Newton on the node speeds (default);
            False returns the lattice optimum itself (speeds on the grid).

    Memory: the stage costs are held as two ``n x n_v x n_v`` float64 arrays (wear and time;
    40 MB for the country route at the default grid).

    Raises:
        ValueError: on a bad value (naming it), a trip time shorter than the fastest feasible
            one (naming that), or boundary speeds that cannot be joined.
    """
    trip_time, time_weight = objective(trip_time, time_weight)
    problem = Problem(route, ds=ds, dv=dv, v_start=v_start, v_end=v_end, vehicle=vehicle,
                      t_air=t_air, tyre_temperature=tyre_temperature,
                      friction_safety=friction_safety, wear_rtol=wear_rtol,
                      max_iterations=max_iterations, time_rtol=time_rtol, refine=refine)
    return problem.optimise(trip_time, time_weight)


def fastest_trip_time(route: Route | str, **solver: object) -> float:
    """The fastest feasible trip along ``route``, s, under the solver's settings (the keyword
    arguments of :func:`optimal_speed_profile`): the lowest ``trip_time`` it accepts."""
    return Problem(route, **solver).fastest().evaluation.time_s


def warm_up() -> float:
    """Compile (or load from numba's disk cache) every kernel of the solver by solving a short
    straight; returns the seconds it took, which a timing of a solve should not count."""
    start = time.perf_counter()
    route = Route([Straight(WARM_UP_LENGTH_M)], "warm-up")
    profile = optimal_speed_profile(route, time_weight=INITIAL_TIME_WEIGHT)
    optimal_speed_profile(route, trip_time=profile.trip_time_s)
    optimal_speed_profile(route, trip_time=fastest_trip_time(route) * 1.01)
    return time.perf_counter() - start
