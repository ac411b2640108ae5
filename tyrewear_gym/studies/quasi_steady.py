"""Quasi-steady tyre wear of one distance step of a speed profile (MODEL.md sections 1-7).

The speed-profile optimiser (:mod:`tyrewear_gym.studies.speed_profile`) prices every move
``v1 -> v2`` over a distance ``ds`` of road with this model; :func:`~tyrewear_gym.studies.
speed_profile.evaluate_profile` prices a whole profile with the very same kernel, so the optimum
and its check share one implementation.

One transition, at constant acceleration along the road (Bellman's stage cost):

* kinematics: ``a = (v2^2 - v1^2) / (2 ds)``; the tyres are evaluated at the mean speed
  ``v = (v1 + v2) / 2`` over ``dt = ds / v`` (exact for constant acceleration);
* loads: quasi-static load transfer from ``ax = a`` and ``ay = v^2 kappa``
  (:func:`~tyrewear_gym.vehicle.wheel_loads_kernel`, Milliken 1995, ch. 18);
* longitudinal: the body needs ``sum Fx = m a + F_drag + sum F_rr`` (rolling resistance acts
  on the body, as in the vehicle model); each wheel's spin balance ``J a / Re = T - Re Fx``
  gives its torque, and the net torque is a drive torque, split by ``drive_shares``, or a brake
  torque, split by ``brake_shares`` (never both: that would only waste grip);
* lateral: ``sum Fy = m v^2 kappa``, split between the axles by the steady yaw-moment balance
  ``lf Fy_front = lr Fy_rear`` and within each axle in proportion to normal load. At
  ``ax = 0`` this is exactly the share in proportion to normal load on all four wheels; under
  braking or driving in a bend it keeps the car in yaw equilibrium, as the vehicle model does;
* each tyre: the theoretical slip that makes the brush model produce the required force
  (:func:`solve_slip_kernel`, an inversion of the physics core's brush and friction kernels),
  then exactly the environment's tyre step (:func:`~tyrewear_gym.physics.tyre.tyre_step_kernel`)
  at that slip: slip speed, Savkoor friction, sliding power ``P_slide = mu_k Fz_slide Vs``
  (thesis 5-4), Archard wear ``K P_slide dt / H`` (thesis 4-2), heat and temperature.

Constraints make a transition infeasible (:class:`Status`): a lifted wheel, the drive or brake
torque limit, the tyres' friction limit (``|F| > safety mu_s Fz`` on any tyre, or a force the
brush model cannot reach at that slip speed), the power limit at the wheels.

Approximations (all small at road speeds and stated here once): each wheel moves at the car's
speed (the yaw rate's +-``kappa y_w v`` across the track, +-1.3 % on a 60 m bend, averages out
between the two sides); the steering angle (~``L kappa``, 0.04 rad on a 60 m bend) is neglected
when the lateral force is put into the front wheels' frame; the wheels' slip is constant along a
step. References: Pacejka, *Tire and Vehicle Dynamics*, 3rd ed. 2012, ch. 1 and 3; Svendenius,
*Tire Modeling and Friction Estimation*, Lund 2007, ch. 4.
"""

from __future__ import annotations

import dataclasses
import math
from enum import IntEnum

import numpy as np
from numpy.typing import ArrayLike

from tyrewear_gym._jit import kernel
from tyrewear_gym.physics import TyreParams
from tyrewear_gym.physics._arrays import broadcast_inputs, require_positive, shaped
from tyrewear_gym.physics.brush import brush_kernel
from tyrewear_gym.physics.constants import V_EPS
from tyrewear_gym.physics.friction import friction_kernel
from tyrewear_gym.physics.pressure import gauge_pressure_kernel
from tyrewear_gym.physics.slip import slip_speed_kernel
from tyrewear_gym.physics.thermal import rolling_resistance_kernel
from tyrewear_gym.physics.tyre import tyre_step_kernel
from tyrewear_gym.vehicle import N_WHEELS, VehicleParams, wheel_loads_kernel

from ..physics.constants import MM3_PER_M3

