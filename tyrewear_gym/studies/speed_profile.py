"""Wear-optimal speed profiles along a route: dynamic programming over (distance, speed).

The problem: choose the speed ``v(s)`` along a route that minimises the tread worn off all four
tyres, subject to a trip time ``T`` (or that minimises wear plus a price ``lambda`` per second of
trip time), the speed limits, the tyres' friction limits, the powertrain's torque and power and
the brakes' torque, and given start and end speeds.

Method.

1. *Lattice dynamic programme* (Bellman, *Dynamic Programming*, 1957; for speed profiles e.g.
   Hellstrom et al., Control Eng. Practice 17, 2009). Distance is cut into ``n`` steps of about
   ``ds`` and speed into a grid of spacing ``dv``. A move from speed ``v1`` at one node to ``v2``
   at the next is priced by the quasi-steady tyre model of
   :mod:`tyrewear_gym.studies.quasi_steady` (the environment's own physics kernels): its wear
   ``W_j(v1, v2)`` and its time ``T_j = 2 ds / (v1 + v2)``. Per step the stage cost is an
   ``n_v x n_v`` matrix ``W_j + lambda T_j`` (``inf`` where infeasible), and Bellman's
   recursion ``V_j(v) = min_v' [W_j(v, v') + lambda T_j(v, v') + V_j+1(v')]`` runs backwards
   from the end. This finds the global structure of the optimum (where to slow down, where to
   cruise) but can change speed only in steps of ``dv``, i.e. with accelerations of at least
   ``v dv / ds``.
2. *Newton refinement*. Wear grows roughly with the cube of the tyre force, so those bursts
   cost far more than the gentle ramps of the true optimum. The objective couples only
   neighbouring nodes, so its Hessian is tridiagonal and a projected Newton step on the node
   speeds costs O(n) (:class:`_Refiner`); it converges to the continuous optimum at the step
   ``ds``, whatever ``dv`` (``refine=False`` keeps the lattice optimum).
3. *Trip time*. Bisection on ``lambda`` over the lattice (Everett's generalised Lagrange
   multipliers, Oper. Res. 11, 1963: the optimum's trip time falls monotonically as ``lambda``
   grows), then a secant on ``log lambda`` for the refined optimum. The sweep over ``lambda``
   traces the Pareto front of wear against trip time (:func:`pareto_front`).
4. *Temperature iteration*. Tyre temperature and pressure (MODEL.md sections 5 and 6) depend on
   the whole history, which a Markov stage cost cannot hold. The stage costs use per-step tyre
   temperatures: the initial one everywhere at first, then those simulated with the thermal
   model along the previous optimum; each re-solve refines the previous optimum with them,
   until the wear changes by less than ``wear_rtol`` (1 %).

:func:`evaluate_profile` prices any profile with the same stage cost and the simulated
temperatures; the optimum's reported wear is that evaluation.

Conventions: s in m from the route's start (a closed route is one lap from ``s = 0``), speeds
in m/s, times in s, wear in mm^3 (all four tyres), the time weight in mm^3 per second.

Run ``python -m tyrewear_gym.studies.speed_profile --route country --out DIR`` for the study:
the optimum at the trip time of a constant cruise, its saving against that cruise, the Pareto
front, CSV files, figures and ``summary.md``. The check against the environment
(``drive_profile_in_env``) will follow once the environment exists.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from tyrewear_gym._jit import kernel
from tyrewear_gym.physics.constants import V_EPS
from tyrewear_gym.road import Route, Straight, resolve_route
from tyrewear_gym.vehicle import N_WHEELS, VehicleParams

from . import quasi_steady as qs
from .quasi_steady import DEFAULT_FRICTION_SAFETY, MM3_PER_M3, Status

# ---------------------------------------------------------------------------------------------
# Defaults and constants
# ---------------------------------------------------------------------------------------------

#: Default distance step, m: short against a bend's clothoid (20-50 m on the built-in routes).
DEFAULT_DS_M: float = 5.0
#: Default speed step, m/s (1.8 km/h).
DEFAULT_DV_MPS: float = 0.5
#: Default air temperature, K (MODEL.md section 8's reference, 22 C).
DEFAULT_T_AIR_K: float = 295.0
#: The temperature iteration stops when the optimum's wear changes by less than this fraction
#: from one iteration to the next.
DEFAULT_WEAR_RTOL: float = 0.01
#: Wear below which the relative temperature residual is taken against this value, mm^3
#: (a profile that wears nothing has converged).
_TINY_WEAR: float = 1e-12
#: Most temperature iterations (each one refinement with freshly simulated temperatures).
DEFAULT_MAX_ITERATIONS: int = 8
#: The bisection (and the secant) on the time weight stop when the trip time is within this
#: fraction of the target (well inside the 1 % asked of the optimiser).
DEFAULT_TIME_RTOL: float = 0.002
#: First time weight the bisection tries, mm^3/s (the order of the default car's wear per
#: second of cruising on a country road).
INITIAL_TIME_WEIGHT: float = 1.0
#: Factor by which the bisection widens its bracket of time weights until it holds the target.
WEIGHT_BRACKET_GROWTH: float = 4.0
#: Most bracketing steps and bisection steps on the time weight.
MAX_BRACKET_STEPS: int = 60
MAX_BISECTION_STEPS: int = 60
#: The bisection's bracket is closed when its weights differ by less than this fraction: the
#: trip time is then a step of the discrete grid, not a matter of the weight.
WEIGHT_BRACKET_RTOL: float = 1e-9
#: Relative round-off allowed when a speed is compared with its limit.
SPEED_LIMIT_RTOL: float = 1e-9
#: Relative slack when a sample's position is matched to a distance node (round-off of s / ds).
SAMPLE_MATCH_RTOL: float = 1e-9
#: The study's default cruise: this fraction of the route's lowest speed limit, so that the
#: constant-speed cruise it is compared with is legal everywhere on the route.
CRUISE_FRACTION: float = 0.7
#: Default Pareto sweep: this many time weights, geometrically spaced by ``PARETO_WEIGHT_RATIO``
#: around a centre weight (in the study, the weight of its optimum).
DEFAULT_PARETO_POINTS: int = 9
PARETO_WEIGHT_RATIO: float = 3.0
#: Relative temperature residual below which the temperatures simulated along the optimum are
#: those it was priced with (isothermal tyres): converged without a second iteration.
_EXACT_RESIDUAL: float = 1e-12

# The Newton refinement of the lattice optimum (see _Refiner).
#: Lowest speed the refinement gives a free node, m/s: the slip regularisation speed of the
#: physics core, below which the quasi-steady model loses its meaning.
MIN_REFINED_SPEED_MPS: float = V_EPS
#: Central-difference step of the stage costs' derivatives, m/s: large against the stage
#: cost's round-off (the slip solve converges to 1e-10 of the load), small against the speeds.
REFINE_FD_STEP_MPS: float = 1e-2
#: Newton iterations at most per refinement, and the largest speed change that ends it, m/s.
REFINE_MAX_ITERATIONS: int = 50
REFINE_SPEED_TOL_MPS: float = 1e-4
#: The refinement stops when Newton's predicted decrease of the objective falls below this
#: fraction of it: the stage costs' round-off (the slip solve's tolerance) is of that order.
REFINE_DECREASE_RTOL: float = 1e-10
#: Relative distance from a speed bound within which a node counts as on it.
BOUND_RTOL: float = 1e-12
#: Levenberg damping: first shift relative to the largest Hessian diagonal, and at most this
#: many doublings.
DAMPING_INITIAL: float = 1e-10
MAX_DAMPING_STEPS: int = 80
#: Armijo's sufficient-decrease fraction and the most halvings of the line search.
ARMIJO_FRACTION: float = 1e-4
MAX_LINE_SEARCH_STEPS: int = 30
#: Time weight, mm^3/s, at which the lattice's time-optimal profile is priced when the trip
#: time asked for is shorter than the lattice can drive: time then outweighs wear by orders of
#: magnitude (the default car wears tens of mm^3 per second at the friction limit).
FASTEST_TIME_WEIGHT: float = 1e5
#: Trip-time secant on the log of the time weight: first step, largest step, most steps.
REFINE_LOG_WEIGHT_STEP: float = 0.2
REFINE_MAX_LOG_WEIGHT_CHANGE: float = 1.5
REFINE_MAX_SECANT_STEPS: int = 30

#: Wheel names for the per-tyre columns, in the vehicle's wheel order.
WHEEL_LABELS: tuple[str, ...] = ("FL", "FR", "RL", "RR")


# ---------------------------------------------------------------------------------------------
# Results
# ---------------------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class SpeedProfile:
    """A wear-optimal speed profile (arrays per distance node, read-only).

    distance_m: node positions from the start, m. speed_mps: speed at each node, m/s.
    time_s: cumulative time, s (0 at the start). wear_mm3: cumulative wear of all four tyres,
    mm^3 (0 at the start). temperature_K: tyre temperatures at each node, K, (n + 1, 4).
    tyre_wear_mm3: wear of each tyre, mm^3, (4,) in the vehicle's wheel order.
    total_wear_mm3, trip_time_s: the totals. time_weight: the weight of trip time at the
    optimum, mm^3/s. iterations: temperature iterations used (each a refinement with the
    temperatures simulated along the previous optimum; the first also the lattice DP).
    converged: whether the temperature iteration met its tolerance. temperature_residual: the
    last iteration's relative difference between the wear the optimiser priced along its
    optimum (at the temperatures it assumed) and the wear with the temperatures simulated along
    it.
    fastest_trip_time_s: the fastest trip the lattice (grid) can drive with the same boundary
    speeds, an upper bound of the fastest feasible trip (the lattice accelerates in steps of
    ``dv``); computed when a trip time was asked for, else NaN. lattice_wear_mm3: the wear of the
    lattice optimum before the Newton refinement, priced at the initial tyre temperatures.
    route_name: the route's name.

    Totals and cumulative wear come from :func:`evaluate_profile`'s model along this profile,
    with the temperature simulated along it.
    """

    distance_m: np.ndarray
    speed_mps: np.ndarray
    time_s: np.ndarray
    wear_mm3: np.ndarray
    temperature_K: np.ndarray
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


@dataclasses.dataclass(frozen=True)
class ProfileEvaluation:
    """A speed profile priced by the quasi-steady model (:func:`evaluate_profile`).

    wear_mm3: total wear of all four tyres, mm^3 (NaN where a tyre cannot produce its force).
    time_s: trip time, s. feasible: whether every constraint holds (speed limits, friction,
    torque, power, wheels on the ground, progress). reason: the first violation, '' if none.
    segment_wear_mm3, segment_time_s: per step (n,). status: per step, a
    :class:`~tyrewear_gym.studies.quasi_steady.Status` code (n,). over_limit: per node, whether
    its speed exceeds the node's speed limit (n + 1,). tyre_wear_mm3: per tyre, mm^3 (4,).
    temperature_K: tyre temperatures at each node, K, (n + 1, 4).
    """

    wear_mm3: float
    time_s: float
    feasible: bool
    reason: str
    segment_wear_mm3: np.ndarray
    segment_time_s: np.ndarray
    status: np.ndarray
    over_limit: np.ndarray
    tyre_wear_mm3: np.ndarray
    temperature_K: np.ndarray


@dataclasses.dataclass(frozen=True)
class ParetoFront:
    """Wear against trip time along a sweep of the time weight, sorted by trip time.

    time_weight: mm^3/s. trip_time_s: s. wear_mm3: total wear, all four tyres, mm^3.
    profiles: the optimum at each weight, in the same order.
    """

    time_weight: np.ndarray
    trip_time_s: np.ndarray
    wear_mm3: np.ndarray
    profiles: tuple[SpeedProfile, ...]


# ---------------------------------------------------------------------------------------------
# Input checks
# ---------------------------------------------------------------------------------------------


def _positive(name: str, value: float, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise TypeError(f"{name}={value!r}: expected a number in {unit}")
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"{name}={value!r}: expected a finite number > 0 {unit}")
    return float(value)


def _non_negative(name: str, value: float, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise TypeError(f"{name}={value!r}: expected a number in {unit}")
    if not (math.isfinite(value) and value >= 0):
        raise ValueError(f"{name}={value!r}: expected a finite number >= 0 {unit}")
    return float(value)


@dataclasses.dataclass(frozen=True)
class _Model:
    """The car and the conditions, checked once; ``vc`` and ``tc`` are the compiled constants
    (:class:`~tyrewear_gym.vehicle.VehicleConsts`, :class:`~tyrewear_gym.physics.TyreConsts`),
    built once because ``VehicleParams.consts`` searches the tyre's peak slip."""

    vehicle: VehicleParams
    t_air: float
    tyre_temperature: float
    friction_safety: float
    vc: tuple
    tc: tuple

    @classmethod
    def build(cls, vehicle: VehicleParams, t_air: float, tyre_temperature: float | None,
              friction_safety: float) -> _Model:
        if not isinstance(vehicle, VehicleParams):
            raise TypeError(f"vehicle={vehicle!r}: expected a VehicleParams")
        t_air = _positive("t_air", t_air, "K")
        t0 = vehicle.tyre.t_cold if tyre_temperature is None else tyre_temperature
        t0 = _positive("tyre_temperature", t0, "K")
        safety = _positive("friction_safety", friction_safety, "(fraction of mu_s Fz)")
        if safety > 1.0:
            raise ValueError(f"friction_safety={friction_safety!r}: expected 0 < value <= 1 "
                             "(the usable fraction of the adhesion limit)")
        return cls(vehicle, t_air, t0, safety, vehicle.consts(), vehicle.tyre.consts())


