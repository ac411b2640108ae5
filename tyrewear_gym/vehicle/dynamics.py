"""The compiled step of a batch of four-wheel cars: wheel spin, load transfer, body dynamics.

A planar two-track model (Pacejka 2012, ch. 1; Milliken and Milliken 1995, ch. 5) in the car's
frame, state ``z = (vx, vy, r, omega_1..4)``:

    m (dvx/dt - r vy) = sum Fx_body - F_drag - m g sin(theta)   F_drag = 0.5 rho Cd A vx |vx|
    m (dvy/dt + r vx) = sum Fy_body
    Iz dr/dt          = sum (x_i Fy_body_i - y_i Fx_body_i)
    J domega_i/dt     = T_drive_i - T_brake_i sign(omega_i) - Re Fx_i - Re F_rr_i sign(omega_i)

with each tyre's ``(Fx_i, Fy_i)`` from the physics core (``tyre_step_kernel``) at the contact
point's velocity in the wheel frame. Rolling resistance ``F_rr = f_r(V) Fz`` is a moment at
each wheel (the hysteresis of the rolling tyre shifts its contact pressure forward), so every
tyre, driven or not, carries it as a longitudinal force and slip of its own. The road's grade
``tan(theta)`` (docs/MODEL.md section 10) acts along the car's heading (the car follows the
road, so the heading error's cosine is taken as one): gravity pulls the body back by
``m g sin(theta)``, the normal loads carry ``m g cos(theta)``, and the load transfer sees the
specific force the suspension feels, gravity's pull along the road included.

Integration. Tyre forces are very stiff at low speed (the slip denominator ``|vc|`` goes to
zero: a wheel's spin time constant falls below 0.1 ms at walking pace), so an explicit step
would chatter or blow up. Each substep is linearly implicit (backward Euler, Hairer and Wanner
1996, IV.9) with the tyre force Jacobian replaced by its *secant* damping ``k = F / v_slip``
(N per m/s of slip velocity, >= 0): ``F_{n+1} = F_n + k (v_slip_{n+1} - v_slip_n)``. The implied
Jacobian ``-sum k b b^T`` is negative semi-definite, so the step is unconditionally stable and
dissipates as the tyre does; in the linear (small-slip) range the secant equals the tangent and
the step is first-order accurate, in sliding it damps more, which only shortens transients. The
7x7 system is an arrow matrix: the four wheel rows are eliminated (a Schur complement) and a
3x3 system is solved by Cramer's rule. At rest with no torque nothing moves (no creep); a braked
wheel that reaches zero spin stays locked while the brake can hold it (Coulomb friction).

Two rates. The tyre's fast states (slip, forces, wheel spin) and its thermal states advance
every substep. The factor by which the inflation pressure scales Savkoor's sliding friction is
evaluated once per call, at the pressure the control step begins with, and held over its
substeps: the pressure follows the carcass temperature, whose time constant is minutes, so over
a 0.1 s step it moves by parts per million (docs/MODEL.md section 10.1 gives the measured
effect). That keeps an exponential and a logarithm per tyre out of every substep.

Actuators. ABS, traction control and the ``slip`` action mode are ideal wheel-slip
controllers: after the step each wheel's spin is brought to its target slip as far as the
actuator's torque range allows within the substep (the torque they apply follows from the spin
they change, ``dT = J domega / dt``). Steering is rate limited. Load transfer is quasi-static
from the lagged body accelerations (``load_transfer_time``).
"""

from __future__ import annotations

import collections
import math

import numpy as np

from .._jit import kernel, kernel_inline
from ..physics.brush import brush_kernel
from ..physics.constants import V_EPS, G
from ..physics.friction import pressure_factor_kernel
from ..physics.params import FrictionLaw, ThermalModel, TyreConsts, WearLaw
from ..physics.pressure import gauge_pressure_kernel
from ..physics.slip import slip_angle_kernel, slip_ratio_kernel, theoretical_slip_velocity_kernel
from ..physics.tyre import TyreForces, tyre_force_law_kernel, tyre_step_from_forces
from .params import N_WHEELS, VehicleConsts, VehicleParams
from .state import (
    O_ALPHA,
    O_BRAKE_TORQUE,
    O_DRIVE_TORQUE,
    O_FX,
    O_FY,
    O_FZ,
    O_KAPPA,
    O_P_FRICTION,
    S_AX,
    S_AY,
    S_DRIVE_ENERGY,
    S_STEER,
    S_VX,
    S_VY,
    S_X,
    S_Y,
    S_YAW,
    S_YAW_RATE,
    W_CARCASS_TEMPERATURE,
    W_FRICTION_WORK,
    W_OMEGA,
    W_PRESSURE,
    W_TEMPERATURE,
    W_WEAR,
    VehicleOutputs,
    VehicleState,
)

#: ``mode`` of :func:`step_cars`: ``u0`` is drive (> 0) or brake (< 0) as a fraction of the
#: maximum, ``u1`` the steering angle target, rad.
TORQUE_MODE = 0
#: ``mode`` of :func:`step_cars`: ``u0`` is a target slip ratio (driven wheels when > 0, all
#: wheels when < 0), ``u1`` a target slip angle of the front axle, rad.
SLIP_MODE = 1

#: Substeps of a 0.1 s control step by default (20 ms each). ``benchmarks/vehicle_convergence.py``
#: prints what they cost in accuracy against a converged reference, and the throughput benchmark
#: what more of them cost in speed.
DEFAULT_SUBSTEPS = 5
#: Slip velocity below which the secant damping is replaced by its small-slip limit, m/s.
_SECANT_MIN_SLIP = 1e-9
#: Finite-difference step of the tangent damping, as a fraction of the slip denominator.
_TANGENT_STEP = 1e-4
#: Normalised slip from which the tangent replaces the secant: below it the brush force is
#: nearly linear in slip and the two agree; near and past the force peak they part.
_TANGENT_PSI = 0.5
#: 1 / V_EPS: the rolling-resistance fade multiplies by it in every substep.
_INV_V_EPS = 1.0 / V_EPS
#: Wheel spin below which the powertrain is taken as torque- rather than power-limited, rad/s.
_MIN_POWER_SPIN = 1e-3
#: Most re-solves of a substep whose end spin asks more drive power than ``max_power``: each
#: scales the drive by ``max_power / power`` (the spin falls with the drive, so one nearly
#: always suffices); past them the drive is cut to zero, which keeps the bound whatever happens.
_POWER_PASSES = 4