# ---------------------------------------------------------------------------------------------
# Constants
# ---------------------------------------------------------------------------------------------

#: Default usable fraction of each tyre's adhesion limit ``mu_s Fz``: a transition that asks any
#: tyre for more is infeasible. The margin keeps the optimum off the force peak, where a real
#: driver (or the environment's controller) cannot hold the car.
DEFAULT_FRICTION_SAFETY: float = 0.95


#: Largest driving theoretical slip ``sigma_x`` the slip solver considers: ``vc = v / (1 -
#: sigma_x)`` is then twice the road speed, far past any force peak of a road tyre.
MAX_DRIVE_SIGMA_X: float = 0.5
#: Slip at which the solver probes the (exactly linear) growth of ``psi`` along a direction.
SLIP_PROBE: float = 1e-3
#: Convergence of the slip solver: force residual relative to the normal load.
FORCE_RTOL: float = 1e-10
#: A Newton step of the slip solver below this fraction of the slip ends it: the remaining
#: error is of the order of its square.
ACCEPT_RTOL: float = 1e-7
#: Smallest bracket of the robust solver relative to the full-sliding slip.
BRACKET_RTOL: float = 1e-13
#: Width, relative to the slip range, to which the robust solver locates the force peak: the
#: force is flat there, so its peak value is then known to about the square of this.
PEAK_RTOL: float = 1e-6
#: 1 / golden ratio, the golden-section search's shrink factor.
INV_GOLDEN: float = 0.5 * (math.sqrt(5.0) - 1.0)
#: Iteration caps of the fast (Newton) and robust (regula falsi) slip magnitude solves and of
#: the direction (secant) solve.
MAX_NEWTON_ITERATIONS: int = 20
MAX_SLIP_ITERATIONS: int = 200
MAX_DIRECTION_ITERATIONS: int = 50
#: Convergence of the slip direction for anisotropic tyres (cx != cy), rad.
DIRECTION_TOL: float = 1e-12


class Status(IntEnum):
    """Outcome of a transition: feasible, or the first constraint it violates."""

    FEASIBLE = 0
    NO_PROGRESS = 1  #: zero mean speed: the step is never covered
    WHEEL_LIFT = 2  #: a wheel's normal load would be <= 0
    DRIVE_TORQUE = 3  #: drive torque above ``max_drive_torque``
    BRAKE_TORQUE = 4  #: brake torque above ``max_brake_torque``
    FRICTION = 5  #: a tyre asked for more than ``safety mu_s Fz``, or more than its peak
    POWER = 6  #: drive power at the wheels above ``max_power``


_FEASIBLE = int(Status.FEASIBLE)
_NO_PROGRESS = int(Status.NO_PROGRESS)
_WHEEL_LIFT = int(Status.WHEEL_LIFT)
_DRIVE_TORQUE = int(Status.DRIVE_TORQUE)
_BRAKE_TORQUE = int(Status.BRAKE_TORQUE)
_FRICTION = int(Status.FRICTION)
_POWER = int(Status.POWER)

# Rows of the per-wheel output of :func:`transition_kernel`.
(ROW_WEAR, ROW_TEMPERATURE, ROW_FX, ROW_FY, ROW_FZ, ROW_SIGMA_X, ROW_SIGMA_Y, ROW_P_SLIDE,
 ROW_HEAT) = range(9)
N_ROWS: int = 9

# Indices into the tuple tyre_step_kernel returns (see its docstring).
_STEP_TEMPERATURE, _STEP_WEAR, _STEP_FX, _STEP_FY, _STEP_P_SLIDE, _STEP_P_ROLL = 0, 2, 4, 5, 9, 10


# ---------------------------------------------------------------------------------------------
# Inverse brush model: the slip that gives a force
# ---------------------------------------------------------------------------------------------