# ---------------------------------------------------------------------------------------------
# The road seen by the profile
# ---------------------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class _Track:
    """The route between consecutive profile nodes.

    ds: step lengths, m (n,). curvature: each step's mean curvature, 1/m (n,): the heading
    change over the step divided by its length, so the lateral impulse of a bend is exact.
    surface: each step's lowest road friction factor (n,): the grip one can count on.
    node_limit: the speed limit at each node (n + 1,), m/s: the lowest limit on the steps on
    either side. Within a step the speed lies between its end speeds, so a profile that keeps
    every node within its limit keeps every point of the road within the local limit.
    """

    distance_m: np.ndarray
    ds: np.ndarray
    curvature: np.ndarray
    surface: np.ndarray
    node_limit: np.ndarray


def _interval_min(values: np.ndarray, spacing: float, lo: np.ndarray,
                  hi: np.ndarray) -> np.ndarray:
    """Lowest sample of ``values`` (sampled every ``spacing`` m from 0) over each [lo, hi],
    counting the samples on either side of the interval (linear interpolation in between)."""
    n = values.shape[0]
    i_lo = np.clip(np.floor(lo / spacing + SAMPLE_MATCH_RTOL).astype(np.int64), 0, n - 1)
    i_hi = np.clip(np.ceil(hi / spacing - SAMPLE_MATCH_RTOL).astype(np.int64), 0, n - 1)
    i_hi = np.maximum(i_hi, i_lo)
    # minimum.reduceat over interleaved [start, stop) pairs; the sentinel makes stop = n valid.
    padded = np.append(values, np.inf)
    bounds = np.empty(2 * lo.shape[0], dtype=np.int64)
    bounds[0::2], bounds[1::2] = i_lo, i_hi + 1
    return np.minimum.reduceat(padded, bounds)[0::2]


def _track(route: Route, distance_m: np.ndarray) -> _Track:
    ra = route.arrays
    heading = np.interp(distance_m, ra.s, ra.heading)
    ds = np.diff(distance_m)
    curvature = np.diff(heading) / ds
    lo, hi = distance_m[:-1], distance_m[1:]
    surface = _interval_min(ra.friction, ra.ds, lo, hi)
    step_limit = _interval_min(ra.speed_limit, ra.ds, lo, hi)
    node_limit = np.minimum(np.append(step_limit[:1], step_limit),
                            np.append(step_limit, step_limit[-1:]))
    return _Track(distance_m, ds, curvature, surface, node_limit)