#: Rows of the per-wheel scratch array of a car's step (``w_scr``, (rows, 4)). What the body's
#: solve and its limiters read and change per wheel in a substep: the wheel's row of the
#: implicit system (:data:`WheelRow`: right-hand side, diagonal and its inverse, coupling to
#: the body), whether its spin is prescribed and by how much it changes then, the brake's sign,
#: whether the brake holds it locked, its commanded torques and the spin they alone give. The
#: wheel's kinematics at the substep's start (:data:`WheelKinematics`, kept by
#: :func:`_keep_kinematics`): its forward speed, its frame's forward row d(v_wheel_x)/d(vx, vy,
#: r) and the yaw term of its left row (the rest of that row is the forward one turned a right
#: angle), and its lateral speed. What the tyre's two stages pass on: the wheel's
#: circumferential speed and its load, then the forces' stage results (:data:`TyreForces`),
#: then the rolling resistance and the frictional power. And, over all of a control step's
#: substeps, the wheel's state (spin, tread and carcass temperatures, worn volume, friction
#: work: read from the state buffers once and written back once) and the factor its pressure
#: gives its sliding friction. Last, each wheel's spin at the substep's start, kept by
#: :func:`_spin_wheels` so that a drive past the power limit can be solved again from it.
SCRATCH_ROWS: tuple[str, ...] = (
    "qw", "d", "inv_d", "gx", "gy", "gr", "fixed", "domega", "sign", "locked", "vxw", "drive",
    "brake", "solved", "ax0", "ax1", "ax2", "ay2",
    "vyw", "vcw", "load", "fx", "fy", "mu_k", "psi", "fz_slide", "slip_speed", "f_roll",
    "p_friction",
    "omega", "temperature", "carcass_temperature", "wear_volume", "friction_work",
    "pressure_factor", "start_omega")
_ROW = {name: k for k, name in enumerate(SCRATCH_ROWS)}
_QW, _D, _INV_D, _GX, _GY, _GR = (_ROW[n] for n in ("qw", "d", "inv_d", "gx", "gy", "gr"))
_FIXED, _DOMEGA, _SIGN, _LOCKED = (_ROW[n] for n in ("fixed", "domega", "sign", "locked"))
_VXW, _DRIVE, _BRAKE, _SOLVED = (_ROW[n] for n in ("vxw", "drive", "brake", "solved"))
_AX0, _AX1, _AX2, _AY2 = (_ROW[n] for n in ("ax0", "ax1", "ax2", "ay2"))
_VYW, _VCW, _LOAD = (_ROW[n] for n in ("vyw", "vcw", "load"))
_FX, _FY, _MU_K, _PSI, _FZ_SLIDE, _SLIP_SPEED = (
    _ROW[n] for n in ("fx", "fy", "mu_k", "psi", "fz_slide", "slip_speed"))
_F_ROLL, _P_FRICTION = _ROW["f_roll"], _ROW["p_friction"]
_OMEGA, _TEMPERATURE, _CARCASS, _WEAR, _WORK = (
    _ROW[n] for n in ("omega", "temperature", "carcass_temperature", "wear_volume",
                      "friction_work"))
_PRESSURE_FACTOR = _ROW["pressure_factor"]
_START_OMEGA = _ROW["start_omega"]
_N_SCRATCH = len(SCRATCH_ROWS)
#: Most solves of a substep's body once limiters act, and the change in a prescribed wheel
#: spin below which they stop, rad/s.
_LIMITER_PASSES = 4
_SPIN_TOLERANCE = 1e-6
#: The tyre model's choices, as the tyre's constants hold them.
_SAVKOOR, _COULOMB, _STRIBECK = (int(FrictionLaw.SAVKOOR), int(FrictionLaw.COULOMB),
                                 int(FrictionLaw.STRIBECK))
_LUMPED, _TWO_NODE = float(ThermalModel.LUMPED), float(ThermalModel.TWO_NODE)
_ARCHARD, _FRICTIONAL_ENERGY = float(WearLaw.ARCHARD), float(WearLaw.FRICTIONAL_ENERGY)


@kernel
def wheel_loads_kernel(mass: float, ax: float, ay: float, cos_grade: float, c):
    """Normal load of each wheel, N (quasi-static load transfer; Milliken 1995, ch. 18).

    The weight normal to the road, ``m g cos(theta)``, is shared by the static axle loads; the
    axle loads shift by ``m ax h / L`` with ``ax`` the specific force along the car (on a
    grade, gravity's pull along the road shifts load as an acceleration would); the lateral
    transfer ``m ay h / t`` is shared by the axles in proportion to their static loads. Loads
    can go negative (a wheel lifts): the tyre then carries nothing.
    """
    weight = mass * G * cos_grade
    front = (weight * c.lr - mass * ax * c.cg_height) / c.wheelbase
    rear = (weight * c.lf + mass * ax * c.cg_height) / c.wheelbase
    lateral = mass * ay * c.cg_height / c.track
    lat_f = lateral * c.lr / c.wheelbase
    lat_r = lateral * c.lf / c.wheelbase
    return 0.5 * front - lat_f, 0.5 * front + lat_f, 0.5 * rear - lat_r, 0.5 * rear + lat_r


@kernel
def _clip(x: float, lo: float, hi: float) -> float:
    return min(max(x, lo), hi)


@kernel
def _solve3(s00, s01, s02, s11, s12, s22, b0, b1, b2):
    """Solve the symmetric 3x3 system ``S x = b`` by Cramer's rule (S is positive definite)."""
    c00 = s11 * s22 - s12 * s12
    c01 = s02 * s12 - s01 * s22
    c02 = s01 * s12 - s02 * s11
    inv_det = 1.0 / (s00 * c00 + s01 * c01 + s02 * c02)
    c11 = s00 * s22 - s02 * s02
    c12 = s01 * s02 - s00 * s12
    c22 = s00 * s11 - s01 * s01
    return ((c00 * b0 + c01 * b1 + c02 * b2) * inv_det,
            (c01 * b0 + c11 * b1 + c12 * b2) * inv_det,
            (c02 * b0 + c12 * b1 + c22 * b2) * inv_det)


@kernel_inline
def wheel_torque_estimate(drive_total, brake_total, w, omega, c):
    """Commanded torque on wheel ``w``, N m: drive minus brake against the spin (an estimate
    of the torque that changes its slip, for choosing the tyre's damping)."""
    brake = brake_total * c.brake_share[w]
    return drive_total * c.drive_share[w] - (math.copysign(brake, omega) if omega != 0.0 else 0.0)


@kernel
def rolling_resistance_torque(f_roll: float, omega: float, re: float) -> float:
    """Rolling-resistance moment on a wheel, N m, against its spin: ``Re F_rr``, faded in below
    a circumferential speed of ``V_EPS`` so that a wheel at rest feels none (thesis 2-5)."""
    return re * f_roll * _clip(re * omega * _INV_V_EPS, -1.0, 1.0)