@kernel
def wheel_kinematics_kernel(speed: float, sigma_x: float, sigma_y: float):
    """Wheel velocities ``(vx, vy, vc)``, m/s, of a wheel moving forward at ``speed`` with
    theoretical slip ``(sigma_x, sigma_y)``: the inverse of the physics core's
    ``sigma = (vc - vx, -vy) / max(|vc|, v_eps)`` (MODEL.md section 1).

    ``sigma_x`` grows monotonically with ``vc``, so the solution is unique: ``vc = v / (1 -
    sigma_x)`` where that is at least ``v_eps``, otherwise the regularised branch
    ``vc = v + sigma_x v_eps``.
    """
    vc = speed / (1.0 - sigma_x)
    if vc < V_EPS:
        vc = speed + sigma_x * V_EPS
    return speed, -sigma_y * max(abs(vc), V_EPS), vc


@kernel
def _brush_at_slip(speed, sigma_x, sigma_y, fz, pressure, surface, c):
    """Brush forces ``(fx, fy)`` and ``psi`` at a theoretical slip, with the sliding friction at
    the slip speed that slip implies (the first half of ``tyre_step_kernel``)."""
    vx, vy, vc = wheel_kinematics_kernel(speed, sigma_x, sigma_y)
    mu_s, mu_k = friction_kernel(pressure, slip_speed_kernel(vx, vy, vc), surface, c)
    r = brush_kernel(sigma_x, sigma_y, fz, mu_s, mu_k, c.a0, c.fz0, c.cx, c.cy)
    return r[0], r[1], r[7]


@kernel
def _projected_force(s, ux, uy, tx, ty, speed, fz, pressure, surface, c):
    """Brush force at slip ``s u`` along the unit target direction ``t``, N."""
    fx, fy, _psi = _brush_at_slip(speed, s * ux, s * uy, fz, pressure, surface, c)
    return fx * tx + fy * ty


@kernel
def _slip_magnitude_robust(target, ux, uy, tx, ty, speed, fz, pressure, surface, c, s_max):
    """The slip magnitude of :func:`_slip_magnitude` by a method that cannot fail: the brush
    curve along ``u`` is unimodal on ``[0, s_max]``, so a golden-section search (Kiefer 1953)
    finds its peak, and the rising branch below the peak is bracketed by Illinois regula
    falsi (Dowell and Jarratt 1971). Returns -1 if the peak lies below the target."""
    a, b = 0.0, s_max
    x1 = b - INV_GOLDEN * (b - a)
    x2 = a + INV_GOLDEN * (b - a)
    f1 = _projected_force(x1, ux, uy, tx, ty, speed, fz, pressure, surface, c)
    f2 = _projected_force(x2, ux, uy, tx, ty, speed, fz, pressure, surface, c)
    while b - a > PEAK_RTOL * s_max:
        if f1 < f2:
            a, x1, f1 = x1, x2, f2
            x2 = a + INV_GOLDEN * (b - a)
            f2 = _projected_force(x2, ux, uy, tx, ty, speed, fz, pressure, surface, c)
        else:
            b, x2, f2 = x2, x1, f1
            x1 = b - INV_GOLDEN * (b - a)
            f1 = _projected_force(x1, ux, uy, tx, ty, speed, fz, pressure, surface, c)
    peak, f_peak = (x1, f1) if f1 > f2 else (x2, f2)
    if f_peak < target:
        return -1.0
    tol = FORCE_RTOL * fz
    lo, hi, h_lo, h_hi = 0.0, peak, -target, f_peak - target
    side = 0
    s = peak
    for _ in range(MAX_SLIP_ITERATIONS):
        if h_hi - h_lo <= 0.0:
            return s
        s = hi - h_hi * (hi - lo) / (h_hi - h_lo)
        h = _projected_force(s, ux, uy, tx, ty, speed, fz, pressure, surface, c) - target
        if abs(h) <= tol or hi - lo <= BRACKET_RTOL * s_max:
            return s
        if h < 0.0:
            lo, h_lo = s, h
            if side == -1:
                h_hi *= 0.5  # Illinois: halve the stale end's value so both ends move
            side = -1
        else:
            hi, h_hi = s, h
            if side == 1:
                h_lo *= 0.5
            side = 1
    return s


