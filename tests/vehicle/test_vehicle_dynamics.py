"""The four-wheel car (tyrewear_gym.vehicle.step_cars) against what a vehicle engineer expects.

Defaults throughout: the vehicle's default substeps (``DEFAULT_SUBSTEPS``) in a control period
of ``DT`` (0.1 s), ``step_cars``' own defaults. Measured figures are printed (run with ``-s`` to
see them).
"""

from __future__ import annotations

import inspect
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st_

from tyrewear_gym.physics import (
    FrictionLaw,
    G,
    ThermalModel,
    WearLaw,
    brush_forces,
    gauge_pressure,
    savkoor_mu,
)
from tyrewear_gym.physics.tyre import tyre_step_kernel
from tyrewear_gym.vehicle import (
    DEFAULT_SUBSTEPS,
    SLIP_MODE,
    TORQUE_MODE,
    Drivetrain,
    VehicleOutputs,
    VehicleParams,
    dynamics,
    initial_state,
    step_cars,
)
from tyrewear_gym.vehicle.params import PEAK_SLIP_REFERENCE_SPEED

P = VehicleParams()
DT = 0.1
V100 = 100 / 3.6
FL, FR, RL, RR = range(4)


def test_the_defaults_named_above_are_step_cars_own():
    defaults = {k: v.default for k, v in inspect.signature(step_cars).parameters.items()}
    assert defaults["duration"] == DT and defaults["n_substeps"] == DEFAULT_SUBSTEPS


def drag_area(p: VehicleParams = P) -> float:
    return 0.5 * p.air_density * p.drag_coefficient * p.frontal_area


def rr_coeff(v, p: VehicleParams = P):
    return p.tyre.rr_coeff * (1 + np.abs(v) / p.tyre.rr_speed_ref)


def simulate(p, u0, u1, seconds, *, speed=0.0, n=1, mode=TORQUE_MODE, surface=1.0,
             until=None):
    """Run ``n`` cars; ``u0``/``u1`` constants, arrays or callables of the state. Returns the
    final state and outputs and per-step copies of both."""
    st = initial_state(n, p, speed=speed)
    out = VehicleOutputs.empty(n)
    states, outs = [], []
    for _ in range(int(round(seconds / DT))):
        a0 = u0(st) if callable(u0) else u0
        a1 = u1(st) if callable(u1) else u1
        step_cars(st, out, p, a0, a1, mode=mode, surface=surface)
        states.append(st.copy())
        outs.append(VehicleOutputs(*out.buffer.copy()))
        if until is not None and until(st):
            break
    return st, out, states, outs


def series(states, name, car=0):
    return np.array([getattr(s, name)[car] for s in states])


# --- longitudinal performance -----------------------------------------------------------------


def test_zero_to_hundred():
    _, _, states, _ = simulate(P, 1.0, 0.0, 20.0)
    vx = series(states, "vx")
    t = DT * np.arange(1, len(vx) + 1)
    i = int(np.argmax(vx >= V100))
    assert i > 0, f"never reached 100 km/h: top {vx.max() * 3.6:.1f} km/h in 20 s"
    t100 = t[i - 1] + (V100 - vx[i - 1]) / (vx[i] - vx[i - 1]) * DT
    print(f"\n0-100 km/h: {t100:.2f} s")
    assert 7.0 <= t100 <= 14.0
    assert np.all(np.diff(vx) > 0)  # accelerates throughout


def _brake_from_100(p):
    st, out, states, outs = simulate(p, -1.0, 0.0, 10.0, speed=V100)
    vx = series(states, "vx")
    return st, out, states, outs, vx


def peak_mu(tyre, speed=PEAK_SLIP_REFERENCE_SPEED):
    """Peak longitudinal friction of the brush model (|Fx|/Fz max over slip), cold tyre."""
    kappa = -np.linspace(1e-3, 0.6, 3000)
    pressure = gauge_pressure(tyre.t_cold, tyre)
    mu_k = savkoor_mu(pressure, speed * np.abs(kappa), tyre)
    fx = brush_forces(kappa / np.abs(1 + kappa), 0.0, tyre.fz0, tyre.mu0, mu_k, tyre).fx
    return float(np.abs(fx).max() / tyre.fz0)


