"""The fastest feasible profile: forward-backward passes on the quasi-steady model.

The minimum-time profile of a point-mass-like car under speed, friction, torque and power
limits is the lower of two envelopes (the classic lap-time method, e.g. Brayshaw and Harrison,
Proc. IMechE D 219, 2005): a forward pass that accelerates as hard as the limits allow from
each node, and a backward pass that brakes as hard as they allow into each. Here each node's
highest speed is found by bisection on the quasi-steady transition's feasibility
(:func:`~tyrewear_gym.studies.quasi_steady.transition_kernel`), so the fastest profile obeys
exactly the constraints of the optimiser, at the resolution of its distance step and not of its
speed grid. Its trip time is the fastest feasible trip: the lower bound of the trip times the
optimiser accepts.
"""

from __future__ import annotations

import math

import numpy as np

from tyrewear_gym._jit import kernel

from .. import quasi_steady as qs
from ..quasi_steady.records import _ROW
from .constants import (
    FASTEST_REPAIR_FACTOR,
    FASTEST_SPEED_RTOL,
    MAX_FASTEST_BISECTIONS,
    MAX_FASTEST_REPAIRS,
    MIN_REFINED_SPEED_MPS,
)
from .model import Model, Temperatures, Track

_FEASIBLE = int(qs.Status.FEASIBLE)
#: Factor by which :func:`causal_repair_kernel` lowers a step's end speed below its start speed
#: while even holding the speed is infeasible (then it bisects up to the highest feasible).
CAUSAL_REPAIR_FACTOR: float = 0.9
_NO_PROGRESS, _WHEEL_LIFT = int(qs.Status.NO_PROGRESS), int(qs.Status.WHEEL_LIFT)
_TEMPERATURE_ROW, _CARCASS_ROW = _ROW["temperature"], _ROW["carcass_temperature"]


@kernel
def _feasible(v1, v2, j, ds, curvature, grade, surface, tread, carcass, t_air, mass, safety,
              vc, tc, scratch) -> bool:
    """Whether the move ``v1 -> v2`` over step ``j`` keeps every limit."""
    status, _dt = qs.transition_kernel(v1, v2, ds[j], curvature[j], grade[j], surface[j],
                                       qs.static_friction(surface[j], tc), tread[j],
                                       carcass[j], t_air, mass, safety, False, vc, tc, scratch)
    return status == _FEASIBLE


@kernel
def fastest_kernel(limit, v_start, v_end, ds, curvature, grade, surface, tread, carcass, t_air,
                   mass, safety, vc, tc, out) -> bool:
    """Forward-backward passes into ``out`` (n + 1 speeds, m/s); ``v_end < 0`` leaves the end
    free. Returns False if the boundary speeds cannot be joined.

    1. Each step's highest steady speed ``cap_j`` (``v -> v`` feasible), each node's the lowest
       of its speed limit and its steps' caps.
    2. Forward: from each node the highest next speed within its cap that the limits allow.
    3. Backward: into each node the highest speed from which the next can be reached.
    Each by bisection to :data:`FASTEST_SPEED_RTOL`, assuming, as the model has it, that the
    feasible speeds of a move form an interval.
    """
    n = ds.shape[0]
    scratch = np.empty((qs.N_FIELDS, qs.N_WHEELS))
    cap = limit.copy()
    for j in range(n):
        top = max(limit[j], limit[j + 1])
        lo, hi = MIN_REFINED_SPEED_MPS, top
        if not _feasible(hi, hi, j, ds, curvature, grade, surface, tread, carcass, t_air, mass,
                         safety, vc, tc, scratch):
            for _ in range(MAX_FASTEST_BISECTIONS):
                if hi - lo <= FASTEST_SPEED_RTOL * hi:
                    break
                mid = 0.5 * (lo + hi)
                if _feasible(mid, mid, j, ds, curvature, grade, surface, tread, carcass, t_air,
                             mass, safety, vc, tc, scratch):
                    lo = mid
                else:
                    hi = mid
            top = lo
        cap[j] = min(cap[j], top)
        cap[j + 1] = min(cap[j + 1], top)
    out[0] = v_start
    for j in range(n):  # forward
        hi = cap[j + 1]
        # A next speed known to be reachable, if any: the same speed, or from rest a crawl.
        lo = min(out[j], hi) if out[j] > 0.0 else min(MIN_REFINED_SPEED_MPS, hi)
        if _feasible(out[j], hi, j, ds, curvature, grade, surface, tread, carcass, t_air, mass,
                     safety, vc, tc, scratch) or not _feasible(
                         out[j], lo, j, ds, curvature, grade, surface, tread, carcass, t_air,
                         mass, safety, vc, tc, scratch):
            out[j + 1] = hi  # reachable, or braking needed: the backward pass decides
            continue
        for _ in range(MAX_FASTEST_BISECTIONS):
            if hi - lo <= FASTEST_SPEED_RTOL * hi:
                break
            mid = 0.5 * (lo + hi)
            if _feasible(out[j], mid, j, ds, curvature, grade, surface, tread, carcass, t_air,
                         mass, safety, vc, tc, scratch):
                lo = mid
            else:
                hi = mid
        out[j + 1] = lo
    if v_end >= 0.0:
        if v_end > out[n]:
            return False
        out[n] = v_end
    for j in range(n - 1, 0, -1):  # backward; the start node is fixed
        hi = out[j]
        lo = min(out[j + 1], hi)
        if _feasible(hi, out[j + 1], j, ds, curvature, grade, surface, tread, carcass, t_air,
                     mass, safety, vc, tc, scratch):
            continue
        for _ in range(MAX_FASTEST_BISECTIONS):
            if hi - lo <= FASTEST_SPEED_RTOL * hi:
                break
            mid = 0.5 * (lo + hi)
            if _feasible(mid, out[j + 1], j, ds, curvature, grade, surface, tread, carcass,
                         t_air, mass, safety, vc, tc, scratch):
                lo = mid
            else:
                hi = mid
        out[j] = lo
    return True