@kernel
def _slip_magnitude(target, ux, uy, tx, ty, speed, fz, mu_s, pressure, surface, c):
    """Slip magnitude ``s >= 0`` with ``F(s u) . t = target`` on the rising branch of the brush
    curve along the slip direction ``u`` (``t``: unit target direction); -1 if unreachable.

    Newton from the inverse of the Coulomb brush (``mu_k = mu_s``: ``F = mu Fz (1 - (1 -
    psi)^3)``, Pacejka 2012, sec. 3.2, with the parabolic pressure), which is exact but for the
    fall of the sliding friction with slip speed: the first slope is that curve's, the later
    ones secants, so each iteration costs one force evaluation (the friction law's pressure
    term makes those the cost). A typical tyre converges in two. Anything unusual -- a falling
    secant (past the force peak), a step out of the bracket -- hands over to
    :func:`_slip_magnitude_robust`.
    """
    if target <= 0.0:
        return 0.0
    # psi = |C sigma| / (3 mu_s Fz) is exactly linear in s along u: one probe gives s at psi = 1.
    psi_probe = brush_kernel(SLIP_PROBE * ux, SLIP_PROBE * uy, fz, mu_s, mu_s,
                             c.a0, c.fz0, c.cx, c.cy)[7]
    s_full = SLIP_PROBE / psi_probe
    s_max = s_full
    if ux > 0.0:
        s_max = min(s_max, MAX_DRIVE_SIGMA_X / ux)
    ratio = min(target / (mu_s * fz), 1.0)
    psi = 1.0 - np.cbrt(1.0 - ratio)
    s = min(psi * s_full, s_max)
    slope = 3.0 * mu_s * fz * (1.0 - psi) ** 2 / s_full  # d/ds of mu_s Fz (1 - (1 - psi)^3)
    h = _projected_force(s, ux, uy, tx, ty, speed, fz, pressure, surface, c) - target
    tol = FORCE_RTOL * fz
    lo, hi = 0.0, s_max
    for _ in range(MAX_NEWTON_ITERATIONS):
        if abs(h) <= tol:
            return s
        if h > 0.0:
            hi = s
        else:
            lo = s
        if not slope > 0.0:
            break
        new = s - h / slope
        if not lo < new < hi:
            break
        if abs(new - s) <= ACCEPT_RTOL * new:
            # Newton converges quadratically: the residual after a step this small is far
            # below the tolerance, not worth another force evaluation.
            return new
        h_new = _projected_force(new, ux, uy, tx, ty, speed, fz, pressure, surface, c) - target
        slope = (h_new - h) / (new - s)
        s, h = new, h_new
    return _slip_magnitude_robust(target, ux, uy, tx, ty, speed, fz, pressure, surface, c,
                                  s_max)


@kernel
def _wrap(angle: float) -> float:
    return math.atan2(math.sin(angle), math.cos(angle))


@kernel
def solve_slip_kernel(fx: float, fy: float, fz: float, speed: float, mu_s: float,
                      pressure: float, surface: float, c):
    """Theoretical slip ``(sigma_x, sigma_y)`` at which the brush model (with Savkoor friction
    at the implied slip speed) produces the force ``(fx, fy)``; returns ``(sx, sy, ok)``.

    Isotropic tyres (``cx == cy``, the default): the brush force is parallel to the slip
    (MODEL.md section 2), so the slip lies along the force and one 1-D solve finds its magnitude.
    Anisotropic tyres: the adhesion force is parallel to ``(Cx sx, Cy sy)`` and the sliding force
    to the slip, so the direction is found by a secant iteration on the slip angle, starting
    from the linear-range direction ``(fx / Cx, fy / Cy)``, each step a 1-D magnitude solve.
    ``mu_s`` is the static friction of the surface (``friction_kernel(.., surface, c)[0]``),
    passed in because it is the same for every tyre of a road step. ``ok`` is False if the force
    lies beyond the brush model's peak.
    """
    magnitude = math.sqrt(fx * fx + fy * fy)
    if magnitude == 0.0 or fz <= 0.0:
        return 0.0, 0.0, fz > 0.0 or magnitude == 0.0
    tx, ty = fx / magnitude, fy / magnitude
    if c.cx == c.cy:
        s = _slip_magnitude(magnitude, tx, ty, tx, ty, speed, fz, mu_s, pressure, surface, c)
        return s * tx, s * ty, s >= 0.0
    target_angle = math.atan2(ty, tx)
    phi = math.atan2(ty / c.cy, tx / c.cx)
    phi_prev, err_prev = 0.0, 0.0
    s, ux, uy = 0.0, tx, ty
    for k in range(MAX_DIRECTION_ITERATIONS):
        ux, uy = math.cos(phi), math.sin(phi)
        s = _slip_magnitude(magnitude, ux, uy, tx, ty, speed, fz, mu_s, pressure, surface, c)
        if s < 0.0:
            return 0.0, 0.0, False
        gx, gy, _psi = _brush_at_slip(speed, s * ux, s * uy, fz, pressure, surface, c)
        err = _wrap(target_angle - math.atan2(gy, gx))
        if abs(err) <= DIRECTION_TOL:
            break
        if k == 0 or err == err_prev:
            new = phi + err  # the force turns with the slip: a unit-gain first step
        else:
            new = phi - err * (phi - phi_prev) / (err - err_prev)
        phi_prev, err_prev, phi = phi, err, new
    return s * ux, s * uy, True


