"""Slip quantities (MODEL.md section 1; ISO 8855 / Pacejka signs)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tyrewear_gym.physics import kinematics_from_slip, theoretical_slip, wheel_slip
from tyrewear_gym.physics.constants import V_EPS

speeds = st.floats(1.0, 100.0)
kappas = st.floats(-0.9, 2.0)
alphas = st.floats(-1.4, 1.4)
velocities = st.floats(-100.0, 100.0)


def test_theoretical_slip_known_values():
    sx, sy = theoretical_slip(0.1, math.radians(5.0))
    assert sx == pytest.approx(0.1 / 1.1)
    assert sy == pytest.approx(math.tan(math.radians(5.0)) / 1.1)
    assert theoretical_slip(0.0, 0.0) == (0.0, 0.0)


@settings(max_examples=100, deadline=None)
@given(vx=speeds, kappa=kappas, alpha=alphas)
def test_velocity_and_slip_forms_agree(vx, kappa, alpha):
    """kinematics_from_slip, wheel_slip and theoretical_slip describe the same wheel."""
    vy, vc = kinematics_from_slip(vx, kappa, alpha)
    s = wheel_slip(vx, vy, vc)
    sx, sy = theoretical_slip(kappa, alpha)
    assert s["kappa"] == pytest.approx(kappa, abs=1e-9)
    assert s["alpha"] == pytest.approx(alpha, abs=1e-9)
    if abs(vc) >= V_EPS:  # below v_eps the velocity form regularises, as it must
        assert s["sigma_x"] == pytest.approx(sx, rel=1e-9, abs=1e-12)
        assert s["sigma_y"] == pytest.approx(sy, rel=1e-9, abs=1e-12)
    # Slip speed from velocities equals its slip form |vx| hypot(kappa, tan alpha).
    assert s["slip_speed"] == pytest.approx(vx * math.hypot(kappa, math.tan(alpha)), rel=1e-9,
                                            abs=1e-12)


@settings(max_examples=100, deadline=None)
@given(vx=velocities, vy=velocities, vc=velocities)
def test_wheel_slip_finite_everywhere(vx, vy, vc):
    s = wheel_slip(vx, vy, vc)
    assert all(np.isfinite(v) for v in s.values())
    assert s["slip_speed"] == pytest.approx(math.hypot(vx - vc, vy))
    # Forces follow sigma: it never points against the slip velocity (vc - vx, -vy)
    # (zero allowed: a subnormal velocity over max(|vc|, v_eps) may round to zero).
    assert s["sigma_x"] * (vc - vx) >= 0 and s["sigma_y"] * -vy >= 0
    assert (s["sigma_x"] == 0) == (vc - vx == 0) or abs(vc - vx) < 1e-300


def test_sign_conventions():
    # Driving: vc > vx gives kappa > 0; moving to the right (vy < 0) gives alpha > 0.
    s = wheel_slip(20.0, -1.0, 21.0)
    assert s["kappa"] > 0 and s["alpha"] > 0 and s["sigma_x"] > 0 and s["sigma_y"] > 0


def test_locked_wheel():
    s = wheel_slip(20.0, 0.0, 0.0)
    assert s["kappa"] == -1.0
    assert s["slip_speed"] == 20.0  # from velocities, not from a clipped vc
    assert np.isfinite(s["sigma_x"]) and s["sigma_x"] < -100.0
    sx, _ = theoretical_slip(-1.0, 0.0)
    assert np.isfinite(sx) and sx < -1e5


def test_standstill_is_zero_slip():
    s = wheel_slip(0.0, 0.0, 0.0)
    assert all(v == 0.0 for v in s.values())


def test_broadcasting():
    sx, sy = theoretical_slip(0.01, 0.02)
    assert np.ndim(sx) == 0 and np.ndim(sy) == 0
    sx, sy = theoretical_slip(np.zeros((3, 1)), np.zeros(4))
    assert sx.shape == sy.shape == (3, 4)
    s = wheel_slip(np.ones((3, 1)), np.zeros(4), 1.0)
    assert all(v.shape == (3, 4) for v in s.values())
    with pytest.raises(ValueError, match="broadcast"):
        wheel_slip(np.ones(3), np.ones(4), 1.0)


def test_nan_raises_naming_argument():
    with pytest.raises(ValueError, match="kappa"):
        theoretical_slip(np.nan, 0.0)
    with pytest.raises(ValueError, match="alpha"):
        theoretical_slip(0.0, [0.0, np.inf])
    with pytest.raises(ValueError, match="vy"):
        wheel_slip(1.0, np.nan, 1.0)


def test_slip_angle_range():
    with pytest.raises(ValueError, match="alpha"):
        theoretical_slip(0.0, math.pi / 2)


def test_kinematics_from_slip_needs_forward_speed():
    with pytest.raises(ValueError, match="vx"):
        kinematics_from_slip(0.0, 0.01, 0.0)
    vy, vc = kinematics_from_slip(10.0, 0.1, 0.0)
    assert (vy, vc) == (pytest.approx(0.0), pytest.approx(11.0))