@kernel
def _carried_status(v1, v2, j, ds, curvature, grade, surface, tread, carcass, t_air, mass,
                    safety, vc, tc, scratch) -> int:
    """The status of the move ``v1 -> v2`` over step ``j`` from the tyres' ``tread`` and
    ``carcass`` temperatures (K, 4 each), its tyres' state after it left in ``scratch``."""
    status, _dt = qs.transition_kernel(v1, v2, ds[j], curvature[j], grade[j], surface[j],
                                       qs.static_friction(surface[j], tc), tread, carcass,
                                       t_air, mass, safety, True, vc, tc, scratch)
    return status


@kernel
def causal_repair_kernel(v, free, ds, curvature, grade, surface, tread0, carcass0, t_air, mass,
                         safety, vc, tc) -> bool:
    """Lower ``v`` (node speeds, m/s, in place) step by step from the start until every step
    is feasible at the temperatures simulated along ``v`` itself; False if a step cannot be.

    The tyres' temperatures at a step depend only on the steps before it (the thermal model
    of docs/MODEL.md section 5 is causal), so walking forwards, carrying them as
    :func:`~tyrewear_gym.studies.quasi_steady.path_kernel` does, and lowering an infeasible
    step's end speed by bisection to the highest feasible one, gives a profile that its own
    simulation passes. Fixed-temperature repairs do not: at a friction wall each pass at the
    temperatures of the previous one moved the first infeasible step one node on (a 40 %
    climb, issue 29 item 10). Lowering a node eases the step into it and can only ask more of
    the step out of it, which the walk meets next.
    """
    n = ds.shape[0]
    scratch = np.empty((qs.N_FIELDS, qs.N_WHEELS))
    tread, carcass = tread0.copy(), carcass0.copy()
    for j in range(n):
        status = _carried_status(v[j], v[j + 1], j, ds, curvature, grade, surface, tread,
                                 carcass, t_air, mass, safety, vc, tc, scratch)
        if status != _FEASIBLE:
            if not free[j + 1]:
                return False
            hi = v[j + 1]
            lo = min(v[j], hi) if v[j] > 0.0 else min(MIN_REFINED_SPEED_MPS, hi)
            # Down from the steady speed until feasible: where holding the speed asks too much
            # (the power of a hotter tyre's slip on a climb), easing off is what is left.
            while _carried_status(v[j], lo, j, ds, curvature, grade, surface, tread, carcass,
                                  t_air, mass, safety, vc, tc, scratch) != _FEASIBLE:
                if lo <= MIN_REFINED_SPEED_MPS:
                    return False
                hi = lo
                lo = max(lo * CAUSAL_REPAIR_FACTOR, MIN_REFINED_SPEED_MPS)
            for _ in range(MAX_FASTEST_BISECTIONS):
                if hi - lo <= FASTEST_SPEED_RTOL * hi:
                    break
                mid = 0.5 * (lo + hi)
                if _carried_status(v[j], mid, j, ds, curvature, grade, surface, tread,
                                   carcass, t_air, mass, safety, vc, tc,
                                   scratch) == _FEASIBLE:
                    lo = mid
                else:
                    hi = mid
            v[j + 1] = lo
            status = _carried_status(v[j], lo, j, ds, curvature, grade, surface, tread,
                                     carcass, t_air, mass, safety, vc, tc, scratch)
        priced = status != _NO_PROGRESS and status != _WHEEL_LIFT
        for w in range(qs.N_WHEELS):
            after = scratch[_TEMPERATURE_ROW, w]
            if priced and after == after:
                tread[w], carcass[w] = after, scratch[_CARCASS_ROW, w]
    return True


