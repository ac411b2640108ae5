"""Continuous refinement of a profile: projected Newton on the node speeds, and the time
weight that meets a trip time.

The lattice optimum can change speed only in steps of ``dv``, i.e. with accelerations of at
least about ``v dv / ds`` (1 m/s^2 at 10 m/s on the default grid). Wear grows steeply with the
tyre force, so such bursts cost far more than the gentle ramps of the true optimum. The
objective ``sum_j W_j(v_j, v_j+1) + lambda sum_j T_j(v_j, v_j+1)`` couples only neighbouring
nodes, so its Hessian is tridiagonal: a Newton step costs O(n), with the stage costs'
derivatives by finite differences of the very stage cost the lattice used (7 evaluations a
step). Speed limits are bounds (projected Newton, Bertsekas, SIAM J. Control Optim. 20, 1982).
The other constraints (friction, torque, power) are walls of infinite cost: where a stencil
point lies beyond one, the derivative is taken one-sided from the feasible side, and a node is
held (an active constraint) only while the descent would push it through the wall. A profile at
the limits can so leave them again when the time weight falls.

The trip time is met by bracketing the time weight on its logarithm and closing the bracket
(regula falsi, Illinois variant; Dowell and Jarratt 1971): the refined trip time falls as the
weight grows. Where it jumps across the target between two weights (two local optima), the
profile is the blend of the two bracketing profiles in ``v^2`` (in which accelerations and
lateral accelerations are linear) that takes the trip time.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from tyrewear_gym._jit import kernel

from .. import quasi_steady as qs
from .constants import (
    ARMIJO_FRACTION,
    BOUND_RTOL,
    DAMPING_INITIAL,
    EARLY_TIME_RTOL,
    INITIAL_TIME_WEIGHT,
    MAX_BISECTION_STEPS,
    MAX_BRACKET_STEPS,
    MAX_DAMPING_STEPS,
    MAX_LINE_SEARCH_STEPS,
    MAX_SEARCH_WEIGHT,
    MIN_REFINED_SPEED_MPS,
    MIN_SEARCH_WEIGHT,
    REFINE_DECREASE_RTOL,
    REFINE_FD_STEP_MPS,
    REFINE_LOG_WEIGHT_GROWTH,
    REFINE_LOG_WEIGHT_STEP,
    REFINE_LOG_WEIGHT_TOL,
    REFINE_MAX_ITERATIONS,
    REFINE_SPEED_TOL_MPS,
)
from .model import Model, Temperatures, Track


class _Refined(NamedTuple):
    """One end of the trip-time bracket: a refined profile at a time weight."""

    log_weight: float  #: log of the time weight, log(mm^3 / s); inf: the fastest profile
    speeds: np.ndarray  #: node speeds, m/s
    trip_time: float  #: s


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


def _on_time(t: float, target: float, rtol: float) -> bool:
    """Whether a trip of ``t`` s meets ``target`` s: no later than ``rtol`` of it, and no
    earlier than :data:`EARLY_TIME_RTOL` of it (arriving early costs wear, steeply so near the
    fastest trip, so the search does not stop early on the fast side)."""
    return target * (1.0 - EARLY_TIME_RTOL) <= t <= target * (1.0 + rtol)


def _difference(plus: np.ndarray, centre: np.ndarray, minus: np.ndarray, h: float,
                far: np.ndarray | None = None):
    """First and second differences of a stencil, and which sides of it are feasible.

    Central where both sides are; where only one is, one-sided of second order from the point
    ``far`` two steps out on that side (``far[j]`` is ``+2h`` where only the plus side is
    feasible, ``-2h`` where only the minus side is; zero curvature if it is not feasible
    either); zero where neither side is.
    """
    up, down = np.isfinite(plus), np.isfinite(minus)
    both = up & down
    with np.errstate(invalid="ignore"):
        first = np.where(both, (plus - minus) / (2.0 * h), 0.0)
        second = np.where(both, (plus - 2.0 * centre + minus) / (h * h), 0.0)
        one = up ^ down
        if far is not None and one.any():
            near = np.where(up, plus, minus)
            sign = np.where(up, 1.0, -1.0)
            reach = one & np.isfinite(far)
            first = np.where(reach, sign * (4.0 * near - 3.0 * centre - far) / (2.0 * h),
                             np.where(one, sign * (near - centre) / h, first))
            second = np.where(reach, (far - 2.0 * near + centre) / (h * h), second)
        elif one.any():
            near = np.where(up, plus, minus)
            first = np.where(one, np.where(up, 1.0, -1.0) * (near - centre) / h, first)
    return first, second, up, down


class Refiner:
    """Projected Newton on the node speeds for one set of per-step tyre temperatures."""

    def __init__(self, track: Track, model: Model, temperatures: Temperatures,
                 free: np.ndarray) -> None:
        self.track, self.model = track, model
        self.temperatures = temperatures
        self.free = free  # nodes whose speed the refinement may change
        self.upper = track.node_limit
        self.lower = np.full_like(self.upper, MIN_REFINED_SPEED_MPS)
        self.wear_sum = math.nan

    def stage_wear(self, v1: np.ndarray, v2: np.ndarray) -> np.ndarray:
        """Each step's wear, mm^3 (inf where infeasible)."""
        t, m = self.track, self.model
        out = np.empty(v1.shape[0])
        qs.stage_wear_kernel(np.ascontiguousarray(v1), np.ascontiguousarray(v2), t.ds,
                             t.curvature, t.grade, t.surface, self.temperatures.tread,
                             self.temperatures.carcass, m.t_air, m.vehicle.mass,
                             m.friction_safety, m.vc, m.tc, out)
        return out

    def objective(self, v: np.ndarray, weight: float) -> float:
        """Wear + ``weight`` x trip time (inf if a step is infeasible); keeps the wear."""
        wear = self.stage_wear(v[:-1], v[1:])
        if not np.all(np.isfinite(wear)):
            return math.inf
        self.wear_sum = float(wear.sum())
        return self.wear_sum + weight * self.track.trip_time(v)

    def _derivatives(self, v: np.ndarray, weight: float):
        """Gradient, tridiagonal Hessian and the nodes a wall holds back, at ``v``."""
        ds, h = self.track.ds, REFINE_FD_STEP_MPS
        f1, f2 = self.free[:-1] * h, self.free[1:] * h
        a, b = v[:-1], v[1:]
        w00 = self.stage_wear(a, b)
        wp0, wm0 = self.stage_wear(a + f1, b), self.stage_wear(a - f1, b)
        w0p, w0m = self.stage_wear(a, b + f2), self.stage_wear(a, b - f2)
        wpp, wmm = self.stage_wear(a + f1, b + f2), self.stage_wear(a - f1, b - f2)
        far1 = far2 = None
        one1 = np.isfinite(wp0) ^ np.isfinite(wm0)
        one2 = np.isfinite(w0p) ^ np.isfinite(w0m)
        if one1.any():  # two steps out on the feasible side, for one-sided curvature
            far1 = self.stage_wear(a + np.where(np.isfinite(wp0), 2.0, -2.0) * f1, b)
        if one2.any():
            far2 = self.stage_wear(a, b + np.where(np.isfinite(w0p), 2.0, -2.0) * f2)
        g1, h11, up1, down1 = _difference(wp0, w00, wm0, h, far1)
        g2, h22, up2, down2 = _difference(w0p, w00, w0m, h, far2)
        inner = up1 & down1 & up2 & down2 & np.isfinite(wpp) & np.isfinite(wmm)
        with np.errstate(invalid="ignore"):
            mixed = wpp - wp0 - w0p + 2.0 * w00 - wm0 - w0m + wmm
        h12 = np.where(inner, mixed / (2.0 * h * h), 0.0)
        # The time term, exactly: T_j = 2 ds / (v_j + v_j+1).
        pair = a + b
        t1 = -2.0 * ds / pair**2
        t2 = 4.0 * ds / pair**3
        n = v.shape[0]
        grad, diag = np.zeros(n), np.zeros(n)
        grad[:-1] += g1 + weight * t1
        grad[1:] += g2 + weight * t1
        diag[:-1] += h11 + weight * t2
        diag[1:] += h22 + weight * t2
        off = h12 + weight * t2
        up_wall, down_wall = np.zeros(n, dtype=bool), np.zeros(n, dtype=bool)
        up_wall[:-1] |= ~up1
        up_wall[1:] |= ~up2
        down_wall[:-1] |= ~down1
        down_wall[1:] |= ~down2
        return grad, diag, off, up_wall, down_wall

    def newton(self, v0: np.ndarray, weight: float) -> np.ndarray:
        """The refined profile at ``weight`` (mm^3/s), from the feasible profile ``v0``."""
        v = v0.copy()
        f = self.objective(v, weight)
        if not math.isfinite(f):
            raise ValueError("the profile to refine is infeasible")
        for _ in range(REFINE_MAX_ITERATIONS):
            grad, diag, off, up_wall, down_wall = self._derivatives(v, weight)
            # Held: fixed nodes, and nodes a bound or a wall keeps from their descent.
            frozen = ~self.free.copy()
            frozen |= (up_wall | (v >= self.upper * (1.0 - BOUND_RTOL))) & (grad < 0.0)
            frozen |= (down_wall | (v <= self.lower * (1.0 + BOUND_RTOL))) & (grad > 0.0)
            frozen |= up_wall & down_wall
            if frozen.all():
                break
            diag[frozen] = 1.0
            grad[frozen] = 0.0
            off[frozen[:-1] | frozen[1:]] = 0.0
            step = np.empty(v.shape[0])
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
            v, f = trial, f_trial
            # Converged when Newton's own step is small, not when a wall cut the one taken.
            if float(np.max(np.abs(step))) <= REFINE_SPEED_TOL_MPS:
                break
        self.objective(v, weight)  # leaves wear_sum at the result
        return v

    def blend(self, slow: np.ndarray, fast: np.ndarray, target: float,
              rtol: float) -> np.ndarray | None:
        """The profile ``v^2 = (1 - theta) slow^2 + theta fast^2`` that takes ``target`` s,
        if it is feasible (bisection on ``theta``; the trip time falls with it)."""
        lo, hi = 0.0, 1.0
        v = slow
        for _ in range(MAX_BISECTION_STEPS):
            theta = 0.5 * (lo + hi)
            v = np.sqrt((1.0 - theta) * slow**2 + theta * fast**2)
            t = self.track.trip_time(v)
            if _on_time(t, target, rtol):
                break
            lo, hi = (theta, hi) if t > target else (lo, theta)
        return v if math.isfinite(self.objective(v, 0.0)) else None

    def meet_trip_time(self, v0: np.ndarray, weight: float, target: float, rtol: float,
                       fastest: np.ndarray) -> tuple[np.ndarray, float]:
        """The refined profile of trip time ``target`` (within ``rtol``) and its time weight.

        ``v0``: a feasible start, ``weight`` its time weight (0: wear alone; it stays 0 if
        wear alone already arrives in time). ``fastest``: the fastest feasible profile, the
        limit of the refinement as the weight grows without bound.
        """
        track = self.track
        if weight == 0.0:
            v = self.newton(v0, 0.0)
            if track.trip_time(v) <= target * (1.0 + rtol):
                return v, 0.0
        log_w = math.log(weight if math.isfinite(weight) and weight > 0 else INITIAL_TIME_WEIGHT)
        log_w = min(max(log_w, math.log(MIN_SEARCH_WEIGHT)), math.log(MAX_SEARCH_WEIGHT))
        v = self.newton(v0, math.exp(log_w))
        t = track.trip_time(v)
        slow = fast = None  # the refined profiles either side of the target
        step = REFINE_LOG_WEIGHT_STEP
        for _ in range(MAX_BRACKET_STEPS):
            if _on_time(t, target, rtol):
                return v, math.exp(log_w)
            if t > target:
                slow = _Refined(log_w, v, t)
            else:
                fast = _Refined(log_w, v, t)
            if slow is not None and fast is not None:
                break
            if t > target and log_w >= math.log(MAX_SEARCH_WEIGHT):
                # The refinement cannot go faster: the rest is the fastest profile's.
                fast = _Refined(math.inf, fastest, track.trip_time(fastest))
                break
            if t < target and log_w <= math.log(MIN_SEARCH_WEIGHT):
                return v, math.exp(log_w)  # wear alone (nearly) arrives sooner
            log_w += step if t > target else -step
            log_w = min(max(log_w, math.log(MIN_SEARCH_WEIGHT)), math.log(MAX_SEARCH_WEIGHT))
            step *= REFINE_LOG_WEIGHT_GROWTH
            v = self.newton(v, math.exp(log_w))
            t = track.trip_time(v)
        assert slow is not None and fast is not None
        # Illinois regula falsi on the log weight (Dowell and Jarratt 1971): the end kept twice
        # in a row has its residual halved, so both ends close in.
        scale_slow = scale_fast = 1.0
        last = 0
        for _ in range(MAX_BISECTION_STEPS):
            if (not math.isfinite(fast.log_weight)
                    or fast.log_weight - slow.log_weight <= REFINE_LOG_WEIGHT_TOL):
                break
            r_slow = scale_slow * (slow.trip_time - target)
            r_fast = scale_fast * (fast.trip_time - target)
            log_w = slow.log_weight + r_slow / (r_slow - r_fast) * (fast.log_weight
                                                                   - slow.log_weight)
            closer = slow if slow.trip_time - target < target - fast.trip_time else fast
            start = closer.speeds
            v = self.newton(start, math.exp(log_w))
            t = track.trip_time(v)
            if _on_time(t, target, rtol):
                return v, math.exp(log_w)
            if t > target:
                slow, scale_slow = _Refined(log_w, v, t), 1.0
                scale_fast = 0.5 * scale_fast if last == 1 else scale_fast
                last = 1
            else:
                fast, scale_fast = _Refined(log_w, v, t), 1.0
                scale_slow = 0.5 * scale_slow if last == -1 else scale_slow
                last = -1
        weight = math.exp(slow.log_weight) if not math.isfinite(fast.log_weight) \
            else math.exp(0.5 * (slow.log_weight + fast.log_weight))
        mixed = self.blend(slow.speeds, fast.speeds, target, rtol)
        if mixed is None:  # the closer end: better a little off the trip time than infeasible
            mixed = min((slow, fast), key=lambda end: abs(end.trip_time - target)).speeds
        self.objective(mixed, weight)
        return mixed, weight
