"""One transition ``v1 -> v2`` over a distance step, in named stages (:func:`transition_kernel`;
the package's docstring lists them)."""

from __future__ import annotations

import math

from tyrewear_gym._jit import kernel, kernel_inline
from tyrewear_gym.physics.constants import G
from tyrewear_gym.physics.pressure import gauge_pressure_kernel
from tyrewear_gym.physics.thermal import rolling_resistance_kernel
from tyrewear_gym.physics.tyre import tyre_step_kernel
from tyrewear_gym.vehicle import N_WHEELS, wheel_loads_kernel

from .records import (
    _BRAKE_TORQUE,
    _DRIVE_TORQUE,
    _F_ROLL,
    _FEASIBLE,
    _FRICTION,
    _FX,
    _FY,
    _FZ,
    _NO_PROGRESS,
    _POWER,
    _SIGMA_X,
    _SIGMA_Y,
    _WEAR,
    _WHEEL_LIFT,
    N_FIELDS,
    WheelStep,
)
from .slip import solve_slip_kernel, wheel_kinematics_kernel


@kernel
def step_kinematics(v1: float, v2: float, ds: float):
    """``(v_mean, dt, accel)`` of the move ``v1 -> v2`` (m/s) over ``ds`` m at constant
    acceleration: mean speed, m/s, duration ``ds / v_mean``, s (inf without progress), and
    ``(v2^2 - v1^2) / (2 ds)``, m/s^2."""
    v_mean = 0.5 * (v1 + v2)
    dt = ds / v_mean if v_mean > 0.0 else math.inf
    return v_mean, dt, (v2 * v2 - v1 * v1) / (2.0 * ds)


@kernel
def grade_terms(grade: float):
    """``(cos(theta), sin(theta))`` of a road rising ``grade = tan(theta)`` (rise over run),
    as the vehicle's step takes them."""
    inv_hyp = 1.0 / math.sqrt(1.0 + grade * grade)
    return inv_hyp, grade * inv_hyp


@kernel_inline
def longitudinal_forces(accel, v_mean, sin_grade, mass, vc, tc, out):
    """Each wheel's tyre force ``fx`` and rolling resistance ``f_roll`` into the rows of
    ``out`` (its ``fz`` row already written); returns the net ``(drive, brake)`` torque, N m.

    The body's balance ``sum Fx = m a + F_drag + m g sin(theta)`` and each wheel's spin balance
    ``J a / Re = T_i - Re Fx_i - Re F_rr_i`` (the vehicle's wheel row) give the net torque
    ``sum T_i = Re (m a + F_drag + m g sin(theta) + sum F_rr_i) + 4 J a / Re``, shared by the
    drive or by the brakes, and each tyre's ``Fx_i = (T_i - J a / Re) / Re - F_rr_i``."""
    re = vc.rolling_radius
    # Each wheel's spin follows the car (omega' = a / Re): that takes J a / Re of its torque.
    inertia_torque = vc.wheel_inertia * accel / re
    f_roll = 0.0
    for w in range(N_WHEELS):
        out[_F_ROLL, w] = rolling_resistance_kernel(v_mean, out[_FZ, w], tc.rr_coeff,
                                                    tc.rr_speed_ref)
        f_roll += out[_F_ROLL, w]
    body_force = mass * accel + vc.drag_area * v_mean * v_mean + mass * G * sin_grade
    net_torque = re * (body_force + f_roll) + N_WHEELS * inertia_torque
    drive = max(net_torque, 0.0)
    brake = max(-net_torque, 0.0)
    for w in range(N_WHEELS):
        torque = drive * vc.drive_share[w] - brake * vc.brake_share[w]
        out[_FX, w] = (torque - inertia_torque) / re - out[_F_ROLL, w]
    return drive, brake


@kernel_inline
def lateral_forces(lateral_accel, mass, vc, out):
    """Each tyre's lateral force ``fy`` into ``out`` (its ``fz`` row already written): ``m ay``
    split by the steady yaw balance ``lf Fy_front = lr Fy_rear``, and within an axle in
    proportion to normal load."""
    fy_total = mass * lateral_accel
    axle_front = fy_total * vc.lr / vc.wheelbase
    axle_rear = fy_total * vc.lf / vc.wheelbase
    load_front = out[_FZ, 0] + out[_FZ, 1]
    load_rear = out[_FZ, 2] + out[_FZ, 3]
    for w in range(N_WHEELS):
        if w < 2:
            out[_FY, w] = axle_front * out[_FZ, w] / load_front
        else:
            out[_FY, w] = axle_rear * out[_FZ, w] / load_rear