@kernel_inline
def _solve_body(k, q, w_scr):
    """Body increments ``(dvx, dvy, dr)``: the wheels' rows eliminated (Schur complement of
    the arrow matrix) where free, their spin increment moved to the right-hand side where
    prescribed."""
    k00, k01, k02, k11, k12, k22 = k
    q0, q1, q2 = q
    for w in range(N_WHEELS):
        gx, gy, gr = w_scr[_GX, w], w_scr[_GY, w], w_scr[_GR, w]
        if w_scr[_FIXED, w] != 0.0:
            dw = w_scr[_DOMEGA, w]
            q0 -= gx * dw
            q1 -= gy * dw
            q2 -= gr * dw
        else:
            inv_d = w_scr[_INV_D, w]
            hx, hy, hr = gx * inv_d, gy * inv_d, gr * inv_d
            qw = w_scr[_QW, w]
            k00 -= gx * hx
            k01 -= gx * hy
            k02 -= gx * hr
            k11 -= gy * hy
            k12 -= gy * hr
            k22 -= gr * hr
            q0 -= hx * qw
            q1 -= hy * qw
            q2 -= hr * qw
    return _solve3(k00, k01, k02, k11, k12, k22, q0, q1, q2)


@kernel_inline
def _wheel_increment(w_scr, w, dvx, dvy, dr):
    """Spin increment of wheel ``w`` given the body's increments."""
    if w_scr[_FIXED, w] != 0.0:
        return w_scr[_DOMEGA, w]
    return (w_scr[_QW, w] - w_scr[_GX, w] * dvx - w_scr[_GY, w] * dvy
            - w_scr[_GR, w] * dr) * w_scr[_INV_D, w]


@kernel_inline
def _limit_spin(mode, u0, w, solved, vxw, available, c, dt, w_scr):
    """Wheel spin after the ideal slip controllers (ABS, traction control, slip mode), rad/s.

    Each brings the spin to its target slip ratio as far as its actuator allows in one
    substep: ABS can only release the brake, traction control only cut the drive, the slip
    mode's controller use the whole torque range of that wheel. ``solved`` is the spin the
    commanded torque alone gives, ``vxw`` the wheel's forward speed at the substep's end.
    """
    re, inertia = c.rolling_radius, c.wheel_inertia
    drive, brake = w_scr[_DRIVE, w], w_scr[_BRAKE, w]
    new = solved
    if mode == TORQUE_MODE:
        if c.abs_enabled != 0.0 and brake > 0.0 and vxw > c.slip_control_min_speed:
            lowest = vxw * (1.0 + c.abs_slip) / re
            if new < lowest:
                new = min(lowest, new + dt * brake / inertia)
        if c.traction_control != 0.0 and drive > 0.0:
            highest = (vxw + c.tc_slip * max(abs(vxw), c.slip_control_min_speed)) / re
            if new > highest:
                new = max(highest, new - dt * drive / inertia)
    elif u0 < 0.0 or c.drive_share[w] > 0.0:
        hi = available * c.drive_share[w] if u0 >= 0.0 else 0.0
        lo = -c.max_brake_torque * c.brake_share[w]
        goal = (vxw + u0 * max(abs(vxw), V_EPS)) / re
        new = _clip(goal, solved + dt * lo / inertia, solved + dt * hi / inertia)
        if u0 >= 0.0 and new > solved:
            # The torque that spin asks, d (new - solved) with d the wheel row's diagonal,
            # times the spin it ends with, within the wheel's share of the power (docs/MODEL.md
            # section 10.7): the positive root of d (x - solved) x = share max_power.
            most = c.max_power * c.drive_share[w] / w_scr[_D, w]
            new = min(new, 0.5 * (solved + math.sqrt(solved * solved + 4.0 * most)))
    return new


# --- Records of a substep's stages ---------------------------------------------------------
# Each stage below is a small inlined function of plain numbers that returns one of these named
# tuples (numba keeps them in registers); only _advance_car reads and writes the buffers.

#: What the driver's pedal asks of the powertrain and brakes in a substep: ``available``, the
#: drive torque the powertrain can give at the driven wheels' spin, N m; ``drive_total`` and
#: ``brake_total``, the commanded totals before their shares per wheel, N m.
Powertrain = collections.namedtuple(  # noqa: PYI024 - numba types namedtuples natively
    "Powertrain", ["available", "drive_total", "brake_total"], module=__name__)

#: The implicit system's body block, symmetric 3x3 ``k`` (``k00``..``k22``, N s/m and its
#: moments) and generalised forces ``q0, q1, q2`` (N, N, N m) on ``(vx, vy, r)``.
BodySystem = collections.namedtuple(  # noqa: PYI024
    "BodySystem", ["k00", "k01", "k02", "k11", "k12", "k22", "q0", "q1", "q2"],
    module=__name__)

#: A wheel's kinematics in a substep: its angle in the car's frame (``cos_angle``,
#: ``sin_angle``: steering plus toe), the contact point's velocity in the wheel frame
#: (``vx``, ``vy``, m/s), and the wheel frame's unit directions as rows of
#: d(v_wheel)/d(vx, vy, r): ``ax0, ax1, ax2`` forward, ``ay0, ay1, ay2`` left.
WheelKinematics = collections.namedtuple(  # noqa: PYI024
    "WheelKinematics",
    ["cos_angle", "sin_angle", "vx", "vy", "ax0", "ax1", "ax2", "ay0", "ay1", "ay2"],
    module=__name__)

#: The tyre's damping, N per m/s of slip velocity: ``kx`` longitudinal, ``ky`` lateral.
TyreDamping = collections.namedtuple(  # noqa: PYI024
    "TyreDamping", ["kx", "ky"], module=__name__)

#: A wheel's row of the implicit system: right-hand side ``qw`` (N m), diagonal ``d`` and its
#: inverse, coupling to the body ``gx, gy, gr``; ``fixed`` (1.0: the brake holds it at rest)
#: and the brake's sign against the spin ``sign`` (0.0: no brake torque).
WheelRow = collections.namedtuple(  # noqa: PYI024
    "WheelRow", ["qw", "d", "inv_d", "gx", "gy", "gr", "fixed", "sign"], module=__name__)

#: The body's increments over a substep: ``dvx``, ``dvy`` (m/s), ``dr`` (rad/s).
BodyIncrement = collections.namedtuple(  # noqa: PYI024
    "BodyIncrement", ["dvx", "dvy", "dr"], module=__name__)

#: A wheel after the substep: its spin ``omega`` (rad/s) and the torque it received, ``applied``
#: (N m: commanded, plus what a limiter, the holding brake or the slip controller applied).
WheelSpin = collections.namedtuple(  # noqa: PYI024
    "WheelSpin", ["omega", "applied"], module=__name__)