def locked_stopping_distance(p: VehicleParams, v0: float) -> float:
    """Savkoor's sliding friction at slip speed = vehicle speed, cold pressure, plus drag and
    rolling resistance: d = int v dv / a(v)."""
    v = np.linspace(0.0, v0, 20001)
    pressure = gauge_pressure(p.tyre.t_cold, p.tyre)
    decel = (G * savkoor_mu(pressure, v, p.tyre) + drag_area(p) * v ** 2 / p.mass
             + rr_coeff(v, p) * G)
    return float(np.trapezoid(v / decel, v))


def test_abs_braking_distance():
    st, _, states, outs, vx = _brake_from_100(P)
    distance = st.x[0]
    predicted = V100 ** 2 / (2 * peak_mu(P.tyre) * G)
    print(f"\nABS 100-0: {distance:.1f} m (peak-friction prediction {predicted:.1f} m, "
          f"{100 * (distance / predicted - 1):+.1f} %)")
    assert 30.0 <= distance <= 50.0
    assert distance == pytest.approx(predicted, rel=0.15)
    # While ABS works, the wheels run near the target slip rather than locking.
    moving = vx > 5.0
    kappa = np.array([o.kappa[0] for o in outs])[moving]
    assert np.all(kappa[2:] > -0.2) and np.all(kappa[2:] < -0.05)
    assert st.vx[0] == 0.0


def test_locked_wheel_braking_matches_savkoor():
    locked = P.replace(abs_enabled=False)
    st, _, states, outs, vx = _brake_from_100(locked)
    d_locked = st.x[0]
    predicted = locked_stopping_distance(locked, V100)
    d_abs = _brake_from_100(P)[0].x[0]
    print(f"\nlocked 100-0: {d_locked:.1f} m (Savkoor prediction {predicted:.1f} m, "
          f"{100 * (d_locked / predicted - 1):+.1f} %); ABS {d_abs:.1f} m")
    assert d_locked > d_abs * 1.2
    assert d_locked == pytest.approx(predicted, rel=0.10)
    # The wheels lock within a step or two and stay locked.
    omega = np.array([s.omega[0] for s in states])
    assert np.all(omega[2:] == 0.0)


def test_locked_stop_ends_at_exact_zero_without_chatter():
    locked = P.replace(abs_enabled=False)
    st, _, states, _, vx = _brake_from_100(locked)
    assert np.all(vx >= 0.0), "vx went negative: the car reversed under braking"
    assert np.all(np.diff(vx) <= 0.0), "speed rose while braking: chatter"
    stop = int(np.argmax(vx == 0.0))
    assert vx[stop] == 0.0, "never reached exactly zero"
    assert np.all(vx[stop:] == 0.0)
    x_stop = states[stop].x[0]
    assert all(s.x[0] == x_stop for s in states[stop:])
    assert st.vy[0] == 0.0 and st.yaw_rate[0] == 0.0 and np.all(st.omega == 0.0)
    # From practically stopped (< 1 mm/s) to below 1 um/s within half a second; the last
    # stretch to exact zero is the implicit step's geometric decay running into underflow.
    near = int(np.argmax(vx < 1e-3))
    assert (int(np.argmax(vx < 1e-6)) - near) * DT <= 0.5


def test_coasting_matches_drag_and_rolling_resistance():
    seconds = 3.0
    _, _, states, _ = simulate(P, 0.0, 0.0, seconds, speed=V100)
    dv_sim = V100 - states[-1].vx[0]
    v, h = V100, 1e-3
    for _ in range(int(seconds / h)):
        v -= (drag_area() * v * v / P.mass + rr_coeff(v) * G) * h
    dv_pred = V100 - v
    print(f"\ncoasting from 100 km/h, {seconds:g} s: loses {dv_sim:.3f} m/s, predicted "
          f"{dv_pred:.3f} m/s ({100 * (dv_sim / dv_pred - 1):+.1f} %)")
    assert dv_sim == pytest.approx(dv_pred, rel=0.10)