@kernel
def torque_status(drive, brake, v_top, vc) -> int:
    """The powertrain's and brakes' limits on the net torques, N m: a :class:`Status` code.
    ``v_top`` is the step's higher end speed: the wheels spin at least at road speed, so the
    power binds there (slip only raises it; :func:`power_status` checks that)."""
    if drive > vc.max_drive_torque:
        return _DRIVE_TORQUE
    if brake > vc.max_brake_torque:
        return _BRAKE_TORQUE
    if drive * v_top / vc.rolling_radius > vc.max_power:
        return _POWER
    return _FEASIBLE


@kernel_inline
def friction_status(mu_s, safety, out) -> int:
    """``FRICTION`` if any tyre's force ``|(fx, fy)|`` exceeds ``safety mu_s Fz``."""
    for w in range(N_WHEELS):
        fx, fy = out[_FX, w], out[_FY, w]
        if math.sqrt(fx * fx + fy * fy) > safety * mu_s * out[_FZ, w]:
            return _FRICTION
    return _FEASIBLE


@kernel
def price_wheel(fx, fy, fz, f_roll, v_mean, mu_s, temperature, carcass, t_air, surface, dt,
                toe_tan, tc):
    """``(reachable, step)``: the :data:`WheelStep` of one tyre producing ``(fx, fy)`` at load
    ``fz`` for ``dt`` s, from its tread and carcass temperatures (K); the pressure follows the
    carcass. Not reachable (the force lies beyond the brush model's peak): NaN slip and wear.

    ``toe_tan`` is the tangent of the wheel's static toe angle (``VehicleParams.toe_angles``):
    the wheel runs at that much more slip angle than the force asks, as it does in the
    vehicle's step, and the axle partners' toe forces cancel (docs/MODEL.md section 10)."""
    pressure = gauge_pressure_kernel(carcass, tc.p_cold, tc.t_cold)
    sx, sy, ok = solve_slip_kernel(fx, fy, fz, v_mean, mu_s, pressure, surface, tc)
    if not ok:
        nan = math.nan
        return False, WheelStep(nan, nan, nan, fx, fy, fz, f_roll, nan, nan, nan, nan, nan)
    # The toe's lateral slip, -vy / vc with vy = -v sin(toe) and vx / vc = 1 - sigma_x.
    sy += toe_tan * (1.0 - sx)
    vx, vy, vcirc = wheel_kinematics_kernel(v_mean, sx, sy)
    r = tyre_step_kernel(temperature, carcass, 0.0, 0.0, vx, vy, vcirc, fz, t_air, surface, dt,
                         tc)
    # The record keeps the required force (the brush reproduces it to FORCE_RTOL of the load),
    # so that an axle partner asked for the same force is recognised as such.
    return True, WheelStep(r.wear_volume, r.temperature, r.carcass_temperature, fx, fy, fz,
                           f_roll, sx, sy, r.p_slide, r.p_friction, r.p_roll)


@kernel_inline
def _write_wheel(out, w, step) -> None:
    """Wheel ``w``'s column of ``out`` from its :data:`WheelStep` (the rows are its fields)."""
    for row in range(N_FIELDS):
        out[row, w] = step[row]


@kernel_inline
def _same_as_partner(out, w, temperatures, carcass) -> bool:
    """Whether wheel ``w`` (a right wheel) carries exactly what its axle partner on the left
    does, at the same temperatures: on a straight they then slip and wear alike."""
    if w % 2 == 0:
        return False
    p = w - 1
    return (out[_FX, w] == out[_FX, p] and out[_FY, w] == out[_FY, p]
            and out[_FZ, w] == out[_FZ, p] and temperatures[w] == temperatures[p]
            and carcass[w] == carcass[p] and out[_WEAR, p] == out[_WEAR, p])