#: The body after the substep: velocities ``vx, vy`` (m/s), yaw rate ``r`` (rad/s), ``yaw``
#: (rad), position ``x, y`` (m) and the lagged accelerations ``ax, ay`` (m/s^2).
BodyMotion = collections.namedtuple(  # noqa: PYI024
    "BodyMotion", ["vx", "vy", "r", "yaw", "x", "y", "ax", "ay"], module=__name__)


@kernel_inline
def _steering_rate_limit(mode, u1, vx, vy, r, steer, c, dt):
    """The front road-wheel angle after a substep, rad: towards its target (``u1``, or in slip
    mode the angle giving the front axle the slip angle ``u1``), at most ``max_steer_rate``."""
    if mode == TORQUE_MODE:
        target = u1
    else:
        target = u1 + math.atan2(vy + c.lf * r, max(abs(vx), V_EPS))
    target = _clip(target, -c.max_steer, c.max_steer)
    return steer + _clip(target - steer, -c.max_steer_rate * dt, c.max_steer_rate * dt)


@kernel_inline
def _powertrain(mode, u0, spin, c):
    """The pedal's torques at the driven wheels' mean spin ``spin`` (rad/s): torque limited at
    low spin, power limited above; the slip mode commands none (its controller sets spins).
    Taken at the spin the substep starts with: :func:`_power_limited` bounds the power at the
    spin it ends with (docs/MODEL.md section 10.7)."""
    available = min(c.max_drive_torque, c.max_power / max(abs(spin), _MIN_POWER_SPIN))
    if mode == TORQUE_MODE:
        return Powertrain(available, max(u0, 0.0) * available,
                          max(-u0, 0.0) * c.max_brake_torque)
    return Powertrain(available, 0.0, 0.0)


@kernel_inline
def _body_system(vx, vy, r, mass, g_along, c, dt):
    """The implicit system's body block before the tyres: inertia over ``dt``, drag, the
    centripetal terms and gravity along the road."""
    return BodySystem(mass / dt, 0.0, 0.0, mass / dt, 0.0, c.yaw_inertia / dt,
                      -c.drag_area * vx * abs(vx) + mass * r * vy - mass * g_along,
                      -mass * r * vx, 0.0)


@kernel_inline
def _wheel_kinematics(w, vx, vy, r, cos_steer, sin_steer, c):
    """Wheel ``w``'s angle (the steering on the front, plus its static toe), its contact
    velocity in its own frame and its frame's unit directions in the body's coordinates."""
    xw, yw = c.wheel_x[w], c.wheel_y[w]
    tc_w, ts_w = c.toe_cos[w], c.toe_sin[w]
    if w < 2:
        cd = cos_steer * tc_w - sin_steer * ts_w
        sd = sin_steer * tc_w + cos_steer * ts_w
    else:
        cd, sd = tc_w, ts_w
    vxb, vyb = vx - r * yw, vy + r * xw
    return WheelKinematics(cd, sd, cd * vxb + sd * vyb, -sd * vxb + cd * vyb,
                           cd, sd, -cd * yw + sd * xw, -sd, cd, sd * yw + cd * xw)


@kernel_inline
def _keep_kinematics(w_scr, w, kin):
    """Keep wheel ``w``'s kinematics in the scratch array, for the tyre's stages, the damping
    and the limiters (what :func:`_kept_kinematics` reads back)."""
    w_scr[_VXW, w], w_scr[_VYW, w] = kin.vx, kin.vy
    w_scr[_AX0, w], w_scr[_AX1, w], w_scr[_AX2, w] = kin.ax0, kin.ax1, kin.ax2
    w_scr[_AY2, w] = kin.ay2


@kernel_inline
def _kept_kinematics(w_scr, w):
    """Wheel ``w``'s :data:`WheelKinematics` from the scratch array: the frame's forward row is
    its angle's cosine and sine, its left row that turned a right angle."""
    ax0, ax1 = w_scr[_AX0, w], w_scr[_AX1, w]
    return WheelKinematics(ax0, ax1, w_scr[_VXW, w], w_scr[_VYW, w], ax0, ax1, w_scr[_AX2, w],
                           -ax1, ax0, w_scr[_AY2, w])


@kernel_inline
def _tyre_damping(res, vxw, vyw, vcw, load, torque, surface, tc, re, inertia, dt):
    """The tyre's damping for the implicit step, N per m/s of slip velocity.

    Laterally, and longitudinally when the slip velocity could change sign within the substep,
    the secant F / v_slip (>= 0: F has the slip's sign), which cannot overshoot zero slip: that
    is what keeps a locked wheel from chattering as the car stops. Otherwise, near and past the
    force peak, longitudinally the tangent dFx/dvc clipped at 0, so that a wheel past its peak
    locks or spins up as fast as it physically does instead of being held back by the secant's
    damping. ``torque`` is the torque commanded on the wheel less its rolling resistance, N m.
    """
    fx, fy = res.fx, res.fy
    denom = max(abs(vcw), V_EPS)
    # The small-slip limit C / |vc|, C = 2 c a^2, a^2 = a0^2 Fz / Fz0 (MODEL.md section 2).
    small_slip = 2.0 * tc.a0 * tc.a0 * (load / tc.fz0) / denom
    slip_x = vcw - vxw
    kx = fx / slip_x if abs(slip_x) > _SECANT_MIN_SLIP else tc.cx * small_slip
    ky = fy / -vyw if abs(vyw) > _SECANT_MIN_SLIP else tc.cy * small_slip
    kx, ky = max(kx, 0.0), max(ky, 0.0)
    slip_rate = re * (torque - re * fx) / inertia
    heading_for_zero = slip_x * slip_rate < 0.0 and abs(slip_x) <= abs(slip_rate) * dt
    if res.psi >= 1.0 and not heading_for_zero:
        # Full sliding: Fx = mu_k Fz (vc - vx) / Vs, whose slope in vc is mu_k Fz vy^2 / Vs^3
        # plus a friction-falls-with-speed term that is <= 0 and left out (the clip at 0 would
        # mostly remove it anyway; leaving it out damps a little).
        vs = res.slip_speed
        kx = res.mu_k * load * vyw * vyw / (vs * vs * vs) if vs > 0.0 else 0.0
    elif res.psi >= _TANGENT_PSI and not heading_for_zero:
        # Near the peak: a finite difference of the brush force at the same friction (the
        # friction's fall with slip speed only lowers the slope; left out as above).
        h = _TANGENT_STEP * denom
        sx_h, sy_h = theoretical_slip_velocity_kernel(vxw, vyw, vcw + h)
        fx_h = brush_kernel(sx_h, sy_h, load, surface * tc.mu0, res.mu_k, tc.a0, tc.fz0,
                            tc.cx, tc.cy).fx
        kx = max((fx_h - fx) / h, 0.0)
    return TyreDamping(kx, ky)