# --- lateral ------------------------------------------------------------------------------------


def test_maximum_lateral_acceleration():
    """Cars at constant speeds try to follow a 60 m radius (speed held by throttle, yaw rate
    by steering); the highest steady v r is the car's lateral limit."""
    radius = 60.0
    speeds = np.arange(12.0, 34.0, 1.0)
    n = len(speeds)

    def steer(st):
        gain = 0.3 * 15.0 / np.maximum(st.vx, 5.0)
        return P.wheelbase / radius + gain * (speeds / radius - st.yaw_rate)

    def throttle(st):
        return np.clip(0.5 * (speeds - st.vx) + 0.15, -1.0, 1.0)

    # The tyres' limit under a throttle held open: traction control would cut the drive of a
    # front wheel past its peak and move the limit with it.
    car = P.replace(traction_control=False)
    _, _, states, _ = simulate(car, throttle, steer, 20.0, speed=speeds, n=n)
    ay = np.array([s.vx * s.yaw_rate for s in states[-30:]])  # the last 3 s
    mean, spread = ay.mean(axis=0), ay.std(axis=0)
    stable = spread < 0.02 * G
    assert stable.sum() >= 5
    best = int(np.argmax(np.where(stable, mean, -np.inf)))
    ay_max = mean[best] / G
    print(f"\nmax steady lateral acceleration: {ay_max:.3f} g at {speeds[best]:.0f} m/s target")
    assert 0.8 <= ay_max <= 1.2
    # A genuine limit: faster cars cannot turn harder.
    assert best < n - 3 and np.all(mean[best + 1:] < mean[best] + 0.02 * G)


def _mirror_wheels(a):
    return a[..., [FR, FL, RR, RL]]


def test_left_right_symmetry():
    kw = dict(speed=20.0)
    _, _, left, lo = simulate(P, 0.3, 0.08, 4.0, **kw)
    _, _, right, ro = simulate(P, 0.3, -0.08, 4.0, **kw)
    for sl, sr, ol, orr in zip(left, right, lo, ro):
        np.testing.assert_allclose(sl.x, sr.x, rtol=1e-9)
        np.testing.assert_allclose(sl.vx, sr.vx, rtol=1e-9)
        for name in ("y", "yaw", "vy", "yaw_rate", "steer"):
            np.testing.assert_allclose(getattr(sl, name), -getattr(sr, name), rtol=1e-7,
                                       atol=1e-9, err_msg=name)
        np.testing.assert_allclose(ol.fy, -_mirror_wheels(orr.fy), rtol=1e-7, atol=1e-6)
        np.testing.assert_allclose(ol.fx, _mirror_wheels(orr.fx), rtol=1e-7, atol=1e-6)
        np.testing.assert_allclose(ol.fz, _mirror_wheels(orr.fz), rtol=1e-7, atol=1e-6)
    assert left[-1].y[0] > 1.0 and left[-1].yaw[0] > 0.1  # it did turn left


# --- batches --------------------------------------------------------------------------------------


def test_batch_cars_are_independent_and_bit_identical():
    rng = np.random.default_rng(3)
    n, steps = 6, 40
    u0 = rng.uniform(-1, 1, (steps, n))
    u1 = rng.uniform(-0.6, 0.6, (steps, n))
    speed = np.array([0.0, 5.0, 15.0, 25.0, 35.0, -3.0])
    mass = np.linspace(1400, 1900, n)
    surface = np.linspace(0.4, 1.0, n)
    t_air = np.linspace(260, 310, n)
    batch = initial_state(n, P, speed=speed)
    bout = VehicleOutputs.empty(n)
    singles = [initial_state(1, P, speed=speed[i]) for i in range(n)]
    souts = [VehicleOutputs.empty(1) for _ in range(n)]
    for k in range(steps):
        step_cars(batch, bout, P, u0[k], u1[k], mass=mass, surface=surface, t_air=t_air)
        for i in range(n):
            step_cars(singles[i], souts[i], P, u0[k, i], u1[k, i], mass=mass[i],
                      surface=surface[i], t_air=t_air[i])
    for i in range(n):
        bs, bw = batch.buffers
        ss, sw = singles[i].buffers
        assert np.array_equal(bs[:, i], ss[:, 0]), i
        assert np.array_equal(bw[:, i], sw[:, 0]), i
        assert np.array_equal(bout.buffer[:, i], souts[i].buffer[:, 0]), i


