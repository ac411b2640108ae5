"""The named stages of a substep (vehicle/dynamics.py), each on its own: what each promises."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tyrewear_gym.vehicle import SLIP_MODE, TORQUE_MODE, VehicleParams
from tyrewear_gym.vehicle import dynamics as dyn

P = VehicleParams()
C = P.consts()
DT = 0.02
speeds = st.floats(-60.0, 60.0)
angles = st.floats(-1.0, 1.0)


def test_the_scratch_rows_are_declared_once_and_distinct():
    rows = dyn.SCRATCH_ROWS
    assert len(set(rows)) == len(rows) == dyn.N_SCRATCH
    constants = [dyn._QW, dyn._D, dyn._INV_D, dyn._GX, dyn._GY, dyn._GR, dyn._FIXED,
                 dyn._DOMEGA, dyn._SIGN, dyn._LOCKED, dyn._VXW, dyn._DRIVE, dyn._BRAKE,
                 dyn._SOLVED, dyn._AX0, dyn._AX1, dyn._AX2, dyn._AY2, dyn._VYW, dyn._VCW,
                 dyn._LOAD, dyn._FX, dyn._FY, dyn._MU_K, dyn._PSI, dyn._FZ_SLIDE, dyn._SLIP_SPEED,
                 dyn._F_ROLL, dyn._P_FRICTION, dyn._OMEGA, dyn._TEMPERATURE, dyn._CARCASS,
                 dyn._WEAR, dyn._WORK, dyn._PRESSURE_FACTOR, dyn._START_OMEGA]
    assert sorted(constants) == list(range(len(rows)))


@settings(max_examples=60, deadline=None)
@given(mode=st.sampled_from([TORQUE_MODE, SLIP_MODE]), u1=angles, vx=speeds, vy=speeds,
       r=st.floats(-2.0, 2.0), steer=st.floats(-P.max_steer, P.max_steer))
def test_steering_moves_at_most_its_rate_and_stays_in_range(mode, u1, vx, vy, r, steer):
    new = dyn._steering_rate_limit(mode, u1, vx, vy, r, steer, C, DT)
    assert abs(new - steer) <= C.max_steer_rate * DT * (1 + 1e-12)
    assert abs(new) <= C.max_steer * (1 + 1e-12)


def test_steering_reaches_a_near_target_and_slip_mode_adds_the_axles_angle():
    assert dyn._steering_rate_limit(TORQUE_MODE, 0.01, 20.0, 0.0, 0.0, 0.0, C, DT) == 0.01
    # Slip mode: the target is u1 plus the front axle's velocity angle (here 0.05 rad).
    vy = 20.0 * math.tan(0.05)
    got = dyn._steering_rate_limit(SLIP_MODE, 0.0, 20.0, vy, 0.0, 0.05, C, DT)
    assert got == pytest.approx(0.05, abs=1e-12)


@settings(max_examples=60, deadline=None)
@given(u0=st.floats(-1.0, 1.0), spin=st.floats(-300.0, 300.0))
def test_the_powertrain_is_torque_then_power_limited(u0, spin):
    pt = dyn._powertrain(TORQUE_MODE, u0, spin, C)
    assert pt.available <= C.max_drive_torque
    if abs(spin) > 1.0:
        assert pt.available * abs(spin) <= C.max_power * (1 + 1e-12)
    assert pt.drive_total == max(u0, 0.0) * pt.available
    assert pt.brake_total == max(-u0, 0.0) * C.max_brake_torque
    slip = dyn._powertrain(SLIP_MODE, u0, spin, C)
    assert (slip.drive_total, slip.brake_total) == (0.0, 0.0)
    assert slip.available == pt.available


@settings(max_examples=60, deadline=None)
@given(w=st.integers(0, 3), vx=speeds, vy=speeds, r=st.floats(-2.0, 2.0), steer=angles)
def test_a_wheels_frame_is_orthonormal_and_gives_its_contact_velocity(w, vx, vy, r, steer):
    kin = dyn._wheel_kinematics(w, vx, vy, r, math.cos(steer), math.sin(steer), C)
    assert kin.cos_angle ** 2 + kin.sin_angle ** 2 == pytest.approx(1.0)
    fwd, left = (kin.ax0, kin.ax1), (kin.ay0, kin.ay1)
    assert np.dot(fwd, left) == pytest.approx(0.0, abs=1e-12)
    # The rows map (vx, vy, r) to the contact point's velocity in the wheel frame.
    assert kin.ax0 * vx + kin.ax1 * vy + kin.ax2 * r == pytest.approx(kin.vx, abs=1e-9)
    assert kin.ay0 * vx + kin.ay1 * vy + kin.ay2 * r == pytest.approx(kin.vy, abs=1e-9)
    if w >= 2:  # rear wheels do not steer
        kin0 = dyn._wheel_kinematics(w, vx, vy, r, 1.0, 0.0, C)
        assert kin == kin0
    # What the scratch array keeps of it gives it back, bit for bit.
    w_scr = np.full((dyn.N_SCRATCH, 4), np.nan)
    dyn._keep_kinematics(w_scr, w, kin)
    assert dyn._kept_kinematics(w_scr, w) == kin


@settings(max_examples=60, deadline=None)
@given(kx=st.floats(0.0, 1e6), ky=st.floats(0.0, 1e6), w=st.integers(0, 3), steer=angles,
       fx=st.floats(-5e3, 5e3), fy=st.floats(-5e3, 5e3))
def test_a_tyre_adds_a_symmetric_positive_semidefinite_block(kx, ky, w, steer, fx, fy):
    zero = dyn.BodySystem(*([0.0] * 9))
    kin = dyn._wheel_kinematics(w, 10.0, 0.0, 0.0, math.cos(steer), math.sin(steer), C)
    s = dyn._add_tyre(zero, kin, fx, fy, dyn.TyreDamping(kx, ky))
    k = np.array([[s.k00, s.k01, s.k02], [s.k01, s.k11, s.k12], [s.k02, s.k12, s.k22]])
    assert np.linalg.eigvalsh(k).min() >= -1e-9 * max(kx, ky, 1.0)
    # The forces enter along the wheel's own directions.
    assert s.q0 == pytest.approx(kin.ax0 * fx + kin.ay0 * fy)
    assert s.q2 == pytest.approx(kin.ax2 * fx + kin.ay2 * fy)
    assert dyn._add_tyre(zero, kin, 0.0, 0.0, dyn.TyreDamping(0.0, 0.0)) == zero


KIN = dyn._wheel_kinematics(0, 10.0, 0.0, 0.0, 1.0, 0.0, C)
RE, J = C.rolling_radius, C.wheel_inertia


def test_a_braked_wheel_at_rest_is_held_while_the_brake_can_hold_it():
    held = dyn._wheel_row(KIN, 100.0, 0.0, 0.0, 0.0, 1000.0, 0.0, RE, J, DT)
    assert (held.fixed, held.sign) == (1.0, 0.0)
    # A tyre force whose torque beats the brake turns it, the brake against that torque.
    turned = dyn._wheel_row(KIN, 1e5, 0.0, 0.0, 0.0, 1000.0, 0.0, RE, J, DT)
    assert (turned.fixed, turned.sign) == (0.0, -1.0)
    spinning = dyn._wheel_row(KIN, 0.0, 0.0, -3.0, 0.0, 1000.0, 0.0, RE, J, DT)
    assert (spinning.fixed, spinning.sign) == (0.0, -1.0)
    free = dyn._wheel_row(KIN, 100.0, 0.0, 0.0, 0.0, 0.0, 0.0, RE, J, DT)
    assert (free.fixed, free.sign) == (0.0, 0.0)


@settings(max_examples=60, deadline=None)
@given(fx=st.floats(-5e3, 5e3), kx=st.floats(0.0, 1e6), omega=st.floats(-100.0, 100.0),
       drive=st.floats(0.0, 3e3), brake=st.floats(0.0, 3e3), t_roll=st.floats(-20.0, 20.0))
def test_a_wheels_row_is_its_implicit_spin_equation(fx, kx, omega, drive, brake, t_roll):
    row = dyn._wheel_row(KIN, fx, kx, omega, drive, brake, t_roll, RE, J, DT)
    assert row.d == J / DT + kx * RE * RE and row.inv_d == 1.0 / row.d
    assert row.qw == drive - RE * fx - brake * row.sign - t_roll
    assert (row.gx, row.gy, row.gr) == (-kx * RE * KIN.ax0, -kx * RE * KIN.ax1,
                                        -kx * RE * KIN.ax2)


def test_the_body_moves_by_its_increments_and_lags_its_accelerations():
    inc = dyn.BodyIncrement(0.2, 0.0, 0.0)
    m = dyn._body_motion(10.0, 0.0, 0.0, 0.0, 1.0, 2.0, 0.0, 0.0, inc, 1.0, 0.0, DT)
    assert (m.vx, m.vy, m.r, m.yaw) == (10.2, 0.0, 0.0, 0.0)
    assert (m.x, m.y) == (1.0 + 10.2 * DT, 2.0)
    assert m.ax == pytest.approx(0.2 / DT) and m.ay == 0.0  # lag 1: no filtering
    still = dyn._body_motion(10.0, 0.0, 0.0, 0.0, 1.0, 2.0, 3.0, 0.0,
                             dyn.BodyIncrement(0.0, 0.0, 0.0), 0.0, 0.0, DT)
    assert still.ax == 3.0  # lag 0: the felt acceleration holds