@kernel_inline
def _add_tyre(s, kin, fx, fy, damping):
    """The body block with one tyre's forces and damping added (through its wheel frame)."""
    kx, ky = damping.kx, damping.ky
    ax0, ax1, ax2, ay0, ay1, ay2 = kin.ax0, kin.ax1, kin.ax2, kin.ay0, kin.ay1, kin.ay2
    return BodySystem(s.k00 + (kx * ax0 * ax0 + ky * ay0 * ay0),
                      s.k01 + (kx * ax0 * ax1 + ky * ay0 * ay1),
                      s.k02 + (kx * ax0 * ax2 + ky * ay0 * ay2),
                      s.k11 + (kx * ax1 * ax1 + ky * ay1 * ay1),
                      s.k12 + (kx * ax1 * ax2 + ky * ay1 * ay2),
                      s.k22 + (kx * ax2 * ax2 + ky * ay2 * ay2),
                      s.q0 + (ax0 * fx + ay0 * fy),
                      s.q1 + (ax1 * fx + ay1 * fy),
                      s.q2 + (ax2 * fx + ay2 * fy))


@kernel_inline
def _wheel_row(kin, fx, kx, omega, drive, brake, t_roll, re, inertia, dt):
    """Wheel's row of the implicit system, and whether its brake holds it: a braked wheel at
    rest stays locked while the brake can hold the torque on it (Coulomb friction)."""
    t_net = drive - re * fx
    fixed = 0.0
    sign = 0.0
    if brake > 0.0:
        if omega == 0.0:
            if abs(t_net) <= brake:
                fixed = 1.0
            else:
                sign = math.copysign(1.0, t_net)
        else:
            sign = math.copysign(1.0, omega)
    d = inertia / dt + kx * re * re
    coupling = -kx * re
    return WheelRow(t_net - brake * sign - t_roll, d, 1.0 / d, coupling * kin.ax0,
                    coupling * kin.ax1, coupling * kin.ax2, fixed, sign)


@kernel_inline
def _store_wheel_row(w_scr, w, row, drive, brake):
    """Keep wheel ``w``'s row and its commanded torques in the scratch array."""
    w_scr[_QW, w], w_scr[_D, w], w_scr[_INV_D, w] = row.qw, row.d, row.inv_d
    w_scr[_GX, w], w_scr[_GY, w], w_scr[_GR, w] = row.gx, row.gy, row.gr
    w_scr[_FIXED, w], w_scr[_DOMEGA, w], w_scr[_SIGN, w] = row.fixed, 0.0, row.sign
    w_scr[_LOCKED, w] = row.fixed
    w_scr[_DRIVE, w], w_scr[_BRAKE, w] = drive, brake


@kernel_inline
def _body_solve(mode, u0, available, s, c, dt, w_scr):
    """The body's increments over the substep, with the limiters acting on the wheels.

    Pass 1: wheels free (but locked ones). Then, while a limiter or a stopping brake acts,
    those wheels get their spin prescribed and the body is solved again with it; the targets
    follow the wheel's speed at the substep's end, which moves with the body's solution, so
    this repeats until the prescribed spins settle (a few passes).
    """
    k = (s.k00, s.k01, s.k02, s.k11, s.k12, s.k22)
    q = (s.q0, s.q1, s.q2)
    dvx, dvy, dr = _solve_body(k, q, w_scr)
    for w in range(N_WHEELS):
        w_scr[_SOLVED, w] = w_scr[_OMEGA, w] + _wheel_increment(w_scr, w, dvx, dvy, dr)
    for _ in range(_LIMITER_PASSES):
        changed = False
        for w in range(N_WHEELS):
            if w_scr[_LOCKED, w] != 0.0:
                continue
            omega, solved = w_scr[_OMEGA, w], w_scr[_SOLVED, w]
            vxw_end = (w_scr[_VXW, w] + w_scr[_AX0, w] * dvx + w_scr[_AX1, w] * dvy
                       + w_scr[_AX2, w] * dr)
            if w_scr[_SIGN, w] != 0.0 and solved * w_scr[_SIGN, w] < 0.0:
                new = 0.0  # the brake stopped the wheel within the substep
            else:
                new = _limit_spin(mode, u0, w, solved, vxw_end, available, c, dt, w_scr)
            if new != solved:
                step = new - omega
                if w_scr[_FIXED, w] == 0.0 or abs(w_scr[_DOMEGA, w] - step) > _SPIN_TOLERANCE:
                    changed = True
                w_scr[_FIXED, w], w_scr[_DOMEGA, w] = 1.0, step
            elif w_scr[_FIXED, w] != 0.0:
                w_scr[_FIXED, w] = 0.0
                changed = True
        if not changed:
            break
        dvx, dvy, dr = _solve_body(k, q, w_scr)
    return BodyIncrement(dvx, dvy, dr)


@kernel_inline
def _wheel_spin_update(w_scr, w, inc):
    """Wheel ``w``'s spin after the substep and the torque it received: beyond its commanded
    torque, what the limiter, the holding brake or the slip controller applied (the wheel's
    row of the implicit system)."""
    dvx, dvy, dr = inc.dvx, inc.dvy, inc.dr
    domega = _wheel_increment(w_scr, w, dvx, dvy, dr)
    extra = 0.0
    if w_scr[_FIXED, w] != 0.0:
        extra = (w_scr[_D, w] * domega + w_scr[_GX, w] * dvx + w_scr[_GY, w] * dvy
                 + w_scr[_GR, w] * dr - w_scr[_QW, w])
    commanded = w_scr[_DRIVE, w] - w_scr[_BRAKE, w] * w_scr[_SIGN, w]
    return WheelSpin(w_scr[_OMEGA, w] + domega, commanded + extra)


@kernel_inline
def _drive_power(w_scr, inc):
    """The drive's power at the substep's end, W, for the increments ``inc``: the torque each
    wheel receives times the spin it ends with, where they agree in sign (docs/MODEL.md
    section 10.7). Changes nothing."""
    power = 0.0
    for w in range(N_WHEELS):
        spun = _wheel_spin_update(w_scr, w, inc)
        power += max(spun.applied * spun.omega, 0.0)
    return power