# --- loads ----------------------------------------------------------------------------------------


def test_load_transfer_braking_and_cornering():
    static = P.static_wheel_loads
    # Braking: load to the front.
    _, out, _, _ = simulate(P, -0.5, 0.0, 1.0, speed=25.0)
    fz = out.fz[0]
    assert fz[FL] > static[FL] * 1.05 and fz[RL] < static[RL] * 0.95
    assert fz.sum() == pytest.approx(P.weight, rel=1e-9)
    # Acceleration: load to the rear.
    _, out, _, _ = simulate(P, 1.0, 0.0, 1.0, speed=5.0)
    assert out.fz[0, RL] > out.fz[0, FL]
    # A left turn (positive steer): load to the right wheels.
    _, out, states, _ = simulate(P, 0.2, 0.05, 5.0, speed=18.0)
    fz = out.fz[0]
    assert states[-1].yaw_rate[0] > 0
    assert fz[FR] > fz[FL] * 1.2 and fz[RR] > fz[RL] * 1.2
    assert fz.sum() == pytest.approx(P.weight, rel=1e-9)


def test_loads_sum_to_weight_at_steady_state():
    _, out, _, _ = simulate(P, 0.05, 0.0, 3.0, speed=15.0, n=2)
    np.testing.assert_allclose(out.fz.sum(axis=1), P.weight, rtol=1e-9)
    mass = 1800.0
    st = initial_state(1, P, speed=10.0)
    out = VehicleOutputs.empty(1)
    for _ in range(30):
        step_cars(st, out, P, 0.05, 0.0, mass=mass)
    assert out.fz[0].sum() == pytest.approx(mass * G, rel=1e-9)


# --- drivetrains and slip controllers ------------------------------------------------------------


@pytest.mark.parametrize("drivetrain, driven", [(Drivetrain.FWD, [1, 1, 0, 0]),
                                                (Drivetrain.RWD, [0, 0, 1, 1]),
                                                (Drivetrain.AWD, [1, 1, 1, 1])])
def test_drivetrain_drives_the_intended_wheels(drivetrain, driven):
    p = P.replace(drivetrain=drivetrain)
    _, out, states, _ = simulate(p, 0.5, 0.0, 1.0, speed=10.0)
    driven = np.array(driven, dtype=bool)
    torque = out.drive_torque[0]
    assert np.all(torque[driven] > 100.0)
    assert np.all(torque[~driven] == 0.0)
    np.testing.assert_allclose(torque[driven], torque[driven][0])
    assert np.all(out.kappa[0, driven] > 0.005)
    assert np.all(np.abs(out.kappa[0, ~driven]) < 0.002)
    assert states[-1].vx[0] > 10.0


@pytest.mark.parametrize("drivetrain", list(Drivetrain))
def test_traction_control_limits_wheelspin(drivetrain):
    """Full throttle at low speed on a slippery road (surface 0.4): without TC the driven
    wheels spin up, with it they stay near the target slip."""
    kw = dict(speed=5.0, surface=0.4)
    p = P.replace(drivetrain=drivetrain, traction_control=False)
    driven = p.drive_shares > 0
    _, out_free, _, _ = simulate(p, 1.0, 0.0, 3.0, **kw)
    tc = p.replace(traction_control=True)
    # 1.2 s: past that the car reaches its power limit and the wheels stop spinning anyway.
    _, out_tc, _, outs = simulate(tc, 1.0, 0.0, 1.2, **kw)
    target = tc.tc_target_slip
    spinning = driven & (out_free.kappa[0] > 1.0)
    assert spinning.any(), out_free.kappa
    for o in outs[3:]:
        assert np.all(o.kappa[0, driven] <= target * 1.1), o.kappa
        np.testing.assert_allclose(o.kappa[0, spinning], target, rtol=0.1)