def _nodes(route: Route, ds: float) -> np.ndarray:
    """``n + 1`` equally spaced nodes from 0 to the route's length, spacing at most ``ds``."""
    n = max(1, math.ceil(route.length / ds - SAMPLE_MATCH_RTOL))
    return np.linspace(0.0, route.length, n + 1)


# ---------------------------------------------------------------------------------------------
# Evaluation: one implementation for the optimiser and for any profile
# ---------------------------------------------------------------------------------------------


def _evaluate(track: _Track, speeds: np.ndarray, model: _Model) -> ProfileEvaluation:
    n = track.ds.shape[0]
    status = np.empty(n, dtype=np.int64)
    dt = np.empty(n)
    rows = np.empty((n, qs.N_ROWS, N_WHEELS))
    temperatures = np.empty((n + 1, N_WHEELS))
    qs.path_kernel(speeds, track.ds, track.curvature, track.surface,
                   np.full(N_WHEELS, model.tyre_temperature), model.t_air, model.vehicle.mass,
                   model.friction_safety, model.vc, model.tc, status, dt, rows, temperatures)
    tyre_steps = rows[:, qs.ROW_WEAR, :] * MM3_PER_M3
    segment_wear = tyre_steps.sum(axis=1)
    over = speeds > track.node_limit * (1.0 + SPEED_LIMIT_RTOL)
    reason = ""
    if over.any():
        k = int(np.argmax(over))
        reason = (f"speed {speeds[k]:.4g} m/s above the speed limit {track.node_limit[k]:.4g} "
                  f"m/s at s = {track.distance_m[k]:.1f} m")
    bad = status != Status.FEASIBLE
    if bad.any():
        k = int(np.argmax(bad))
        if not reason or track.distance_m[k] < track.distance_m[int(np.argmax(over))]:
            reason = (f"{Status(status[k]).name.lower()} limit on the step from "
                      f"s = {track.distance_m[k]:.1f} m to {track.distance_m[k + 1]:.1f} m "
                      f"({speeds[k]:.4g} -> {speeds[k + 1]:.4g} m/s)")
    for a in (segment_wear, dt, status, over, temperatures):
        a.flags.writeable = False
    return ProfileEvaluation(
        wear_mm3=float(segment_wear.sum()), time_s=float(dt.sum()), feasible=not reason,
        reason=reason, segment_wear_mm3=segment_wear, segment_time_s=dt, status=status,
        over_limit=over, tyre_wear_mm3=tyre_steps.sum(axis=0), temperature_K=temperatures)


def evaluate_profile(route: Route | str, distance_m: ArrayLike, speed_mps: ArrayLike, *,
                     vehicle: VehicleParams = VehicleParams(), t_air: float = DEFAULT_T_AIR_K,
                     tyre_temperature: float | None = None,
                     friction_safety: float = DEFAULT_FRICTION_SAFETY) -> ProfileEvaluation:
    """Wear, trip time and feasibility of a speed profile under the quasi-steady model.

    The profile is piecewise constant-acceleration between the given nodes (``v^2`` linear in
    ``s``); every step is priced by :func:`~tyrewear_gym.studies.quasi_steady.transition_kernel`,
    the optimiser's stage cost, with the tyre temperatures carried along by the thermal model.

    Args:
        route: a :class:`~tyrewear_gym.road.Route` or a name :func:`resolve_route` accepts.
        distance_m: node positions, m, strictly increasing within ``[0, route.length]``.
        speed_mps: speed at each node, m/s (>= 0).
        vehicle: the car. t_air: air temperature, K. tyre_temperature: the tyres' temperature at
            the start, K (default their cold-inflation temperature ``t_cold``).
        friction_safety: the usable fraction of each tyre's adhesion limit.
    """
    route = resolve_route(route)
    model = _Model.build(vehicle, t_air, tyre_temperature, friction_safety)
    s = np.asarray(distance_m, dtype=np.float64)
    v = np.asarray(speed_mps, dtype=np.float64)
    if s.ndim != 1 or s.shape[0] < 2:
        raise ValueError(f"distance_m must be 1-D with at least 2 nodes, got shape {s.shape}")
    if v.shape != s.shape:
        raise ValueError(f"speed_mps has shape {v.shape}, expected distance_m's {s.shape}")
    for name, a in (("distance_m", s), ("speed_mps", v)):
        if not np.all(np.isfinite(a)):
            raise ValueError(f"{name} must be finite, got {a[~np.isfinite(a)][0]!r}")
    if np.any(np.diff(s) <= 0):
        k = int(np.argmax(np.diff(s) <= 0))
        raise ValueError(f"distance_m must be strictly increasing, got {s[k]!r} then "
                         f"{s[k + 1]!r} at index {k}")
    slack = SAMPLE_MATCH_RTOL * route.length
    if s[0] < -slack or s[-1] > route.length + slack:
        raise ValueError(f"distance_m must lie within [0, {route.length:.6g}] m (route "
                         f"{route.name!r}), got [{s[0]!r}, {s[-1]!r}]")
    if np.any(v < 0):
        raise ValueError(f"speed_mps must be >= 0, got {v[v < 0][0]!r}")
    return _evaluate(_track(route, np.clip(s, 0.0, route.length)), v, model)


# ---------------------------------------------------------------------------------------------
# The dynamic programme
# ---------------------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class _Grid:
    """Allowed speeds at each node: ``speeds[j, :counts[j]]`` (padding beyond), m/s. The start
    (and the end, if fixed) node holds one speed, the boundary value; the others the grid
    ``i dv`` up to the node's speed limit."""

    speeds: np.ndarray
    counts: np.ndarray
    time: np.ndarray  # (n, n_v, n_v): each move's duration, s (0 where it is no move)


def _grid(track: _Track, dv: float, v_start: float, v_end: float | None) -> _Grid:
    top = float(track.node_limit.max())
    levels = np.arange(math.floor(top / dv * (1.0 + SPEED_LIMIT_RTOL)) + 1) * dv
    n_v = levels.shape[0]
    counts = np.searchsorted(levels, track.node_limit * (1.0 + SPEED_LIMIT_RTOL), side="right")
    speeds = np.broadcast_to(levels, (track.node_limit.shape[0], n_v)).copy()
    speeds[0, 0], counts[0] = v_start, 1
    if v_end is not None:
        speeds[-1, 0], counts[-1] = v_end, 1
    valid = np.arange(n_v)[None, :] < counts[:, None]
    speeds[~valid] = 0.0
    pair = speeds[:-1, :, None] + speeds[1:, None, :]
    moves = valid[:-1, :, None] & valid[1:, None, :] & (pair > 0)
    duration = np.zeros(pair.shape)
    np.divide(2.0 * track.ds[:, None, None], pair, out=duration, where=moves)
    return _Grid(speeds, counts.astype(np.int64), duration)


def _wear_tensor(track: _Track, grid: _Grid, temperatures: np.ndarray,
                 model: _Model) -> np.ndarray:
    """Stage wear ``W[j, i, k]``, mm^3, inf where infeasible (see ``wear_tensor_kernel``)."""
    wear = np.empty(grid.time.shape)
    qs.wear_tensor_kernel(grid.speeds, grid.counts, track.ds, track.curvature, track.surface,
                          np.ascontiguousarray(temperatures), model.t_air, model.vehicle.mass,
                          model.friction_safety, model.vc, model.tc, wear)
    return wear