@kernel_inline
def _spin_wheels(w_scr, inc, ob, i, last, dt):
    """Every wheel's spin after the substep (into the scratch row ``omega``, the spin it
    started with kept in ``start_omega``) and, on the control step's ``last`` substep, the
    torques it received (into ``ob``); returns the drive's energy over the substep, J: its
    power at the end spins (:func:`_drive_power`) times ``dt``, what
    :data:`~tyrewear_gym.vehicle.state.VehicleState` ``drive_energy`` accumulates."""
    energy = 0.0
    for w in range(N_WHEELS):
        spun = _wheel_spin_update(w_scr, w, inc)
        w_scr[_START_OMEGA, w] = w_scr[_OMEGA, w]
        w_scr[_OMEGA, w] = spun.omega
        if last:
            # Torque along the spin drives, against it brakes.
            along = spun.applied if spun.omega >= 0.0 else -spun.applied
            ob[O_DRIVE_TORQUE, i, w] = max(along, 0.0)
            ob[O_BRAKE_TORQUE, i, w] = max(-along, 0.0)
        energy += max(spun.applied * spun.omega, 0.0) * dt
    return energy


@kernel_inline
def _rescale_drive(w_scr, drive_total, c):
    """The wheels' rows with the drive torque ``drive_total`` (N m) in place of the one they
    were built with, and every wheel free again but those the brake holds: the body's solve
    starts afresh (the drive enters a wheel's row only through its right-hand side)."""
    for w in range(N_WHEELS):
        drive = drive_total * c.drive_share[w]
        w_scr[_QW, w] += drive - w_scr[_DRIVE, w]
        w_scr[_DRIVE, w] = drive
        w_scr[_FIXED, w], w_scr[_DOMEGA, w] = w_scr[_LOCKED, w], 0.0


# Not inlined: it runs only at full drive past the power limit, and its second body solve
# need not enlarge every substep's code.
@kernel
def _power_limited(mode, u0, pt, power, body, c, dt, w_scr):
    """The powertrain and the body's increments once the drive is scaled so that its power at
    the substep's end spin is within ``max_power`` (docs/MODEL.md section 10.7).

    ``power`` (W, > ``max_power``) is what the drive ``pt`` gives. The drive's power at a scale
    ``f`` of its torque is modelled as ``f A + f^2 B``: ``A`` the torque times the spin the
    substep starts with (the pedal's drive in torque mode, the slip controller's most in slip
    mode), ``B`` what the spin-up within the substep adds (the spin a torque gives grows with
    it). Each pass solves that for ``f`` within the bracket of scales known too strong, solves
    the body again and fits ``B`` anew; one pass nearly always suffices. Past
    :data:`_POWER_PASSES` the drive is cut to zero, which keeps the bound whatever happens.
    Reads the spins the substep starts with (the scratch row ``omega``) and changes none."""
    torque = pt.drive_total if mode == TORQUE_MODE else pt.available
    start = 0.0
    for w in range(N_WHEELS):
        start += max(torque * c.drive_share[w] * w_scr[_OMEGA, w], 0.0)
    start = min(start, c.max_power)
    base = Powertrain(pt.available, pt.drive_total, pt.brake_total)
    f, too_strong = 1.0, 1.0
    inc = BodyIncrement(0.0, 0.0, 0.0)
    for attempt in range(_POWER_PASSES + 1):
        if attempt == _POWER_PASSES:
            f = 0.0
        else:
            b = max((power - f * start) / (f * f), 0.0)
            # The positive root of B f^2 + A f = max_power, in the form that does not cancel.
            f = 2.0 * c.max_power / (start + math.sqrt(start * start + 4.0 * b * c.max_power))
            if not f < too_strong:
                f = 0.5 * too_strong
        pt = Powertrain(base.available * f, base.drive_total * f, base.brake_total)
        _rescale_drive(w_scr, pt.drive_total, c)
        inc = _body_solve(mode, u0, pt.available, body, c, dt, w_scr)
        power = _drive_power(w_scr, inc)
        if power <= c.max_power or f == 0.0:
            break
        too_strong = f
    return pt, inc


@kernel_inline
def _body_motion(vx, vy, r, yaw, x, y, ax, ay, inc, lag, g_along, dt):
    """The body after the substep: the accelerations the suspension feels (body frame,
    centripetal terms included) through the load-transfer lag, the velocities, the heading and
    the position (semi-implicit: the new velocities move the car)."""
    dvx, dvy, dr = inc.dvx, inc.dvy, inc.dr
    ax_new = ax + lag * (dvx / dt - r * vy + g_along - ax)
    ay_new = ay + lag * (dvy / dt + r * vx - ay)
    vx, vy, r = vx + dvx, vy + dvy, r + dr
    yaw = yaw + r * dt
    x = x + (vx * math.cos(yaw) - vy * math.sin(yaw)) * dt
    y = y + (vx * math.sin(yaw) + vy * math.cos(yaw)) * dt
    return BodyMotion(vx, vy, r, yaw, x, y, ax_new, ay_new)


@kernel_inline
def _tyre_forces(law, surface, tc, w_scr):
    """Every wheel's tyre forces (:data:`TyreForces`, into the scratch array) from its
    velocities and load there, under the friction law ``law``: a loop over the four wheels
    alone, free of branches, which compiles to SIMD lanes when ``law`` is a constant."""
    for w in range(N_WHEELS):
        f = tyre_force_law_kernel(law, w_scr[_VXW, w], w_scr[_VYW, w], w_scr[_VCW, w],
                                  w_scr[_LOAD, w], w_scr[_PRESSURE_FACTOR, w], surface, tc)
        w_scr[_FX, w], w_scr[_FY, w], w_scr[_MU_K, w] = f.fx, f.fy, f.mu_k
        w_scr[_PSI, w], w_scr[_FZ_SLIDE, w] = f.psi, f.fz_slide
        w_scr[_SLIP_SPEED, w] = f.slip_speed


@kernel_inline
def _tyre_forces_stage(law, surface, tc, w_scr):
    """:func:`_tyre_forces` with the law made a constant in each branch: the law's choice is
    taken once per substep, not once per wheel inside the loop."""
    if law == _SAVKOOR:
        _tyre_forces(_SAVKOOR, surface, tc, w_scr)
    elif law == _COULOMB:
        _tyre_forces(_COULOMB, surface, tc, w_scr)
    else:
        _tyre_forces(_STRIBECK, surface, tc, w_scr)


@kernel_inline
def _tyre_heat_and_wear(thermal_model, wear_law, t_air, dt, tc, w_scr):
    """Every wheel's tyre state after the substep (temperatures, worn volume, friction work)
    and its rolling resistance and frictional power, from its forces in the scratch array."""
    for w in range(N_WHEELS):
        f = TyreForces(w_scr[_FX, w], w_scr[_FY, w], w_scr[_MU_K, w], w_scr[_PSI, w],
                       w_scr[_FZ_SLIDE, w], w_scr[_SLIP_SPEED, w])
        res = tyre_step_from_forces(
            thermal_model, wear_law, w_scr[_TEMPERATURE, w], w_scr[_CARCASS, w],
            w_scr[_WEAR, w], w_scr[_WORK, w], w_scr[_VXW, w], w_scr[_VYW, w], w_scr[_VCW, w],
            w_scr[_LOAD, w], t_air, dt, f, tc)
        w_scr[_TEMPERATURE, w], w_scr[_CARCASS, w] = res.temperature, res.carcass_temperature
        w_scr[_WEAR, w], w_scr[_WORK, w] = res.wear_volume, res.friction_work
        w_scr[_F_ROLL, w], w_scr[_P_FRICTION, w] = res.f_roll, res.p_friction