def test_slip_mode_realises_drive_slip():
    # 5 % slip from 20 m/s asks about 110-160 kW at the wheels: a car with the power for it
    # (the default's 90 kW holds it lower; test_slip_mode_keeps_the_power_limit).
    target = 0.05
    _, out, _, outs = simulate(P.replace(max_power=200e3), target, 0.0, 3.0, speed=20.0,
                               mode=SLIP_MODE)
    for o in outs[10:]:
        np.testing.assert_allclose(o.kappa[0, :2], target, rtol=0.05)
        assert np.all(np.abs(o.kappa[0, 2:]) < 0.005)  # undriven rear rolls freely


@pytest.mark.parametrize("target", [-0.03, -0.08])
def test_slip_mode_realises_braking_slip_at_speed(target):
    # Within 0.005 above 20 m/s.
    _, _, states, outs = simulate(P, target, 0.0, 2.0, speed=30.0, mode=SLIP_MODE)
    for s, o in zip(states[3:], outs[3:]):
        if s.vx[0] > 20.0:
            np.testing.assert_allclose(o.kappa[0], target, rtol=0, atol=0.005)


def test_slip_mode_realises_braking_slip_at_low_speed():
    target = -0.05
    _, _, states, outs = simulate(P, target, 0.0, 1.0, speed=8.0, mode=SLIP_MODE)
    for s, o in zip(states[3:], outs[3:]):
        if s.vx[0] > 3.0:
            assert np.all(o.brake_torque[0] < 0.9 * P.max_brake_torque * P.brake_shares)
            np.testing.assert_allclose(o.kappa[0], target, rtol=0.10)


def test_slip_mode_realises_front_slip_angle():
    target = 0.03
    _, _, states, outs = simulate(P, 0.02, target, 3.0, speed=20.0, mode=SLIP_MODE)
    for o in outs[15:]:
        np.testing.assert_allclose(o.alpha[0, :2], target, rtol=0.05)
    assert states[-1].yaw_rate[0] > 0.1  # a positive slip angle turns left


# --- rest -----------------------------------------------------------------------------------------


def test_no_creep_at_rest():
    st, out, states, _ = simulate(P, 0.0, 0.0, 10.0, n=2)
    scalars, wheels = st.buffers
    np.testing.assert_array_equal(scalars, 0.0)
    np.testing.assert_array_equal(st.omega, 0.0)
    np.testing.assert_array_equal(out.fx, 0.0)
    np.testing.assert_array_equal(out.fy, 0.0)
    assert np.all(st.temperature == P.tyre.t_cold)  # 295 K air: nothing heats


def test_braked_car_at_rest_stays_exactly_at_rest():
    st, _, _, _ = simulate(P, -1.0, 0.0, 10.0)
    for name in ("x", "y", "yaw", "vx", "vy", "yaw_rate"):
        assert getattr(st, name)[0] == 0.0, name
    assert np.all(st.omega == 0.0)


def test_abs_stop_ends_at_exact_zero():
    st, _, states, _, vx = _brake_from_100(P)
    assert np.all(vx >= 0.0) and np.all(np.diff(vx) <= 0.0)
    assert st.vx[0] == 0.0 and np.all(st.omega == 0.0)


# --- robustness -----------------------------------------------------------------------------------

_ACTION = st_.one_of(st_.sampled_from([-1.0, -0.5, 0.0, 0.5, 1.0]),
                     st_.floats(-1.0, 1.0, allow_nan=False))
_STEER = st_.one_of(st_.sampled_from([-0.6, 0.0, 0.6, -1.0, 1.0]),
                    st_.floats(-0.7, 0.7, allow_nan=False))