@kernel
def bellman_kernel(wear, duration, counts, wear_coeff, time_coeff, path):
    """Bellman's backward recursion over the stage cost ``wear_coeff W + time_coeff T``
    (``inf`` wear marks an infeasible move), then the forward pass from the start node's
    single speed. Writes the optimal speed index of each node into ``path``; returns the
    optimal cost and the path's wear and time (``inf`` if no feasible path exists)."""
    n, n_v = wear.shape[0], wear.shape[2]
    policy = np.empty((n, n_v), dtype=np.int64)
    value = np.full(n_v, math.inf)
    new = np.full(n_v, math.inf)
    for k in range(counts[n]):
        value[k] = 0.0
    for j in range(n - 1, -1, -1):
        for i in range(n_v):
            new[i] = math.inf
            policy[j, i] = -1
        for i in range(counts[j]):
            best, arg = math.inf, -1
            for k in range(counts[j + 1]):
                w = wear[j, i, k]
                if w < math.inf and value[k] < math.inf:
                    q = wear_coeff * w + time_coeff * duration[j, i, k] + value[k]
                    if q < best:
                        best, arg = q, k
            new[i], policy[j, i] = best, arg
        value, new = new, value
    path[0] = 0
    if not value[0] < math.inf:
        return math.inf, math.inf, math.inf
    total_wear, total_time = 0.0, 0.0
    for j in range(n):
        k = policy[j, path[j]]
        total_wear += wear[j, path[j], k]
        total_time += duration[j, path[j], k]
        path[j + 1] = k
    return value[0], total_wear, total_time


def bellman_numpy(wear: np.ndarray, duration: np.ndarray, counts: np.ndarray,
                  wear_coeff: float, time_coeff: float) -> tuple[np.ndarray, float]:
    """Reference implementation of :func:`bellman_kernel` in plain numpy, one ``n_v x n_v``
    stage-cost matrix per step; returns the path's speed indices and the optimal cost."""
    n, n_v = wear.shape[0], wear.shape[2]
    value = np.where(np.arange(n_v) < counts[n], 0.0, np.inf)
    policy = np.empty((n, n_v), dtype=np.int64)
    rows = np.arange(n_v)
    for j in range(n - 1, -1, -1):
        feasible = np.isfinite(wear[j])
        finite_wear = np.where(feasible, wear[j], 0.0)
        stage = np.where(feasible, wear_coeff * finite_wear + time_coeff * duration[j], np.inf)
        q = stage + value[None, :]
        policy[j] = np.argmin(q, axis=1)
        value = q[rows, policy[j]]
    path = np.zeros(n + 1, dtype=np.int64)
    for j in range(n):
        path[j + 1] = policy[j, path[j]]
    return path, float(value[0])


@dataclasses.dataclass(frozen=True)
class _Solution:
    path: np.ndarray
    wear: float
    time: float
    weight: float


def _solve(wear: np.ndarray, grid: _Grid, weight: float) -> _Solution:
    path = np.empty(wear.shape[0] + 1, dtype=np.int64)
    _, w, t = bellman_kernel(wear, grid.time, grid.counts, 1.0, weight, path)
    if not math.isfinite(t):
        raise ValueError("no feasible speed profile: the start and end speeds cannot be joined "
                         "within the limits (speed, friction, torque, power) on this grid")
    return _Solution(path, w, t, weight)


def _fastest(wear: np.ndarray, grid: _Grid) -> _Solution:
    """The minimum-time profile (time only; wear merely marks feasibility)."""
    path = np.empty(wear.shape[0] + 1, dtype=np.int64)
    _, w, t = bellman_kernel(wear, grid.time, grid.counts, 0.0, 1.0, path)
    if not math.isfinite(t):
        raise ValueError("no feasible speed profile: the start and end speeds cannot be joined "
                         "within the limits (speed, friction, torque, power) on this grid")
    return _Solution(path, w, t, math.inf)


def _meet_trip_time(wear: np.ndarray, grid: _Grid, trip_time: float, rtol: float,
                    guess: float) -> _Solution:
    """The optimum whose trip time is within ``rtol`` of ``trip_time``: bisection on the time
    weight in log space (the trip time falls monotonically with the weight)."""
    slowest = _solve(wear, grid, 0.0)
    if slowest.time <= trip_time * (1.0 + rtol):
        return slowest  # the time constraint does not bind: wear alone is already that quick
    lo = hi = None
    weight = guess
    for _ in range(MAX_BRACKET_STEPS):
        sol = _solve(wear, grid, weight)
        if abs(sol.time - trip_time) <= rtol * trip_time:
            return sol
        if sol.time > trip_time:
            lo = sol
            if hi is not None:
                break
            weight *= WEIGHT_BRACKET_GROWTH
        else:
            hi = sol
            if lo is not None:
                break
            weight /= WEIGHT_BRACKET_GROWTH
    if lo is None or hi is None:
        raise ValueError(f"trip_time={trip_time!r} s could not be bracketed by time weights "
                         f"up to {weight:.3g} mm^3/s")
    for _ in range(MAX_BISECTION_STEPS):
        if hi.weight <= lo.weight * (1.0 + WEIGHT_BRACKET_RTOL):
            break
        sol = _solve(wear, grid, math.sqrt(lo.weight * hi.weight))
        if abs(sol.time - trip_time) <= rtol * trip_time:
            return sol
        if sol.time > trip_time:
            lo = sol
        else:
            hi = sol
    # The trip time jumps across the target between two adjacent optima (a non-convex step of
    # the discrete front): take the closer one.
    return min((lo, hi), key=lambda s: abs(s.time - trip_time))


# ---------------------------------------------------------------------------------------------
# Continuous refinement: projected Newton on the node speeds
# ---------------------------------------------------------------------------------------------
#
# The lattice optimum can change speed only in steps of dv, i.e. with accelerations of at least
# about v dv / ds (1 m/s^2 at 10 m/s on the default grid). Wear grows roughly with the cube of
# the tyre force, so such bursts cost far more than the gentle ramps of the true optimum (on
# the country route the lattice optimum wears about 50 % more than the converged one). The
# objective sum_j W_j(v_j, v_j+1) + lambda sum_j T_j(v_j, v_j+1) couples only neighbouring
# nodes, so its Hessian is tridiagonal: a Newton step costs O(n), with the stage costs'
# derivatives by central differences of the very stage cost the lattice used (7 evaluations a
# step). Speed limits are bounds (projected Newton, Bertsekas, SIAM J. Control Optim. 20, 1982);
# the other constraints are walls of infinite cost that the line search does not cross, and a
# stage whose stencil touches one keeps its speeds.

@kernel
def tridiagonal_spd_solve(diag, off, rhs, out):
    """Solve the symmetric tridiagonal system (``diag``, ``off``) ``x = rhs`` by Cholesky
    (Thomas) elimination into ``out``; returns False, leaving ``out`` undefined, if the matrix
    is not positive definite (a pivot <= 0)."""
    n = diag.shape[0]
    pivot = np.empty(n)
    y = np.empty(n)
    for i in range(n):
        p = diag[i]
        yi = rhs[i]
        if i > 0:
            factor = off[i - 1] / pivot[i - 1]
            p -= factor * off[i - 1]
            yi -= factor * y[i - 1]
        if not p > 0.0:
            return False
        pivot[i] = p
        y[i] = yi
    for i in range(n - 1, -1, -1):
        xi = y[i]
        if i < n - 1:
            xi -= off[i] * out[i + 1]
        out[i] = xi / pivot[i]
    return True