@kernel_inline
def _tyre_heat_and_wear_stage(thermal_model, wear_law, t_air, dt, tc, w_scr):
    """:func:`_tyre_heat_and_wear` with the thermal model and the wear law made constants in
    each branch, as :func:`_tyre_forces_stage` does the friction law."""
    if thermal_model == _LUMPED:
        if wear_law == _ARCHARD:
            _tyre_heat_and_wear(_LUMPED, _ARCHARD, t_air, dt, tc, w_scr)
        else:
            _tyre_heat_and_wear(_LUMPED, _FRICTIONAL_ENERGY, t_air, dt, tc, w_scr)
    elif wear_law == _ARCHARD:
        _tyre_heat_and_wear(_TWO_NODE, _ARCHARD, t_air, dt, tc, w_scr)
    else:
        _tyre_heat_and_wear(_TWO_NODE, _FRICTIONAL_ENERGY, t_air, dt, tc, w_scr)


@kernel_inline
def _advance_car(sc, wh, ob, i, mode, u0, u1, mass, t_air, surface, grade, c, tc, dt, lag,
                 n_substeps, w_scr):
    """:func:`_advance_car_in_mode` with the action mode a constant in each branch, so that
    each mode's substeps compile without the other's code (the slip controller's power cap
    slowed the torque mode's step by 5 % when they shared it)."""
    if mode == TORQUE_MODE:
        _advance_car_in_mode(sc, wh, ob, i, TORQUE_MODE, u0, u1, mass, t_air, surface, grade,
                             c, tc, dt, lag, n_substeps, w_scr)
    else:
        _advance_car_in_mode(sc, wh, ob, i, SLIP_MODE, u0, u1, mass, t_air, surface, grade,
                             c, tc, dt, lag, n_substeps, w_scr)


@kernel_inline
def _advance_car_in_mode(sc, wh, ob, i, mode, u0, u1, mass, t_air, surface, grade, c, tc, dt,
                         lag, n_substeps, w_scr):
    """Advance car ``i`` of the state buffers ``sc``, ``wh`` (:attr:`VehicleState.buffers`) by
    ``n_substeps`` substeps of ``dt`` s on a road of ``grade`` (rise over run); ``lag`` is the
    load-transfer filter's gain for ``dt``. The outputs buffer ``ob`` receives the last
    substep's forces.

    Each substep runs the stages above in turn: steering and powertrain; each wheel's
    kinematics and load; the four tyres' forces, then their heat and wear (each stage a loop
    of its own over the wheels, with the tyre model's choices taken outside it); per wheel its
    damping and row of the implicit system; then the body's solve with the limiters, the
    wheels' spin and the body's motion. This function only moves numbers between the buffers
    and the stages. The car's state is read from the buffers before the substeps and written
    back after them: in between it lives in local variables and the scratch array, which the
    compiler can keep apart from the buffers that every store might otherwise change. It is
    one function for all of a car's substeps, because numba reference-counts the arrays an
    inlined function takes each time it is entered."""
    inv_hyp = 1.0 / math.sqrt(1.0 + grade * grade)
    cos_grade, g_along = inv_hyp, G * grade * inv_hyp  # cos(theta), g sin(theta)
    re, inertia = c.rolling_radius, c.wheel_inertia
    law, thermal_model, wear_law = int(tc.friction_law), tc.thermal_model, tc.wear_law
    vx, vy, r, steer = sc[S_VX, i], sc[S_VY, i], sc[S_YAW_RATE, i], sc[S_STEER, i]
    yaw, x, y, ax, ay = sc[S_YAW, i], sc[S_X, i], sc[S_Y, i], sc[S_AX, i], sc[S_AY, i]
    drive_energy = sc[S_DRIVE_ENERGY, i]
    for w in range(N_WHEELS):
        w_scr[_OMEGA, w] = wh[W_OMEGA, i, w]
        w_scr[_TEMPERATURE, w] = wh[W_TEMPERATURE, i, w]
        w_scr[_CARCASS, w] = wh[W_CARCASS_TEMPERATURE, i, w]
        w_scr[_WEAR, w], w_scr[_WORK, w] = wh[W_WEAR, i, w], wh[W_FRICTION_WORK, i, w]
        # The pressure's factor in the sliding friction is held over the substeps: the
        # pressure follows the carcass temperature, minutes slow (docs/MODEL.md section 10.1).
        pressure = gauge_pressure_kernel(w_scr[_CARCASS, w], tc.p_cold, tc.t_cold)
        w_scr[_PRESSURE_FACTOR, w] = pressure_factor_kernel(pressure, tc)
    for k in range(n_substeps):
        last = k == n_substeps - 1
        steer = _steering_rate_limit(mode, u1, vx, vy, r, steer, c, dt)
        spin = 0.0
        for w in range(N_WHEELS):
            spin += c.drive_share[w] * w_scr[_OMEGA, w]
        pt = _powertrain(mode, u0, spin, c)

        cos_steer, sin_steer = math.cos(steer), math.sin(steer)
        fz = wheel_loads_kernel(mass, ax, ay, cos_grade, c)
        for w in range(N_WHEELS):
            kin = _wheel_kinematics(w, vx, vy, r, cos_steer, sin_steer, c)
            _keep_kinematics(w_scr, w, kin)
            w_scr[_VCW, w] = re * w_scr[_OMEGA, w]
            w_scr[_LOAD, w] = max(fz[w], 0.0)
        _tyre_forces_stage(law, surface, tc, w_scr)
        _tyre_heat_and_wear_stage(thermal_model, wear_law, t_air, dt, tc, w_scr)

        body = _body_system(vx, vy, r, mass, g_along, c, dt)
        for w in range(N_WHEELS):
            kin = _kept_kinematics(w_scr, w)
            omega, vcw, load = w_scr[_OMEGA, w], w_scr[_VCW, w], w_scr[_LOAD, w]
            forces = TyreForces(w_scr[_FX, w], w_scr[_FY, w], w_scr[_MU_K, w], w_scr[_PSI, w],
                                w_scr[_FZ_SLIDE, w], w_scr[_SLIP_SPEED, w])
            t_roll = rolling_resistance_torque(w_scr[_F_ROLL, w], omega, re)
            torque = wheel_torque_estimate(pt.drive_total, pt.brake_total, w, omega, c) - t_roll
            damping = _tyre_damping(forces, kin.vx, kin.vy, vcw, load, torque, surface, tc, re,
                                    inertia, dt)
            body = _add_tyre(body, kin, forces.fx, forces.fy, damping)
            drive = pt.drive_total * c.drive_share[w]
            brake = pt.brake_total * c.brake_share[w]
            row = _wheel_row(kin, forces.fx, damping.kx, omega, drive, brake, t_roll, re,
                             inertia, dt)
            _store_wheel_row(w_scr, w, row, drive, brake)
            if last:
                ob[O_FX, i, w], ob[O_FY, i, w], ob[O_FZ, i, w] = forces.fx, forces.fy, load
                ob[O_KAPPA, i, w] = slip_ratio_kernel(kin.vx, vcw)
                ob[O_ALPHA, i, w] = slip_angle_kernel(kin.vx, kin.vy)
                ob[O_P_FRICTION, i, w] = w_scr[_P_FRICTION, w]

        inc = _body_solve(mode, u0, pt.available, body, c, dt, w_scr)
        energy = _spin_wheels(w_scr, inc, ob, i, last, dt)
        if energy > c.max_power * dt:
            # Rare (full drive past the power limit): undo the spins, limit, spin again.
            for w in range(N_WHEELS):
                w_scr[_OMEGA, w] = w_scr[_START_OMEGA, w]
            pt, inc = _power_limited(mode, u0, pt, energy / dt, body, c, dt, w_scr)
            energy = _spin_wheels(w_scr, inc, ob, i, last, dt)
        drive_energy += energy

        m = _body_motion(vx, vy, r, yaw, x, y, ax, ay, inc, lag, g_along, dt)
        vx, vy, r, yaw, x, y, ax, ay = m.vx, m.vy, m.r, m.yaw, m.x, m.y, m.ax, m.ay
    sc[S_VX, i], sc[S_VY, i], sc[S_YAW_RATE, i], sc[S_STEER, i] = vx, vy, r, steer
    sc[S_YAW, i], sc[S_X, i], sc[S_Y, i], sc[S_AX, i], sc[S_AY, i] = yaw, x, y, ax, ay
    sc[S_DRIVE_ENERGY, i] = drive_energy
    for w in range(N_WHEELS):
        wh[W_OMEGA, i, w] = w_scr[_OMEGA, w]
        wh[W_TEMPERATURE, i, w] = w_scr[_TEMPERATURE, w]
        wh[W_CARCASS_TEMPERATURE, i, w] = w_scr[_CARCASS, w]
        wh[W_WEAR, i, w], wh[W_FRICTION_WORK, i, w] = w_scr[_WEAR, w], w_scr[_WORK, w]
        # The pressure after the last substep (the tyre's step gives it from its carcass
        # temperature, docs/MODEL.md section 6).
        wh[W_PRESSURE, i, w] = gauge_pressure_kernel(w_scr[_CARCASS, w], tc.p_cold, tc.t_cold)


