"""The inverse brush model: the theoretical slip that makes the physics core's tyre produce a
required force (:func:`solve_slip_kernel`, :func:`required_slip`)."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from tyrewear_gym._jit import kernel
from tyrewear_gym.physics import TyreParams
from tyrewear_gym.physics._arrays import broadcast_inputs, require_positive, shaped
from tyrewear_gym.physics.brush import brush_kernel
from tyrewear_gym.physics.constants import V_EPS
from tyrewear_gym.physics.friction import friction_kernel
from tyrewear_gym.physics.pressure import gauge_pressure_kernel
from tyrewear_gym.physics.tyre import tyre_force_kernel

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




@kernel
def static_friction(surface: float, c) -> float:
    """Static (adhesion-limit) friction of a road surface: the physics core's ``mu_s``, which
    does not depend on pressure or slip speed (docs/MODEL.md section 3), so it is taken once per
    road step rather than once per tyre solve."""
    mu_s, _mu_k = friction_kernel(c.p_ref, 0.0, surface, c)
    return mu_s


@kernel
def wheel_kinematics_kernel(speed: float, sigma_x: float, sigma_y: float):
    """Wheel velocities ``(vx, vy, vc)``, m/s, of a wheel moving forward at ``speed`` with
    theoretical slip ``(sigma_x, sigma_y)``: the inverse of the physics core's
    ``sigma = (vc - vx, -vy) / max(|vc|, v_eps)`` (docs/MODEL.md section 1).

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
    the slip speed that slip implies: the physics core's force kernel, the first half of
    ``tyre_step_kernel``."""
    vx, vy, vc = wheel_kinematics_kernel(speed, sigma_x, sigma_y)
    f = tyre_force_kernel(vx, vy, vc, fz, pressure, surface, c)
    return f.fx, f.fy, f.psi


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
    (_fx, _fy, _fx_adh, _fy_adh, _fx_slide, _fy_slide, _fz_slide,
     psi_probe) = brush_kernel(SLIP_PROBE * ux, SLIP_PROBE * uy, fz, mu_s, mu_s, c.a0, c.fz0,
                               c.cx, c.cy)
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
    (docs/MODEL.md section 2), so the slip lies along the force and one 1-D solve finds its
    magnitude. Anisotropic tyres: the adhesion force is parallel to ``(Cx sx, Cy sy)`` and the
    sliding force to the slip, so the direction is found by a secant iteration on the slip
    angle, starting from the linear-range direction ``(fx / Cx, fy / Cy)``, each step a 1-D
    magnitude solve. ``mu_s`` is the static friction of the surface (:func:`static_friction`),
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
        mu_s = static_friction(surface[i], c)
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
        temperature: the carcass (inflation-air) temperature, K; the gauge pressure (and so
            Savkoor's friction) follows from it (docs/MODEL.md sections 3 and 6).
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