class _Refiner:
    """Projected Newton on the node speeds for one set of per-step tyre temperatures."""

    def __init__(self, track: _Track, model: _Model, temperatures: np.ndarray,
                 free: np.ndarray) -> None:
        self.track, self.model = track, model
        self.temperatures = np.ascontiguousarray(temperatures)
        self.free = free  # nodes whose speed the refinement may change
        self.upper = track.node_limit
        self.lower = np.full_like(self.upper, MIN_REFINED_SPEED_MPS)
        self.wear_sum = math.nan

    def stage_wear(self, v1: np.ndarray, v2: np.ndarray) -> np.ndarray:
        out = np.empty(v1.shape[0])
        qs.stage_wear_kernel(np.ascontiguousarray(v1), np.ascontiguousarray(v2), self.track.ds,
                             self.track.curvature, self.track.surface, self.temperatures,
                             self.model.t_air, self.model.vehicle.mass,
                             self.model.friction_safety, self.model.vc, self.model.tc, out)
        return out

    def objective(self, v: np.ndarray, weight: float) -> float:
        wear = self.stage_wear(v[:-1], v[1:])
        if not np.all(np.isfinite(wear)):
            return math.inf
        self.wear_sum = float(wear.sum())
        return self.wear_sum + weight * _trip_time(self.track, v)

    def newton(self, v0: np.ndarray, weight: float) -> np.ndarray:
        """The refined profile at ``weight`` (mm^3/s), from the feasible profile ``v0``."""
        ds = self.track.ds
        h = REFINE_FD_STEP_MPS
        v = v0.copy()
        f = self.objective(v, weight)
        if not math.isfinite(f):
            raise ValueError("the profile to refine is infeasible")
        for _ in range(REFINE_MAX_ITERATIONS):
            f1, f2 = self.free[:-1] * h, self.free[1:] * h
            a, b = v[:-1], v[1:]
            w00 = self.stage_wear(a, b)
            wp0, wm0 = self.stage_wear(a + f1, b), self.stage_wear(a - f1, b)
            w0p, w0m = self.stage_wear(a, b + f2), self.stage_wear(a, b - f2)
            wpp, wmm = self.stage_wear(a + f1, b + f2), self.stage_wear(a - f1, b - f2)
            stencil = np.stack((w00, wp0, wm0, w0p, w0m, wpp, wmm))
            blocked = ~np.all(np.isfinite(stencil), axis=0)
            stencil[:, blocked] = 0.0
            w00, wp0, wm0, w0p, w0m, wpp, wmm = stencil
            g1 = (wp0 - wm0) / (2.0 * h)
            g2 = (w0p - w0m) / (2.0 * h)
            h11 = (wp0 - 2.0 * w00 + wm0) / h**2
            h22 = (w0p - 2.0 * w00 + w0m) / h**2
            h12 = (wpp - wp0 - w0p + 2.0 * w00 - wm0 - w0m + wmm) / (2.0 * h**2)
            # The time term, exactly: T_j = 2 ds / (v_j + v_j+1).
            pair = a + b
            t1 = -2.0 * ds / pair**2
            t2 = 4.0 * ds / pair**3
            n = v.shape[0]
            grad = np.zeros(n)
            diag = np.zeros(n)
            off = np.zeros(n - 1)
            grad[:-1] += g1 + weight * t1
            grad[1:] += g2 + weight * t1
            diag[:-1] += h11 + weight * t2
            diag[1:] += h22 + weight * t2
            off[:] = h12 + weight * t2
            # Frozen: fixed nodes, nodes of blocked stages, bounds that hold the descent back.
            frozen = ~self.free.copy()
            frozen[:-1] |= blocked
            frozen[1:] |= blocked
            frozen |= (v >= self.upper * (1.0 - BOUND_RTOL)) & (grad < 0.0)
            frozen |= (v <= self.lower * (1.0 + BOUND_RTOL)) & (grad > 0.0)
            if frozen.all():
                break
            diag[frozen] = 1.0
            grad[frozen] = 0.0
            off[frozen[:-1] | frozen[1:]] = 0.0
            step = np.empty(n)
            damping = 0.0
            scale = float(np.max(np.abs(diag[~frozen])))
            for _ in range(MAX_DAMPING_STEPS):
                if tridiagonal_spd_solve(diag + damping * ~frozen, off, -grad, step) \
                        and float(grad @ step) < 0.0:
                    break
                # Levenberg: shift the spectrum until the Newton matrix is positive definite.
                damping = max(2.0 * damping, DAMPING_INITIAL * scale)
            else:
                break
            slope = float(grad @ step)
            if -slope <= REFINE_DECREASE_RTOL * abs(f):
                break  # Newton predicts no decrease above the stage costs' round-off
            alpha = 1.0
            for _ in range(MAX_LINE_SEARCH_STEPS):
                trial = np.clip(v + alpha * step, self.lower, self.upper)
                trial[~self.free] = v[~self.free]
                f_trial = self.objective(trial, weight)
                if f_trial <= f + ARMIJO_FRACTION * alpha * slope:
                    break
                alpha *= 0.5
            else:
                break
            moved = float(np.max(np.abs(trial - v)))
            v, f = trial, f_trial
            if moved <= REFINE_SPEED_TOL_MPS:
                break
        self.objective(v, weight)  # leaves wear_sum at the result
        return v

    def meet_trip_time(self, v0: np.ndarray, weight: float, target: float,
                       rtol: float) -> tuple[np.ndarray, float]:
        """The refined profile of trip time ``target`` (within ``rtol``): secant iteration on
        the log of the time weight (the refined trip time falls smoothly with the weight).
        A weight of 0 (wear alone already arrives in time) stays 0 if the refined profile
        still arrives in time."""
        if weight == 0.0:
            v = self.newton(v0, 0.0)
            if _trip_time(self.track, v) <= target * (1.0 + rtol):
                return v, 0.0
        weight = weight if math.isfinite(weight) and weight > 0 else INITIAL_TIME_WEIGHT
        v_a = self.newton(v0, weight)
        t_a, lw_a = _trip_time(self.track, v_a), math.log(weight)
        if abs(t_a - target) <= rtol * target:
            return v_a, weight
        lw_b = lw_a + (REFINE_LOG_WEIGHT_STEP if t_a > target else -REFINE_LOG_WEIGHT_STEP)
        v_b = self.newton(v_a, math.exp(lw_b))
        t_b = _trip_time(self.track, v_b)
        best = min(((abs(t_a - target), lw_a, v_a), (abs(t_b - target), lw_b, v_b)),
                   key=lambda c: c[0])
        for _ in range(REFINE_MAX_SECANT_STEPS):
            if abs(t_b - target) <= rtol * target:
                return v_b, math.exp(lw_b)
            if t_b != t_a:
                lw_new = lw_b + (target - t_b) * (lw_b - lw_a) / (t_b - t_a)
            else:
                lw_new = lw_b + (REFINE_LOG_WEIGHT_STEP if t_b > target
                                 else -REFINE_LOG_WEIGHT_STEP)
            lw_new = min(max(lw_new, lw_b - REFINE_MAX_LOG_WEIGHT_CHANGE),
                         lw_b + REFINE_MAX_LOG_WEIGHT_CHANGE)
            v_new = self.newton(v_b, math.exp(lw_new))
            lw_a, t_a = lw_b, t_b
            lw_b, v_b, t_b = lw_new, v_new, _trip_time(self.track, v_new)
            if abs(t_b - target) < best[0]:
                best = (abs(t_b - target), lw_b, v_b)
        _, lw, v = best
        self.objective(v, math.exp(lw))
        return v, math.exp(lw)


def _trip_time(track: _Track, v: np.ndarray) -> float:
    """Trip time of a profile, s: ``sum 2 ds / (v_j + v_j+1)``, constant acceleration."""
    return float(np.sum(2.0 * track.ds / (v[:-1] + v[1:])))