@kernel_inline
def price_tyres(v_mean, dt, mu_s, temperatures, carcass, t_air, surface, status, full, vc,
                tc, out) -> tuple:
    """Every tyre's :data:`WheelStep` into ``out`` (forces and loads already there); returns
    ``(status, spin)``: ``FRICTION`` if a force is beyond a tyre's peak (at once, unless
    ``full``), and the drive-share weighted spin of the driven wheels, rad/s."""
    spin = 0.0
    for w in range(N_WHEELS):
        if _same_as_partner(out, w, temperatures, carcass):
            # Its axle partner carries the same force at the same load and temperatures (a
            # straight): the same slip and wear, no second solve.
            for row in range(N_FIELDS):
                out[row, w] = out[row, w - 1]
        else:
            ok, step = price_wheel(out[_FX, w], out[_FY, w], out[_FZ, w], out[_F_ROLL, w],
                                   v_mean, mu_s, temperatures[w], carcass[w], t_air, surface,
                                   dt, vc.toe_sin[w] / vc.toe_cos[w], tc)
            _write_wheel(out, w, step)
            if not ok:
                if status == _FEASIBLE:
                    status = _FRICTION
                if not full:
                    return status, spin
                continue
        _vx, _vy, vcirc = wheel_kinematics_kernel(v_mean, out[_SIGMA_X, w], out[_SIGMA_Y, w])
        spin += vc.drive_share[w] * vcirc / vc.rolling_radius
    return status, spin


@kernel
def power_status(drive, spin, v_top, v_mean, vc) -> int:
    """``POWER`` if the drive torque at the driven wheels' spin exceeds ``max_power``: at the
    same slip the spin grows with road speed, so the power binds at the faster end."""
    if drive * spin * v_top / v_mean > vc.max_power:
        return _POWER
    return _FEASIBLE


@kernel_inline
def _fill_nan(out) -> None:
    for w in range(N_WHEELS):
        for row in range(N_FIELDS):
            out[row, w] = math.nan


@kernel
def transition_kernel(v1, v2, ds, curvature, grade, surface, mu_s, temperatures, carcass,
                      t_air, mass, safety, full, vc, tc, out):
    """Price the move ``v1 -> v2`` (m/s) over ``ds`` m of road of ``curvature`` (1/m),
    ``grade`` (rise over run) and friction factor ``surface`` (static friction ``mu_s`` there,
    from :func:`static_friction`), with the tyres' tread and carcass at ``temperatures`` and
    ``carcass`` (K, 4 each) at its start.

    ``vc``, ``tc``: :class:`~tyrewear_gym.vehicle.VehicleConsts` and
    :class:`~tyrewear_gym.physics.TyreConsts`; ``mass`` kg; ``safety`` the usable fraction of
    the adhesion limit. Writes each wheel's :data:`WheelStep` into the column of ``out``
    (``N_FIELDS`` x 4). Returns ``(status, dt)``: a :class:`Status` code and the step's
    duration, s.

    With ``full`` False (the optimiser) it returns at the first violated constraint, before any
    slip is solved where it can; with ``full`` True (evaluation) it still prices the tyres
    wherever the brush model can produce the forces, and the slip and wear of a tyre it cannot
    are NaN.
    """
    v_mean, dt, accel = step_kinematics(v1, v2, ds)
    if not v_mean > 0.0:
        return _NO_PROGRESS, dt
    cos_grade, sin_grade = grade_terms(grade)
    lateral_accel = v_mean * v_mean * curvature
    fz = wheel_loads_kernel(mass, accel + G * sin_grade, lateral_accel, cos_grade, vc)
    for w in range(N_WHEELS):
        if fz[w] <= 0.0:
            _fill_nan(out)
            return _WHEEL_LIFT, dt
        out[_FZ, w] = fz[w]
    drive, brake = longitudinal_forces(accel, v_mean, sin_grade, mass, vc, tc, out)
    v_top = max(v1, v2)
    status = torque_status(drive, brake, v_top, vc)
    if status != _FEASIBLE and not full:
        return status, dt
    lateral_forces(lateral_accel, mass, vc, out)
    if status == _FEASIBLE:
        status = friction_status(mu_s, safety, out)
    if status != _FEASIBLE and not full:
        return status, dt
    status, spin = price_tyres(v_mean, dt, mu_s, temperatures, carcass, t_air, surface, status,
                               full, vc, tc, out)
    if status == _FEASIBLE:
        status = power_status(drive, spin, v_top, v_mean, vc)
    return status, dt