@settings(max_examples=25, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(
    speeds=st_.lists(st_.sampled_from([-8.0, -0.5, 0.0, 0.05, 3.0, 20.0, 45.0]),
                     min_size=3, max_size=3),
    actions=st_.lists(st_.tuples(_ACTION, _STEER), min_size=5, max_size=25),
    mode=st_.sampled_from([TORQUE_MODE, SLIP_MODE]),
    surface=st_.floats(0.2, 1.0),
    abs_on=st_.booleans(),
    drivetrain=st_.sampled_from(list(Drivetrain)),
)
def test_forces_within_friction_limit_and_states_finite(speeds, actions, mode, surface, abs_on,
                                                         drivetrain):
    p = P.replace(abs_enabled=abs_on, drivetrain=drivetrain, traction_control=not abs_on)
    n = len(speeds)
    st = initial_state(n, p, speed=speeds)
    out = VehicleOutputs.empty(n)
    mu_s = p.tyre.mu0 * surface
    tyre = p.tyre
    for k, (a0, a1) in enumerate(actions):
        # Car 0 takes the action, car 1 its mirror, car 2 a slip-scaled one.
        u0 = np.array([a0, -a0, 0.2 * a0]) if mode == SLIP_MODE else np.array([a0, -a0, a0])
        u1 = np.array([a1, -a1, 0.25 * a1])
        step_cars(st, out, p, u0, u1, mode=mode, surface=surface)
        scalars, wheels = st.buffers
        assert np.isfinite(scalars).all() and np.isfinite(wheels).all(), k
        assert np.isfinite(out.buffer).all(), k
        force = np.hypot(out.fx, out.fy)
        # MODEL.md: mu_s = mu0 is pressure independent, but sliding mu_k = (P_ref/P)^k mu0 at
        # zero slip speed exceeds it when P < P_ref (a cold tyre: +0.17 %). So the bound on a
        # sliding tyre is mu_s max(1, (P_ref/P)^k); 1e-4 covers the in-step pressure change.
        factor = np.maximum(1.0, (tyre.p_ref / st.pressure) ** tyre.k)
        limit = mu_s * factor * out.fz * (1 + 1e-4) + 1e-6
        assert np.all(force <= limit), (k, force / out.fz, mu_s * factor)
        assert np.all(out.fz >= 0.0)
        assert np.all(st.temperature > 200.0) and np.all(st.temperature < 600.0)


@pytest.mark.parametrize("speed", [-10.0, -0.01, 0.0, 1e-6, 60.0])
@pytest.mark.parametrize("u0, u1", [(1.0, 0.6), (-1.0, -0.6), (1.0, 0.0), (-1.0, 0.0),
                                    (0.0, 0.6)])
def test_extreme_inputs_stay_finite(speed, u0, u1):
    for p in (P, P.replace(abs_enabled=False), P.replace(drivetrain=Drivetrain.AWD,
                                                        traction_control=True)):
        st, out, _, _ = simulate(p, u0, u1, 2.0, speed=speed)
        scalars, wheels = st.buffers
        assert np.isfinite(scalars).all() and np.isfinite(wheels).all()
        assert np.isfinite(out.buffer).all()
        factor = np.maximum(1.0, (p.tyre.p_ref / st.pressure) ** p.tyre.k)
        assert np.all(np.hypot(out.fx, out.fy) <= p.tyre.mu0 * factor * out.fz * (1 + 1e-4)
                      + 1e-6)
        assert abs(st.steer[0]) <= p.max_steer + 1e-12
        assert abs(st.vx[0]) < 80.0 and math.isfinite(st.x[0])


def _control_steps(p: VehicleParams, seconds: float, split: bool):
    """A braking turn from 100 km/h, one control step (``DEFAULT_SUBSTEPS`` substeps) at a
    time, or with each substep a step of its own (``split``)."""
    st = initial_state(1, p, speed=V100)
    out = VehicleOutputs.empty(1)
    for _ in range(int(round(seconds / DT))):
        if split:
            for _ in range(DEFAULT_SUBSTEPS):
                step_cars(st, out, p, -0.3, 0.04, duration=DT / DEFAULT_SUBSTEPS, n_substeps=1)
        else:
            step_cars(st, out, p, -0.3, 0.04)
    return st


def test_a_control_step_holds_only_the_friction_pressure_factor():
    """A control step's substeps are its substeps stepped one by one, but for the friction's
    pressure factor, held over the control step (docs/MODEL.md section 10.1): bit for bit under
    Coulomb's law, which has no such factor, and within parts per million under Savkoor's."""
    coulomb = P.replace(tyre=P.tyre.replace(friction_law=FrictionLaw.COULOMB))
    held, split = _control_steps(coulomb, 3.0, False), _control_steps(coulomb, 3.0, True)
    for name in ("vx", "vy", "x", "y", "omega", "temperature", "wear"):
        np.testing.assert_array_equal(getattr(held, name), getattr(split, name), err_msg=name)
    held, split = _control_steps(P, 3.0, False), _control_steps(P, 3.0, True)
    assert not np.array_equal(held.wear, split.wear)  # Savkoor's factor is held
    np.testing.assert_allclose(held.wear, split.wear, rtol=1e-5)
    np.testing.assert_allclose(held.temperature - P.tyre.t_cold,
                               split.temperature - P.tyre.t_cold, rtol=1e-5)
    np.testing.assert_allclose(held.x, split.x, rtol=1e-6)


@pytest.mark.parametrize("friction_law", list(FrictionLaw))
@pytest.mark.parametrize("thermal_model", list(ThermalModel))
@pytest.mark.parametrize("wear_law", list(WearLaw))
def test_a_substep_runs_each_tyre_through_the_tyres_own_step(friction_law, thermal_model,
                                                              wear_law):
    """The substep runs the four tyres' forces, then their heat and wear, as loops of their own
    with the tyre model's choices taken outside them: one substep leaves each tyre, and gives
    its forces, as the tyre's own step would, bit for bit, under every choice of the three."""
    tyre = P.tyre.replace(friction_law=friction_law, thermal_model=thermal_model,
                          wear_law=wear_law)
    p = P.replace(tyre=tyre)
    vx, vy, r, dt, t_air, surface = 20.0, 0.8, 0.15, 0.02, 290.0, 0.9
    st = initial_state(1, p, speed=vx, tyre_temperature=np.array([[300.0, 310.0, 320.0, 330.0]]))
    st.vy[:], st.yaw_rate[:] = vy, r
    # Braking, driving, locked and spinning wheels: slips of either sign, and full sliding.
    st.omega[0] = vx / p.rolling_radius * np.array([0.9, 1.02, 0.0, 1.1])
    if thermal_model == ThermalModel.TWO_NODE:
        st.carcass_temperature[0] = [305.0, 300.0, 315.0, 335.0]
    st.wear[0], st.friction_work[0] = [1e-7, 2e-7, 0.0, 3e-7], [10.0, 20.0, 0.0, 30.0]
    before = st.copy()
    out = VehicleOutputs.empty(1)
    step_cars(st, out, p, 0.0, 0.0, t_air=t_air, surface=surface, duration=dt, n_substeps=1)

    c, tc = p.consts(), tyre.consts()
    loads = dynamics.wheel_loads_kernel(p.mass, 0.0, 0.0, 1.0, c)  # level road, no transfer
    for w in range(4):
        kin = dynamics._wheel_kinematics(w, vx, vy, r, 1.0, 0.0, c)  # no steering
        want = tyre_step_kernel(
            before.temperature[0, w], before.carcass_temperature[0, w], before.wear[0, w],
            before.friction_work[0, w], kin.vx, kin.vy, p.rolling_radius * before.omega[0, w],
            max(loads[w], 0.0), t_air, surface, dt, tc)
        got = (st.temperature[0, w], st.carcass_temperature[0, w], st.pressure[0, w],
               st.wear[0, w], st.friction_work[0, w], out.fx[0, w], out.fy[0, w],
               out.p_friction[0, w])
        assert got == (want.temperature, want.carcass_temperature, want.pressure,
                       want.wear_volume, want.friction_work, want.fx, want.fy,
                       want.p_friction), f"wheel {w}"
    assert out.fx[0, 0] < 0.0 < out.fx[0, 1] and out.fx[0, 2] < 0.0  # braking, driving, locked