class _Problem:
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
        self.model = _Model.build(vehicle, t_air, tyre_temperature, friction_safety)
        ds = _positive("ds", ds, "m")
        dv = _positive("dv", dv, "m/s")
        v_start = _non_negative("v_start", v_start, "m/s")
        if v_end is not None:
            v_end = _non_negative("v_end", v_end, "m/s")
        self.wear_rtol = _positive("wear_rtol", wear_rtol, "(fraction)")
        self.time_rtol = _positive("time_rtol", time_rtol, "(fraction)")
        if isinstance(max_iterations, bool) or not isinstance(max_iterations, int) \
                or max_iterations < 1:
            raise ValueError(f"max_iterations={max_iterations!r}: expected an integer >= 1")
        self.max_iterations = max_iterations
        if ds > route.length:
            raise ValueError(f"ds={ds!r} m: expected at most the length of route "
                             f"{route.name!r}, {route.length:.6g} m")
        self.track = track = _track(route, _nodes(route, ds))
        if dv > track.node_limit.max():
            raise ValueError(f"dv={dv!r} m/s: expected at most the route's highest speed "
                             f"limit, {track.node_limit.max():.4g} m/s")
        for name, value, limit, where in (("v_start", v_start, track.node_limit[0], "start"),
                                          ("v_end", v_end, track.node_limit[-1], "end")):
            if value is not None and value > limit * (1.0 + SPEED_LIMIT_RTOL):
                raise ValueError(f"{name}={value!r} m/s: expected at most the speed limit at "
                                 f"the {where} of route {route.name!r}, {limit:.4g} m/s")
        self.v_end = v_end
        self.grid = _grid(track, dv, v_start, v_end)
        self._initial_wear: np.ndarray | None = None

    def initial_temperatures(self) -> np.ndarray:
        return np.full((self.track.ds.shape[0], N_WHEELS), self.model.tyre_temperature)

    def initial_wear(self) -> np.ndarray:
        """Stage costs with the tyres at their initial temperature all along (computed once)."""
        if self._initial_wear is None:
            self._initial_wear = _wear_tensor(self.track, self.grid,
                                              self.initial_temperatures(), self.model)
        return self._initial_wear

    def optimise(self, trip_time: float | None, time_weight: float | None) -> SpeedProfile:
        """Lattice DP, Newton refinement, and the temperature iteration around them."""
        track, grid, model = self.track, self.grid, self.model
        wear = self.initial_wear()
        fastest = math.nan
        near_fastest = False
        if trip_time is not None:
            quickest = _fastest(wear, grid)
            fastest = quickest.time
            if trip_time <= fastest * (1.0 + self.time_rtol):
                # Shorter than the lattice can drive (it accelerates only in steps of dv):
                # start from its time-optimal profile, priced at a weight at which time
                # dominates, and let the refinement find the rest -- or show that it is not
                # there.
                if not self.refine and trip_time < fastest * (1.0 - self.time_rtol):
                    raise ValueError(
                        f"trip_time={trip_time!r} s: expected at least the fastest feasible "
                        f"trip of route {self.route.name!r} on this grid, {fastest:.6g} s")
                sol = _solve(wear, grid, FASTEST_TIME_WEIGHT)
                near_fastest = True
            else:
                sol = _meet_trip_time(wear, grid, trip_time, self.time_rtol,
                                      INITIAL_TIME_WEIGHT)
        else:
            sol = _solve(wear, grid, time_weight)
        speeds = grid.speeds[np.arange(grid.speeds.shape[0]), sol.path]
        weight = sol.weight
        free = np.ones(speeds.shape[0], dtype=bool)
        free[0] = False
        if grid.counts[-1] == 1 and self.v_end is not None:
            free[-1] = False

        # The temperature iteration: each re-solve refines the previous optimum by Newton with
        # the per-step pressures simulated along it (the lattice DP runs once, at the initial
        # temperatures: a temperature change moves stage costs by about a per cent, too little
        # to change the optimum's structure). It stops when the wear changes by less than
        # wear_rtol from one iteration to the next.
        temperatures = self.initial_temperatures()
        previous = math.nan
        converged = False
        iterations = 0
        evaluation = None
        residual = math.inf
        for iterations in range(1, self.max_iterations + 1):  # noqa: B007 - reported below
            refiner = _Refiner(track, model, temperatures, free)
            if self.refine:
                if trip_time is not None:
                    speeds, weight = refiner.meet_trip_time(speeds, weight, trip_time,
                                                            self.time_rtol)
                    achieved = _trip_time(track, speeds)
                    if near_fastest and achieved > trip_time * (1.0 + self.time_rtol):
                        fastest = min(fastest, achieved)
                        raise ValueError(
                            f"trip_time={trip_time!r} s: expected at least the fastest "
                            f"feasible trip of route {self.route.name!r}, about "
                            f"{fastest:.6g} s")
                else:
                    speeds = refiner.newton(speeds, weight)
            else:
                refiner.objective(speeds, 0.0)
            evaluation = _evaluate(track, speeds, model)
            residual = abs(evaluation.wear_mm3 - refiner.wear_sum) / max(evaluation.wear_mm3,
                                                                         _TINY_WEAR)
            change = abs(evaluation.wear_mm3 - previous)
            if change <= self.wear_rtol * evaluation.wear_mm3 or residual <= _EXACT_RESIDUAL:
                converged = True
                break
            previous = evaluation.wear_mm3
            temperatures = evaluation.temperature_K[:-1]

        assert evaluation is not None
        return SpeedProfile(
            distance_m=_readonly(track.distance_m.copy()),
            speed_mps=_readonly(speeds),
            time_s=_readonly(np.concatenate(([0.0], np.cumsum(evaluation.segment_time_s)))),
            wear_mm3=_readonly(np.concatenate(([0.0],
                                                np.cumsum(evaluation.segment_wear_mm3)))),
            temperature_K=evaluation.temperature_K,
            tyre_wear_mm3=_readonly(evaluation.tyre_wear_mm3),
            total_wear_mm3=evaluation.wear_mm3,
            trip_time_s=evaluation.time_s,
            time_weight=float(weight),
            iterations=iterations,
            converged=converged,
            temperature_residual=residual,
            fastest_trip_time_s=fastest,
            lattice_wear_mm3=float(sol.wear),
            route_name=self.route.name,
        )