@kernel_inline
def load_transfer_gain(dt, c):
    """The load-transfer filter's gain for substeps of ``dt`` s (``lag`` of :func:`advance_car`)."""
    return 1.0 - math.exp(-dt / c.load_transfer_time)


#: Rows of the substep's scratch array (``w_scr`` of :func:`advance_car`, (rows, 4)), for
#: callers that step cars one at a time (the environment's step, one scratch per thread).
N_SCRATCH: int = _N_SCRATCH
#: One car's substeps: the environment's step calls it car by car, on one thread or several.
advance_car = _advance_car


@kernel
def step_cars_kernel(scalars, wheels, outputs, mode, u0, u1, mass, t_air, surface, grade,
                     vehicle, tyre, dt, n_substeps):
    """Advance every car of the state buffers (:attr:`VehicleState.buffers`) by ``n_substeps``
    substeps of ``dt`` seconds, in place; ``outputs`` (:attr:`VehicleOutputs.buffer`) receives
    the last substep's forces.

    The constants come as *plain* tuples (of :class:`VehicleConsts` and
    :class:`~tyrewear_gym.physics.TyreConsts`), and the state as its buffers, indexed by row:
    numba unboxes two arrays and plain tuples several times faster than fifteen arrays and
    named tuples, which matters to a single car's step, and it reference-counts every array of
    a tuple of views each time the tuple is passed on, which cost a third of the batched step.
    """
    c, tc = VehicleConsts(*vehicle), TyreConsts(*tyre)
    w_scr = np.empty((_N_SCRATCH, N_WHEELS))
    lag = load_transfer_gain(dt, c)
    for i in range(scalars.shape[1]):
        _advance_car(scalars, wheels, outputs, i, mode, u0[i], u1[i], mass[i], t_air[i],
                     surface[i], grade[i], c, tc, dt, lag, n_substeps, w_scr)


def step_cars(state: VehicleState, outputs: VehicleOutputs, params: VehicleParams,
              u0: np.ndarray, u1: np.ndarray, *, mode: int = TORQUE_MODE,
              mass: np.ndarray | float | None = None, t_air: np.ndarray | float = 295.0,
              surface: np.ndarray | float = 1.0, grade: np.ndarray | float = 0.0,
              duration: float = 0.1,
              n_substeps: int = DEFAULT_SUBSTEPS) -> None:
    """Advance ``state`` by ``duration`` seconds in ``n_substeps`` equal substeps, in place;
    the friction's pressure factor is held over ``duration`` (a control step).

    Args:
        state, outputs: the cars (updated in place) and where the last substep's tyre forces,
            loads, slips and torques go.
        params: the car.
        u0, u1: per-car controls, (n,) or scalars. ``TORQUE_MODE``: drive (> 0) or brake (< 0)
            as a fraction of the maximum, and the front road-wheel angle target, rad.
            ``SLIP_MODE``: a target slip ratio and a target front slip angle, rad.
        mass: per-car mass, kg (default ``params.mass``). t_air: air temperature, K.
        surface: road friction factor under each car. grade: road grade under each car, rise
            over run (+0.08: 8 % uphill).

    The environment calls :func:`step_cars_kernel` directly with its cached tuples; this is the
    convenient entry for studies and tests.
    """
    n = state.n

    def per_car(value: np.ndarray | float) -> np.ndarray:
        # Always a fresh, writable, contiguous array: one compiled signature for every call.
        return np.array(np.broadcast_to(np.asarray(value, dtype=np.float64), (n,)))

    scalars, wheels = state.buffers
    step_cars_kernel(scalars, wheels, outputs.buffer, mode, per_car(u0), per_car(u1),
                     per_car(params.mass if mass is None else mass), per_car(t_air),
                     per_car(surface), per_car(grade), tuple(params.consts()),
                     tuple(params.tyre.consts()),
                     duration / n_substeps, n_substeps)