def causal_repair(track: Track, model: Model, speeds: np.ndarray,
                  free: np.ndarray) -> np.ndarray | None:
    """``speeds`` lowered where needed so that the profile is feasible at the temperatures
    simulated along it (:func:`causal_repair_kernel`); None if that does not succeed."""
    v = np.array(speeds, dtype=np.float64)
    start = np.full(qs.N_WHEELS, model.tyre_temperature)
    ok = causal_repair_kernel(v, free, track.ds, track.curvature, track.grade, track.surface,
                              start, start.copy(), model.t_air, model.vehicle.mass,
                              model.friction_safety, model.vc, model.tc)
    return v if ok else None


def repair(track: Track, model: Model, temperatures: Temperatures, speeds: np.ndarray,
           free: np.ndarray) -> np.ndarray | None:
    """``speeds`` with the higher free node of every infeasible step lowered a little at a
    time (which eases its acceleration, braking and cornering alike; where that node's speed
    is fixed, the other is raised towards it) until every step is feasible at the per-step
    ``temperatures``; None if that does not succeed."""
    v = speeds.copy()
    wear = np.empty(track.n_steps)
    for _ in range(MAX_FASTEST_REPAIRS):
        qs.stage_wear_kernel(v[:-1], v[1:], track.ds, track.curvature, track.grade,
                             track.surface, temperatures.tread, temperatures.carcass,
                             model.t_air, model.vehicle.mass, model.friction_safety, model.vc,
                             model.tc, wear)
        bad = np.flatnonzero(~np.isfinite(wear))
        if bad.size == 0:
            return v
        for j in bad:
            high, low = (j, j + 1) if v[j] >= v[j + 1] else (j + 1, j)
            if free[high]:
                v[high] = max(v[high] * (1.0 - FASTEST_REPAIR_FACTOR), MIN_REFINED_SPEED_MPS)
            elif free[low]:  # a fixed boundary speed: bring the other end towards it instead
                v[low] = min(v[low] * (1.0 + FASTEST_REPAIR_FACTOR), v[high],
                             track.node_limit[low])
            else:
                return None
    return None


def fastest_profile(track: Track, model: Model, temperatures: Temperatures, v_start: float,
                    v_end: float | None, free: np.ndarray) -> np.ndarray:
    """The fastest feasible node speeds, m/s, at the per-step ``temperatures``."""
    out = np.empty(track.n_steps + 1)
    ok = fastest_kernel(track.node_limit, v_start, -1.0 if v_end is None else v_end, track.ds,
                        track.curvature, track.grade, track.surface, temperatures.tread,
                        temperatures.carcass, model.t_air, model.vehicle.mass,
                        model.friction_safety, model.vc, model.tc, out)
    fixed = repair(track, model, temperatures, out, free) if ok else None
    if fixed is None or not math.isfinite(track.trip_time(fixed)):
        raise ValueError("no feasible speed profile: the start and end speeds cannot be joined "
                         "within the limits (speed, friction, torque, power)")
    return fixed