@kernel
def _solve_slip_loop(fx, fy, fz, speed, pressure, surface, c, sx, sy, ok):
    for i in range(fx.size):
        mu_s = friction_kernel(pressure[i], 0.0, surface[i], c)[0]
        sx[i], sy[i], ok[i] = solve_slip_kernel(fx[i], fy[i], fz[i], speed[i], mu_s,
                                                pressure[i], surface[i], c)


def required_slip(fx: ArrayLike, fy: ArrayLike, fz: ArrayLike, speed: ArrayLike,
                  temperature: ArrayLike, surface: ArrayLike = 1.0,
                  tyre: TyreParams = TyreParams()) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Theoretical slip ``(sigma_x, sigma_y, reachable)`` that makes a tyre produce ``(fx, fy)``.

    Args:
        fx, fy: required brush force in the wheel frame, N.
        fz: normal load, N (> 0).
        speed: forward speed of the wheel centre, m/s (> 0).
        temperature: tyre temperature, K; the gauge pressure (and so Savkoor's friction)
            follows from it (MODEL.md sections 3 and 6).
        surface: road friction factor (> 0).
        tyre: the tyre.

    ``reachable`` is False where the force exceeds the brush model's peak (the slip is then 0).
    """
    shape, flat = broadcast_inputs(fx=fx, fy=fy, fz=fz, speed=speed, temperature=temperature,
                                   surface=surface)
    for name, arr in zip(("fz", "speed", "temperature", "surface"), flat[2:]):
        require_positive(name, arr)
    pressure = gauge_pressure_kernel(flat[4], tyre.p_cold, tyre.t_cold)
    sx, sy = np.empty_like(flat[0]), np.empty_like(flat[0])
    ok = np.empty(flat[0].size, dtype=np.bool_)
    _solve_slip_loop(flat[0], flat[1], flat[2], flat[3], pressure, flat[5], tyre.consts(),
                     sx, sy, ok)
    return shaped(shape, sx), shaped(shape, sy), ok.reshape(shape)[()]


# ---------------------------------------------------------------------------------------------
# One transition
# ---------------------------------------------------------------------------------------------


@kernel
def static_friction(surface: float, c) -> float:
    """Static (adhesion-limit) friction of a road surface: the physics core's ``mu_s``, which
    does not depend on pressure or slip speed (MODEL.md section 3), so it is taken once per
    road step rather than once per tyre solve."""
    return friction_kernel(c.p_ref, 0.0, surface, c)[0]


@kernel
def transition_kernel(v1, v2, ds, curvature, surface, mu_s, temperatures, t_air, mass, safety,
                      full, vc, tc, out):
    """Price the move ``v1 -> v2`` (m/s) over ``ds`` m of road of ``curvature`` (1/m) and
    friction factor ``surface`` (static friction ``mu_s`` there, from :func:`static_friction`),
    with the tyres at ``temperatures`` (K, 4) at its start.

    ``vc``, ``tc``: :class:`~tyrewear_gym.vehicle.VehicleConsts` and
    :class:`~tyrewear_gym.physics.TyreConsts`; ``mass`` kg; ``safety`` the usable fraction of
    the adhesion limit. Writes per-wheel rows (``ROW_*``) into ``out`` (``N_ROWS`` x 4): wear,
    m^3; temperature after the step, K; forces, N; theoretical slip; sliding and total heat
    power, W. Returns ``(status, dt)``: a :class:`Status` code and the step's duration, s.

    With ``full`` False (the optimiser) it returns at the first violated constraint, before any
    slip is solved; with ``full`` True (evaluation) it still prices the tyres wherever the brush
    model can produce the forces, and the rows of a tyre it cannot are NaN.
    """
    v_mean = 0.5 * (v1 + v2)
    if not v_mean > 0.0:
        return _NO_PROGRESS, math.inf
    dt = ds / v_mean
    accel = (v2 * v2 - v1 * v1) / (2.0 * ds)
    lateral_accel = v_mean * v_mean * curvature
    fz = wheel_loads_kernel(mass, accel, lateral_accel, vc)
    for w in range(N_WHEELS):
        if fz[w] <= 0.0:
            for row in range(N_ROWS):
                out[row, w] = math.nan
            return _WHEEL_LIFT, dt

    re = vc.rolling_radius
    # Each wheel's spin follows the car (omega' = a / Re): that takes J a / Re of its torque.
    inertia_torque = vc.wheel_inertia * accel / re
    f_roll = 0.0
    for w in range(N_WHEELS):
        f_roll += rolling_resistance_kernel(v_mean, fz[w], tc.rr_coeff, tc.rr_speed_ref)
    body_force = mass * accel + vc.drag_area * v_mean * v_mean + f_roll
    net_torque = re * body_force + N_WHEELS * inertia_torque
    drive = max(net_torque, 0.0)
    brake = max(-net_torque, 0.0)
    status = _FEASIBLE
    if drive > vc.max_drive_torque:
        status = _DRIVE_TORQUE
    elif brake > vc.max_brake_torque:
        status = _BRAKE_TORQUE
    elif drive * max(v1, v2) / re > vc.max_power:
        # The wheels spin at least at road speed; slip only raises the power (checked below).
        status = _POWER
    if status != _FEASIBLE and not full:
        return status, dt

    fy_total = mass * lateral_accel
    axle_fy_front = fy_total * vc.lr / vc.wheelbase  # steady yaw balance: lf Fy_f = lr Fy_r
    axle_fy_rear = fy_total * vc.lf / vc.wheelbase
    load_front = fz[0] + fz[1]
    load_rear = fz[2] + fz[3]
    for w in range(N_WHEELS):
        torque = drive * vc.drive_share[w] - brake * vc.brake_share[w]
        fx = (torque - inertia_torque) / re
        fy = (axle_fy_front * fz[w] / load_front if w < 2 else axle_fy_rear * fz[w] / load_rear)
        out[ROW_FX, w], out[ROW_FY, w], out[ROW_FZ, w] = fx, fy, fz[w]
        if status == _FEASIBLE and math.sqrt(fx * fx + fy * fy) > safety * mu_s * fz[w]:
            status = _FRICTION
    if status != _FEASIBLE and not full:
        return status, dt

    spin = 0.0
    for w in range(N_WHEELS):
        fx, fy, load = out[ROW_FX, w], out[ROW_FY, w], out[ROW_FZ, w]
        same = (w % 2 == 1 and fx == out[ROW_FX, w - 1] and fy == out[ROW_FY, w - 1]
                and load == out[ROW_FZ, w - 1] and temperatures[w] == temperatures[w - 1]
                and out[ROW_WEAR, w - 1] == out[ROW_WEAR, w - 1])
        if same:
            # Its axle partner carries the same force at the same load and temperature (a
            # straight): the same slip and wear, no second solve.
            for row in range(N_ROWS):
                out[row, w] = out[row, w - 1]
            sx = out[ROW_SIGMA_X, w]
            sy = out[ROW_SIGMA_Y, w]
        else:
            pressure = gauge_pressure_kernel(temperatures[w], tc.p_cold, tc.t_cold)
            sx, sy, ok = solve_slip_kernel(fx, fy, load, v_mean, mu_s, pressure, surface, tc)
            if not ok:
                for row in (ROW_WEAR, ROW_TEMPERATURE, ROW_SIGMA_X, ROW_SIGMA_Y, ROW_P_SLIDE,
                            ROW_HEAT):
                    out[row, w] = math.nan
                if status == _FEASIBLE:
                    status = _FRICTION
                if not full:
                    return status, dt
                continue
            vx, vy, vcirc = wheel_kinematics_kernel(v_mean, sx, sy)
            r = tyre_step_kernel(temperatures[w], 0.0, 0.0, vx, vy, vcirc, load, t_air,
                                 surface, dt, tc)
            out[ROW_WEAR, w] = r[_STEP_WEAR]
            out[ROW_TEMPERATURE, w] = r[_STEP_TEMPERATURE]
            out[ROW_SIGMA_X, w], out[ROW_SIGMA_Y, w] = sx, sy
            out[ROW_P_SLIDE, w] = r[_STEP_P_SLIDE]
            out[ROW_HEAT, w] = r[_STEP_P_SLIDE] + r[_STEP_P_ROLL]
        spin += vc.drive_share[w] * wheel_kinematics_kernel(v_mean, sx, sy)[2] / re
    # At the same slip the spin grows with road speed: the power binds at the faster end.
    if status == _FEASIBLE and drive * spin * max(v1, v2) / v_mean > vc.max_power:
        status = _POWER
    return status, dt


@kernel
def wear_tensor_kernel(node_speeds, node_counts, ds, curvature, surface, temperatures, t_air,
                       mass, safety, vc, tc, out):
    """Stage costs of the dynamic programme: ``out[j, i, k]`` is the wear, mm^3 (all four
    tyres), of the move from speed ``node_speeds[j, i]`` to ``node_speeds[j + 1, k]`` over step
    ``j``, and ``inf`` where that move is infeasible (or ``i``, ``k`` pad the node's speeds).

    ``temperatures[j]`` (K, 4) are the tyres' temperatures at the start of step ``j``, taken
    from the previous profile (the temperature iteration of the optimiser).
    """
    scratch = np.empty((N_ROWS, N_WHEELS))
    temps = np.empty(N_WHEELS)
    out[:] = math.inf
    for j in range(ds.shape[0]):
        for w in range(N_WHEELS):
            temps[w] = temperatures[j, w]
        mu_s = static_friction(surface[j], tc)
        for i in range(node_counts[j]):
            for k in range(node_counts[j + 1]):
                status, _dt = transition_kernel(
                    node_speeds[j, i], node_speeds[j + 1, k], ds[j], curvature[j], surface[j],
                    mu_s, temps, t_air, mass, safety, False, vc, tc, scratch)
                if status == _FEASIBLE:
                    total = 0.0
                    for w in range(N_WHEELS):
                        total += scratch[ROW_WEAR, w]
                    out[j, i, k] = total * MM3_PER_M3


@kernel
def stage_wear_kernel(v1, v2, ds, curvature, surface, temperatures, t_air, mass, safety, vc,
                      tc, out):
    """``out[j]``: wear, mm^3 (all four tyres), of the move ``v1[j] -> v2[j]`` over step ``j``
    with the tyres at ``temperatures[j]``; ``inf`` where it is infeasible. The stage cost the
    continuous refinement of the optimiser differentiates."""
    scratch = np.empty((N_ROWS, N_WHEELS))
    temps = np.empty(N_WHEELS)
    for j in range(ds.shape[0]):
        for w in range(N_WHEELS):
            temps[w] = temperatures[j, w]
        status, _dt = transition_kernel(v1[j], v2[j], ds[j], curvature[j], surface[j],
                                        static_friction(surface[j], tc), temps, t_air, mass,
                                        safety, False, vc, tc, scratch)
        if status == _FEASIBLE:
            total = 0.0
            for w in range(N_WHEELS):
                total += scratch[ROW_WEAR, w]
            out[j] = total * MM3_PER_M3
        else:
            out[j] = math.inf


@kernel
def path_kernel(speeds, ds, curvature, surface, temperature0, t_air, mass, safety, vc, tc,
                status, dt, rows, temperatures):
    """A whole profile, step by step, with the tyre temperatures carried along (the thermal
    model of MODEL.md section 5 through ``tyre_step_kernel``): pressure from the temperature at
    the start of each step, as in the environment.

    Writes ``status[k]`` and ``dt[k]`` of each step, the per-wheel rows of each step into
    ``rows[k]`` (``N_ROWS`` x 4) and the temperatures at each node into ``temperatures``
    ((n + 1) x 4). A tyre that cannot produce its force keeps its temperature.
    """
    scratch = np.empty((N_ROWS, N_WHEELS))
    temps = np.empty(N_WHEELS)
    for w in range(N_WHEELS):
        temps[w] = temperature0[w]
        temperatures[0, w] = temps[w]
    for k in range(ds.shape[0]):
        status[k], dt[k] = transition_kernel(speeds[k], speeds[k + 1], ds[k], curvature[k],
                                             surface[k], static_friction(surface[k], tc), temps,
                                             t_air, mass, safety, True, vc, tc, scratch)
        for w in range(N_WHEELS):
            for row in range(N_ROWS):
                rows[k, row, w] = scratch[row, w]
            after = scratch[ROW_TEMPERATURE, w]
            if status[k] != _NO_PROGRESS and status[k] != _WHEEL_LIFT and after == after:
                temps[w] = after
            temperatures[k + 1, w] = temps[w]


# ---------------------------------------------------------------------------------------------
# Python entry for one transition
# ---------------------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class Transition:
    """One transition priced by :func:`transition` (per-wheel arrays in ``WHEELS`` order).

    status: :class:`Status`. time_s: duration, s. wear_mm3: per wheel, mm^3. fx, fy, fz:
    forces, N. sigma_x, sigma_y: theoretical slip. temperature_K: after the step, K.
    p_slide_W: sliding power, W.
    """

    status: Status
    time_s: float
    wear_mm3: np.ndarray
    fx: np.ndarray
    fy: np.ndarray
    fz: np.ndarray
    sigma_x: np.ndarray
    sigma_y: np.ndarray
    temperature_K: np.ndarray
    p_slide_W: np.ndarray


def transition(v1: float, v2: float, ds: float, curvature: float = 0.0, surface: float = 1.0,
               temperatures: ArrayLike | None = None, *, t_air: float = 295.0,
               vehicle: VehicleParams = VehicleParams(),
               friction_safety: float = DEFAULT_FRICTION_SAFETY) -> Transition:
    """Price one move ``v1 -> v2`` (m/s) over ``ds`` m (see :func:`transition_kernel`).

    ``temperatures``: the tyres' temperatures at the start, K (default the tyres'
    cold-inflation temperature).
    """
    if not ds > 0:
        raise ValueError(f"ds={ds!r}: expected a distance > 0 m")
    temps = np.broadcast_to(np.asarray(vehicle.tyre.t_cold if temperatures is None
                                       else temperatures, dtype=np.float64), (N_WHEELS,)).copy()
    out = np.full((N_ROWS, N_WHEELS), np.nan)
    tc = vehicle.tyre.consts()
    status, dt = transition_kernel(float(v1), float(v2), float(ds), float(curvature),
                                   float(surface), static_friction(float(surface), tc), temps,
                                   float(t_air), vehicle.mass,
                                   float(friction_safety), True, vehicle.consts(), tc, out)
    return Transition(Status(status), float(dt), out[ROW_WEAR] * MM3_PER_M3, out[ROW_FX],
                      out[ROW_FY], out[ROW_FZ], out[ROW_SIGMA_X], out[ROW_SIGMA_Y],
                      out[ROW_TEMPERATURE], out[ROW_P_SLIDE])