def _objective(trip_time: float | None, time_weight: float | None) -> tuple:
    if (trip_time is None) == (time_weight is None):
        raise ValueError("give exactly one of trip_time (s) and time_weight (mm^3/s), got "
                         f"trip_time={trip_time!r}, time_weight={time_weight!r}")
    if trip_time is not None:
        return _positive("trip_time", trip_time, "s"), None
    return None, _non_negative("time_weight", time_weight, "mm^3/s")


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

    Give exactly one of ``trip_time`` (minimise wear subject to the trip time; met within
    ``time_rtol`` by bisection on the time weight, or sooner if wear alone already arrives
    sooner) and ``time_weight`` (minimise wear + ``time_weight`` x trip time).

    Args:
        route: a :class:`~tyrewear_gym.road.Route` or a name :func:`resolve_route` accepts;
            a closed route is driven as one lap from ``s = 0``.
        trip_time: s (> 0, at least the fastest feasible trip).
        time_weight: mm^3 of wear that one second of trip time is worth (>= 0).
        ds: distance step, m (> 0); the route is cut into equal steps of at most ``ds``.
        dv: speed step of the grid, m/s (> 0).
        v_start: speed at the start, m/s (need not lie on the grid).
        v_end: speed at the end, m/s, or None (free).
        vehicle: the car (its mass, aerodynamics, powertrain, brakes, load transfer, tyres).
        t_air: air temperature, K. tyre_temperature: the tyres' temperature at the start, K
            (default their cold-inflation temperature).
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
            one, or boundary speeds that cannot be joined.
    """
    trip_time, time_weight = _objective(trip_time, time_weight)
    problem = _Problem(route, ds=ds, dv=dv, v_start=v_start, v_end=v_end, vehicle=vehicle,
                       t_air=t_air, tyre_temperature=tyre_temperature,
                       friction_safety=friction_safety, wear_rtol=wear_rtol,
                       max_iterations=max_iterations, time_rtol=time_rtol, refine=refine)
    return problem.optimise(trip_time, time_weight)


def _readonly(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


def _pareto(problem: _Problem, weights: Sequence[float]) -> ParetoFront:
    profiles = sorted((problem.optimise(None, w) for w in weights),
                      key=lambda p: p.trip_time_s)
    return ParetoFront(
        time_weight=_readonly(np.array([p.time_weight for p in profiles])),
        trip_time_s=_readonly(np.array([p.trip_time_s for p in profiles])),
        wear_mm3=_readonly(np.array([p.total_wear_mm3 for p in profiles])),
        profiles=tuple(profiles),
    )


def default_weights(centre: float = INITIAL_TIME_WEIGHT,
                    n_points: int = DEFAULT_PARETO_POINTS) -> np.ndarray:
    """``n_points`` time weights, mm^3/s, spaced by :data:`PARETO_WEIGHT_RATIO` around
    ``centre``."""
    centre = _positive("centre_weight", centre, "mm^3/s")
    if isinstance(n_points, bool) or not isinstance(n_points, int) or n_points < 2:
        raise ValueError(f"n_points={n_points!r}: expected an integer >= 2")
    return centre * PARETO_WEIGHT_RATIO ** (np.arange(n_points) - 0.5 * (n_points - 1))


def pareto_front(route: Route | str, weights: Sequence[float] | None = None, *,
                 n_points: int = DEFAULT_PARETO_POINTS,
                 centre_weight: float = INITIAL_TIME_WEIGHT, **solver: object) -> ParetoFront:
    """Wear against trip time: the optimum (:func:`optimal_speed_profile`) at each time weight.

    Args:
        route: as for :func:`optimal_speed_profile`.
        weights: time weights, mm^3/s (>= 0); default :func:`default_weights` of
            ``centre_weight`` and ``n_points``.
        solver: the keyword arguments of :func:`optimal_speed_profile` (``ds``, ``dv``,
            ``v_start``, ``v_end``, ``vehicle``, ...), the same for every weight.

    The points are Lagrangian optima, so they lie on the convex hull of the (trip time, wear)
    set of profiles the grid allows; wear falls as the trip time grows.
    """
    if "trip_time" in solver or "time_weight" in solver:
        raise ValueError("pareto_front sweeps the time weight: pass weights, not trip_time or "
                         "time_weight")
    if weights is None:
        weights = default_weights(centre_weight, n_points)
    weights = [_non_negative(f"weights[{i}]", w, "mm^3/s") for i, w in enumerate(weights)]
    if not weights:
        raise ValueError("weights must not be empty")
    return _pareto(_Problem(route, **solver), weights)


#: Length of the straight :func:`warm_up` solves on, m: a few steps, enough to run every kernel.
WARM_UP_LENGTH_M: float = 4.0 * DEFAULT_DS_M


def warm_up() -> float:
    """Compile (or load from numba's disk cache) every kernel of the solver by solving a short
    straight; returns the seconds it took, which a timing of a solve should not count."""
    start = time.perf_counter()
    route = Route([Straight(WARM_UP_LENGTH_M)], "warm-up")
    profile = optimal_speed_profile(route, time_weight=INITIAL_TIME_WEIGHT)
    optimal_speed_profile(route, trip_time=profile.trip_time_s)
    return time.perf_counter() - start


# ---------------------------------------------------------------------------------------------
# The study: optimum against a constant cruise, Pareto front, files, figures
# ---------------------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class StudyResult:
    """What :func:`run_study` computed.

    optimum: the wear-optimal profile at the cruise's trip time. cruise: the constant-speed
    cruise of the same trip time, evaluated by :func:`evaluate_profile`. cruise_speed_mps: its
    speed. pareto: the front. node_limit_mps, curvature_per_m: the route at the nodes / steps.
    solve_s: wall time of the optimum's solve (including its temperature iterations), s.
    warm_up_s: time the kernels took to compile or load before it, s (not in ``solve_s``).
    trip_time_source: how the trip time was chosen.
    """

    optimum: SpeedProfile
    cruise: ProfileEvaluation
    cruise_speed_mps: float
    pareto: ParetoFront
    node_limit_mps: np.ndarray
    curvature_per_m: np.ndarray
    solve_s: float
    warm_up_s: float
    trip_time_source: str

    @property
    def saving_mm3(self) -> float:
        """Wear the optimum saves against the cruise, mm^3."""
        return self.cruise.wear_mm3 - self.optimum.total_wear_mm3

    @property
    def saving_fraction(self) -> float:
        """The saving as a fraction of the cruise's wear."""
        return self.saving_mm3 / self.cruise.wear_mm3


def run_study(route: Route | str = "country", trip_time: float | None = None, *,
              v_start: float | None = None, v_end: float | None = None,
              pareto_weights: Sequence[float] | None = None,
              pareto_points: int = DEFAULT_PARETO_POINTS, **solver: object) -> StudyResult:
    """The optimum at a trip time against a constant-speed cruise of the same trip time.

    ``trip_time`` defaults to that of a constant cruise at :data:`CRUISE_FRACTION` of the
    route's lowest speed limit (so the cruise is legal everywhere); otherwise the cruise speed
    is the route's length over ``trip_time``. The optimum starts and ends at the cruise speed
    (the cruise's own boundary speeds, a like-for-like comparison) unless ``v_start`` /
    ``v_end`` say otherwise. The Pareto front shares those settings; its weights default to
    :func:`default_weights` around the optimum's weight.
    """
    route = resolve_route(route)
    if "ds" in solver:
        nodes = _nodes(route, _positive("ds", solver["ds"], "m"))  # type: ignore[arg-type]
    else:
        nodes = _nodes(route, DEFAULT_DS_M)
    track = _track(route, nodes)
    if trip_time is None:
        cruise_speed = CRUISE_FRACTION * float(track.node_limit.min())
        trip_time = route.length / cruise_speed
        source = (f"constant cruise at {CRUISE_FRACTION:.0%} of the route's lowest speed limit "
                  f"({track.node_limit.min():.4g} m/s)")
    else:
        trip_time = _positive("trip_time", trip_time, "s")
        cruise_speed = route.length / trip_time
        source = "given"
    warm_up_s = warm_up()
    problem = _Problem(route, v_start=cruise_speed if v_start is None else v_start,
                       v_end=cruise_speed if v_end is None else v_end, **solver)
    start = time.perf_counter()
    optimum = problem.optimise(trip_time, None)
    solve_s = time.perf_counter() - start
    cruise = _evaluate(problem.track, np.full(problem.track.distance_m.shape, cruise_speed),
                       problem.model)
    weights = (default_weights(optimum.time_weight if math.isfinite(optimum.time_weight)
                               and optimum.time_weight > 0 else INITIAL_TIME_WEIGHT,
                               pareto_points)
               if pareto_weights is None else list(pareto_weights))
    pareto = _pareto(problem, weights)
    return StudyResult(optimum, cruise, cruise_speed, pareto, problem.track.node_limit,
                       problem.track.curvature, solve_s, warm_up_s, source)


def write_profile_csv(profile: SpeedProfile, path: Path) -> None:
    """``distance_m,speed_mps,time_s,wear_mm3``, one row per node."""
    table = np.column_stack((profile.distance_m, profile.speed_mps, profile.time_s,
                             profile.wear_mm3))
    np.savetxt(path, table, delimiter=",", header="distance_m,speed_mps,time_s,wear_mm3",
               comments="", fmt="%.10g")


def write_pareto_csv(front: ParetoFront, path: Path) -> None:
    """``time_weight_mm3_per_s,trip_time_s,wear_mm3``, one row per weight."""
    table = np.column_stack((front.time_weight, front.trip_time_s, front.wear_mm3))
    np.savetxt(path, table, delimiter=",", header="time_weight_mm3_per_s,trip_time_s,wear_mm3",
               comments="", fmt="%.10g")


#: Figure size, inches, and resolution, dots per inch.
FIGURE_SIZE_IN: tuple[float, float] = (9.0, 6.0)
PARETO_SIZE_IN: tuple[float, float] = (6.0, 4.5)
FIGURE_DPI: int = 120


def _figure(size: tuple[float, float]):
    """A matplotlib Figure on the Agg canvas (no pyplot state; imported only when drawing)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, dpi=FIGURE_DPI, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def plot_profile(result: StudyResult, path: Path) -> None:
    """Speed against distance (optimum, cruise, speed limit) over the curvature."""
    p = result.optimum
    fig = _figure(FIGURE_SIZE_IN)
    top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=(2, 1))
    top.step(p.distance_m, result.node_limit_mps, where="mid", color="tab:red",
             linewidth=1.0, label="speed limit")
    top.plot(p.distance_m, p.speed_mps, color="tab:blue", label=(
        f"wear-optimal: {p.total_wear_mm3:.1f} mm$^3$ in {p.trip_time_s:.0f} s"))
    top.plot(p.distance_m, np.full_like(p.distance_m, result.cruise_speed_mps),
             color="tab:gray", linestyle="--", label=(
                 f"constant cruise: {result.cruise.wear_mm3:.1f} mm$^3$ in "
                 f"{result.cruise.time_s:.0f} s"))
    top.set_ylabel("Speed (m/s)")
    top.set_ylim(bottom=0.0)
    top.grid(True, alpha=0.3)
    top.legend(fontsize="small", loc="lower right")
    top.set_title(f"Wear-optimal speed profile, route {p.route_name!r}")
    mid = 0.5 * (p.distance_m[:-1] + p.distance_m[1:])
    bottom.plot(mid, result.curvature_per_m, color="tab:green")
    bottom.axhline(0.0, color="black", linewidth=0.5)
    bottom.set_xlabel("Distance (m)")
    bottom.set_ylabel("Curvature (1/m)")
    bottom.grid(True, alpha=0.3)
    fig.savefig(path)


def plot_pareto(result: StudyResult, path: Path) -> None:
    """Wear against trip time along the sweep, with the optimum and the cruise marked."""
    front, p = result.pareto, result.optimum
    fig = _figure(PARETO_SIZE_IN)
    ax = fig.subplots()
    ax.plot(front.trip_time_s, front.wear_mm3, "o-", color="tab:blue",
            label="wear-optimal (time-weight sweep)")
    ax.plot([p.trip_time_s], [p.total_wear_mm3], "*", markersize=12, color="tab:orange",
            label="optimum at the study's trip time")
    ax.plot([result.cruise.time_s], [result.cruise.wear_mm3], "s", color="tab:gray",
            label="constant cruise")
    ax.set_xlabel("Trip time (s)")
    ax.set_ylabel("Tyre wear, four tyres (mm$^3$)")
    ax.set_yscale("log")
    ax.grid(True, alpha=0.3, which="both")
    ax.legend(fontsize="small")
    ax.set_title(f"Wear against trip time, route {p.route_name!r}")
    fig.savefig(path)


def summary_markdown(result: StudyResult) -> str:
    """The study's numbers as Markdown."""
    p, c = result.optimum, result.cruise
    rows = [
        ("Wear, four tyres (mm^3)", f"{p.total_wear_mm3:.3f}", f"{c.wear_mm3:.3f}"),
        ("Trip time (s)", f"{p.trip_time_s:.2f}", f"{c.time_s:.2f}"),
        ("Wear per km (mm^3/km)", f"{p.total_wear_mm3 / p.distance_m[-1] * 1e3:.3f}",
         f"{c.wear_mm3 / p.distance_m[-1] * 1e3:.3f}"),
        ("Wear per tyre FL/FR/RL/RR (mm^3)", "/".join(f"{w:.2f}" for w in p.tyre_wear_mm3),
         "/".join(f"{w:.2f}" for w in c.tyre_wear_mm3)),
        ("Feasible", "yes", "yes" if c.feasible else f"no: {c.reason}"),
    ]
    lines = [
        f"# Wear-optimal speed profile: route {p.route_name!r}",
        "",
        f"Route length {p.distance_m[-1]:.1f} m in {p.distance_m.size - 1} steps; trip time "
        f"{p.trip_time_s:.2f} s ({result.trip_time_source}); start and end at "
        f"{p.speed_mps[0]:.4g} and {p.speed_mps[-1]:.4g} m/s.",
        "",
        f"Saving against the constant cruise at {result.cruise_speed_mps:.4g} m/s of the same "
        f"trip time: **{result.saving_mm3:.3f} mm^3 ({result.saving_fraction:.1%})**.",
        "",
        "| | Wear-optimal | Constant cruise |",
        "|---|---|---|",
        *[f"| {name} | {a} | {b} |" for name, a, b in rows],
        "",
        f"Solve: {result.solve_s:.3f} s (one core; kernels compiled or loaded beforehand in "
        f"{result.warm_up_s:.2f} s), {p.iterations} temperature iteration(s), "
        f"temperature residual {p.temperature_residual:.2e}, time weight "
        f"{p.time_weight:.4g} mm^3/s; the lattice optimum before refinement wore "
        f"{p.lattice_wear_mm3:.3f} mm^3; the lattice's fastest trip {p.fastest_trip_time_s:.2f} s.",
        "",
        "## Pareto front (wear against trip time)",
        "",
        "| Time weight (mm^3/s) | Trip time (s) | Wear (mm^3) |",
        "|---|---|---|",
        *[f"| {w:.4g} | {t:.2f} | {q:.3f} |" for w, t, q in
          zip(result.pareto.time_weight, result.pareto.trip_time_s, result.pareto.wear_mm3)],
    ]
    return "\n".join(lines) + "\n"


def write_study(result: StudyResult, out_dir: Path) -> str:
    """Write ``profile.csv``, ``profile.png``, ``pareto.csv``, ``pareto.png`` and
    ``summary.md`` into ``out_dir`` (created); returns the summary."""
    out_dir.mkdir(parents=True, exist_ok=True)
    write_profile_csv(result.optimum, out_dir / "profile.csv")
    write_pareto_csv(result.pareto, out_dir / "pareto.csv")
    plot_profile(result, out_dir / "profile.png")
    plot_pareto(result, out_dir / "pareto.png")
    text = summary_markdown(result)
    (out_dir / "summary.md").write_text(text)
    return text


def main(argv: Sequence[str] | None = None) -> None:
    """``python -m tyrewear_gym.studies.speed_profile --route NAME [--trip-time T] --out DIR``."""
    parser = argparse.ArgumentParser(
        prog="python -m tyrewear_gym.studies.speed_profile",
        description="Wear-optimal speed profile of a route against a constant cruise of the "
                    "same trip time, and the Pareto front of wear against trip time.")
    parser.add_argument("--route", default="country",
                        help="built-in route name or route .json file (default %(default)s)")
    parser.add_argument("--trip-time", type=float, default=None,
                        help="trip time, s (default: a constant cruise at "
                             f"{CRUISE_FRACTION:.0%} of the route's lowest speed limit)")
    parser.add_argument("--out", type=Path, default=Path("results/speed_profile"),
                        help="directory for the CSV files, figures and summary.md "
                             "(created; default %(default)s)")
    parser.add_argument("--ds", type=float, default=DEFAULT_DS_M, help="distance step, m")
    parser.add_argument("--dv", type=float, default=DEFAULT_DV_MPS, help="speed step, m/s")
    parser.add_argument("--v-start", type=float, default=None,
                        help="start speed, m/s (default: the cruise speed)")
    parser.add_argument("--v-end", type=float, default=None,
                        help="end speed, m/s (default: the cruise speed)")
    parser.add_argument("--pareto-points", type=int, default=DEFAULT_PARETO_POINTS,
                        help="time weights of the Pareto sweep (default %(default)s)")
    args = parser.parse_args(argv)
    result = run_study(args.route, args.trip_time, v_start=args.v_start, v_end=args.v_end,
                       pareto_points=args.pareto_points, ds=args.ds, dv=args.dv)
    text = write_study(result, args.out)
    p, c = result.optimum, result.cruise
    print(f"optimum: {p.total_wear_mm3:.3f} mm^3 in {p.trip_time_s:.2f} s; constant cruise at "
          f"{result.cruise_speed_mps:.4g} m/s: {c.wear_mm3:.3f} mm^3 in {c.time_s:.2f} s; "
          f"saving {result.saving_mm3:.3f} mm^3 ({result.saving_fraction:.1%}); "
          f"solve {result.solve_s:.3f} s")
    print(text)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
